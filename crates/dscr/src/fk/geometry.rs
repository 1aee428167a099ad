//! The robot as the solvers see it: anchors relative to their centroid (for round-off at any
//! scale, a stadium as well as a tabletop), length offsets, and the checks and diagnostics
//! every method shares.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::fk::options::FkOptions;
use crate::fk::solution::{FkSolution, Warning, Warnings};
use crate::linalg::condition_from_gram;
use crate::robot::{MAX_MAGNITUDE, Robot, Workspace};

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
    /// The Hessian of half the cost over the cables used (1): `J^T J` plus, from
    /// [`CableGeometry::evaluate_newton`], the residuals' curvature `sum (r_i / d_i) (I - u_i u_i^T)`.
    pub(crate) hessian: Matrix3<f64>,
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

    /// Checks the count and every reading (finite, at least its offset, a length within
    /// [`MAX_MAGNITUDE`]); afterwards [`Self::lengths`] yields valid lengths.
    #[inline]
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
            if length > MAX_MAGNITUDE {
                return Err(Error::OutOfRange {
                    what: format!("cable {} length", i + 1),
                    value: length,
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
        self.evaluate_with(p, readings, used, false)
    }

    /// [`Self::evaluate`] with [`Evaluation::hessian`] the exact Hessian of half the cost, for
    /// Newton steps that converge fast also when the residuals are large.
    pub(crate) fn evaluate_newton(
        &self,
        p: &Vector3<f64>,
        readings: &[f64],
        used: usize,
    ) -> Evaluation {
        self.evaluate_with(p, readings, used, true)
    }

    #[inline(always)]
    fn evaluate_with(
        &self,
        p: &Vector3<f64>,
        readings: &[f64],
        used: usize,
        second_order: bool,
    ) -> Evaluation {
        let mut e = Evaluation {
            cost: 0.0,
            max_abs: 0.0,
            gram: Matrix3::zeros(),
            hessian: Matrix3::zeros(),
            gradient: Vector3::zeros(),
        };
        // Symmetric matrices: accumulate the six distinct entries. The residuals' own
        // curvature is `(r / d) (I - u u^T)` per cable, `u` the unit direction.
        let [mut xx, mut xy, mut xz, mut yy, mut yz, mut zz] = [0.0; 6];
        let [mut cxx, mut cxy, mut cxz, mut cyy, mut cyz, mut czz] = [0.0; 6];
        let mut trace = 0.0;
        for (i, (anchor, length)) in self.anchors.iter().zip(self.lengths(readings)).enumerate() {
            let d = p - anchor;
            let distance = d.norm();
            let r = distance - length;
            e.cost += r * r;
            e.max_abs = e.max_abs.max(r.abs());
            // At the anchor itself the direction is undefined and the cable constrains nothing
            // to first order: it adds no row.
            if i < used && distance > 0.0 {
                // 1/d^2 from d^2, not from d: the division need not wait for the square root.
                let w = 1.0 / d.norm_squared();
                let inverse = distance * w;
                xx += d.x * d.x * w;
                xy += d.x * d.y * w;
                xz += d.x * d.z * w;
                yy += d.y * d.y * w;
                yz += d.y * d.z * w;
                zz += d.z * d.z * w;
                e.gradient += d * (r * inverse);
                if second_order {
                    let c = r * inverse * w;
                    trace += r * inverse;
                    cxx += d.x * d.x * c;
                    cxy += d.x * d.y * c;
                    cxz += d.x * d.z * c;
                    cyy += d.y * d.y * c;
                    cyz += d.y * d.z * c;
                    czz += d.z * d.z * c;
                }
            }
        }
        e.gram = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        e.hessian = if second_order {
            e.gram + Matrix3::from_diagonal_element(trace)
                - Matrix3::new(cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz)
        } else {
            e.gram
        };
        e
    }

    /// The solution value at `p` (relative to `origin`), with the shared diagnostics; an
    /// error naming `method` when `p` is not finite.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn finish(
        &self,
        method: &'static str,
        p: &Vector3<f64>,
        readings: &[f64],
        used: usize,
        iterations: u32,
        converged: bool,
        warnings: Warnings,
    ) -> Result<FkSolution> {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(Error::NonFiniteSolution { method });
        }
        let e = self.evaluate(p, readings, used);
        let condition = condition_from_gram(&e.gram);
        let position = p + self.origin;
        let limit = self.options.consistency_limit();
        let outside = self.workspace.is_some_and(|w| !w.contains(&position));
        Ok(FkSolution {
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
        })
    }
}
