//! Planning the poses of a calibration run.

use nalgebra::{DMatrix, Vector3};

use crate::calibration::options::CalibrationOptions;
use crate::calibration::parameters::Layout;
use crate::calibration::problem::{Residual, parameter_row, prior_std};
use crate::error::{Error, Result};
use crate::robot::{Robot, Workspace, check_position};

/// Grid points per axis of the candidate poses.
const GRID: usize = 7;

/// Grid points per axis of the positions over which the planner averages the FK error.
const EVALUATION_GRID: usize = 5;

/// Length noise (m) the planner weighs the readings with against the prior. Only the ratio of
/// prior to noise matters for the choice, so 0.5 mm (the calibration's default) serves any
/// encoder within a factor of a few.
const PLANNING_NOISE: f64 = 0.5e-3;

/// A planned calibration run: where to drive the robot, and at which of those poses to
/// measure the position too. Serialises with its fields' names, the poses as `[x, y, z]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CalibrationPlan {
    /// The poses (m), in the order to drive to them.
    pub poses: Vec<Vector3<f64>>,
    /// Indices into `poses` of the reference marks (increasing): the poses whose position the
    /// operator measures (a total station, a tape from known points).
    pub marks: Vec<usize>,
    /// The predicted RMS FK error over the workspace that the calibration's parameter
    /// uncertainty causes, over the RMS error that the length noise alone causes there with
    /// exact anchors (no unit; first-order, for 0.5 mm noise). Near 0 means a calibration
    /// as good as knowing the anchors; compare plans by it.
    pub predicted_fk_ratio: f64,
}

/// `count` poses (m) in `robot.workspace_or_default()` chosen to calibrate the anchors well,
/// none of them a reference mark: [`plan_calibration`] without marks or offsets.
///
/// Fails when `count` is 0.
///
/// # Example
///
/// ```
/// let robot = dscr::robots::aras_cam();
/// let poses = dscr::calibration::plan_poses(&robot, 20)?;
/// assert_eq!(poses.len(), 20);
/// assert!(poses.iter().all(|p| robot.workspace_or_default().contains(p)));
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn plan_poses(robot: &Robot, count: usize) -> Result<Vec<Vector3<f64>>> {
    plan_calibration(robot, count, 0, false).map(|plan| plan.poses)
}

/// A calibration run of `count` poses in `robot.workspace_or_default()`, the first `marks` of
/// them reference marks, chosen over a 7 x 7 x 7 grid of candidate poses to make FK with the
/// calibrated robot accurate over the workspace (I-optimal design).
///
/// The planner keeps the information matrix of the robot's parameters (3n anchor coordinates,
/// and n length offsets when `estimate_offsets`), per unit noise variance, with readings of
/// 0.5 mm noise: the prior (`1 / R^2` per anchor coordinate, R the robot's anchor radius or
/// 0.25 m, as [`calibrate`](super::calibrate) uses it) plus, for every pose chosen, what its
/// readings say about the parameters: all of it for a reference mark, and for any other pose
/// what is left once its own unknown position is eliminated (the readings' Jacobian projected
/// off the cable directions). The criterion is the mean, over a 5 x 5 x 5 grid of the
/// workspace, of the squared first-order FK error that the parameters' covariance causes.
/// The marks are chosen first, then the other poses, each greedily; then exchange passes
/// (Fedorov) replace any pose by the candidate that improves the criterion. A candidate may
/// be chosen more than once, except as a mark.
///
/// The marks end up spread over the workspace: they fix the frame (its rotation above all),
/// which no unknown pose sees, and they are what limits the FK accuracy once there are a few
/// dozen poses.
///
/// Fails when `count` is 0 or `marks > count`.
///
/// # Example
///
/// ```
/// use dscr::calibration::plan_calibration;
///
/// let robot = dscr::robots::aras_cam();
/// let plan = plan_calibration(&robot, 30, 3, false)?;
/// assert_eq!((plan.poses.len(), plan.marks.len()), (30, 3));
/// assert!(plan.predicted_fk_ratio > 0.0 && plan.predicted_fk_ratio < 2.0);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn plan_calibration(
    robot: &Robot,
    count: usize,
    marks: usize,
    estimate_offsets: bool,
) -> Result<CalibrationPlan> {
    let options = CalibrationOptions::default().with_estimate_offsets(estimate_offsets);
    plan_calibration_for(robot, count, marks, &options)
}

