//! Settings shared by the forward-kinematics methods.

use crate::error::{Error, Result};
use crate::robot::{DEFAULT_LENGTH_TOLERANCE, Robot, length_setting};

/// Default [`FkOptions::condition_limit`] (no unit).
pub const DEFAULT_CONDITION_LIMIT: f64 = 100.0;

/// Default [`FkOptions::max_iterations`].
pub const DEFAULT_MAX_ITERATIONS: u32 = 100;

/// Settings of a forward-kinematics solve.
///
/// Each setter validates its value when it is set.
///
/// # Example
///
/// ```
/// use dscr::fk::FkOptions;
///
/// let robot = dscr::robots::aras_cam();
/// let options = FkOptions::for_robot(&robot).with_length_tolerance(0.002)?;
/// assert_eq!(options.consistency_limit(), 0.25 + 0.002);
/// assert!(FkOptions::for_robot(&robot).with_length_tolerance(-1.0).is_err());
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkOptions {
    anchor_radius: f64,
    length_tolerance: f64,
    condition_limit: f64,
    max_iterations: u32,
}

impl FkOptions {
    /// The robot's anchor radius (0 when it has none) and length tolerance (default
    /// [`DEFAULT_LENGTH_TOLERANCE`]), and the default limits.
    pub fn for_robot(robot: &Robot) -> Self {
        Self {
            anchor_radius: robot.anchor_radius().unwrap_or(0.0),
            length_tolerance: robot.length_tolerance().unwrap_or(DEFAULT_LENGTH_TOLERANCE),
            condition_limit: DEFAULT_CONDITION_LIMIT,
            max_iterations: DEFAULT_MAX_ITERATIONS,
        }
    }

    /// Anchor-uncertainty radius `R` (m) assumed by the consistency check.
    pub fn with_anchor_radius(mut self, radius: f64) -> Result<Self> {
        self.anchor_radius = length_setting("anchor_radius", radius)?;
        Ok(self)
    }

    /// Tolerance on the length readings (m), beyond the anchor radius.
    pub fn with_length_tolerance(mut self, tolerance: f64) -> Result<Self> {
        self.length_tolerance = length_setting("length_tolerance", tolerance)?;
        Ok(self)
    }

    /// Condition number (no unit, at least 1) above which a solution is flagged
    /// [`NearSingular`]; see [`FkSolution::condition`](crate::fk::FkSolution::condition).
    ///
    /// [`NearSingular`]: crate::fk::Warning::NearSingular
    pub fn with_condition_limit(mut self, limit: f64) -> Result<Self> {
        if !(limit >= 1.0) || limit.is_nan() {
            return Err(Error::NonPositiveSetting {
                key: "condition_limit (>= 1)",
                value: limit,
            });
        }
        self.condition_limit = limit;
        Ok(self)
    }

    /// Iteration limit of the iterative methods (`nonlinear`: Levenberg-Marquardt steps);
    /// at least 1.
    pub fn with_max_iterations(mut self, iterations: u32) -> Result<Self> {
        if iterations == 0 {
            return Err(Error::NonPositiveSetting {
                key: "max_iterations",
                value: 0.0,
            });
        }
        self.max_iterations = iterations;
        Ok(self)
    }

    /// Anchor radius `R` (m).
    pub fn anchor_radius(&self) -> f64 {
        self.anchor_radius
    }

    /// Length tolerance (m).
    pub fn length_tolerance(&self) -> f64 {
        self.length_tolerance
    }

    /// Condition-number limit (no unit).
    pub fn condition_limit(&self) -> f64 {
        self.condition_limit
    }

    /// Iteration limit.
    pub fn max_iterations(&self) -> u32 {
        self.max_iterations
    }

    /// Largest length residual (m) that consistent lengths can leave: `R + length_tolerance`.
    ///
    /// At the true position every residual against the nominal anchors is at most `R` (the
    /// true anchor is within `R` of the nominal one) plus the reading's own error, so an RMS
    /// residual above this limit at the best position proves that no position fits.
    pub fn consistency_limit(&self) -> f64 {
        self.anchor_radius + self.length_tolerance
    }
}
