//! The calibration problem as a weighted least-squares problem: its data, its unknowns and
//! its objective.

use nalgebra::Vector3;

use crate::calibration::parameters::Layout;
use crate::calibration::report::FramePrior;
use crate::winch::{Pulley, Spool};

/// Prior standard deviation of a length offset around its nominal value (m): weak.
pub(crate) const OFFSET_PRIOR: f64 = 1.0;

/// Prior standard deviation of a pulley radius around its nominal value (m): weak, a few
/// times the radius of any pulley a cable robot uses.
pub(crate) const PULLEY_RADIUS_PRIOR: f64 = 0.1;

/// Prior standard deviation of a spool radius around its nominal value (m): weak, a few times
/// the radius of any spool a cable robot uses.
pub(crate) const SPOOL_RADIUS_PRIOR: f64 = 0.1;

/// Shortest anchor-to-pose distance (m) in a residual's direction, against division by zero.
const MIN_DISTANCE: f64 = 1e-9;

/// The validated data of a calibration.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    /// Number of cables n.
    pub n: usize,
    /// Standard deviation of a reading (m).
    pub sigma: f64,
    /// Huber threshold in standard deviations; infinite for least squares.
    pub huber: f64,
    /// The estimated parameters and their columns.
    pub layout: Layout,
    /// Readings, n per pose, pose after pose (m): with motor angles, the nominal spools'
    /// lengths at them plus the nominal length offsets.
    pub readings: Vec<f64>,
    /// With motor angles, the derivative of each reading with respect to its cable's spool
    /// radius (m/m), in the order of `readings`; empty for length readings.
    pub spool_slopes: Vec<f64>,
    /// Each cable's nominal pulley; its radius is [`State::pulley_radii`]'s.
    pub pulleys: Vec<Option<Pulley>>,
    /// Each cable's nominal spool.
    pub spools: Vec<Option<Spool>>,
    /// Known position of each pose (m).
    pub known: Vec<Option<Vector3<f64>>>,
    pub nominal_anchors: Vec<Vector3<f64>>,
    pub nominal_offsets: Vec<f64>,
    /// Nominal pulley radii (m), 0 for a cable without one.
    pub nominal_pulley_radii: Vec<f64>,
    /// Nominal spool radii (m), 0 for a cable without one.
    pub nominal_spool_radii: Vec<f64>,
    /// Prior standard deviation of each anchor coordinate (m).
    pub prior_radius: f64,
    /// The robot's span (m): the scale of the step tolerances.
    pub span: f64,
    /// Diagonal of the robot's workspace (m): the scale of the known positions' layout.
    pub workspace_size: f64,
}

/// Values of every unknown (and of the known poses, which never move).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct State {
    /// Anchors (m).
    pub anchors: Vec<Vector3<f64>>,
    /// Length offsets (m).
    pub offsets: Vec<f64>,
    /// Pulley radii (m), 0 for a cable without one.
    pub pulley_radii: Vec<f64>,
    /// Spool radii (m), 0 for a cable without one.
    pub spool_radii: Vec<f64>,
    /// Every pose (m); the known ones at their known positions.
    pub poses: Vec<Vector3<f64>>,
}

/// One length residual, whitened, with its derivatives.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Residual {
    /// `(l(P; A, r) + o - reading) / sigma` (no unit), `l` the cable's model length (m).
    pub value: f64,
    /// Unit vector from the exit point (the anchor, for a straight cable) to the pose: the
    /// derivative of the unwhitened residual with respect to the pose (m/m), and minus that
    /// with respect to the anchor.
    pub direction: Vector3<f64>,
    /// Derivative of the unwhitened residual with respect to the pulley radius (m/m; 0
    /// without a pulley).
    pub d_pulley_radius: f64,
    /// Derivative of the unwhitened residual with respect to the spool radius (m/m; 0 for
    /// length readings).
    pub d_spool_radius: f64,
    /// IRLS weight of the loss at `value` (1 for least squares).
    pub weight: f64,
}

/// A cable's model length to a pose (m), its direction there and its derivative with respect
/// to the pulley radius (m/m).
type ModelPath = (f64, Vector3<f64>, f64);

