//! The home mapping (paper Fig. 6): the offset from the centroid of the home readings to the
//! home position, added to every estimate.

use std::sync::OnceLock;

use nalgebra::Vector3;

use super::solver::*;
use crate::error::{Error, Result};

/// The home pose and, once first needed, the offset from its readings' centroid to its
/// position.
#[derive(Debug, Clone)]
pub(super) struct HomeMapping {
    /// Home position (m, robot frame).
    pub(super) position: Vector3<f64>,
    /// Readings at home (m).
    pub(super) readings: Vec<f64>,
    /// `position - centroid` (m), or why there is none; computed at the first use with the
    /// correction on, so that a solver with it off never integrates the home readings.
    pub(super) offset: OnceLock<Result<Vector3<f64>>>,
}

impl Geometric {
    /// The offset added to every centroid (m): home position minus the centroid of the home
    /// readings, or zero without a home pose or with the correction off. The first call with
    /// the correction on computes it; when no point lies in every shell of the home lengths,
    /// this and every solve fail with [`Error::EmptyHomeIntersection`].
    pub fn home_offset(&self) -> Result<Vector3<f64>> {
        match &self.home {
            Some(home) if self.home_correction => {
                home.offset.get_or_init(|| self.map_home(home)).clone()
            }
            _ => Ok(Vector3::zeros()),
        }
    }

    /// The offset from the centroid of `home`'s readings to its position (m).
    ///
    /// With pulleys the home readings are first made straight-cable equivalents at the home
    /// position, as the solve does at its estimate.
    pub(super) fn map_home(&self, home: &HomeMapping) -> Result<Vector3<f64>> {
        let g = &self.geometry;
        let mut readings = home.readings.clone();
        g.straight_equivalent(&(home.position - g.origin), &home.readings, &mut readings);
        let integral = self.integrate(&readings).map_err(|e| match e {
            Error::EmptyIntersection { anchor_radius }
            | Error::ShellsDoNotMeet { anchor_radius, .. }
            | Error::RegionAboveAnchors { anchor_radius, .. } => Error::EmptyHomeIntersection {
                position: home.position.into(),
                anchor_radius,
            },
            other => other,
        })?;
        Ok(home.position - (integral.centroid + self.geometry.origin))
    }
}
