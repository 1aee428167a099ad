//! The cyclic-difference linear system shared by `conventional` (cables 1-3) and
//! `least-squares` (all cables).
//!
//! Subtracting the squared-length equations of cables i and j = i + 1 (cyclically) removes
//! `|P|^2` (THEORY.md eqs. 13-17, corrected):
//!
//! ```text
//! 2 (A_j - A_i) . P = l_i^2 - l_j^2 - |A_i|^2 + |A_j|^2
//! ```
//!
//! When the anchors used span 3-D these equations give `P` in full by linear least squares.
//! When they are coplanar (always for three cables; for the paper's robot all anchors share one
//! height) the equations fix only the in-plane part of `P` (eq. 18), and the distance from the
//! plane comes from cable 1 (eq. 19), choosing the root below the anchors. In both cases the
//! least-squares solution is linear in the squared lengths, so it is precomputed as
//! `P = k0 + sum_i h_i l_i^2` and a solve costs a few multiply-adds per cable.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::fk::geometry::CableGeometry;
use crate::fk::method::Method;
use crate::fk::solution::{Warning, Warnings};
use crate::linalg::symmetric_eigen;

/// Relative size below which a singular value of the difference matrix counts as zero.
const RANK_TOLERANCE: f64 = 1e-10;

/// Relative size of the smallest singular value below which the anchors count as nearly
/// coplanar: the full solve would turn round-off (and any length noise) into metres of error
/// along the normal (1e-4 of the span loses four digits on exact lengths), so the out-of-plane
/// part comes from cable 1's sphere instead, which is still exact on exact lengths.
const NEAR_COPLANAR: f64 = 1e-3;

/// Most rounds of the closed forms' iteration to the pulley model.
const MODEL_ROUNDS: usize = 50;

/// Step, relative to the span, at which the iteration to the pulley model has converged.
const MODEL_TOLERANCE: f64 = 1e-10;

/// The anchor plane of a rank-2 system.
#[derive(Debug, Clone)]
struct Plane {
    /// Unit normal, pointing up (z >= 0).
    normal: Vector3<f64>,
}

/// The precomputed least-squares solution of the cyclic differences of the first `used` cables.
#[derive(Debug, Clone)]
pub(crate) struct DifferenceSystem {
    used: usize,
    /// `k0` (m, relative to the geometry's origin).
    constant: Vector3<f64>,
    /// `h_i` (1/m), one per cable used.
    coefficients: Vec<Vector3<f64>>,
    plane: Option<Plane>,
}

/// What a solve of the system gives before the root is chosen.
pub(crate) enum Estimate {
    /// The position (relative to the geometry's origin).
    Full(Vector3<f64>),
    /// The point of the plane's normal line through the in-plane solution that is nearest
    /// anchor 1, and the squared distance `t^2` (m^2) from it to cable 1's sphere along that
    /// line, which may be negative when the lengths are too short for cable 1 to reach. For
    /// coplanar anchors the point lies in the anchor plane.
    Plane {
        in_plane: Vector3<f64>,
        out_of_plane_sq: f64,
    },
}

