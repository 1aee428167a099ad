//! The starting point of the joint solve: poses by forward kinematics with the nominal robot,
//! then rounds of alternation between the poses (anchors fixed) and the anchors (poses fixed),
//! each a set of small independent Gauss-Newton problems.
//!
//! A joint solve from the nominal anchors can end in a wrong local minimum; alternation moves
//! the anchors most of the way first.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use rayon::prelude::*;

use crate::admissible::AnchorPlane;
use crate::calibration::problem::{Problem, State};
use crate::fk::{FkOptions, ForwardKinematics, Nonlinear};
use crate::linalg::cholesky_solve;
use crate::robot::{Cable, Robot, Workspace};

/// Iteration limit of each small Gauss-Newton problem.
const SMALL_ITERATIONS: u32 = 30;

/// How much worse (as a ratio of twice the loss) a pose below the anchors may fit than its
/// mirror above them and still be preferred.
const MIRROR_PREFERENCE: f64 = 4.0;

/// Poses from which the pose refinement runs in parallel.
const PARALLEL_POSES: usize = 512;

/// The starting state: nominal anchors and offsets, known poses as given, and every other pose
/// by `nonlinear` forward kinematics with the nominal robot (its consistency limit loosened to
/// several times the prior radius, since the anchors are off), or the workspace's centre
/// where that fails.
pub(crate) fn initial_state(problem: &Problem, nominal: &Robot) -> State {
    let mut state = State {
        anchors: problem.nominal_anchors.clone(),
        offsets: problem.nominal_offsets.clone(),
        pulley_radii: problem.nominal_pulley_radii.clone(),
        spool_radii: problem.nominal_spool_radii.clone(),
        poses: Vec::new(),
    };
    state.poses = poses_by_fk(problem, nominal, &state);
    state
}

/// Every pose by `nonlinear` forward kinematics with `robot` (its consistency limit loosened
/// to several times the prior radius) on the readings with the spool radii of `state`, the
/// known ones as given, the workspace's centre where the solve fails.
fn poses_by_fk(problem: &Problem, robot: &Robot, state: &State) -> Vec<Vector3<f64>> {
    let centre = robot.workspace_or_default().centre();
    let solver = FkOptions::for_robot(robot)
        .with_anchor_radius(4.0 * problem.prior_radius)
        .and_then(|options| Nonlinear::with_options(robot, options))
        .ok();
    problem
        .known
        .iter()
        .enumerate()
        .map(|(k, known)| {
            known.unwrap_or_else(|| {
                solver
                    .as_ref()
                    .and_then(|s| s.solve(&problem.readings_at(state, k)).ok())
                    .map_or(centre, |solution| solution.position)
            })
        })
        .collect()
}

/// Every pose of unknown position afresh by forward kinematics with the anchors and offsets
/// of `state` (on `nominal`'s workspace), rather than refined from where it was: after the
/// anchors have moved a long way the old poses can sit in the wrong basin.
pub(crate) fn poses_from_anchors(problem: &Problem, nominal: &Robot, state: &mut State) {
    let cables = state
        .anchors
        .iter()
        .zip(&state.offsets)
        .zip(problem.pulleys.iter().zip(&state.pulley_radii))
        .map(|((a, &o), (pulley, &radius))| {
            let cable = Cable::new([a.x, a.y, a.z]).with_length_offset(o);
            match pulley.map(|p| p.with_radius(radius)) {
                Some(Ok(p)) => cable.with_pulley(p),
                _ => cable,
            }
        })
        .collect();
    if let Ok(robot) = Robot::new("calibrating", cables) {
        let robot = robot.with_workspace_unchecked(nominal.workspace_or_default());
        state.poses = poses_by_fk(problem, &robot, state);
    }
}

/// `rounds` rounds of poses-then-anchors.
/// Stops early once a round lowers the objective by less than 1 %.
pub(crate) fn alternate(problem: &Problem, state: &mut State, rounds: u32) {
    let mut cost = problem.cost(state);
    for _ in 0..rounds {
        refine_poses(problem, state);
        refine_anchors(problem, state);
        let next = problem.cost(state);
        let done = next > 0.99 * cost;
        cost = next;
        if done {
            break;
        }
    }
}