/// [`plan_calibration`] for the parameters that `options` estimates: the anchors, and the
/// length offsets, pulley radii and spool radii as [`CalibrationOptions`] asks (each with the
/// prior [`calibrate`](super::calibrate) puts on it: 1 m for an offset, 0.1 m for a radius),
/// so that the poses also tell those apart. With the spool radii estimated (from motor
/// angles), a pose's readings change with a spool radius by `phi / M` (m/m) at the motor angle
/// the nominal spool has there. The other settings of `options` (noise, loss) do not enter:
/// the plan weighs 0.5 mm of length noise against the prior.
///
/// Fails as `plan_calibration` does, and as `calibrate` does on parameters the robot lacks
/// ([`Error::NotEstimable`], [`Error::NoSpool`]).
///
/// # Example
///
/// ```
/// use dscr::calibration::{CalibrationOptions, plan_calibration_for};
/// use dscr::winch::Pulley;
///
/// let robot = dscr::robots::aras_cam();
/// let options = CalibrationOptions::default().with_estimate_pulley_radius(true);
/// // The built-in robot has no pulleys: nothing to estimate.
/// assert!(plan_calibration_for(&robot, 30, 3, &options).is_err());
/// let pulley = Pulley::new(0.03, [0.0, 0.0, 1.0])?;
/// let cables = robot.cables().iter().map(|c| c.clone().with_pulley(pulley)).collect();
/// let with_pulleys = dscr::Robot::new("with pulleys", cables)?
///     .with_workspace(robot.workspace_or_default())?;
/// let plan = plan_calibration_for(&with_pulleys, 30, 3, &options)?;
/// assert_eq!(plan.poses.len(), 30);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn plan_calibration_for(
    robot: &Robot,
    count: usize,
    marks: usize,
    options: &CalibrationOptions,
) -> Result<CalibrationPlan> {
    if count == 0 {
        return Err(Error::NonPositiveSetting {
            key: "count",
            value: 0.0,
        });
    }
    if marks > count {
        return Err(Error::MarkCount {
            marks,
            poses: count,
        });
    }
    let layout = super::calibrate::layout(robot, options)?;
    let workspace = robot.workspace_or_default();
    let candidates: Vec<(Vector3<f64>, PoseJacobians)> = grid(&workspace, GRID)
        .filter_map(|p| PoseJacobians::new(robot, &layout, &p).map(|j| (p, j)))
        .collect();
    let mut design = Design::new(robot, &layout, &workspace);
    let mut poses: Vec<Vector3<f64>> = Vec::with_capacity(count);
    for step in 0..count {
        let as_mark = step < marks;
        let Some((p, j)) = design.best(&candidates, as_mark, poses.get(..marks).unwrap_or(&poses))
        else {
            break;
        };
        design.add(j, as_mark);
        poses.push(*p);
    }
    exchange(&mut design, &mut poses, marks, &candidates);
    Ok(CalibrationPlan {
        marks: (0..marks.min(poses.len())).collect(),
        poses,
        predicted_fk_ratio: design.predicted_fk_ratio(),
    })
}

