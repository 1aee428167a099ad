//! The joint Levenberg-Marquardt solve, with the poses eliminated by the Schur complement.
//!
//! Each pose's three coordinates couple only to the robot's parameters (anchors and offsets),
//! never to another pose, so the normal matrix is an arrow: 3x3 pose blocks on the diagonal
//! and a dense parameter block. Eliminating the pose blocks leaves a dense system of size 3n
//! (plus one per offset, pulley radius and spool radius estimated): one iteration costs O(K)
//! plus that small dense solve.

use nalgebra::{DMatrix, DVector, Dyn, Matrix3, OMatrix, U3, Vector3};

use crate::calibration::problem::{Problem, State, parameter_row};
use crate::error::{Error, Result};

type Coupling = OMatrix<f64, U3, Dyn>;

/// Relative ridge added to a pose block before inverting it, against round-off singularity.
const POSE_RIDGE: f64 = 1e-12;

/// Relative ridge of the pose blocks in the analysis of what the readings determine: at
/// round-off. [`POSE_RIDGE`] there would lift a direction that moves a pose near the anchors'
/// plane a long way (its height, which such a pose's readings barely see) off zero.
pub(crate) const ANALYSIS_RIDGE: f64 = 4.0 * f64::EPSILON;

/// The pose block of one pose of unknown position.
#[derive(Debug, Clone)]
struct PoseBlock {
    /// `J_p^T W J_p` (1/m^2 after whitening).
    h: Matrix3<f64>,
    /// `J_p^T W r`.
    g: Vector3<f64>,
    /// `J_p^T W J_c`: the coupling to the parameters.
    coupling: Coupling,
    /// Scratch: the damped block's inverse times `coupling`.
    t: Coupling,
    /// Scratch: the damped block's inverse times `g`.
    inv_g: Vector3<f64>,
}

/// The normal equations of the problem at one state.
#[derive(Debug, Clone)]
pub(crate) struct Normal {
    poses: Vec<Option<PoseBlock>>,
    /// `J_c^T W J_c`, with the prior when asked.
    hcc: DMatrix<f64>,
    /// `J_c^T W r`, with the prior when asked.
    gc: DVector<f64>,
}

impl Normal {
    /// Blocks of the right sizes for `problem`, all zero.
    pub fn new(problem: &Problem) -> Self {
        let m = problem.parameter_count();
        let block = PoseBlock {
            h: Matrix3::zeros(),
            g: Vector3::zeros(),
            coupling: Coupling::zeros(m),
            t: Coupling::zeros(m),
            inv_g: Vector3::zeros(),
        };
        Self {
            poses: problem
                .known
                .iter()
                .map(|k| k.is_none().then(|| block.clone()))
                .collect(),
            hcc: DMatrix::zeros(m, m),
            gc: DVector::zeros(m),
        }
    }

    /// Fills the blocks at `state`, with the prior on the parameters when `with_prior`.
    pub fn linearise(&mut self, problem: &Problem, state: &State, with_prior: bool) {
        let n = problem.n;
        let s = 1.0 / problem.sigma;
        self.hcc.fill(0.0);
        self.gc.fill(0.0);
        for (k, block) in self.poses.iter_mut().enumerate() {
            let pose = state.poses.get(k).copied().unwrap_or_default();
            if let Some(b) = block.as_mut() {
                b.h = Matrix3::zeros();
                b.g = Vector3::zeros();
                b.coupling.fill(0.0);
            }
            for i in 0..n {
                let r = problem.residual(state, k, i, &pose);
                let u = r.direction;
                let wss = r.weight * s * s;
                let wrs = r.weight * r.value * s;
                let row = parameter_row(&problem.layout, i, &r);
                let estimated = || row.iter().filter_map(|(c, d)| c.map(|c| (c, *d)));
                for (a, da) in estimated() {
                    for (b, db) in estimated() {
                        if let Some(h) = self.hcc.get_mut((a, b)) {
                            *h += da * db * wss;
                        }
                    }
                    if let Some(g) = self.gc.get_mut(a) {
                        *g += da * wrs;
                    }
                }
                if let Some(b) = block.as_mut() {
                    b.h += u * u.transpose() * wss;
                    b.g += u * wrs;
                    for (a, da) in estimated() {
                        let mut coupling = b.coupling.column_mut(a);
                        coupling += u * da * wss;
                    }
                }
            }
        }
        if with_prior {
            let w = 1.0 / problem.prior_radius.powi(2);
            for i in 0..n {
                let a = state.anchors.get(i).copied().unwrap_or_default();
                let a0 = problem.nominal_anchors.get(i).copied().unwrap_or_default();
                add_to_diagonal(&mut self.hcc, 3 * i..3 * i + 3, w);
                let mut anchor_gradient = self.gc.fixed_rows_mut::<3>(3 * i);
                anchor_gradient += (a - a0) * w;
                for (_, column, delta, std) in problem.cable_priors(state, i) {
                    let w = 1.0 / (std * std);
                    add_to_diagonal(&mut self.hcc, column..column + 1, w);
                    if let Some(g) = self.gc.get_mut(column) {
                        *g += delta * w;
                    }
                }
            }
        }
    }

    /// The Schur complement `S = H_cc - sum_k H_cp,k H_pp,k^-1 H_pc,k` of the damped system
    /// (every diagonal scaled by `1 + lambda`) and its right-hand side; `None` when a pose
    /// block is singular.
    pub fn schur_complement(&mut self, lambda: f64) -> Option<(DMatrix<f64>, DVector<f64>)> {
        self.schur_complement_with_ridge(lambda, POSE_RIDGE)
    }