/// Every pose of unknown position by Levenberg-Marquardt on its own readings, the robot fixed.
///
/// A suspended end effector hangs below its anchors, but with nearly coplanar anchors the
/// readings have a second, near-mirror minimum above them: a pose that ends above the
/// anchors' best-fit plane is also refined from its mirror image, and the better kept.
pub(crate) fn refine_poses(problem: &Problem, state: &mut State) {
    let fixed = State {
        poses: Vec::new(),
        ..state.clone()
    };
    let plane = AnchorPlane::fit(&state.anchors);
    let refine = |(k, pose): (usize, &mut Vector3<f64>)| {
        if problem.known.get(k).is_some_and(Option::is_some) {
            return;
        }
        let (mut best, cost) = refine_pose(problem, &fixed, k, *pose);
        if plane.height(&best) > 0.0 {
            let (mirror, mirror_cost) = refine_pose(problem, &fixed, k, plane.mirror(&best));
            // While the anchors are still off, the physical (lower) side may fit a little
            // worse than its mirror: it is kept unless it fits much worse.
            let below = plane.height(&mirror) < 0.0;
            if mirror_cost < cost || below && mirror_cost <= MIRROR_PREFERENCE * cost {
                best = mirror;
            }
        }
        *pose = best;
    };
    // Threads pay off only for many poses.
    if state.poses.len() >= PARALLEL_POSES {
        state.poses.par_iter_mut().enumerate().for_each(refine);
    } else {
        state.poses.iter_mut().enumerate().for_each(refine);
    }
}

/// Every pose of unknown position whose residual RMS exceeds `limit` standard deviations
/// refined again from each point of a 3 x 3 x 3 grid over `workspace` (m), the best end kept:
/// a pose stuck in a wrong local minimum of its own readings cannot be freed by the joint
/// solve. Returns whether any pose moved.
pub(crate) fn rescue_poses(
    problem: &Problem,
    state: &mut State,
    workspace: &Workspace,
    limit: f64,
) -> bool {
    let fixed = State {
        poses: Vec::new(),
        ..state.clone()
    };
    let threshold = limit * limit * problem.n as f64;
    let mut moved = false;
    for (k, pose) in state.poses.iter_mut().enumerate() {
        let cost = problem.pose_cost(&fixed, k, pose);
        if problem.known.get(k).is_some_and(Option::is_some) || !(cost > threshold) {
            continue;
        }
        let best = (0..27)
            .map(|g| {
                let t = Vector3::new(g % 3, (g / 3) % 3, g / 9).map(|v| v as f64 / 2.0);
                workspace.min + (workspace.max - workspace.min).component_mul(&t)
            })
            .map(|start| refine_pose(problem, &fixed, k, start))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((p, c)) = best
            && c < cost
        {
            *pose = p;
            moved = true;
        }
    }
    moved
}

/// Levenberg-Marquardt on pose `k` alone from `pose` (m): the end and twice its loss.
fn refine_pose(
    problem: &Problem,
    fixed: &State,
    k: usize,
    mut pose: Vector3<f64>,
) -> (Vector3<f64>, f64) {
    let s = 1.0 / problem.sigma;
    let mut cost = problem.pose_cost(fixed, k, &pose);
    let mut lambda = 1e-6;
    for _ in 0..SMALL_ITERATIONS {
        let mut h = Matrix3::zeros();
        let mut g = Vector3::zeros();
        for i in 0..problem.n {
            let r = problem.residual(fixed, k, i, &pose);
            h += r.direction * r.direction.transpose() * (r.weight * s * s);
            g += r.direction * (r.weight * r.value * s);
        }
        let damped = h + Matrix3::from_diagonal(&h.diagonal()) * lambda;
        let Some(step) = cholesky_solve(&damped, &-g) else {
            break;
        };
        let next = pose + step;
        let next_cost = problem.pose_cost(fixed, k, &next);
        let (accepted, stop) = judge_step(&mut lambda, cost, next_cost);
        if accepted {
            pose = next;
            cost = next_cost;
        }
        if stop {
            break;
        }
    }
    (pose, cost)
}

/// Every anchor (and its offset, pulley radius and spool radius, when estimated) by
/// Levenberg-Marquardt on its cable's readings at all poses and its prior, the poses fixed.
pub(crate) fn refine_anchors(problem: &Problem, state: &mut State) {
    refine_anchors_from(problem, state, false);
}

/// Every anchor by multilateration from the poses of known position alone (the reference
/// marks: spheres of the readings' radii around them), from the anchors in `state`; false,
/// with `state` unchanged, when fewer than three poses are known. The other poses' estimates
/// carry the nominal anchors' error, the marks do not.
pub(crate) fn anchors_from_marks(problem: &Problem, state: &mut State) -> bool {
    if problem.known.iter().flatten().count() < 3 {
        return false;
    }
    refine_anchors_from(problem, state, true);
    true
}

/// [`refine_anchors`] over every pose, or over the poses of known position only: the small
/// solve has the anchor's three coordinates and the offset, and the pulley and spool radii
/// too when the calibration estimates any.
fn refine_anchors_from(problem: &Problem, state: &mut State, marks_only: bool) {
    if problem.layout.estimates_radii() {
        refine_cables::<6>(problem, state, marks_only);
    } else {
        refine_cables::<4>(problem, state, marks_only);
    }
}