/// The derivatives (m/m) of the unwhitened residual `r` of cable `i` with respect to the
/// parameters of that cable that `layout` estimates, with their columns: the anchor's three
/// coordinates (minus the direction), the offset (1), the pulley radius and the spool radius.
pub(crate) fn parameter_row(layout: &Layout, i: usize, r: &Residual) -> [(Option<usize>, f64); 6] {
    let column = |columns: &[Option<usize>]| columns.get(i).copied().flatten();
    let u = r.direction;
    [
        (Some(3 * i), -u.x),
        (Some(3 * i + 1), -u.y),
        (Some(3 * i + 2), -u.z),
        (column(&layout.offsets), 1.0),
        (column(&layout.pulley_radii), r.d_pulley_radius),
        (column(&layout.spool_radii), r.d_spool_radius),
    ]
}

/// Prior standard deviation of the parameter in column `j` of `layout` (m), with
/// `anchor_prior` (m) that of an anchor coordinate.
pub(crate) fn prior_std(layout: &Layout, j: usize, anchor_prior: f64) -> f64 {
    let is = |columns: &[Option<usize>]| columns.contains(&Some(j));
    if j < 3 * layout.n {
        anchor_prior
    } else if is(&layout.pulley_radii) {
        PULLEY_RADIUS_PRIOR
    } else if is(&layout.spool_radii) {
        SPOOL_RADIUS_PRIOR
    } else {
        OFFSET_PRIOR
    }
}

impl Problem {
    /// Number of poses K.
    pub fn pose_count(&self) -> usize {
        self.known.len()
    }

    /// Size of the robot's parameter block: 3 per anchor, plus 1 per offset, pulley radius
    /// and spool radius estimated.
    pub fn parameter_count(&self) -> usize {
        self.layout.count
    }

    /// The readings of pose `k` (m) with the spool radii of `state`.
    pub fn readings_at(&self, state: &State, k: usize) -> Vec<f64> {
        (0..self.n).map(|i| self.reading(state, k, i).0).collect()
    }

    /// The reading of cable `i` at pose `k` (m) with the spool radius of `state`, and its
    /// derivative with respect to that radius (m/m): the spool's length is linear in it.
    fn reading(&self, state: &State, k: usize, i: usize) -> (f64, f64) {
        let index = k * self.n + i;
        let reading = self.readings.get(index).copied().unwrap_or(0.0);
        match self.spool_slopes.get(index) {
            None => (reading, 0.0),
            Some(slope) => {
                let r0 = state.spool_radii.get(i).copied().unwrap_or(0.0);
                let nominal = self.nominal_spool_radii.get(i).copied().unwrap_or(0.0);
                (reading + (r0 - nominal) * slope, *slope)
            }
        }
    }

    /// Cable `i`'s model path to `relative` = `P - A` (m) with the pulley radius of `state`;
    /// NaN where the pulley model has no path (on its swivel axis, within its circle), so that
    /// a step there is refused.
    fn model_path(&self, state: &State, i: usize, relative: &Vector3<f64>) -> ModelPath {
        let Some(nominal) = self.pulleys.get(i).copied().flatten() else {
            let distance = relative.norm();
            return (distance, relative / distance.max(MIN_DISTANCE), 0.0);
        };
        let radius = state.pulley_radii.get(i).copied().unwrap_or(0.0);
        let pulley = if radius == nominal.radius() {
            Ok(nominal)
        } else {
            nominal.with_radius(radius)
        };
        match pulley.ok().map(|p| p.path(relative)) {
            Some(Ok(path)) => (path.length, path.direction, path.d_radius),
            _ => (f64::NAN, Vector3::zeros(), 0.0),
        }
    }

    /// Residual of cable `i` at pose `k` for `state`.
    pub fn residual(&self, state: &State, k: usize, i: usize, pose: &Vector3<f64>) -> Residual {
        let anchor = state.anchors.get(i).copied().unwrap_or_default();
        let offset = state.offsets.get(i).copied().unwrap_or(0.0);
        let (reading, d_reading) = self.reading(state, k, i);
        let (length, direction, d_pulley_radius) = self.model_path(state, i, &(pose - anchor));
        let value = (length + offset - reading) / self.sigma;
        Residual {
            value,
            direction,
            d_pulley_radius,
            d_spool_radius: -d_reading,
            weight: self.weight(value),
        }
    }

    /// IRLS weight of the loss at whitened residual `r`: `psi(r) / r`.
    pub fn weight(&self, r: f64) -> f64 {
        if r.abs() <= self.huber {
            1.0
        } else {
            self.huber / r.abs()
        }
    }

    /// Twice the loss of whitened residual `r`: `r^2`, or Huber's `2 c |r| - c^2` beyond `c`.
    pub fn rho2(&self, r: f64) -> f64 {
        if r.abs() <= self.huber {
            r * r
        } else {
            2.0 * self.huber * r.abs() - self.huber * self.huber
        }
    }

