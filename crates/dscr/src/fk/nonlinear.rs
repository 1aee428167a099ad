//! `nonlinear`: Levenberg-Marquardt on the length residuals of all cables.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::fk::difference::{ClosedForm, Estimate};
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::options::FkOptions;
use crate::fk::solution::FkSolution;
use crate::linalg::{cholesky_solve, symmetric_eigen};
use crate::robot::Robot;

/// Step size, relative to the robot's span, below which the iteration has converged.
const STEP_TOLERANCE: f64 = 1e-10;

/// Minimises `sum_i (|P - A_i| - l_i)^2` over all cables by Levenberg-Marquardt with the
/// analytic Jacobian (rows `u_i^T = (P - A_i)^T / d_i`, `d_i = |P - A_i|`) and the exact
/// Hessian `J^T J + sum_i (r_i / d_i) (I - u_i u_i^T)`, which keeps the convergence quadratic
/// when the residuals `r_i` are large (noisy lengths near a singularity, where Gauss-Newton
/// crawls), started from `least-squares` (which is `conventional` for three cables) or, when
/// tracking, from the previous pose.
///
/// A suspended end effector cannot hang above its highest anchor (gravity and every cable
/// pull it down there), but with nearly coplanar anchors the residuals have a second,
/// near-mirror minimum up there; an iteration that ends above the highest anchor is restarted
/// from its mirror image across the anchors' best-fit plane.
///
/// The 3x3 normal equations are formed and solved on the stack: a solve allocates nothing,
/// whatever the number of cables.
///
/// Its minimum certifies consistency: at the true position every residual against the nominal
/// anchors is at most `R` plus the reading error, so when the best RMS residual exceeds
/// [`FkOptions::consistency_limit`] no position fits and the solve fails with
/// [`Error::InconsistentLengths`].
///
/// # Example
///
/// ```
/// use dscr::fk::{ForwardKinematics, Nonlinear};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let truth = Vector3::new(-2.0, 1.5, -3.0);
/// let mut lengths = robot.inverse_kinematics(&truth)?;
/// lengths[3] += 0.001; // one encoder 1 mm off
/// let solution = Nonlinear::new(&robot)?.solve(&lengths)?;
/// assert!(solution.converged);
/// assert!((solution.position - truth).norm() < 0.005);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Nonlinear {
    start: ClosedForm,
    step_tolerance: f64,
    /// Unit normal of the anchors' best-fit plane (through their centroid, the origin),
    /// pointing up.
    fit_normal: Vector3<f64>,
    /// Height of the highest anchor (m, relative to the origin).
    highest: f64,
}