/// [`refine_anchors_from`] with `D` unknowns per cable: x, y, z, then the offset, the pulley
/// radius and the spool radius in that order, as many as `D` holds; those the calibration
/// does not estimate stay fixed.
fn refine_cables<const D: usize>(problem: &Problem, state: &mut State, marks_only: bool) {
    let used = |k: usize| !marks_only || problem.known.get(k).is_some_and(Option::is_some);
    let s = 1.0 / problem.sigma;
    let w_anchor = 1.0 / problem.prior_radius.powi(2);
    for i in 0..problem.n {
        let cable_cost = |state: &State| -> f64 {
            let data: f64 = state
                .poses
                .iter()
                .enumerate()
                .filter(|&(k, _)| used(k))
                .map(|(k, p)| problem.rho2(problem.residual(state, k, i, p).value))
                .sum();
            data + problem.prior_cost(state, i)
        };
        let mut cost = cable_cost(state);
        let mut lambda = 1e-6;
        for _ in 0..SMALL_ITERATIONS {
            let mut h = SMatrix::<f64, D, D>::zeros();
            let mut g = SVector::<f64, D>::zeros();
            for (k, p) in state.poses.iter().enumerate().filter(|&(k, _)| used(k)) {
                let r = problem.residual(state, k, i, p);
                let u = r.direction;
                let full = [
                    -u.x * s,
                    -u.y * s,
                    -u.z * s,
                    s,
                    r.d_pulley_radius * s,
                    r.d_spool_radius * s,
                ];
                let j = SVector::<f64, D>::from_fn(|d, _| full.get(d).copied().unwrap_or(0.0));
                h += j * j.transpose() * r.weight;
                g += j * (r.weight * r.value);
            }
            let a = state.anchors.get(i).copied().unwrap_or_default();
            let a0 = problem.nominal_anchors.get(i).copied().unwrap_or_default();
            let pull = (a - a0) * w_anchor;
            for (c, pull) in pull.iter().enumerate() {
                add(h.get_mut((c, c)), w_anchor);
                add(g.get_mut(c), *pull);
            }
            let priors = problem.cable_priors(state, i);
            for slot in 3..D {
                match priors.iter().find(|(s, ..)| *s + 3 == slot) {
                    Some((_, _, delta, std)) => {
                        let w = 1.0 / (std * std);
                        add(h.get_mut((slot, slot)), w);
                        add(g.get_mut(slot), delta * w);
                    }
                    None => {
                        // Fixed: its row and column become the identity's.
                        h.row_mut(slot).fill(0.0);
                        h.column_mut(slot).fill(0.0);
                        if let Some(d) = h.get_mut((slot, slot)) {
                            *d = 1.0;
                        }
                        if let Some(d) = g.get_mut(slot) {
                            *d = 0.0;
                        }
                    }
                }
            }
            let damped = h + SMatrix::<f64, D, D>::from_diagonal(&h.diagonal()) * lambda;
            let Some(step) = damped.cholesky().map(|c| c.solve(&-g)) else {
                break;
            };
            let mut next = state.clone();
            if let Some(anchor) = next.anchors.get_mut(i) {
                *anchor += Vector3::from_fn(|c, _| step.get(c).copied().unwrap_or(0.0));
            }
            for (slot, values) in [
                &mut next.offsets,
                &mut next.pulley_radii,
                &mut next.spool_radii,
            ]
            .into_iter()
            .enumerate()
            {
                if let (Some(v), Some(d)) = (values.get_mut(i), step.get(slot + 3)) {
                    *v += d;
                }
            }
            let next_cost = cable_cost(&next);
            let (accepted, stop) = judge_step(&mut lambda, cost, next_cost);
            if accepted {
                *state = next;
                cost = next_cost;
            }
            if stop {
                break;
            }
        }
    }
}

/// Adds `value` to `entry`, when there is one.
fn add(entry: Option<&mut f64>, value: f64) {
    if let Some(entry) = entry {
        *entry += value;
    }
}

/// The Levenberg-Marquardt rule of the small solves, for a trial step from `cost` to
/// `next_cost` (twice the objective): whether to take it, and whether to stop (the decrease
/// is at round-off, or the damping `lambda` grew beyond use). Taking a step relaxes the
/// damping three times, refusing one raises it ten times.
fn judge_step(lambda: &mut f64, cost: f64, next_cost: f64) -> (bool, bool) {
    if next_cost <= cost {
        *lambda = (*lambda / 3.0).max(1e-12);
        (true, cost - next_cost <= 1e-12 * cost)
    } else {
        *lambda *= 10.0;
        (false, *lambda > 1e12)
    }
}
