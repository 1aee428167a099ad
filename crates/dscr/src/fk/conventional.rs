//! `conventional`: the paper's closed form from cables 1-3 (THEORY.md eq. 4, corrected).

use nalgebra::Vector3;

use crate::error::Result;
use crate::fk::difference::ClosedForm;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::options::FkOptions;
use crate::fk::solution::FkSolution;
use crate::robot::Robot;

/// The textbook forward kinematics: the intersection of the spheres of cables 1, 2 and 3, the
/// root below the anchors. Any further cable is ignored (its residual is still reported).
///
/// For the paper's rectangle layout this is eq. 4,
/// `x = (l2^2 - l3^2) / 2a`, `y = (l1^2 - l2^2) / 2b`,
/// `z = h - sqrt(l1^2 - (x + a/2)^2 - (y + b/2)^2)`; for anchors in general position it is the
/// same three-sphere trilateration. When the spheres do not meet it fails with
/// [`Error::NoRealRoot`](crate::Error::NoRealRoot) rather than return NaN.
///
/// # Example
///
/// ```
/// use dscr::fk::{Conventional, ForwardKinematics};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let truth = Vector3::new(1.0, -0.5, -2.0);
/// let lengths = robot.inverse_kinematics(&truth)?;
/// let solution = Conventional::new(&robot)?.solve(&lengths)?;
/// assert!((solution.position - truth).norm() < 1e-12);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Conventional(ClosedForm);

impl Conventional {
    /// The solver for `robot` with the robot's own options.
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options`; fails when anchors 1-3 lie on one line.
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        ClosedForm::new(robot, options, Some(3), Method::Conventional).map(Self)
    }
}

impl ForwardKinematics for Conventional {
    fn method(&self) -> Method {
        Method::Conventional
    }

    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        self.0.solve(readings)
    }

    fn solve_position(&self, readings: &[f64]) -> Result<Vector3<f64>> {
        self.0.solve_position(readings)
    }
}