    /// Twice the loss of pose `k` at `pose` (m) with the anchors and offsets of `state`.
    pub fn pose_cost(&self, state: &State, k: usize, pose: &Vector3<f64>) -> f64 {
        (0..self.n)
            .map(|i| self.rho2(self.residual(state, k, i, pose).value))
            .sum()
    }

    /// The prior terms of cable `i` beyond its anchor, for the parameters estimated: each as
    /// its slot (0 offset, 1 pulley radius, 2 spool radius), its column, its value less the
    /// nominal one at `state` (m) and its prior standard deviation (m).
    pub fn cable_priors(&self, state: &State, i: usize) -> Vec<(usize, usize, f64, f64)> {
        let at = |v: &[f64]| v.get(i).copied().unwrap_or(0.0);
        let terms = [
            (
                &self.layout.offsets,
                at(&state.offsets) - at(&self.nominal_offsets),
                OFFSET_PRIOR,
            ),
            (
                &self.layout.pulley_radii,
                at(&state.pulley_radii) - at(&self.nominal_pulley_radii),
                PULLEY_RADIUS_PRIOR,
            ),
            (
                &self.layout.spool_radii,
                at(&state.spool_radii) - at(&self.nominal_spool_radii),
                SPOOL_RADIUS_PRIOR,
            ),
        ];
        terms
            .into_iter()
            .enumerate()
            .filter_map(|(slot, (columns, delta, std))| {
                columns
                    .get(i)
                    .copied()
                    .flatten()
                    .map(|c| (slot, c, delta, std))
            })
            .collect()
    }

    /// Twice the prior's part of the objective for cable `i`.
    pub fn prior_cost(&self, state: &State, i: usize) -> f64 {
        let anchor = state.anchors.get(i).copied().unwrap_or_default();
        let nominal = self.nominal_anchors.get(i).copied().unwrap_or_default();
        let mut cost = (anchor - nominal).norm_squared() / self.prior_radius.powi(2);
        for (_, _, delta, std) in self.cable_priors(state, i) {
            cost += (delta / std).powi(2);
        }
        cost
    }

    /// Twice the objective: the chi-square of readings and prior together.
    pub fn cost(&self, state: &State) -> f64 {
        let data: f64 = state
            .poses
            .iter()
            .enumerate()
            .map(|(k, p)| self.pose_cost(state, k, p))
            .sum();
        let prior: f64 = (0..self.n).map(|i| self.prior_cost(state, i)).sum();
        data + prior
    }

    /// Residuals minus unknowns: every reading and prior term, less every estimated value.
    pub fn degrees_of_freedom(&self) -> usize {
        let unknown_poses = self.known.iter().filter(|k| k.is_none()).count();
        (self.pose_count() * self.n).saturating_sub(3 * unknown_poses)
    }

    /// Dimension of the rigid motions the known positions leave free, which the readings
    /// cannot see: 6 without known positions, 3 with one point, 1 with points on one line
    /// (to 1e-9 of the span: exactly, as far as the fit can tell).
    pub fn gauge_dimension(&self) -> usize {
        self.frame_prior(1e-9 * self.span).degrees_of_freedom()
    }

    /// The rigid motions the known positions leave free, known positions within `tolerance`
    /// (m) of one point or one line counting as at it.
    pub fn frame_prior(&self, tolerance: f64) -> FramePrior {
        let known: Vec<(usize, Vector3<f64>)> = self
            .known
            .iter()
            .enumerate()
            .filter_map(|(k, p)| p.map(|p| (k, p)))
            .collect();
        let Some(&(first, origin)) = known.first() else {
            return FramePrior::RigidMotion;
        };
        let Some(&(far, end)) = known
            .iter()
            .max_by(|a, b| (a.1 - origin).norm().total_cmp(&(b.1 - origin).norm()))
        else {
            return FramePrior::RigidMotion;
        };
        let axis = end - origin;
        if !(axis.norm() > tolerance) {
            return FramePrior::RotationsAboutPoint { at: first };
        }
        let axis = axis.normalize();
        let off_line = known
            .iter()
            .map(|(_, p)| (p - origin).cross(&axis).norm())
            .fold(0.0, f64::max);
        if off_line > tolerance {
            FramePrior::None
        } else {
            FramePrior::RotationAboutLine {
                through: [first, far],
                axis,
            }
        }
    }
}
