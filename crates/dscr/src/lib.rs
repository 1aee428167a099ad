//! dscr: kinematics of deployable suspended cable robots.
//!
//! A suspended cable robot hangs its end effector from n cables wound on winches at anchors
//! placed high around a site. This crate holds the robot model ([`Robot`], read from TOML with
//! [`Robot::from_toml_str`]), inverse kinematics ([`Robot::inverse_kinematics`]) and the
//! forward-kinematics methods of [`fk`], all behind [`fk::ForwardKinematics`]. It does no I/O:
//! the `dscr` binary reads the files. [`sensitivity`] bounds how far anchor and length errors
//! move the end effector; [`sim`] simulates the paper's comparison of the methods on robots
//! installed with anchor errors; [`calibration`] finds the true anchors (and encoder offsets)
//! from the readings of many poses. [`statics`] finds the cable tensions that hold a platform of
//! known mass ([`Platform`], with each cable's [`TensionLimits`]). [`robots`] holds the built-in
//! ARAS-CAM and other canonical layouts.
//!
//! Every length, position and coordinate is in metres, in the robot's frame: z up, the
//! anchors high, the end effector hanging below them. Equations follow `THEORY.md`, the
//! corrected form of the source paper's, and the docs cite the paper's equation numbers
//! (eq. 4 for the conventional closed form, eqs. 13-19 for least squares, eqs. 5-12 for the
//! sensitivity, Section IV-B for the geometric method, Section V for the simulation).
//!
//! Nothing a user or a file controls makes the library panic: every failure is an [`Error`]
//! value that names the offending cable, pose, key or value.
//!
//! # Example
//!
//! A robot file read and the end effector found from its cable lengths, as in the README:
//!
//! ```
//! use dscr::fk::{ForwardKinematics, Method, FkOptions};
//! use nalgebra::Vector3;
//!
//! let path = std::env::temp_dir().join(format!("robot-{}.toml", std::process::id()));
//! std::fs::write(&path, dscr::robots::aras_cam().to_toml_string())?; // or your own robot file
//!
//! let robot = dscr::Robot::from_toml_str(&std::fs::read_to_string(&path)?)?;
//! let solver = Method::Nonlinear.solver(&robot, FkOptions::for_robot(&robot))?;
//! let lengths = robot.inverse_kinematics(&Vector3::new(0.5, 1.0, -2.5))?;
//! let solution = solver.solve(&lengths)?;
//! println!("{} (residual {} m, {:?})", solution.position, solution.residual_rms, solution.warnings);
//! # std::fs::remove_file(&path)?;
//! # assert!((solution.position - Vector3::new(0.5, 1.0, -2.5)).norm() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The same with the built-in robot and one method's own type, checking the round trip:
//!
//! ```
//! use dscr::fk::{ForwardKinematics, Nonlinear};
//! use nalgebra::Vector3;
//!
//! let robot = dscr::robots::aras_cam();
//! let lengths = robot.inverse_kinematics(&Vector3::new(0.5, 1.0, -2.5))?;
//! let solution = Nonlinear::new(&robot)?.solve(&lengths)?;
//! assert!((solution.position - Vector3::new(0.5, 1.0, -2.5)).norm() < 1e-12);
//! assert!(solution.warnings.is_empty());
//! # Ok::<(), dscr::Error>(())
//! ```
//!
//! More in `crates/dscr/examples/`: `fk_from_file` (positions from a CSV of readings),
//! `sensitivity_map` (a table of the sensitivity index) and `calibrate_from_log` (anchors
//! from a log of readings).

#![deny(missing_docs)]
// Errors are values: nothing a user or a file controls may panic the library (STYLE.md).
// Unit tests may: that is how they fail.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]
// Checks are written `!(x > limit)` on purpose: they also reject NaN, which `x <= limit` lets by.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod admissible;
pub mod calibration;
pub mod catenary;
mod error;
pub mod fk;
mod ik;
mod linalg;
pub mod physical;
mod robot;
pub mod robot_file;
pub mod robots;
pub mod sag;
pub mod sensitivity;
pub mod sim;
pub mod statics;
pub mod winch;
mod workspace_grid;

pub use admissible::{AdmissibleRegion, Placement};
pub use error::{Error, Requirement, Result, RobotFileError, Shortest};
pub use physical::{CableMaterial, LineWeight, Platform, STANDARD_GRAVITY, TensionLimits};
pub use robot::{
    Cable, CablePath, DEFAULT_LENGTH_TOLERANCE, Home, MAX_MAGNITUDE, Robot, Workspace,
};
pub use workspace_grid::WorkspaceGrid;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
