//! The estimators a simulation compares, and the paper's claim about them.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

/// One estimator of a simulation: a forward-kinematics method given the nominal robot, or
/// with a correction the paper proposes (Section V).
///
/// # Example
///
/// ```
/// use dscr::sim::Estimator;
///
/// let estimator: Estimator = "geometric+home".parse()?;
/// assert_eq!(estimator, Estimator::GeometricHome);
/// assert_eq!(estimator.name(), "geometric+home");
/// assert_eq!(Estimator::ALL.map(Estimator::name)[1], "least-squares");
/// assert!("kalman".parse::<Estimator>().is_err());
/// assert_eq!(format!("{:<12}|", Estimator::Nonlinear), "nonlinear   |"); // pads as a str
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Estimator {
    /// The conventional closed form (the paper's eq. 4) on the nominal robot.
    Conventional,
    /// Least squares over all cables (eqs. 13-19), one of the paper's two proposals.
    LeastSquares,
    /// Nonlinear least squares on the nominal robot.
    Nonlinear,
    /// The geometric centroid (Section IV-B) without home correction, the paper's other
    /// proposal.
    Geometric,
    /// The geometric centroid plus the offset that maps the home pose's centroid onto the
    /// home pose (Fig. 6).
    GeometricHome,
    /// Nonlinear least squares on the robot a simulated calibration run found.
    Calibrated,
    /// With pulleys on the true robot ([`crate::sim::SimConfig::with_pulley_radius`]) only:
    /// the calibration and nonlinear least squares with the pulley model, where
    /// [`Estimator::Calibrated`] and the others ignore the pulleys.
    CalibratedPulley,
}

impl Estimator {
    /// Every estimator of a simulation of straight cables, in the order of
    /// [`crate::sim::SimRun::methods`]; with pulleys [`Estimator::CalibratedPulley`] follows.
    pub const ALL: [Estimator; 6] = [
        Estimator::Conventional,
        Estimator::LeastSquares,
        Estimator::Nonlinear,
        Estimator::Geometric,
        Estimator::GeometricHome,
        Estimator::Calibrated,
    ];

    /// The proposals whose claim [`Claim`] checks against [`Estimator::Conventional`].
    pub const PROPOSED: [Estimator; 2] = [Estimator::LeastSquares, Estimator::Geometric];

    /// The corrections a claim reports alongside the proposals (those that were run).
    pub const CORRECTED: [Estimator; 3] = [
        Estimator::GeometricHome,
        Estimator::Calibrated,
        Estimator::CalibratedPulley,
    ];

    /// The known names, comma separated, for error messages.
    const NAMES: &'static str = "conventional, least-squares, nonlinear, geometric, geometric+home, calibrated, calibrated+pulley";

    /// The estimator's name, as the command line and its tables spell it.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Conventional => "conventional",
            Estimator::LeastSquares => "least-squares",
            Estimator::Nonlinear => "nonlinear",
            Estimator::Geometric => "geometric",
            Estimator::GeometricHome => "geometric+home",
            Estimator::Calibrated => "calibrated",
            Estimator::CalibratedPulley => "calibrated+pulley",
        }
    }
}

impl fmt::Display for Estimator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Estimator {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Estimator::ALL
            .into_iter()
            .chain([Estimator::CalibratedPulley])
            .find(|e| e.name() == s)
            .ok_or_else(|| Error::UnknownEstimator {
                name: s.to_owned(),
                expected: Estimator::NAMES,
            })
    }
}

/// Serialised as its [`Estimator::name`].
impl serde::Serialize for Estimator {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// Whether the paper's claim holds: both proposed estimators ([`Estimator::PROPOSED`]) have a
/// smaller mean error than the conventional one.
///
/// Made by [`crate::sim::SimRun::claim`] (the mean over the path) and
/// [`crate::sim::TrialsSummary::claim`] (the mean of the trial means).
///
/// # Example
///
/// ```
/// use dscr::sim::{Claim, Estimator};
///
/// let means = [
///     (Estimator::Conventional, 0.3), // m
///     (Estimator::LeastSquares, 0.2),
///     (Estimator::Geometric, f64::NAN), // failed everywhere
/// ];
/// let claim = Claim::from_means(&means);
/// assert_eq!(claim.conventional, Some(0.3));
/// assert!(!claim.holds);
/// assert_eq!(claim.proposed[1], (Estimator::Geometric, None));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The conventional estimator's mean error (m); `None` when it failed everywhere, and then
    /// the claim cannot be checked.
    pub conventional: Option<f64>,
    /// Whether every proposed estimator's mean error is finite and below the conventional
    /// one's; false when the claim cannot be checked.
    pub holds: bool,
    /// The mean error (m) of each of [`Estimator::PROPOSED`]; `None` where it failed
    /// everywhere.
    pub proposed: Vec<(Estimator, Option<f64>)>,
    /// The mean error (m) of each of [`Estimator::CORRECTED`] that was run, NaN where it
    /// failed everywhere.
    pub corrected: Vec<(Estimator, f64)>,
}

impl Claim {
    /// The claim for the mean errors `means` (m) of some estimators; one missing from `means`
    /// counts as failed (and a missing correction is left out).
    pub fn from_means(means: &[(Estimator, f64)]) -> Claim {
        let of = |e: Estimator| means.iter().find(|(m, _)| *m == e).map(|(_, v)| *v);
        let finite = |e: Estimator| of(e).filter(|v| v.is_finite());
        let conventional = finite(Estimator::Conventional);
        let proposed: Vec<(Estimator, Option<f64>)> = Estimator::PROPOSED
            .into_iter()
            .map(|e| (e, finite(e)))
            .collect();
        let holds =
            conventional.is_some_and(|c| proposed.iter().all(|(_, m)| m.is_some_and(|m| m < c)));
        let corrected = Estimator::CORRECTED
            .into_iter()
            .filter_map(|e| of(e).map(|m| (e, m)))
            .collect();
        Claim {
            conventional,
            holds,
            proposed,
            corrected,
        }
    }
}
