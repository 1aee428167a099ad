//! The robot as the solvers see it: anchors relative to their centroid (for round-off at any
//! scale, a stadium as well as a tabletop), length offsets, and the checks and diagnostics
//! every method shares.

use nalgebra::{Matrix3, Vector3};

use crate::admissible::{AdmissibleRegion, Placement};
use crate::error::{Error, Result};
use crate::fk::method::Method;
use crate::fk::options::FkOptions;
use crate::fk::solution::{FkSolution, Warning, Warnings};
use crate::linalg::condition_from_gram;
use crate::robot::{MAX_MAGNITUDE, Robot, Workspace};
use crate::winch::{PathLanes, Pulley, PulleyPath, PulleyTrouble};

/// Anchors, offsets and limits of one robot, prepared once per solver.
#[derive(Debug, Clone)]
pub(crate) struct CableGeometry {
    /// Centroid of the nominal anchors (m); every other position here is relative to it.
    pub(crate) origin: Vector3<f64>,
    /// Nominal anchors relative to `origin` (m).
    pub(crate) anchors: Vec<Vector3<f64>>,
    offsets: Vec<f64>,
    /// Each cable's pulley, `None` for a straight cable ([`crate::winch`]).
    pulleys: Vec<Option<Pulley>>,
    /// Whether any cable has a pulley: the straight-cable loops skip the model.
    has_pulleys: bool,
    /// Whether the robot's cables sag or stretch ([`crate::sag::SagModel::for_robot`]): every
    /// solution of a straight-cable method carries [`Warning::StraightCableModel`].
    sagging: bool,
    workspace: Option<Workspace>,
    /// Where the end effector can be, relative to `origin`.
    pub(crate) region: AdmissibleRegion,
    /// The robot's span (m).
    span: f64,
    pub(crate) options: FkOptions,
}

/// A ceiling on heights over the horizontal plane: `z <= c + gx x + gy y` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlaneCeiling {
    /// Height at x = y = 0 (m).
    pub(crate) c: f64,
    /// Slope along x (m/m).
    pub(crate) gx: f64,
    /// Slope along y (m/m).
    pub(crate) gy: f64,
}

impl PlaneCeiling {
    /// The ceiling's height at `(x, y)` (m).
    #[inline(always)]
    pub(crate) fn at(&self, x: f64, y: f64) -> f64 {
        self.c + self.gx * x + self.gy * y
    }

    /// The lowest and highest height (m) of the ceiling over the cell
    /// `[x0, x1] x [y0, y1]` (m), and a bound on the magnitude of its terms there (m), for
    /// round-off allowances.
    pub(crate) fn range(&self, [x0, x1, y0, y1]: [f64; 4]) -> (f64, f64, f64) {
        let (xa, xb) = (self.gx * x0, self.gx * x1);
        let (ya, yb) = (self.gy * y0, self.gy * y1);
        let magnitude = self.c.abs() + xa.abs().max(xb.abs()) + ya.abs().max(yb.abs());
        (
            self.c + xa.min(xb) + ya.min(yb),
            self.c + xa.max(xb) + ya.max(yb),
            magnitude,
        )
    }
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
    /// Whether some cable's pulley model had no path at the position (on its swivel axis,
    /// within its circle): the straight distance stood in for it.
    pub(crate) trouble: bool,
}

