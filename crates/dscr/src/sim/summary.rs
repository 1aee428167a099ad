//! A simulation's outcome in numbers: the document `dscr simulate --json` prints.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::sim::config::SimConfig;
use crate::sim::experiment::{ErrorStats, SimRun};
use crate::sim::trials::{TrialStats, TrialsSummary};

/// The numbers of one simulated run and, optionally, of its trials: each estimator's error
/// statistics (m) by name.
///
/// Serialised with its keys in alphabetical order and NaN as `null` (JSON has no NaN): the
/// document `dscr simulate --json` prints.
///
/// # Example
///
/// ```
/// use dscr::sim::{SimConfig, SimSummary, simulate, spiral_path};
///
/// let robot = dscr::robots::aras_cam();
/// let path = spiral_path(&robot.workspace_or_default(), 10);
/// let config = SimConfig::default();
/// let run = simulate(&robot, &path, &config, 0)?;
/// let summary = SimSummary::new(&run, &config, None);
/// assert_eq!(summary.points, 10);
/// assert_eq!(summary.methods.len(), 6);
/// assert!(summary.methods["calibrated"].mean < 1e-6); // exact lengths: calibration is exact
/// assert!(summary.trials.is_none());
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimSummary {
    /// The anchor radius `R` given to the geometric method (m): [`SimRun::anchor_radius`].
    pub anchor_radius: f64,
    /// The home pose of `geometric+home` (m).
    pub home: [f64; 3],
    /// Each estimator's errors over the path (m), by [`crate::sim::Estimator::name`].
    pub methods: BTreeMap<&'static str, ErrorStats>,
    /// Number of path points.
    pub points: usize,
    /// The robot's name.
    pub robot: String,
    /// The seed of the random numbers ([`SimConfig::seed`]).
    pub seed: u64,
    /// The trials' statistics, when there were trials.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trials: Option<TrialsTable>,
}

/// The trials part of a [`SimSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialsTable {
    /// Number of trials.
    pub count: usize,
    /// Each estimator's per-trial mean errors (m), by [`crate::sim::Estimator::name`].
    pub methods: BTreeMap<&'static str, TrialStats>,
}

impl SimSummary {
    /// The summary of `run`, simulated with `config`, and of `trials` if any.
    pub fn new(run: &SimRun, config: &SimConfig, trials: Option<&TrialsSummary>) -> Self {
        Self {
            anchor_radius: run.anchor_radius,
            home: run.home.into(),
            methods: run.methods.iter().map(|m| (m.name(), m.stats())).collect(),
            points: run.path.len(),
            robot: run.true_robot.name().to_owned(),
            seed: config.seed(),
            trials: trials.map(|t| TrialsTable {
                count: t.trials(),
                methods: t.methods.iter().map(|(e, s)| (e.name(), *s)).collect(),
            }),
        }
    }
}