/// The FK accuracy a calibration run of `poses` (m) promises, `marks` (indices into `poses`)
/// of them reference marks, with length offsets estimated when `estimate_offsets`: the RMS
/// FK error over the workspace that the calibrated parameters' uncertainty causes, over the
/// RMS error that 0.5 mm length noise alone causes there with exact anchors (first order, no
/// unit), as [`CalibrationPlan::predicted_fk_ratio`] reports it for a plan. Use it to compare
/// a run of one's own choosing with [`plan_calibration`]'s.
///
/// Fails when a mark names no pose, or a pose is not finite, beyond 1e9 m or at an anchor.
///
/// # Example
///
/// ```
/// use dscr::calibration::{plan_calibration, predicted_fk_ratio};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let plan = plan_calibration(&robot, 30, 3, false)?;
/// let again = predicted_fk_ratio(&robot, &plan.poses, &plan.marks, false)?;
/// assert!((again - plan.predicted_fk_ratio).abs() < 1e-9);
/// // Three marks close together fix the frame far worse.
/// let huddled: Vec<Vector3<f64>> = (0..30)
///     .map(|k| Vector3::new(0.1 * (k % 3) as f64, 0.1 * (k / 3 % 3) as f64, -2.0 - 0.05 * k as f64))
///     .collect();
/// assert!(predicted_fk_ratio(&robot, &huddled, &[0, 1, 2], false)? > 10.0 * again);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn predicted_fk_ratio(
    robot: &Robot,
    poses: &[Vector3<f64>],
    marks: &[usize],
    estimate_offsets: bool,
) -> Result<f64> {
    if let Some(&index) = marks.iter().find(|&&k| k >= poses.len()) {
        return Err(Error::MarkIndex {
            index,
            poses: poses.len(),
        });
    }
    let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
    let layout = Layout::new(anchors.len(), estimate_offsets, &[], &[]);
    let mut design = Design::new(robot, &layout, &robot.workspace_or_default());
    for (k, p) in poses.iter().enumerate() {
        check_position("calibration pose", p)?;
        let Some(j) = PoseJacobians::new(robot, &layout, p) else {
            let cable = anchors
                .iter()
                .map(|a| (a - p).norm())
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(1, |(i, _)| i + 1);
            return Err(Error::PoseAtAnchor {
                pose: k,
                cable,
                position: (*p).into(),
            });
        };
        design.add(&j, marks.contains(&k));
    }
    Ok(design.predicted_fk_ratio())
}

/// Exchange passes after the greedy choice.
const EXCHANGE_PASSES: usize = 3;

/// Improves a greedy design by exchange (Fedorov): each chosen pose in turn is replaced by
/// the candidate that lowers the criterion most, if that is not the pose itself; up to
/// [`EXCHANGE_PASSES`] passes, fewer when a pass changes nothing.
fn exchange(
    design: &mut Design,
    poses: &mut [Vector3<f64>],
    marks: usize,
    candidates: &[(Vector3<f64>, PoseJacobians)],
) {
    let jacobians_at = |p: &Vector3<f64>| candidates.iter().find(|(c, _)| c == p).map(|(_, j)| j);
    for _ in 0..EXCHANGE_PASSES {
        let mut changed = false;
        for k in 0..poses.len() {
            let as_mark = k < marks;
            let Some((current, j)) = poses.get(k).and_then(|p| jacobians_at(p).map(|j| (*p, j)))
            else {
                continue;
            };
            design.remove(j, as_mark);
            let other_marks: Vec<Vector3<f64>> = poses
                .iter()
                .take(marks)
                .enumerate()
                .filter(|(m, _)| *m != k)
                .map(|(_, p)| *p)
                .collect();
            let kept = design.gain(j, as_mark);
            match design.best(candidates, as_mark, &other_marks) {
                Some((p, j_new))
                    if *p != current && design.gain(j_new, as_mark) > kept * (1.0 + 1e-9) =>
                {
                    design.add(j_new, as_mark);
                    if let Some(slot) = poses.get_mut(k) {
                        *slot = *p;
                    }
                    changed = true;
                }
                _ => design.add(j, as_mark),
            }
        }
        if !changed {
            break;
        }
    }
}

/// The points of a `per_axis`^3 grid spanning `workspace` (m), clamped against round-off.
fn grid(workspace: &Workspace, per_axis: usize) -> impl Iterator<Item = Vector3<f64>> + '_ {
    let step = (workspace.max - workspace.min) / (per_axis.max(2) - 1) as f64;
    (0..per_axis * per_axis * per_axis).map(move |g| {
        let index = Vector3::new(
            g % per_axis,
            (g / per_axis) % per_axis,
            g / (per_axis * per_axis),
        );
        (workspace.min + step.component_mul(&index.map(|v| v as f64)))
            .sup(&workspace.min)
            .inf(&workspace.max)
    })
}

/// What the n readings at one pose say about the robot's m parameters (3n anchor
/// coordinates, then n offsets if estimated), per unit noise: the pose's information is
/// `F^T W F` for a factor `F` (r x m) and a weight `W` (r x r), stored as `W^-1`.
struct PoseJacobians {
    /// An unknown pose: `F = (I - U (U^T U)^-1 U^T) J` (n x m), the readings' Jacobian `J` in
    /// the parameters projected off what a change of the pose explains (`U` the unit cable
    /// directions), and `W = I`.
    unknown: (DMatrix<f64>, DMatrix<f64>),
    /// A reference mark: the unknown pose's factor with `U^T J` below it ((n + 3) x m), and
    /// `W^-1 = diag(I, U^T U)`: together `J^T J`.
    mark: (DMatrix<f64>, DMatrix<f64>),
}