impl DifferenceSystem {
    /// The system of cables `1..=used`; fails when their anchors lie on one line.
    pub(crate) fn new(geometry: &CableGeometry, used: usize, method: Method) -> Result<Self> {
        let collinear = Error::DegenerateGeometry {
            method,
            reason: "the anchors of the cables it uses lie on one line",
        };
        let anchors = geometry.anchors.get(..used).unwrap_or(&geometry.anchors);
        let Some(&a1) = anchors.first() else {
            return Err(collinear);
        };
        let used = anchors.len();
        let centroid = anchors.iter().sum::<Vector3<f64>>() / used as f64;
        let rel: Vec<Vector3<f64>> = anchors.iter().map(|a| a - centroid).collect();
        // Anchors relative to the centroid, each with the next one cyclically: (i, i + 1), and
        // their differences `A_j - A_i`, one per equation.
        let cyclic = || rel.iter().zip(rel.iter().cycle().skip(1));
        let pairs: Vec<Vector3<f64>> = cyclic().map(|(a, b)| b - a).collect();
        let gram: Matrix3<f64> = pairs.iter().map(|d| d * d.transpose()).sum();

        let same_height = anchors.iter().all(|a| a.z == a1.z);
        // Singular values of the difference matrix itself (not eigenvalues of its Gram matrix,
        // whose round-off would hide a rank deficiency below 1e-8 of the span), as the lengths
        // of the differences along the Gram matrix's eigenvectors, which are accurate.
        // nalgebra's SVD is not used: with a singular value near zero, as always for three
        // anchors, it can lose half the digits (dimforge/nalgebra#1172).
        // Anchors are finite and within 1e9 m, so the decomposition converges; a robot that
        // defeats it is refused rather than solved on a wrong basis.
        let axes = symmetric_eigen(gram)
            .ok_or(Error::DegenerateGeometry {
                method,
                reason: "the anchors' difference matrix has no eigen-decomposition",
            })?
            .eigenvectors;
        // Each singular value with its axis, in increasing order.
        let mut singular: [(f64, Vector3<f64>); 3] = std::array::from_fn(|k| {
            let axis = axes.column(k).into_owned();
            let value = pairs
                .iter()
                .map(|d| d.dot(&axis).powi(2))
                .sum::<f64>()
                .sqrt();
            (value, axis)
        });
        singular.sort_by(|a, b| a.0.total_cmp(&b.0));
        let [(smallest, normal_axis), (middle, _), (largest, _)] = singular;
        if !(middle > RANK_TOLERANCE * largest) {
            return Err(collinear);
        }
        // Three anchors are always coplanar, whatever round-off says.
        let coplanar = used == 3 || smallest <= NEAR_COPLANAR * largest;
        // The inverse of the Gram matrix restricted to the span of the differences.
        let (inverse, plane, origin) = if same_height {
            // The paper's own form: x and y by least squares, z from cable 1 (eqs. 18-19),
            // with exact axes so that results equal the paper's estimator.
            let xy = gram.fixed_view::<2, 2>(0, 0).into_owned();
            let xy_inverse = xy.try_inverse().unwrap_or_default();
            let mut inverse = Matrix3::zeros();
            inverse.fixed_view_mut::<2, 2>(0, 0).copy_from(&xy_inverse);
            let origin = Vector3::new(centroid.x, centroid.y, a1.z);
            let plane = Plane {
                normal: Vector3::z(),
            };
            (inverse, Some(plane), origin)
        } else if coplanar {
            let mut inverse = Matrix3::zeros();
            for (value, v) in singular.iter().skip(1) {
                inverse += v * v.transpose() / value.powi(2);
            }
            let mut normal = normal_axis;
            if normal.z < 0.0 {
                normal = -normal;
            }
            let plane = Plane { normal };
            (inverse, Some(plane), centroid)
        } else {
            (gram.try_inverse().unwrap_or_default(), None, centroid)
        };
        // P - origin = sum_p K d_p rhs_p / 2 with rhs_p = l_i^2 - l_j^2 - |a_i|^2 + |a_j|^2
        // (anchors relative to the system's centroid); collect the terms per cable.
        // Cable i enters equations i - 1 (as j) and i (as i), cyclically.
        let previous = pairs.last().into_iter().chain(&pairs);
        let coefficients = pairs
            .iter()
            .zip(previous)
            .map(|(d, d_previous)| inverse * (d - d_previous) / 2.0)
            .collect();
        let constant = origin
            + cyclic()
                .zip(&pairs)
                .map(|((a_i, a_j), d)| {
                    inverse * d * (a_j.norm_squared() - a_i.norm_squared()) / 2.0
                })
                .sum::<Vector3<f64>>();
        Ok(Self {
            used,
            constant,
            coefficients,
            plane,
        })
    }

    /// Cables used, counted from cable 1.
    pub(crate) fn used(&self) -> usize {
        self.used
    }

    /// The least-squares estimate for checked `readings`, before the root is chosen.
    #[inline(always)]
    pub(crate) fn estimate(&self, geometry: &CableGeometry, readings: &[f64]) -> Estimate {
        let point = self.constant
            + self
                .coefficients
                .iter()
                .zip(geometry.lengths(readings))
                .map(|(h, l)| h * (l * l))
                .sum::<Vector3<f64>>();
        match &self.plane {
            None => Estimate::Full(point),
            Some(plane) => {
                // The in-plane least-squares part does not depend on the position along the
                // normal (the normal is an eigenvector of the Gram matrix), so the solution
                // lies on the line `point + t n`, and cable 1's sphere fixes t: exact for
                // exact lengths even when the anchors are only nearly coplanar.
                let l1 = geometry.lengths(readings).next().unwrap_or(0.0);
                let a1 = geometry.anchors.first().copied().unwrap_or_default();
                let height = (a1 - point).dot(&plane.normal);
                let foot = point + plane.normal * height;
                Estimate::Plane {
                    in_plane: foot,
                    out_of_plane_sq: l1 * l1 - (foot - a1).norm_squared(),
                }
            }
        }
    }

