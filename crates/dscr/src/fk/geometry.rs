//! The robot as the solvers see it: anchors relative to their centroid (for round-off at any
//! scale, a stadium as well as a tabletop), length offsets, and the checks and diagnostics
//! every method shares.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::fk::options::FkOptions;
use crate::fk::solution::{FkSolution, Warning, Warnings};
use crate::linalg::condition_from_gram;
use crate::robot::{Robot, Workspace};

/// Anchors, offsets and limits of one robot, prepared once per solver.
#[derive(Debug, Clone)]
pub(crate) struct CableGeometry {
    /// Centroid of the nominal anchors (m); every other position here is relative to it.
    pub(crate) origin: Vector3<f64>,
    /// Nominal anchors relative to `origin` (m).
    pub(crate) anchors: Vec<Vector3<f64>>,
    offsets: Vec<f64>,
    workspace: Option<Workspace>,
    pub(crate) options: FkOptions,
}

/// Length residuals and the Gauss-Newton quantities at one position.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Evaluation {
    /// Sum of squared residuals over all cables (m^2).
    pub(crate) cost: f64,
    /// Largest absolute residual over all cables (m).
    pub(crate) max_abs: f64,
    /// `J^T J` over the cables used, `J` the unit cable directions.
    pub(crate) gram: Matrix3<f64>,
    /// `J^T r` over the cables used (m).
    pub(crate) gradient: Vector3<f64>,
}

impl CableGeometry {
    pub(crate) fn new(robot: &Robot, options: FkOptions) -> Self {
        let origin = robot.anchor_centroid();
        Self {
            origin,
            anchors: robot.anchors().map(|a| a - origin).collect(),
            offsets: robot.cables().iter().map(|c| c.length_offset).collect(),
            workspace: robot.workspace().copied(),
            options,
        }
    }

    pub(crate) fn cable_count(&self) -> usize {
        self.anchors.len()
    }

    /// Checks the count and every reading; afterwards [`Self::lengths`] yields valid lengths.
    pub(crate) fn check(&self, readings: &[f64]) -> Result<()> {
        if readings.len() != self.anchors.len() {
            return Err(Error::CableCount {
                expected: self.anchors.len(),
                found: readings.len(),
            });
        }
        for (i, (&reading, &offset)) in readings.iter().zip(&self.offsets).enumerate() {
            let length = reading - offset;
            if !(reading.is_finite() && length.is_finite() && length >= 0.0) {
                return Err(Error::InvalidCableLength {
                    cable: i + 1,
                    reading,
                    offset,
                });
            }
        }
        Ok(())
    }

    /// Offset-corrected cable lengths `l_i` (m).
    pub(crate) fn lengths<'a>(&'a self, readings: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        readings.iter().zip(&self.offsets).map(|(r, o)| r - o)
    }

    /// Residuals `|P - A_i| - l_i` at `p` (relative to `origin`); the Gram matrix and gradient
    /// over the first `used` cables.
    pub(crate) fn evaluate(&self, p: &Vector3<f64>, readings: &[f64], used: usize) -> Evaluation {
        let mut e = Evaluation {
            cost: 0.0,
            max_abs: 0.0,
            gram: Matrix3::zeros(),
            gradient: Vector3::zeros(),
        };
        // The Gram matrix is symmetric: accumulate its six distinct entries.
        let [mut xx, mut xy, mut xz, mut yy, mut yz, mut zz] = [0.0; 6];
        for (i, (anchor, length)) in self.anchors.iter().zip(self.lengths(readings)).enumerate() {
            let d = p - anchor;
            let distance = d.norm();
            let r = distance - length;
            e.cost += r * r;
            e.max_abs = e.max_abs.max(r.abs());
            // At the anchor itself the direction is undefined and the cable constrains nothing
            // to first order: it adds no row.
            if i < used && distance > 0.0 {
                let inverse = 1.0 / distance;
                let w = inverse * inverse;
                xx += d.x * d.x * w;
                xy += d.x * d.y * w;
                xz += d.x * d.z * w;
                yy += d.y * d.y * w;
                yz += d.y * d.z * w;
                zz += d.z * d.z * w;
                e.gradient += d * (r * inverse);
            }
        }
        e.gram = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        e
    }

    /// The solution value at `p` (relative to `origin`), with the shared diagnostics.
    pub(crate) fn finish(
        &self,
        p: &Vector3<f64>,
        readings: &[f64],
        used: usize,
        iterations: u32,
        converged: bool,
        warnings: Warnings,
    ) -> FkSolution {
        let e = self.evaluate(p, readings, used);
        let condition = condition_from_gram(&e.gram);
        let position = p + self.origin;
        let limit = self.options.consistency_limit();
        let outside = self.workspace.is_some_and(|w| !w.contains(&position));
        FkSolution {
            position,
            residual_rms: (e.cost / self.anchors.len() as f64).sqrt(),
            residual_max: e.max_abs,
            condition,
            iterations,
            converged,
            warnings: warnings
                .with_if(
                    Warning::NearSingular,
                    !(condition <= self.options.condition_limit()),
                )
                .with_if(Warning::InconsistentLengths, e.max_abs > limit)
                .with_if(Warning::OutsideWorkspace, outside)
                .with_if(Warning::NotConverged, !converged),
            region: None,
        }
    }
}