impl Nonlinear {
    /// The solver for `robot` with the robot's own options.
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options`.
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        let start = ClosedForm::new(robot, options, None, Method::Nonlinear.name())?;
        let anchors = &start.geometry.anchors;
        let scatter: Matrix3<f64> = anchors.iter().map(|a| a * a.transpose()).sum();
        // Anchors are finite and within 1e9 m, so the decomposition converges; vertical
        // otherwise, as for a flat robot.
        let mut fit_normal = symmetric_eigen(scatter).map_or(Vector3::z(), |eigen| {
            eigen
                .eigenvectors
                .column(eigen.eigenvalues.imin())
                .into_owned()
        });
        if fit_normal.z < 0.0 {
            fit_normal = -fit_normal;
        }
        let highest = anchors
            .iter()
            .map(|a| a.z)
            .fold(f64::NEG_INFINITY, f64::max);
        Ok(Self {
            step_tolerance: STEP_TOLERANCE * robot.span(),
            fit_normal,
            highest,
            start,
        })
    }

    /// The starting point (relative to the origin): the least-squares estimate, or when its
    /// root is imaginary a point a little below its in-plane part, which the iteration can
    /// leave (the anchor plane itself is a stationary set for coplanar anchors).
    ///
    /// For anchors that are not coplanar but nearly so, the z column of the least-squares
    /// system is nearly zero and noise can put its estimate hundreds of metres off, where
    /// the cables are nearly parallel and the iteration loses its way; the same construction
    /// on the anchors' best-fit plane (the in-plane part, then cable 1's root below it) is
    /// then the start, whichever of the two fits the lengths better.
    fn cold_start(&self, readings: &[f64]) -> Vector3<f64> {
        let geometry = &self.start.geometry;
        let mean = geometry.lengths(readings).sum::<f64>() / geometry.cable_count() as f64;
        let min_depth_sq = (0.05 * mean).powi(2);
        match self.start.system.estimate(geometry, readings) {
            Estimate::Full(p) => {
                let normal = self.fit_normal;
                let in_plane = p - normal * p.dot(&normal);
                let l1 = geometry.lengths(readings).next().unwrap_or(0.0);
                let a1 = geometry.anchors.first().copied().unwrap_or_default();
                let t_sq = l1 * l1 - (in_plane - a1).norm_squared();
                let planar = in_plane - normal * t_sq.max(min_depth_sq).sqrt();
                let n = geometry.cable_count();
                let planar_cost = geometry.evaluate(&planar, readings, n).cost;
                if planar_cost < geometry.evaluate(&p, readings, n).cost {
                    planar
                } else {
                    p
                }
            }
            Estimate::Plane {
                in_plane,
                out_of_plane_sq,
            } => {
                let t = out_of_plane_sq.max(min_depth_sq).sqrt();
                self.start
                    .system
                    .lower_root(geometry, readings, in_plane, t)
                    .0
            }
        }
    }

    /// Levenberg-Marquardt from `p` (relative to the origin): the final point, iterations,
    /// and whether it converged.
    fn iterate(&self, readings: &[f64], mut p: Vector3<f64>) -> (Vector3<f64>, u32, bool) {
        let geometry = &self.start.geometry;
        let n = geometry.cable_count();
        let mut e = geometry.evaluate_newton(&p, readings, n);
        let mut lambda = 1e-9;
        let max_iterations = geometry.options.max_iterations();
        for iteration in 1..=max_iterations {
            // Newton steps on the exact Hessian, damped towards gradient descent scaled by
            // the Gram matrix's diagonal; a Hessian that is not positive definite (far from
            // the minimum, or large residuals) fails the Cholesky factorisation and raises
            // the damping until it is.
            let floor = 1e-12 * e.gram.trace().max(1e-300);
            let damping = Matrix3::from_diagonal(&e.gram.diagonal().map(|d| d.max(floor)));
            let Some(step) = cholesky_solve(&(e.hessian + damping * lambda), &-e.gradient) else {
                lambda = lambda * 10.0 + 1e-9;
                continue;
            };
            let small = step.norm() <= self.step_tolerance;
            let candidate = p + step;
            let trial = geometry.evaluate_newton(&candidate, readings, n);
            // Within a few hundred step tolerances of the minimum the cost's own round-off
            // (each residual is a difference of two lengths) can hide the decrease a Newton
            // step brings: such a step is taken unless the cost rises beyond round-off.
            let near =
                step.norm() <= 100.0 * self.step_tolerance && trial.cost <= e.cost * (1.0 + 1e-12);
            if trial.cost <= e.cost || near {
                p = candidate;
                e = trial;
                lambda = (lambda * 0.1).max(1e-15);
            } else {
                lambda *= 10.0;
            }
            // A step below tolerance, taken or not, means the minimum is found to round-off;
            // so does a damping that no longer lets any step through.
            if small || lambda > 1e12 {
                return (p, iteration, true);
            }
        }
        (p, max_iterations, false)
    }

    /// [`Self::iterate`] from `start`, and again from the mirror image of its end across the
    /// anchors' best-fit plane when that end lies above the highest anchor.
    fn descend(&self, readings: &[f64], start: Vector3<f64>) -> (Vector3<f64>, u32, bool) {
        let (p, iterations, converged) = self.iterate(readings, start);
        if !(p.z > self.highest) {
            return (p, iterations, converged);
        }
        let mirror = p - self.fit_normal * (2.0 * p.dot(&self.fit_normal));
        let (q, more, q_converged) = self.iterate(readings, mirror);
        if q.z <= self.highest {
            (q, iterations + more, q_converged)
        } else {
            (p, iterations, converged)
        }
    }

    fn finish(
        &self,
        readings: &[f64],
        p: Vector3<f64>,
        iterations: u32,
        converged: bool,
    ) -> Result<FkSolution> {
        let p = self.start.system.to_lower_side(&self.start.geometry, p);
        let n = self.start.geometry.cable_count();
        let solution = self.start.geometry.finish(
            Method::Nonlinear.name(),
            &p,
            readings,
            n,
            iterations,
            converged,
            Default::default(),
        )?;
        let limit = self.start.geometry.options.consistency_limit();
        // Written so that a NaN residual fails too.
        if !(solution.residual_rms <= limit) {
            return Err(Error::InconsistentLengths {
                residual_rms: solution.residual_rms,
                limit,
            });
        }
        Ok(solution)
    }
}

impl ForwardKinematics for Nonlinear {
    fn method(&self) -> Method {
        Method::Nonlinear
    }

    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        self.start.geometry.check(readings)?;
        let (p, iterations, converged) = self.descend(readings, self.cold_start(readings));
        self.finish(readings, p, iterations, converged)
    }

    /// Starts from `previous` (m) and falls back to a cold start when that does not converge
    /// to a consistent position that fits the readings within the length tolerance (RMS) or
    /// at least as well as where a cold start begins.
    fn solve_near(&self, readings: &[f64], previous: &Vector3<f64>) -> Result<FkSolution> {
        let geometry = &self.start.geometry;
        geometry.check(readings)?;
        let start = previous - geometry.origin;
        if start.iter().all(|c| c.is_finite()) {
            let (p, iterations, converged) = self.descend(readings, start);
            // From a poor start the iteration can stop in another local minimum, or in the
            // plane of coplanar anchors (a stationary set); either is worse than the cold
            // start's own starting point.
            // A fit within the length tolerance (RMS) is no such trap: it explains the readings,
            // and the check, which costs as much as the warm solve itself, is skipped.
            let n = geometry.cable_count();
            let warm = geometry.evaluate(&p, readings, n).cost;
            let fits = warm <= n as f64 * geometry.options.length_tolerance().powi(2);
            let round_off = n as f64 * self.step_tolerance.powi(2);
            if converged
                && (fits
                    || warm
                        <= geometry
                            .evaluate(&self.cold_start(readings), readings, n)
                            .cost
                            + round_off)
                && let Ok(solution) = self.finish(readings, p, iterations, converged)
            {
                return Ok(solution);
            }
        }
        self.solve(readings)
    }
}
