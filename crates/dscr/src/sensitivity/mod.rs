//! Kinematic sensitivity (THEORY.md, "Sensitivity analysis", eqs. 5-12): how far the end
//! effector moves, to first order, when the anchors and cable lengths are off.
//!
//! Differentiating the inverse kinematics gives `Jx dP = Jp dp` ([`jacobians`]); the index
//! [`sensitivity`] is the largest position error (m) that unit errors of a chosen set of
//! parameters ([`ParameterSet`]) can cause, measured by a chosen [`Norm`] on the parameters;
//! [`worst_case_error`] is the same for errors within given bounds, and [`sensitivity_map`]
//! evaluates the index on a grid of positions, in parallel.
//!
//! # Example
//!
//! ```
//! use dscr::sensitivity::{Norm, ParameterSet, sensitivity};
//! use nalgebra::Vector3;
//!
//! let robot = dscr::robots::aras_cam();
//! let high = sensitivity(&robot, &Vector3::new(0.0, 0.0, -0.5), ParameterSet::Lengths, Norm::Infinity)?;
//! let low = sensitivity(&robot, &Vector3::new(0.0, 0.0, -2.5), ParameterSet::Lengths, Norm::Infinity)?;
//! // Near the anchor plane 1 mm of error in each cable can move the end effector 1 cm.
//! assert!(high > 10.0 && low < 3.0);
//! # Ok::<(), dscr::Error>(())
//! ```

mod geometry;
mod index;
mod jacobian;
mod map;
mod map_grid;
mod numerics;
mod parameters;
// `pub(crate)` for [`crate::testing`], which re-exports the brute-force reference.
pub(crate) mod zonotope;

pub use index::{sensitivity, worst_case_error};
pub use jacobian::{Jacobians, jacobians};
pub use map::{SensitivityMap, sensitivity_map};
pub use map_grid::MapGrid;
pub use parameters::{DEFAULT_PULLEY_RADIUS_BOUND, Norm, ParameterSet};
pub use zonotope::zonotope_max_norm;
