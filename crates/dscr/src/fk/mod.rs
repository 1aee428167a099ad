//! Forward kinematics: end-effector position from cable lengths, by several methods behind one
//! interface, [`ForwardKinematics`].

mod conventional;
mod difference;
mod geometric;
mod geometry;
mod least_squares;
mod method;
mod monte_carlo;
mod nonlinear;
mod options;
mod solution;

pub use conventional::Conventional;
pub use geometric::Geometric;
pub use least_squares::LeastSquares;
pub use method::{ForwardKinematics, Method};
pub use monte_carlo::monte_carlo_centroid;
pub use nonlinear::Nonlinear;
pub use options::{DEFAULT_CONDITION_LIMIT, DEFAULT_MAX_ITERATIONS, FkOptions};
pub use solution::{FeasibleRegion, FkSolution, Warning, Warnings};
