//! Forward kinematics: end-effector position (m) from cable-length readings (m), by several
//! methods behind one interface, [`ForwardKinematics`]:
//!
//! - [`Conventional`]: the paper's closed form from cables 1-3 (THEORY.md eq. 4);
//! - [`LeastSquares`]: linear least squares on the cyclic differences of all cables
//!   (eqs. 13-19);
//! - [`Nonlinear`]: Levenberg-Marquardt on the length residuals of all cables;
//! - [`Geometric`]: the centroid of the intersection of the cables' shells, with guaranteed
//!   bounds (Section IV-B); [`monte_carlo_centroid`] is its slow reference;
//! - [`Sag`]: cables that sag under their weight and stretch under their tension (the elastic
//!   catenary, [`crate::sag`]), for a robot with a platform and cable materials.
//!
//! [`Method`] names them for the command line and makes their solvers; [`FkOptions`] holds
//! the settings they share; [`Tracker`] solves a stream of readings, each sample
//! warm-started from the previous ones.

mod conventional;
mod difference;
mod geometric;
mod geometry;
mod least_squares;
mod method;
mod monte_carlo;
mod nonlinear;
mod options;
mod sag;
mod solution;
mod tracker;

pub use conventional::Conventional;
pub use geometric::Geometric;
pub use geometric::{Section, SectionPlane, ShellCircle, ShellSphere};
pub use least_squares::LeastSquares;
pub use method::{ForwardKinematics, Method};
pub use monte_carlo::monte_carlo_centroid;
pub use nonlinear::Nonlinear;
pub use options::{DEFAULT_CONDITION_LIMIT, DEFAULT_MAX_ITERATIONS, FkOptions};
pub use sag::{SAG_CHECK_SPREAD, Sag};
pub use solution::{FeasibleRegion, FkSolution, Warning, Warnings};
pub use tracker::Tracker;