    /// The position (relative to the geometry's origin) for checked `readings`: the linear
    /// solution, or for coplanar anchors its lower root. Fails when the root is imaginary
    /// beyond round-off.
    #[inline]
    pub(crate) fn solve(
        &self,
        geometry: &CableGeometry,
        readings: &[f64],
    ) -> Result<(Vector3<f64>, Warnings)> {
        match self.estimate(geometry, readings) {
            Estimate::Full(p) => Ok((p, Warnings::NONE)),
            Estimate::Plane {
                in_plane,
                out_of_plane_sq,
            } => match self.imaginary(geometry, readings, in_plane, out_of_plane_sq) {
                Some(gap) => Err(Error::NoRealRoot {
                    used: self.used,
                    gap,
                }),
                None => Ok(self.choose_root(
                    geometry,
                    readings,
                    in_plane,
                    out_of_plane_sq.max(0.0).sqrt(),
                )),
            },
        }
    }

    /// How far below zero (m^2) the squared distance `out_of_plane_sq` from the plane
    /// came out, beyond round-off; `None` for a real root.
    #[inline(always)]
    fn imaginary(
        &self,
        geometry: &CableGeometry,
        readings: &[f64],
        in_plane: Vector3<f64>,
        out_of_plane_sq: f64,
    ) -> Option<f64> {
        let l1 = geometry.lengths(readings).next().unwrap_or(0.0);
        let round_off = 1e-12 * (l1 * l1 + in_plane.norm_squared());
        (out_of_plane_sq < -round_off || out_of_plane_sq.is_nan()).then_some(-out_of_plane_sq)
    }

    /// [`Self::solve`] that takes an imaginary root as zero (the point in the plane) and
    /// says by how much it was imaginary, beyond round-off (m^2), instead of failing.
    #[inline]
    pub(crate) fn solve_lenient(
        &self,
        geometry: &CableGeometry,
        readings: &[f64],
    ) -> (Vector3<f64>, Warnings, Option<f64>) {
        match self.estimate(geometry, readings) {
            Estimate::Full(p) => (p, Warnings::NONE, None),
            Estimate::Plane {
                in_plane,
                out_of_plane_sq,
            } => {
                let gap = self.imaginary(geometry, readings, in_plane, out_of_plane_sq);
                let (p, w) = self.choose_root(
                    geometry,
                    readings,
                    in_plane,
                    out_of_plane_sq.max(0.0).sqrt(),
                );
                (p, w, gap)
            }
        }
    }

    /// Of the two roots `in_plane -+ t n`, the one the readings and the admissible region
    /// choose, and [`Warning::AmbiguousMirror`] when the other fits as well.
    ///
    /// When only one root is admissible ([`AdmissibleRegion`](crate::AdmissibleRegion):
    /// where the cables can hold the end effector; the workspace box plays no part) it is the
    /// answer. When both are (a vertical plane, the three anchors of `conventional` among
    /// others at other heights, a printer-style layout), or neither, the cables decide: the
    /// root with the smaller sum of squared residuals over all cables (the cables the
    /// system did not use tell the roots apart; exact lengths give the exact pose), the one
    /// on the side of the negative normal on a tie. The other root is reported as a fit, and
    /// the answer flagged, when every one of its residuals is within the consistency limit
    /// (`R` plus the length tolerance): the readings cannot tell the two apart.
    pub(crate) fn choose_root(
        &self,
        geometry: &CableGeometry,
        readings: &[f64],
        in_plane: Vector3<f64>,
        t: f64,
    ) -> (Vector3<f64>, Warnings) {
        let Some(plane) = &self.plane else {
            return (in_plane, Warnings::NONE);
        };
        let below = in_plane - plane.normal * t;
        if t == 0.0 {
            return (below, Warnings::NONE);
        }
        let above = in_plane + plane.normal * t;
        match (
            geometry.region.supports(&below),
            geometry.region.supports(&above),
        ) {
            (true, false) => return (below, Warnings::NONE),
            (false, true) => return (above, Warnings::NONE),
            _ => {}
        }
        let n = geometry.cable_count();
        let e_below = geometry.evaluate(&below, readings, n);
        let e_above = geometry.evaluate(&above, readings, n);
        // Residuals are differences of lengths: their squares carry the round-off of the
        // lengths' own squares.
        let round_off = n as f64 * (1e-14 * (t + in_plane.norm() + geometry.span())).powi(2);
        let tie = (e_below.cost - e_above.cost).abs()
            <= 1e-12 * (e_below.cost + e_above.cost) + round_off;
        let (chosen, other) = if e_above.cost < e_below.cost && !tie {
            (above, e_below)
        } else {
            (below, e_above)
        };
        let ambiguous = tie || other.max_abs <= geometry.options.consistency_limit();
        (
            chosen,
            Warnings::NONE.with_if(Warning::AmbiguousMirror, ambiguous),
        )
    }
}

/// A closed-form solver: the difference system of the first `used` cables, and the shared
/// diagnostics. `conventional` and `least-squares` are this with 3 and n cables.
#[derive(Debug, Clone)]
pub(crate) struct ClosedForm {
    pub(crate) geometry: CableGeometry,
    /// `geometry` with straight cables, on which the system's roots are chosen when it is
    /// solved on straight-cable equivalent readings (the same as `geometry` without pulleys).
    straight: CableGeometry,
    pub(crate) system: DifferenceSystem,
    /// The method's name, for errors.
    pub(crate) method: Method,
}

