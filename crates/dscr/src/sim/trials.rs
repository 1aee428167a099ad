//! Many simulated installations: the distribution of each method's mean error over trials.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::sim::config::SimConfig;
use crate::sim::estimator::{Claim, Estimator};
use crate::sim::experiment::Estimators;

/// Summary of one method's per-trial mean errors (m) over the trials.
///
/// Means, percentiles and maximum are over the trials in which the method solved at least one
/// point (NaN when there is none); percentiles are nearest-rank: the `p` percentile of `N`
/// sorted values is the one of rank `ceil(p / 100 * N)` (from 1), so the median of an even
/// count is the lower of the middle two.
///
/// Serialised with its fields in alphabetical order (the keys of `dscr simulate --json`), NaN
/// as `null`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TrialStats {
    /// Fraction of all trials (0 to 1) whose mean error is below the conventional method's in
    /// the same trial; a trial where either failed at every point does not count as beating.
    /// 0 for the conventional method itself.
    pub beats_conventional: f64,
    /// Largest per-trial mean error (m).
    pub max: f64,
    /// Mean of the per-trial mean errors (m).
    pub mean: f64,
    /// Median (nearest-rank 50th percentile) of the per-trial mean errors (m).
    pub median: f64,
    /// Nearest-rank 95th percentile of the per-trial mean errors (m).
    pub p95: f64,
}

/// The outcome of [`simulate_trials`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrialsSummary {
    /// Each estimator's statistics, in the order of [`Estimator::ALL`].
    pub methods: Vec<(Estimator, TrialStats)>,
    /// The mean error (m) of each estimator (in the order of [`Estimator::ALL`]) in each
    /// trial: `trial_means[method][trial]`, NaN where the method solved no point of the trial.
    pub trial_means: Vec<Vec<f64>>,
}

impl TrialsSummary {
    /// Number of trials summarised.
    pub fn trials(&self) -> usize {
        self.trial_means.first().map_or(0, Vec::len)
    }

    /// Whether the paper's claim holds over the trials, on the mean of each estimator's
    /// per-trial mean errors.
    pub fn claim(&self) -> Claim {
        let means: Vec<(Estimator, f64)> = self.methods.iter().map(|(e, s)| (*e, s.mean)).collect();
        Claim::from_means(&means)
    }
}

