//! dscr: kinematics of deployable suspended cable robots.
//!
//! A suspended cable robot hangs its end effector from n cables wound on winches at anchors
//! placed high around a site. This crate holds the robot model ([`Robot`], read from TOML with
//! [`Robot::from_toml_str`]), inverse kinematics ([`Robot::inverse_kinematics`]) and the
//! forward-kinematics methods of [`fk`], all behind [`fk::ForwardKinematics`]. It does no I/O:
//! the `dscr` binary reads the files. [`sim`] simulates the paper's comparison of the methods
//! on robots installed with anchor errors; [`calibration`] finds the true anchors (and encoder
//! offsets) from the readings of many poses.
//!
//! Equations follow `THEORY.md`, the corrected form of the source paper's.
//!
//! # Example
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

#![deny(missing_docs)]
// Checks are written `!(x > limit)` on purpose: they also reject NaN, which `x <= limit` lets by.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod calibration;
mod error;
pub mod fk;
mod ik;
mod linalg;
mod robot;
pub mod robot_file;
pub mod robots;
pub mod sensitivity;
pub mod sim;

pub use error::{Error, Result};
pub use robot::{Cable, DEFAULT_LENGTH_TOLERANCE, Home, Robot, Workspace};
