//! The calibration problem as a weighted least-squares problem: its data, its unknowns and
//! its objective.

use nalgebra::Vector3;

use crate::calibration::report::FramePrior;

/// Prior standard deviation of a length offset around its nominal value (m): weak.
pub(crate) const OFFSET_PRIOR: f64 = 1.0;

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
    pub estimate_offsets: bool,
    /// Readings, n per pose, pose after pose (m).
    pub readings: Vec<f64>,
    /// Known position of each pose (m).
    pub known: Vec<Option<Vector3<f64>>>,
    pub nominal_anchors: Vec<Vector3<f64>>,
    pub nominal_offsets: Vec<f64>,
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
    /// Every pose (m); the known ones at their known positions.
    pub poses: Vec<Vector3<f64>>,
}

/// One length residual, whitened, with its direction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Residual {
    /// `(|P - A| + o - reading) / sigma` (no unit).
    pub value: f64,
    /// Unit vector from the anchor to the pose.
    pub direction: Vector3<f64>,
    /// IRLS weight of the loss at `value` (1 for least squares).
    pub weight: f64,
}

impl Problem {
    /// Number of poses K.
    pub fn pose_count(&self) -> usize {
        self.known.len()
    }

    /// Size of the robot's parameter block: 3 per anchor, plus 1 per offset when estimated.
    pub fn parameter_count(&self) -> usize {
        if self.estimate_offsets {
            4 * self.n
        } else {
            3 * self.n
        }
    }

    /// The readings of pose `k` (m).
    pub fn pose_readings(&self, k: usize) -> &[f64] {
        self.readings
            .get(k * self.n..(k + 1) * self.n)
            .unwrap_or(&[])
    }

    /// Residual of cable `i` at pose `k` for `state`.
    pub fn residual(&self, state: &State, k: usize, i: usize, pose: &Vector3<f64>) -> Residual {
        let anchor = state.anchors.get(i).copied().unwrap_or_default();
        let offset = state.offsets.get(i).copied().unwrap_or(0.0);
        let reading = self.readings.get(k * self.n + i).copied().unwrap_or(0.0);
        let delta = pose - anchor;
        let distance = delta.norm();
        let value = (distance + offset - reading) / self.sigma;
        Residual {
            value,
            direction: delta / distance.max(MIN_DISTANCE),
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

    /// Twice the prior's part of the objective for cable `i`.
    pub fn prior_cost(&self, state: &State, i: usize) -> f64 {
        let anchor = state.anchors.get(i).copied().unwrap_or_default();
        let nominal = self.nominal_anchors.get(i).copied().unwrap_or_default();
        let mut cost = (anchor - nominal).norm_squared() / self.prior_radius.powi(2);
        if self.estimate_offsets {
            let o = state.offsets.get(i).copied().unwrap_or(0.0);
            let o0 = self.nominal_offsets.get(i).copied().unwrap_or(0.0);
            cost += ((o - o0) / OFFSET_PRIOR).powi(2);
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
