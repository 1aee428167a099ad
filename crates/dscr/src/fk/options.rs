//! Settings shared by the forward-kinematics methods.

use crate::error::{Requirement, Result};
use crate::robot::{DEFAULT_LENGTH_TOLERANCE, Robot, length_setting};

/// Default [`FkOptions::condition_limit`] (no unit).
pub const DEFAULT_CONDITION_LIMIT: f64 = 100.0;

/// Default [`FkOptions::max_iterations`].
pub const DEFAULT_MAX_ITERATIONS: u32 = 100;

/// Settings of a forward-kinematics solve.
///
/// Each setter validates its value when it is set, so a bad value is reported before any
/// solve; a value out of its range is [`Error::OutOfRangeSetting`](crate::Error::OutOfRangeSetting),
/// named by the setter (`condition_limit`, `tolerance`).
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
///
/// // The geometric method's settings: its centroid tolerance and the home correction.
/// let geometric = options.with_tolerance(1e-3)?.with_home_correction(false);
/// assert_eq!(geometric.tolerance(), Some(1e-3));
/// assert_eq!(
///     options.with_condition_limit(0.5).unwrap_err().to_string(),
///     "condition_limit must be at least 1 (got 0.5)"
/// );
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkOptions {
    anchor_radius: f64,
    length_tolerance: f64,
    condition_limit: f64,
    max_iterations: u32,
    tolerance: Option<f64>,
    home_correction: bool,
    equilibrium_check: bool,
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
            tolerance: None,
            home_correction: true,
            equilibrium_check: false,
        }
    }

    /// Anchor-uncertainty radius `R` (m, finite, at least 0 and at most
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE)) assumed by the consistency check, and the
    /// shells' half thickness of the geometric method (which needs it above 0).
    pub fn with_anchor_radius(mut self, radius: f64) -> Result<Self> {
        let radius = Requirement::NonNegative("radius").check("anchor_radius", radius)?;
        self.anchor_radius = length_setting("anchor_radius", radius)?;
        Ok(self)
    }

    /// Tolerance on the length readings (m, finite, at least 0 and at most
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE)), beyond the anchor radius.
    pub fn with_length_tolerance(mut self, tolerance: f64) -> Result<Self> {
        let tolerance =
            Requirement::NonNegative("tolerance").check("length_tolerance", tolerance)?;
        self.length_tolerance = length_setting("length_tolerance", tolerance)?;
        Ok(self)
    }

    /// `geometric` only: the accuracy of the centroid (m, finite and above 0; at least
    /// [`Geometric::min_tolerance`](crate::fk::Geometric::min_tolerance), which the solver
    /// checks when it is built); default
    /// [`Geometric::DEFAULT_TOLERANCE`](crate::fk::Geometric::DEFAULT_TOLERANCE).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        self.tolerance = Some(Requirement::Positive("tolerance").check("tolerance", tolerance)?);
        Ok(self)
    }

    /// `geometric` only: whether to add the home correction (the offset from the home
    /// readings' centroid to the home position, m) when the robot has a home pose; on by
    /// default.
    pub fn with_home_correction(mut self, on: bool) -> Self {
        self.home_correction = on;
        self
    }

    /// `sag` only: whether each cold solve is repeated from six starts
    /// [`SAG_CHECK_SPREAD`](crate::fk::SAG_CHECK_SPREAD) of the robot's span away, to flag
    /// [`OtherEquilibrium`](crate::fk::Warning::OtherEquilibrium) when one of them ends at
    /// another equilibrium; off by default (it costs about eight times the solve).
    pub fn with_equilibrium_check(mut self, on: bool) -> Self {
        self.equilibrium_check = on;
        self
    }

    /// Condition number (no unit, at least 1) above which a solution is flagged
    /// [`NearSingular`]; see [`FkSolution::condition`](crate::fk::FkSolution::condition).
    ///
    /// [`NearSingular`]: crate::fk::Warning::NearSingular
    pub fn with_condition_limit(mut self, limit: f64) -> Result<Self> {
        self.condition_limit = Requirement::AtLeast(1.0).check("condition_limit", limit)?;
        Ok(self)
    }

    /// Iteration limit of the iterative methods (`nonlinear`: Levenberg-Marquardt steps);
    /// at least 1.
    pub fn with_max_iterations(mut self, iterations: u32) -> Result<Self> {
        Requirement::AtLeast(1.0).check("max_iterations", f64::from(iterations))?;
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

    /// The geometric centroid's tolerance (m) when one was set; `None` for the method's
    /// default.
    pub fn tolerance(&self) -> Option<f64> {
        self.tolerance
    }

    /// Whether `sag` checks for other equilibria ([`FkOptions::with_equilibrium_check`]).
    pub fn equilibrium_check(&self) -> bool {
        self.equilibrium_check
    }

    /// Whether the geometric method adds the home correction.
    pub fn home_correction(&self) -> bool {
        self.home_correction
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