/// Runs `trials` simulated installations (trial k is [`crate::sim::simulate`] with
/// `trial = k`, so the whole is reproducible from `config.seed`) in parallel with rayon, and
/// summarises each method's mean error per trial (m).
///
/// `progress(1)` is called after each trial, from the worker threads, in no fixed order: a
/// progress bar can count them. The solvers are built once for all trials.
///
/// Fails on `trials == 0` and on everything [`crate::sim::simulate`] fails on.
///
/// # Example
///
/// ```
/// use dscr::sim::{SimConfig, simulate_trials, spiral_path};
///
/// let robot = dscr::robots::aras_cam();
/// let path = spiral_path(&robot.workspace_or_default(), 10);
/// let summary = simulate_trials(&robot, &path, &SimConfig::default(), 4, &|_| {})?;
/// assert_eq!(summary.trials(), 4);
/// let (estimator, stats) = summary.methods[2];
/// assert_eq!(estimator.name(), "nonlinear");
/// assert!(stats.median <= stats.p95 && stats.p95 <= stats.max);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn simulate_trials(
    nominal: &Robot,
    path: &[Vector3<f64>],
    config: &SimConfig,
    trials: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<TrialsSummary> {
    if trials == 0 {
        return Err(Error::NonPositiveSetting {
            key: "trials",
            value: 0.0,
        });
    }
    let estimators = Estimators::new(nominal, path, config)?;
    let per_trial: Vec<Vec<f64>> = (0..trials as u64)
        .into_par_iter()
        .map(|trial| {
            let run = estimators.run(trial)?;
            progress(1);
            Ok(run.methods.iter().map(|m| m.stats().mean).collect())
        })
        .collect::<Result<_>>()?;
    let list = estimators.estimators();
    let trial_means: Vec<Vec<f64>> = (0..list.len())
        .map(|m| {
            per_trial
                .iter()
                .map(|means| means.get(m).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let conventional = trial_means.first().cloned().unwrap_or_default();
    let methods = list
        .into_iter()
        .zip(&trial_means)
        .map(|(estimator, means)| (estimator, trial_stats(means, &conventional)))
        .collect();
    Ok(TrialsSummary {
        methods,
        trial_means,
    })
}

/// The statistics of one method's per-trial means against the conventional method's.
fn trial_stats(means: &[f64], conventional: &[f64]) -> TrialStats {
    let mut solved: Vec<f64> = means.iter().copied().filter(|m| m.is_finite()).collect();
    solved.sort_by(f64::total_cmp);
    let beating = means
        .iter()
        .zip(conventional)
        .filter(|(m, c)| m < c)
        .count();
    TrialStats {
        mean: solved.iter().sum::<f64>() / solved.len() as f64,
        median: nearest_rank(&solved, 50.0),
        p95: nearest_rank(&solved, 95.0),
        max: solved.last().copied().unwrap_or(f64::NAN),
        beats_conventional: beating as f64 / means.len().max(1) as f64,
    }
}

/// The nearest-rank `percentile` (0 to 100) of `sorted` (ascending): the value of rank
/// `ceil(percentile / 100 * N)`, at least 1; NaN for no values.
fn nearest_rank(sorted: &[f64], percentile: f64) -> f64 {
    let rank = (percentile / 100.0 * sorted.len() as f64).ceil() as usize;
    sorted
        .get(rank.clamp(1, sorted.len().max(1)) - 1)
        .copied()
        .unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_by_hand() {
        let sorted: Vec<f64> = (1..=20).map(f64::from).collect();
        // ceil(0.5 * 20) = 10, ceil(0.95 * 20) = 19, ceil(0.01 * 20) = 1.
        assert_eq!(nearest_rank(&sorted, 50.0), 10.0);
        assert_eq!(nearest_rank(&sorted, 95.0), 19.0);
        assert_eq!(nearest_rank(&sorted, 1.0), 1.0);
        assert_eq!(nearest_rank(&sorted, 0.0), 1.0);
        assert_eq!(nearest_rank(&sorted, 100.0), 20.0);
        // Odd count: the middle value; ceil(0.95 * 5) = 5.
        assert_eq!(nearest_rank(&[1.0, 2.0, 3.0, 4.0, 5.0], 50.0), 3.0);
        assert_eq!(nearest_rank(&[1.0, 2.0, 3.0, 4.0, 5.0], 95.0), 5.0);
        assert!(nearest_rank(&[], 50.0).is_nan());
    }

    #[test]
    fn trial_stats_by_hand() {
        let means = [0.4, 0.1, f64::NAN, 0.3];
        let conventional = [0.5, 0.05, 0.2, 0.3];
        let stats = trial_stats(&means, &conventional);
        // Over the three solved trials 0.1, 0.3, 0.4.
        assert!((stats.mean - 0.8 / 3.0).abs() < 1e-15);
        assert_eq!(stats.median, 0.3); // rank ceil(1.5) = 2
        assert_eq!(stats.p95, 0.4); // rank ceil(2.85) = 3
        assert_eq!(stats.max, 0.4);
        // Only trial 0 is below (trial 3 ties, trial 2 failed), out of 4.
        assert_eq!(stats.beats_conventional, 0.25);
        let itself = trial_stats(&conventional, &conventional);
        assert_eq!(itself.beats_conventional, 0.0);
    }

    #[test]
    fn trial_stats_of_all_failures_are_nan() {
        let stats = trial_stats(&[f64::NAN, f64::NAN], &[0.1, 0.2]);
        assert!(stats.mean.is_nan() && stats.median.is_nan() && stats.max.is_nan());
        assert_eq!(stats.beats_conventional, 0.0);
    }
}