impl PoseJacobians {
    /// The factors at `p` (m); `None` at an anchor or where the cable directions do not
    /// span space.
    fn new(robot: &Robot, layout: &Layout, p: &Vector3<f64>) -> Option<Self> {
        let (u, j) = reading_jacobians(robot, layout, p)?;
        let n = layout.n;
        let gram = u.transpose() * &u;
        let gram_inverse = gram.clone().try_inverse()?;
        let projection = DMatrix::<f64>::identity(n, n) - &u * gram_inverse * u.transpose();
        let unknown = projection * &j;
        let known = u.transpose() * &j;
        let mut mark = DMatrix::<f64>::zeros(n + 3, j.ncols());
        mark.rows_mut(0, n).copy_from(&unknown);
        mark.rows_mut(n, 3).copy_from(&known);
        let mut mark_weight_inverse = DMatrix::<f64>::identity(n + 3, n + 3);
        mark_weight_inverse
            .view_mut((n, n), (3, 3))
            .copy_from(&gram);
        Some(Self {
            unknown: (unknown, DMatrix::identity(n, n)),
            mark: (mark, mark_weight_inverse),
        })
    }

    /// The factor and inverse weight of the pose as a mark or not.
    fn factor(&self, as_mark: bool) -> &(DMatrix<f64>, DMatrix<f64>) {
        if as_mark { &self.mark } else { &self.unknown }
    }
}

/// The unit cable directions `U` (n x 3, rows the unit vectors from each cable's exit point
/// to `p`: `(p - A_i) / |p - A_i|` for a straight cable) at `p` (m) and the readings'
/// Jacobian `J` (n x m) in the parameters of `layout`: `-u_i^T` in anchor i's columns, 1 in
/// offset i's column, the length's derivative in pulley radius i's, and minus the spool's
/// length's derivative (at the motor angle that gives the model length there) in spool
/// radius i's. `None` at an anchor or where a pulley or spool has no path or angle.
fn reading_jacobians(
    robot: &Robot,
    layout: &Layout,
    p: &Vector3<f64>,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = layout.n;
    let mut u = DMatrix::<f64>::zeros(n, 3);
    let mut j = DMatrix::<f64>::zeros(n, layout.count);
    for (i, cable) in robot.cables().iter().enumerate() {
        let path = robot.cable_path(i, p).ok()?;
        if !(path.length > 1e-12) {
            return None;
        }
        let d_spool = match (layout.spool_radii.get(i).copied().flatten(), &cable.spool) {
            (Some(_), Some(spool)) => {
                -spool.d_length_d_radius(spool.motor_angle(path.length).ok()?)
            }
            _ => 0.0,
        };
        let residual = Residual {
            value: 0.0,
            direction: path.direction,
            d_pulley_radius: path.d_radius,
            d_spool_radius: d_spool,
            weight: 1.0,
        };
        for (k, d) in path.direction.iter().enumerate() {
            *u.get_mut((i, k))? = *d;
        }
        for (column, d) in parameter_row(layout, i, &residual) {
            if let Some(c) = column {
                *j.get_mut((i, c))? = d;
            }
        }
    }
    Some((u, j))
}

/// The state of a greedy design: the parameters' information and covariance, and what the
/// FK error over the workspace weighs.
struct Design {
    /// Information matrix of the parameters per unit noise variance (m x m).
    information: DMatrix<f64>,
    /// Its inverse, the covariance per unit noise variance (m x m).
    covariance: DMatrix<f64>,
    /// `M = mean_q E_q^T E_q` (m x m) over the evaluation grid, with `E_q = (U^T U)^-1 U^T J`
    /// the first-order FK error at q per unit parameter error.
    fk_weight: DMatrix<f64>,
    /// `covariance * M * covariance`, for the gains.
    weighted: DMatrix<f64>,
    /// Mean of `trace((U^T U)^-1)` over the evaluation grid: the FK error variance per unit
    /// length noise with exact parameters.
    floor: f64,
}

