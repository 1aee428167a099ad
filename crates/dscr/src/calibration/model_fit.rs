//! The test of a fit against its noise model: the chi-square of the readings' residuals
//! against the chi-square distribution of their degrees of freedom.
//!
//! The prior's terms are left out of the test. The nominal robot's anchor radius is a bound
//! on the installation error more than a standard deviation, so the prior's residuals are
//! not chi-square distributed; with them in, a correct model gives p-values biased towards 1
//! and a poor fit passes more easily. The readings' own residuals have, when the noise model
//! holds, a chi-square distribution with as many degrees of freedom as there are readings
//! less the unknowns they fix: 3 per pose of unknown position and every robot parameter but
//! the frame's motions that only the prior fixes.

use crate::calibration::chi_square::{chi_square_upper_tail, huber_expectation};
use crate::calibration::problem::{Problem, State};
use crate::calibration::report::{FitVerdict, ModelFit};
use crate::error::{Error, Result};

/// Chi-square per degree of freedom above which the fit is reported as failed.
pub(crate) const CHI_SQUARE_LIMIT: f64 = 3.0;

/// p-value (no unit) below which a fit is poor: one fit in a thousand whose noise model holds
/// is called poor.
pub(crate) const POOR_FIT_P: f64 = 1e-3;

/// Degrees of freedom of the readings: readings less 3 per pose of unknown position, less the
/// robot's parameters that the readings fix (all but the frame's free motions).
fn readings_dof(problem: &Problem) -> usize {
    let fixed = problem
        .parameter_count()
        .saturating_sub(problem.gauge_dimension());
    problem.degrees_of_freedom().saturating_sub(fixed)
}

/// The readings' part of twice the objective `cost` at `state` (the prior's removed), in
/// units comparable to a chi-square: a Huber objective is divided by its expectation per
/// reading under Gaussian noise.
fn readings_chi_square(problem: &Problem, state: &State, cost: f64) -> f64 {
    let prior: f64 = (0..problem.n).map(|i| problem.prior_cost(state, i)).sum();
    (cost - prior).max(0.0) / huber_expectation(problem.huber)
}

/// Whether the noise model explains the fit at `state` (twice-objective `cost`) within
/// [`CHI_SQUARE_LIMIT`] per degree of freedom of the readings, every pose counted: the test
/// that decides whether the solver tries other starts.
pub(crate) fn explained(problem: &Problem, state: &State, cost: f64) -> bool {
    readings_chi_square(problem, state, cost)
        <= CHI_SQUARE_LIMIT * readings_dof(problem).max(1) as f64
}

/// The test of `state`, whose twice-objective is `cost`, with the measurements `outliers`
/// (indices) flagged; [`Error::CalibrationFailed`] above [`CHI_SQUARE_LIMIT`] per degree of
/// freedom.
///
/// Least squares tests every reading, the outliers' too: nothing has bounded their pull. A
/// Huber loss has, and reports them, so its test leaves their readings out, and divides the
/// Huber objective of the rest by its expectation per reading under Gaussian noise, which
/// makes it comparable to a chi-square. A Huber fit that calls half the poses or more
/// outliers, or leaves no degree of freedom among the rest, explains nothing and fails, with
/// the statistic over all poses. With no degree of freedom at all the readings cannot show a
/// misfit: the verdict is [`FitVerdict::Untestable`].
pub(crate) fn model_fit(
    problem: &Problem,
    state: &State,
    cost: f64,
    outliers: &[usize],
) -> Result<ModelFit> {
    let dof = readings_dof(problem);
    let all = readings_chi_square(problem, state, cost);
    let (chi_square, tested_dof) = if problem.huber.is_finite() {
        let mut removed_cost = 0.0;
        let mut removed_dof = 0;
        for &k in outliers {
            if let Some(pose) = state.poses.get(k) {
                removed_cost += problem.pose_cost(state, k, pose);
                let known = problem.known.get(k).is_some_and(Option::is_some);
                removed_dof += if known { problem.n } else { problem.n - 3 };
            }
        }
        if 2 * outliers.len() >= problem.pose_count() || removed_dof > 0 && removed_dof >= dof {
            return Err(failure(problem, all, dof, outliers));
        }
        let removed = removed_cost / huber_expectation(problem.huber);
        ((all - removed).max(0.0), dof.saturating_sub(removed_dof))
    } else {
        (all, dof)
    };
    if tested_dof == 0 {
        return Ok(ModelFit {
            chi_square,
            degrees_of_freedom: 0,
            p_value: f64::NAN,
            verdict: FitVerdict::Untestable,
            std_scale: 1.0,
        });
    }
    if !(chi_square <= CHI_SQUARE_LIMIT * tested_dof as f64) {
        return Err(failure(problem, chi_square, tested_dof, outliers));
    }
    let p_value = chi_square_upper_tail(chi_square, tested_dof);
    let verdict = if p_value < POOR_FIT_P {
        FitVerdict::Poor
    } else {
        FitVerdict::Good
    };
    let std_scale = match verdict {
        FitVerdict::Poor => (chi_square / tested_dof as f64).sqrt().max(1.0),
        FitVerdict::Good | FitVerdict::Untestable => 1.0,
    };
    Ok(ModelFit {
        chi_square,
        degrees_of_freedom: tested_dof,
        p_value,
        verdict,
        std_scale,
    })
}

/// The error of a fit whose statistic `chi_square` over `dof` degrees of freedom fails.
fn failure(problem: &Problem, chi_square: f64, dof: usize, outliers: &[usize]) -> Error {
    let per_dof = chi_square / dof.max(1) as f64;
    Error::CalibrationFailed {
        // An overflowing objective still says "far too large", as a number.
        chi_square_per_dof: if per_dof.is_finite() {
            per_dof
        } else {
            f64::MAX
        },
        outliers: outliers.to_vec(),
        poses: problem.pose_count(),
        robust: problem.huber.is_finite(),
    }
}