impl ClosedForm {
    pub(crate) fn new(
        robot: &crate::robot::Robot,
        options: crate::fk::options::FkOptions,
        used: Option<usize>,
        method: Method,
    ) -> Result<Self> {
        let geometry = CableGeometry::new(robot, options);
        let used = used.unwrap_or(geometry.cable_count());
        let system = DifferenceSystem::new(&geometry, used, method)?;
        Ok(Self {
            straight: geometry.straight(),
            method,
            geometry,
            system,
        })
    }

    /// The system's solution for checked `readings` (relative to the origin), iterated to
    /// the pulley model when cables run over pulleys: the readings are replaced by their
    /// straight-cable equivalents at the last estimate (each less what its pulley adds to the
    /// straight distance there) and solved again, until the estimate moves less than 1e-10 of
    /// the span. The fixed point meets the pulley model exactly on the cables the system
    /// uses; the correction's gradient is the difference of two unit vectors, about `r / l`,
    /// so each round shrinks the error by about that times the pose's conditioning. An
    /// iteration that stops contracting or runs out of rounds keeps its last estimate with
    /// [`Warning::StraightCableModel`].
    #[inline(always)]
    fn solve_model(&self, readings: &[f64]) -> Result<(Vector3<f64>, Warnings)> {
        if self.geometry.has_pulleys() {
            self.solve_model_rounds(readings, MODEL_ROUNDS)
        } else {
            self.system.solve(&self.geometry, readings)
        }
    }

    /// [`Self::solve_model`] with at most `rounds` rounds of correction; out of line, so that
    /// the straight cables' solve stays small.
    #[inline(never)]
    pub(crate) fn solve_model_rounds(
        &self,
        readings: &[f64],
        rounds: usize,
    ) -> Result<(Vector3<f64>, Warnings)> {
        if !self.geometry.has_pulleys() {
            return self.system.solve(&self.geometry, readings);
        }
        // The straight cables' spheres may not meet where the pulley model's surfaces do
        // (a large pulley on a short cable): until the last round an imaginary root counts
        // as zero.
        let (mut p, mut warnings, _) = self.system.solve_lenient(&self.geometry, readings);
        let mut gap;
        let no_root = |gap: Option<f64>| {
            gap.map(|gap| Error::NoRealRoot {
                used: self.system.used(),
                gap,
            })
        };
        let n = readings.len();
        let mut stack = [0.0; 16];
        let mut heap = Vec::new();
        let straight: &mut [f64] = match stack.get_mut(..n) {
            Some(s) => s,
            None => {
                heap.resize(n, 0.0);
                &mut heap
            }
        };
        let span = self.geometry.span();
        let mut last_step = f64::INFINITY;
        for _ in 0..rounds {
            self.geometry.straight_equivalent(&p, readings, straight);
            let (q, w, g) = self.system.solve_lenient(&self.straight, straight);
            let step = (q - p).norm();
            p = q;
            warnings = w;
            gap = g;
            if step <= MODEL_TOLERANCE * span {
                return match no_root(gap) {
                    Some(e) => Err(e),
                    None => Ok((p, warnings)),
                };
            }
            // Round-off stops the contraction short of the tolerance near a singularity:
            // converged when it stalls there, not when it stalls far from it.
            if step >= last_step {
                let stalled_at_round_off = step <= 1e3 * MODEL_TOLERANCE * span;
                if stalled_at_round_off && let Some(e) = no_root(gap) {
                    return Err(e);
                }
                return Ok((
                    p,
                    warnings.with_if(Warning::StraightCableModel, !stalled_at_round_off),
                ));
            }
            last_step = step;
        }
        Ok((p, warnings.with_if(Warning::StraightCableModel, true)))
    }

    /// The position without the diagnostics (m).
    pub(crate) fn solve_position(&self, readings: &[f64]) -> Result<Vector3<f64>> {
        self.geometry.check(readings)?;
        let (p, _) = self.solve_model(readings)?;
        let position = p + self.geometry.origin;
        if !position.iter().all(|c| c.is_finite()) {
            return Err(Error::NonFiniteSolution {
                method: self.method,
            });
        }
        Ok(position)
    }

    pub(crate) fn solve(&self, readings: &[f64]) -> Result<crate::fk::solution::FkSolution> {
        self.geometry.check(readings)?;
        let (p, warnings) = self.solve_model(readings)?;
        self.geometry.finish(
            self.method,
            &p,
            readings,
            self.system.used(),
            0,
            true,
            warnings,
        )
    }
}