    /// [`Normal::schur_complement`] with `ridge` times its trace added to each pose block's
    /// diagonal.
    pub fn schur_complement_with_ridge(
        &mut self,
        lambda: f64,
        ridge: f64,
    ) -> Option<(DMatrix<f64>, DVector<f64>)> {
        let mut s = self.hcc.clone();
        s.set_diagonal(&(s.diagonal() * (1.0 + lambda)));
        let mut rhs = -&self.gc;
        for b in self.poses.iter_mut().flatten() {
            let mut h = b.h;
            let ridge = ridge * h.trace();
            h.set_diagonal(&h.diagonal().map(|d| d * (1.0 + lambda) + ridge));
            let inverse = h.cholesky()?.inverse();
            b.t.gemm(1.0, &inverse, &b.coupling, 0.0);
            b.inv_g = inverse * b.g;
            s.gemm_tr(-1.0, &b.coupling, &b.t, 1.0);
            rhs.gemv_tr(1.0, &b.t, &b.g, 1.0);
        }
        Some((s, rhs))
    }

    /// The damped Gauss-Newton step: parameters (anchors, then offsets) and every pose's
    /// (zero for known poses); `None` when the damped system is not positive definite.
    pub fn step(&mut self, lambda: f64) -> Option<(DVector<f64>, Vec<Vector3<f64>>)> {
        let (s, rhs) = self.schur_complement(lambda)?;
        let dc = s.cholesky()?.solve(&rhs);
        if dc.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let dp = self
            .poses
            .iter()
            .map(|b| match b {
                Some(b) => -b.inv_g - &b.t * &dc,
                None => Vector3::zeros(),
            })
            .collect();
        Some((dc, dp))
    }
}

/// Adds `value` to the diagonal entries `(d, d)` of `matrix` for `d` in `range`.
fn add_to_diagonal(matrix: &mut DMatrix<f64>, range: std::ops::Range<usize>, value: f64) {
    for d in range {
        if let Some(entry) = matrix.get_mut((d, d)) {
            *entry += value;
        }
    }
}

/// `state` moved by a step.
pub(crate) fn apply(
    problem: &Problem,
    state: &State,
    dc: &DVector<f64>,
    dp: &[Vector3<f64>],
) -> State {
    let layout = &problem.layout;
    let mut next = state.clone();
    for (i, a) in next.anchors.iter_mut().enumerate() {
        *a += Vector3::from_fn(|c, _| dc.get(3 * i + c).copied().unwrap_or(0.0));
    }
    for (values, columns) in [
        (&mut next.offsets, &layout.offsets),
        (&mut next.pulley_radii, &layout.pulley_radii),
        (&mut next.spool_radii, &layout.spool_radii),
    ] {
        for (v, c) in values.iter_mut().zip(columns) {
            if let Some(d) = c.and_then(|c| dc.get(c)) {
                *v += d;
            }
        }
    }
    for (p, d) in next.poses.iter_mut().zip(dp) {
        *p += d;
    }
    next
}

/// Where a joint solve ended.
#[derive(Debug, Clone)]
pub(crate) struct Solved {
    pub state: State,
    /// Twice the objective at `state`.
    pub cost: f64,
    pub iterations: u32,
    pub converged: bool,
}

impl Solved {
    /// A solve that reached its minimum (to round-off) at linearisation `iterations`.
    fn converged(state: State, cost: f64, iterations: u32) -> Self {
        Self {
            state,
            cost,
            iterations,
            converged: true,
        }
    }
}

/// Levenberg-Marquardt on every unknown from `start`, for at most `max_iterations`
/// linearisations. Fails when the objective stops being finite.
pub(crate) fn levenberg_marquardt(
    problem: &Problem,
    start: State,
    max_iterations: u32,
) -> Result<Solved> {
    let mut normal = Normal::new(problem);
    let mut state = start;
    let mut cost = problem.cost(&state);
    if !cost.is_finite() {
        return Err(Error::CalibrationDiverged { iterations: 0 });
    }
    let mut lambda = 1e-6;
    let step_tolerance = 1e-12 * problem.span;
    for iteration in 1..=max_iterations {
        normal.linearise(problem, &state, true);
        loop {
            let Some((dc, dp)) = normal.step(lambda) else {
                lambda *= 10.0;
                if lambda > 1e16 {
                    return Ok(Solved::converged(state, cost, iteration));
                }
                continue;
            };
            let largest = dc
                .iter()
                .map(|v| v.abs())
                .chain(dp.iter().map(|d| d.amax()))
                .fold(0.0, f64::max);
            let next = apply(problem, &state, &dc, &dp);
            let next_cost = problem.cost(&next);
            if next_cost <= cost {
                let decrease = cost - next_cost;
                state = next;
                cost = next_cost;
                lambda = (lambda / 3.0).max(1e-12);
                if decrease <= 1e-12 * cost || largest <= step_tolerance {
                    return Ok(Solved::converged(state, cost, iteration));
                }
                break;
            }
            // A rejected step below the tolerance: the minimum is found to round-off.
            if largest <= step_tolerance {
                return Ok(Solved::converged(state, cost, iteration));
            }
            lambda *= 10.0;
            if lambda > 1e16 {
                return Ok(Solved::converged(state, cost, iteration));
            }
        }
        if !cost.is_finite() {
            return Err(Error::CalibrationDiverged {
                iterations: iteration,
            });
        }
    }
    Ok(Solved {
        state,
        cost,
        iterations: max_iterations,
        converged: false,
    })
}