/// Where [`CableGeometry::path_in_order`] is: the last four cables' paths it computed
/// together, from which cable.
#[derive(Default)]
struct PathCursor<'a> {
    chunk: Option<(usize, PathLanes<4>, [&'a Pulley; 4])>,
}

/// The sums of [`CableGeometry::evaluate`] over the cables, the symmetric matrices by their
/// six distinct entries (xx, xy, xz, yy, yz, zz).
#[derive(Default)]
struct Sums {
    cost: f64,
    max_abs: f64,
    gram: [f64; 6],
    /// `sum_i (r_i / d_i) u_i u_i^T`, the residuals' own curvature less its trace part.
    curvature: [f64; 6],
    trace: f64,
    gradient: Vector3<f64>,
    trouble: bool,
}

impl Sums {
    /// One cable's residual `r` (m), and with `row` its row and curvature: a vector `v` along
    /// its straight part with the Gram weight `w` (`v v^T w = u u^T`), the factor `g` that
    /// makes it the unit vector `u = g v`, and `1 / l` of the straight part's length `l`.
    #[inline(always)]
    fn add(&mut self, row: bool, v: &Vector3<f64>, w: f64, g: f64, inverse: f64, r: f64) {
        self.cost += r * r;
        self.max_abs = self.max_abs.max(r.abs());
        if row {
            let q = [
                v.x * v.x,
                v.x * v.y,
                v.x * v.z,
                v.y * v.y,
                v.y * v.z,
                v.z * v.z,
            ];
            let c = r * inverse * w;
            for ((gram, curvature), q) in self.gram.iter_mut().zip(&mut self.curvature).zip(q) {
                *gram += q * w;
                *curvature += q * c;
            }
            self.trace += r * inverse;
            self.gradient += v * (r * g);
        }
    }

    /// The evaluation these sums make; [`Evaluation::hessian`] the exact Hessian of half the
    /// cost with `second_order`, the Gram matrix without.
    #[inline(always)]
    fn evaluation(self, second_order: bool) -> Evaluation {
        let symmetric =
            |[xx, xy, xz, yy, yz, zz]: [f64; 6]| Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let gram = symmetric(self.gram);
        // The residuals' curvature is `(r / d) (I - u u^T)` per cable.
        let hessian = if second_order {
            gram + Matrix3::from_diagonal_element(self.trace) - symmetric(self.curvature)
        } else {
            gram
        };
        Evaluation {
            cost: self.cost,
            max_abs: self.max_abs,
            gram,
            hessian,
            gradient: self.gradient,
            trouble: self.trouble,
        }
    }
}

impl CableGeometry {
    pub(crate) fn new(robot: &Robot, options: FkOptions) -> Self {
        let origin = robot.anchor_centroid();
        Self {
            origin,
            anchors: robot.anchors().map(|a| a - origin).collect(),
            offsets: robot.cables().iter().map(|c| c.length_offset).collect(),
            pulleys: robot.cables().iter().map(|c| c.pulley).collect(),
            has_pulleys: robot.has_pulleys(),
            sagging: robot.platform().is_some()
                && robot.cables().iter().any(|c| !c.material.is_ideal()),
            workspace: robot.workspace().copied(),
            region: robot.admissible_region().relative_to(&origin),
            span: robot.span(),
            options,
        }
    }

    /// The robot's span (m).
    pub(crate) fn span(&self) -> f64 {
        self.span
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

    /// The tilted anchor plane raised by `radius` (m) as a ceiling on heights, relative to
    /// the origin: every admissible point with the true anchors within `radius` of the
    /// nominal ones has `n . P <= top + radius` (rule 2 of
    /// [`AdmissibleRegion`](crate::AdmissibleRegion)); `None` for a vertical plane.
    pub(crate) fn plane_ceiling(&self, radius: f64) -> Option<PlaneCeiling> {
        // A horizontal plane's ceiling is the highest anchor raised by R, above every lower
        // half-shell: no ceiling at all.
        self.region
            .plane()
            .filter(|(n, _)| n.z < 1.0)
            .map(|(n, top)| {
                let c = (top + radius) / n.z;
                PlaneCeiling {
                    c,
                    gx: -n.x / n.z,
                    gy: -n.y / n.z,
                }
            })
    }

    /// Whether `p` (relative to the origin) lies in every cable's lower half-shell for
    /// checked `readings` with anchor radius `radius` (m): within `radius` of the
    /// offset-corrected length from the nominal anchor and not above the anchor, and below the
    /// raised anchor plane ([`Self::plane_ceiling`]). The geometric method's region.
    pub(crate) fn in_lower_shells(&self, p: &Vector3<f64>, readings: &[f64], radius: f64) -> bool {
        let below_plane = self
            .plane_ceiling(radius)
            .is_none_or(|ceiling| p.z <= ceiling.at(p.x, p.y));
        below_plane
            && self
                .anchors
                .iter()
                .zip(self.lengths(readings))
                .all(|(a, l)| {
                    let d_sq = (p - a).norm_squared();
                    p.z <= a.z
                        && d_sq <= (l + radius) * (l + radius)
                        && d_sq >= (l - radius).max(0.0).powi(2)
                })
    }

    /// The same geometry with straight cables: what the closed forms solve on.
    pub(crate) fn straight(&self) -> Self {
        Self {
            pulleys: vec![None; self.pulleys.len()],
            has_pulleys: false,
            ..self.clone()
        }
    }

    /// The same geometry for a method that models the sag itself: its solutions do not carry
    /// [`Warning::StraightCableModel`] for the sag.
    pub(crate) fn modelling_sag(self) -> Self {
        Self {
            sagging: false,
            ..self
        }
    }

    /// Whether any cable runs over a pulley.
    pub(crate) fn has_pulleys(&self) -> bool {
        self.has_pulleys
    }

    /// Cable `i`'s path over its pulley to `p` (relative to the origin) from `anchor` (its
    /// anchor, relative to the origin); `None` for a straight cable, and an error where the
    /// pulley model has no path (on the swivel axis, within the pulley).
    #[inline(always)]
    fn pulley_path_or_trouble(
        &self,
        i: usize,
        anchor: &Vector3<f64>,
        p: &Vector3<f64>,
    ) -> Option<std::result::Result<PulleyPath, PulleyTrouble>> {
        if !self.has_pulleys {
            return None;
        }
        let pulley = self.pulleys.get(i).and_then(Option::as_ref)?;
        Some(pulley.path(&(p - anchor)))
    }

    /// [`Self::pulley_path_or_trouble`] where a position without a path counts as straight:
    /// the straight distance stands in for it during an iteration
    /// ([`Self::pulley_trouble`] reports it at the end).
    #[inline(always)]
    pub(crate) fn pulley_path(
        &self,
        i: usize,
        anchor: &Vector3<f64>,
        p: &Vector3<f64>,
    ) -> Option<PulleyPath> {
        self.pulley_path_or_trouble(i, anchor, p)?.ok()
    }

    /// Model length of cable `i` to `p` (relative to the origin), without the offset (m).
    pub(crate) fn model_length(&self, i: usize, p: &Vector3<f64>) -> f64 {
        let anchor = self.anchors.get(i).copied().unwrap_or_default();
        match self.pulley_path(i, &anchor, p) {
            Some(path) => path.length,
            None => (p - anchor).norm(),
        }
    }

    /// The first cable whose pulley model has no path to `p` (relative to the origin), as
    /// an error.
    pub(crate) fn pulley_trouble(&self, p: &Vector3<f64>) -> Result<()> {
        for (i, anchor) in self.anchors.iter().enumerate() {
            if let Some(Err(trouble)) = self.pulley_path_or_trouble(i, anchor, p) {
                return Err(crate::robot::no_path(i, &(p + self.origin))(trouble));
            }
        }
        Ok(())
    }

    /// Straight-cable readings equivalent at `p` (relative to the origin): each reading
    /// less what its pulley adds to the straight distance there,
    /// `reading - (l_pulley(p) - |p - A|)`, written into `out`. A closed form solved on them
    /// meets the pulley model exactly at `p`: iterated, the fixed point fits the pulley
    /// model (see [`crate::fk::Conventional`]).
    pub(crate) fn straight_equivalent(&self, p: &Vector3<f64>, readings: &[f64], out: &mut [f64]) {
        let mut cursor = PathCursor::default();
        for (i, ((o, r), a)) in out.iter_mut().zip(readings).zip(&self.anchors).enumerate() {
            *o = match self.path_in_order(&mut cursor, i, a, p) {
                Some(Ok(path)) => r - (path.length - (p - a).norm()),
                _ => *r,
            };
        }
    }

    /// A bound (m) on how much any cable's pulley correction (pulley length minus straight
    /// distance) varies over the box `[min, max]` (relative to the origin): the box's
    /// diagonal times the largest bound on the correction's gradient. The gradient is
    /// `u_C - u_A`, the difference of the unit vectors to the end effector from the exit
    /// point and from the anchor, which lie at most `2 r` apart: at distance `d` from the
    /// anchor their angle is at most `asin(2 r / d)`, and the vectors' difference at most
    /// that angle (at most 2 when `d <= 2 r`).
    pub(crate) fn pulley_variation(&self, min: &Vector3<f64>, max: &Vector3<f64>) -> f64 {
        let diagonal = (max - min).norm();
        let slope = self
            .pulleys
            .iter()
            .zip(&self.anchors)
            .filter_map(|(p, a)| p.map(|p| (p, a)))
            .map(|(pulley, a)| {
                let nearest = a.sup(min).inf(max);
                let d = (nearest - a).norm();
                let ratio = 2.0 * pulley.radius() / d;
                if ratio < 1.0 { ratio.asin() } else { 2.0 }
            })
            .fold(0.0, f64::max);
        diagonal * slope
    }

    /// Offset-corrected cable lengths `l_i` (m).
    pub(crate) fn lengths<'a>(&'a self, readings: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        readings.iter().zip(&self.offsets).map(|(r, o)| r - o)
    }

    /// Residuals `l_i(P) - l_i` at `p` (relative to `origin`; `l_i(P)` the cable's model
    /// length, `|P - A_i|` for a straight cable); the Gram matrix and gradient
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
        let mut sums = Sums::default();
        let cables = self.anchors.iter().zip(self.lengths(readings)).enumerate();
        if self.has_pulleys {
            let mut cursor = PathCursor::default();
            for (i, (anchor, length)) in cables {
                let path = self.path_in_order(&mut cursor, i, anchor, p);
                Self::add_cable(&mut sums, i < used, anchor, length, p, path);
            }
        } else {
            for (i, (anchor, length)) in cables {
                Self::add_cable(&mut sums, i < used, anchor, length, p, None);
            }
        }
        sums.evaluation(second_order)
    }

    /// Cable `i`'s pulley path to `p` (relative to the origin) from `anchor` (its anchor,
    /// relative to the origin), or why it has none; `None` for a straight cable. Called for
    /// the cables in order with one `cursor`: where four cables in a row have pulleys, their
    /// paths are computed together ([`PathLanes`]) when the first is asked for.
    #[inline(always)]
    fn path_in_order<'a>(
        &'a self,
        cursor: &mut PathCursor<'a>,
        i: usize,
        anchor: &Vector3<f64>,
        p: &Vector3<f64>,
    ) -> Option<std::result::Result<PulleyPath, PulleyTrouble>> {
        if !self.has_pulleys {
            return None;
        }
        if cursor.chunk.is_none_or(|(first, ..)| i >= first + 4)
            && let Some((lanes, pulleys)) = self.pulley_paths::<4>(i, p)
        {
            cursor.chunk = Some((i, lanes, pulleys));
        }
        match &cursor.chunk {
            Some((first, lanes, pulleys)) if i < first + 4 => {
                let k = i - first;
                // Not `Option::map`: its closure stays a call of its own.
                let pulley = pulleys.get(k)?;
                Some(lanes.path(k, pulley))
            }
            _ => self.pulley_path_or_trouble(i, anchor, p),
        }
    }

    /// The paths of cables `first..first + L` to `p` (relative to the origin), computed
    /// together ([`PathLanes`]), with the cables' pulleys; `None` unless all `L` cables
    /// exist and have pulleys.
    #[inline(always)]
    fn pulley_paths<const L: usize>(
        &self,
        first: usize,
        p: &Vector3<f64>,
    ) -> Option<(PathLanes<L>, [&Pulley; L])> {
        let pulleys = self.pulleys.get(first..first + L)?;
        let anchors = self.anchors.get(first..first + L)?;
        let pulleys = <&[Option<Pulley>; L]>::try_from(pulleys).ok()?;
        let anchors = <&[Vector3<f64>; L]>::try_from(anchors).ok()?;
        let some = pulleys.first()?.as_ref()?;
        if pulleys.iter().any(Option::is_none) {
            return None;
        }
        let pulleys: [&Pulley; L] =
            std::array::from_fn(|k| pulleys.get(k).and_then(Option::as_ref).unwrap_or(some));
        let relatives: [Vector3<f64>; L] =
            std::array::from_fn(|k| p - anchors.get(k).copied().unwrap_or_default());
        Some((PathLanes::new(pulleys, relatives), pulleys))
    }

    /// A cable's residual at `p` (relative to the origin) added to `sums`, and with `row` its
    /// row and curvature: its `anchor` (relative to the origin), offset-corrected `length`
    /// (m) and its pulley's `path` (`None` for a straight cable).
    #[inline(always)]
    fn add_cable(
        sums: &mut Sums,
        row: bool,
        anchor: &Vector3<f64>,
        length: f64,
        p: &Vector3<f64>,
        path: Option<std::result::Result<PulleyPath, PulleyTrouble>>,
    ) {
        // The straight part of the cable: from the anchor, or from the pulley's exit point
        // (whose length gradient is the unit vector along it; the curvature term is then the
        // straight part's, which leaves out the exit point's slow motion). A pulley's path
        // gives the unit vector itself; a straight cable's `1 / d^2` comes from `d^2`, not from
        // `d`: the division need not wait for the square root.
        match path {
            Some(Ok(path)) => sums.add(
                row,
                &path.direction,
                1.0,
                1.0,
                1.0 / path.free_length,
                path.length - length,
            ),
            other => {
                sums.trouble |= matches!(other, Some(Err(_)));
                let d = p - anchor;
                let d_sq = d.norm_squared();
                let distance = d_sq.sqrt();
                let w = 1.0 / d_sq;
                let inverse = distance * w;
                // At the anchor itself the direction is undefined and the cable constrains
                // nothing to first order: it adds no row.
                sums.add(
                    row && d_sq > 0.0,
                    &d,
                    w,
                    inverse,
                    inverse,
                    distance - length,
                );
            }
        }
    }

    /// The solution value at `p` (relative to `origin`), with the shared diagnostics; an
    /// error naming `method` when `p` is not finite.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn finish(
        &self,
        method: Method,
        p: &Vector3<f64>,
        readings: &[f64],
        used: usize,
        iterations: u32,
        converged: bool,
        warnings: Warnings,
    ) -> Result<FkSolution> {
        let e = self.evaluate(p, readings, used);
        self.finish_evaluated(method, p, &e, iterations, converged, warnings)
    }

    /// [`Self::finish`] with the residuals at `p` already evaluated (`e`, its Gram matrix
    /// over the cables the method used).
    pub(crate) fn finish_evaluated(
        &self,
        method: Method,
        p: &Vector3<f64>,
        e: &Evaluation,
        iterations: u32,
        converged: bool,
        warnings: Warnings,
    ) -> Result<FkSolution> {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(Error::NonFiniteSolution { method });
        }
        if e.trouble {
            self.pulley_trouble(p)?;
        }
        let condition = condition_from_gram(&e.gram);
        let position = p + self.origin;
        let limit = self.options.consistency_limit();
        let outside = self.workspace.is_some_and(|w| !w.contains(&position));
        let above = self.region.placement(p) == Placement::AboveAnchors;
        Ok(FkSolution {
            method,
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
                .with_if(Warning::AboveAnchors, above)
                .with_if(Warning::NotConverged, !converged)
                .with_if(Warning::StraightCableModel, self.sagging),
            region: None,
        })
    }
}
