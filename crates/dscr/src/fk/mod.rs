//! Forward kinematics: end-effector position from cable lengths, by several methods behind one
//! interface, [`ForwardKinematics`].

mod conventional;
mod difference;
mod geometry;
mod least_squares;
mod method;
mod nonlinear;
mod options;
mod solution;

pub use conventional::Conventional;
pub use least_squares::LeastSquares;
pub use method::{ForwardKinematics, Method};
pub use nonlinear::Nonlinear;
pub use options::{DEFAULT_CONDITION_LIMIT, DEFAULT_MAX_ITERATIONS, FkOptions};
pub use solution::{FkSolution, Warning, Warnings};
