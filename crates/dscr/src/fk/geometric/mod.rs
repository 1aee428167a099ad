//! `geometric`: the centroid of the intersection of the cables' shells (the paper's
//! Section IV-B, THEORY.md "Geometrical method").
//!
//! One file a step: [`solver`] (the settings and the solve), [`home`] (the home mapping),
//! [`shells`] (bounds over a cell), [`zoom`] (onto the support), [`integration`] (the
//! centroid), [`bounds`] (the guarantees).

mod bounds;
mod home;
mod integration;
mod section;
mod shells;
mod solver;
mod zoom;

pub use section::{Section, SectionPlane, ShellCircle, ShellSphere};
pub use solver::Geometric;
