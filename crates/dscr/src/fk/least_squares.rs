//! `least-squares`: the paper's linear least squares on the cyclic differences of all cables
//! (THEORY.md eqs. 13-19, corrected).

use nalgebra::Vector3;

use crate::error::Result;
use crate::fk::difference::ClosedForm;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::options::FkOptions;
use crate::fk::solution::FkSolution;
use crate::robot::Robot;

/// Linear least squares on `2 (A_j - A_i) . P = l_i^2 - l_j^2 - |A_i|^2 + |A_j|^2` for the
/// cyclic pairs (1,2), (2,3), ..., (n,1).
///
/// When all anchors share one height this is exactly the paper's estimator: x and y from
/// `X = (U^T U)^-1 U^T theta` (eq. 18) and z from cable 1 (eq. 19), so it equals the paper's
/// numbers even on inconsistent lengths. Anchors in a tilted plane get the same treatment in
/// the plane's own axes, and so do anchors that are only nearly coplanar (smallest singular
/// value of the difference matrix below 1e-3 of the largest), where the full solve would
/// amplify round-off and noise along the normal by the inverse of that ratio; the normal part
/// then comes from cable 1's sphere, still exact on exact lengths. Otherwise the z column is
/// kept and exact lengths give the exact pose.
///
/// # Example
///
/// ```
/// use dscr::fk::{ForwardKinematics, LeastSquares};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::stadium();
/// let truth = Vector3::new(40.0, 30.0, 12.0);
/// let lengths = robot.inverse_kinematics(&truth)?;
/// let solution = LeastSquares::new(&robot)?.solve(&lengths)?;
/// assert!((solution.position - truth).norm() < 1e-9);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct LeastSquares(ClosedForm);

impl LeastSquares {
    /// The solver for `robot` with the robot's own options.
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options`.
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        ClosedForm::new(robot, options, None, Method::LeastSquares).map(Self)
    }
}

impl ForwardKinematics for LeastSquares {
    fn method(&self) -> Method {
        Method::LeastSquares
    }

    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        self.0.solve(readings)
    }

    fn solve_position(&self, readings: &[f64]) -> Result<Vector3<f64>> {
        self.0.solve_position(readings)
    }
}