impl Design {
    /// The prior alone, and the FK weights over a grid of `workspace`.
    fn new(robot: &Robot, layout: &Layout, workspace: &Workspace) -> Self {
        let m = layout.count;
        let radius = robot.anchor_radius().filter(|r| *r > 0.0).unwrap_or(0.25);
        let prior = DMatrix::<f64>::from_fn(m, m, |r, c| {
            if r == c {
                (PLANNING_NOISE / prior_std(layout, r, radius)).powi(2)
            } else {
                0.0
            }
        });
        let mut fk_weight = DMatrix::<f64>::zeros(m, m);
        let mut floor = 0.0;
        let mut points = 0usize;
        for q in grid(workspace, EVALUATION_GRID) {
            let Some((u, j)) = reading_jacobians(robot, layout, &q) else {
                continue;
            };
            let Some(gram_inverse) = (u.transpose() * &u).try_inverse() else {
                continue;
            };
            let e = &gram_inverse * u.transpose() * j;
            fk_weight += e.transpose() * e;
            floor += gram_inverse.trace();
            points += 1;
        }
        let scale = 1.0 / points.max(1) as f64;
        let mut design = Self {
            information: prior,
            covariance: DMatrix::zeros(m, m),
            fk_weight: fk_weight * scale,
            weighted: DMatrix::zeros(m, m),
            floor: floor * scale,
        };
        design.refresh();
        design
    }

    /// Recomputes the covariance from the information (positive definite: the prior is).
    fn refresh(&mut self) {
        if let Some(c) = self.information.clone().cholesky() {
            self.covariance = c.inverse();
            self.weighted = &self.covariance * &self.fk_weight * &self.covariance;
        }
    }

    /// How much adding pose `j` (as a mark when `as_mark`) lowers the criterion
    /// `trace(M covariance)`: with the pose's factor `F` and weight `W`, by Woodbury,
    /// `trace((W^-1 + F C F^T)^-1 F C M C F^T)`. `-inf` if that fails.
    fn gain(&self, j: &PoseJacobians, as_mark: bool) -> f64 {
        let (factor, weight_inverse) = j.factor(as_mark);
        let s = weight_inverse + factor * &self.covariance * factor.transpose();
        let b = factor * &self.weighted * factor.transpose();
        s.cholesky()
            .map_or(f64::NEG_INFINITY, |c| c.solve(&b).trace())
    }

    /// The candidate with the largest gain, a mark only where no mark in `marks` is.
    fn best<'a>(
        &self,
        candidates: &'a [(Vector3<f64>, PoseJacobians)],
        as_mark: bool,
        marks: &[Vector3<f64>],
    ) -> Option<(&'a Vector3<f64>, &'a PoseJacobians)> {
        candidates
            .iter()
            .filter(|(p, _)| !as_mark || !marks.contains(p))
            .map(|(p, j)| (p, j, self.gain(j, as_mark)))
            .filter(|(_, _, gain)| gain.is_finite())
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .map(|(p, j, _)| (p, j))
    }

    /// Adds pose `j` (a mark when `as_mark`).
    fn add(&mut self, j: &PoseJacobians, as_mark: bool) {
        self.information += information(j.factor(as_mark));
        self.refresh();
    }

    /// Takes pose `j` (a mark when `as_mark`) out again.
    fn remove(&mut self, j: &PoseJacobians, as_mark: bool) {
        self.information -= information(j.factor(as_mark));
        self.refresh();
    }

    /// `sqrt(trace(M covariance) / floor)`: RMS FK error from the parameters over RMS FK
    /// error from the noise, over the evaluation grid.
    fn predicted_fk_ratio(&self) -> f64 {
        ((&self.fk_weight * &self.covariance).trace() / self.floor).sqrt()
    }
}

/// `F^T W F` of a factor and inverse weight; zero if the weight is singular (it is not: `I`
/// or a Gram matrix of unit vectors that span space).
fn information((factor, weight_inverse): &(DMatrix<f64>, DMatrix<f64>)) -> DMatrix<f64> {
    weight_inverse.clone().cholesky().map_or_else(
        || DMatrix::zeros(factor.ncols(), factor.ncols()),
        |c| factor.transpose() * c.solve(factor),
    )
}
