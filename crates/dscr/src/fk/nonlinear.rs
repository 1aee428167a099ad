//! `nonlinear`: Levenberg-Marquardt on the length residuals of all cables.

use nalgebra::{Matrix3, Vector3};

use crate::admissible::AnchorPlane;
use crate::error::{Error, Result};
use crate::fk::difference::{ClosedForm, Estimate};
use crate::fk::geometry::Evaluation;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::options::FkOptions;
use crate::fk::solution::{FkSolution, Warning, Warnings};
use crate::linalg::cholesky_solve;
use crate::robot::Robot;

/// Step size, relative to the robot's span, below which the iteration has converged.
const STEP_TOLERANCE: f64 = 1e-10;

/// RMS residual, relative to the robot's span plus its longest reading, at or below which
/// the iteration has converged: the round-off of the residuals themselves.
const RESIDUAL_TOLERANCE: f64 = 1e-14;

/// Step size, relative to the robot's span, below which a Newton step is taken without
/// evaluating the cables again: the position it reaches is then off by about the step's
/// square over the span, 1e-16 of the span.
const EXTRAPOLATION: f64 = 1e-8;

/// Damping below which a step is Newton's own.
const UNDAMPED: f64 = 1e-6;

/// Rounds of the closed form's iteration to the pulley model in a cold start.
const START_ROUNDS: usize = 1;

/// Distance between two minima, in step tolerances, within which they are the same.
const SAME_MINIMUM: f64 = 1e3;

/// Where an iteration ended.
#[derive(Debug, Clone, Copy)]
struct Descent {
    /// The final point (m, relative to the origin).
    p: Vector3<f64>,
    iterations: u32,
    converged: bool,
    warnings: Warnings,
    /// The residuals at `p`, which the solution's diagnostics reuse.
    evaluation: Evaluation,
}

/// Minimises `sum_i (|P - A_i| - l_i)^2` over all cables (with pulleys, each cable's model
/// length in place of `|P - A_i|`: [`crate::winch`]) by Levenberg-Marquardt with the
/// analytic Jacobian (rows `u_i^T = (P - A_i)^T / d_i`, `d_i = |P - A_i|`) and the exact
/// Hessian `J^T J + sum_i (r_i / d_i) (I - u_i u_i^T)`, which keeps the convergence quadratic
/// when the residuals `r_i` are large (noisy lengths near a singularity, where Gauss-Newton
/// crawls), started from `least-squares` (which is `conventional` for three cables) or, when
/// tracking, from the previous pose.
///
/// The residuals of (nearly) coplanar anchors have two minima, a pose and its mirror image
/// across the anchors' plane, and the admissible region
/// ([`AdmissibleRegion`](crate::AdmissibleRegion): below the anchors that hold the end
/// effector) decides between them. An iteration that ends outside the region, or whose mirror
/// image across the anchors' best-fit plane lies in it, is run again from that mirror image;
/// of two distinct minima the admissible one is kept, or when both are (a vertical plane of
/// anchors) the one with the smaller residuals (the one the first iteration reached on a
/// tie), flagged [`Warning::AmbiguousMirror`](crate::fk::Warning::AmbiguousMirror) when
/// the other fits the readings as well (every residual within
/// [`FkOptions::consistency_limit`]).
///
/// The iteration has converged when its step falls below 1e-10 of the robot's span, or when
/// the residuals themselves are at round-off (a pose in the plane of three anchors is exact
/// though the iteration crawls along the plane's normal there). An undamped Newton step below
/// 1e-8 of the span is the last: the point it reaches is within about its square over the
/// span (1e-16 of the span) of the minimum, and the residuals there come from the cost's
/// quadratic model (the RMS exact to that order, the largest residual at most the smaller of
/// its value before the step and the RMS bound), which saves evaluating every cable once more.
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
    /// [`EXTRAPOLATION`] times the span (m).
    extrapolation: f64,
    /// The anchors' best-fit plane, relative to the origin.
    plane: AnchorPlane,
    /// Distance from the anchors' plane (m) within which pulleys can put a second
    /// admissible minimum near a pose's mirror image: the anchors' deviation from their
    /// plane plus 8 times the largest pulley radius; `None` without pulleys.
    pulley_band: Option<f64>,
}

impl Nonlinear {
    /// The solver for `robot` with the robot's own options.
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options`.
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        let start = ClosedForm::new(robot, options, None, Method::Nonlinear)?;
        let plane = AnchorPlane::fit(&start.geometry.anchors);
        let largest_pulley = robot
            .cables()
            .iter()
            .filter_map(|c| c.pulley.map(|p| p.radius()))
            .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))));
        Ok(Self {
            step_tolerance: STEP_TOLERANCE * robot.span(),
            extrapolation: EXTRAPOLATION * robot.span(),
            pulley_band: largest_pulley.map(|r| plane.deviation + 8.0 * r),
            plane,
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
    ///
    /// With pulleys the closed form is first iterated a few rounds towards the pulley model
    /// ([`Warning::StraightCableModel`] explains how): it chooses its root among the
    /// model's, where the straight cables' mirror image across the anchors' plane may be no
    /// minimum of the pulley model at all.
    fn cold_start(&self, readings: &[f64]) -> Vector3<f64> {
        let geometry = &self.start.geometry;
        if geometry.has_pulleys()
            && let Ok((p, _)) = self.start.solve_model_rounds(readings, START_ROUNDS)
            && p.iter().all(|c| c.is_finite())
        {
            return p;
        }
        let mean = geometry.lengths(readings).sum::<f64>() / geometry.cable_count() as f64;
        let min_depth_sq = (0.05 * mean).powi(2);
        match self.start.system.estimate(geometry, readings) {
            Estimate::Full(p) => {
                let normal = self.plane.normal;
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
                    .choose_root(geometry, readings, in_plane, t)
                    .0
            }
        }
    }

    /// Levenberg-Marquardt from `p` (relative to the origin): where it ended.
    fn iterate(&self, readings: &[f64], p: Vector3<f64>) -> Descent {
        let (p, iterations, converged, evaluation) = self.iterate_from(readings, p);
        Descent {
            p,
            iterations,
            converged,
            warnings: Warnings::NONE,
            evaluation,
        }
    }

    /// [`Self::iterate`]: the final point, iterations, whether it converged, and the
    /// residuals there.
    fn iterate_from(
        &self,
        readings: &[f64],
        mut p: Vector3<f64>,
    ) -> (Vector3<f64>, u32, bool, Evaluation) {
        let geometry = &self.start.geometry;
        let n = geometry.cable_count();
        let mut e = geometry.evaluate_newton(&p, readings, n);
        let longest = geometry.lengths(readings).fold(0.0, f64::max);
        let floor = n as f64 * (RESIDUAL_TOLERANCE * (geometry.span() + longest)).powi(2);
        let mut lambda = 1e-9;
        let max_iterations = geometry.options.max_iterations();
        for iteration in 1..=max_iterations {
            if e.cost <= floor {
                return (p, iteration - 1, true, e);
            }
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
            // A Newton step this short ends within round-off of the minimum (the next one
            // would be about its square over the robot's size): taken without evaluating the
            // cables again, the residuals there from the quadratic model of the cost (exact to
            // the step's square), and the largest residual no larger than the RMS allows.
            if step.norm() <= self.extrapolation && lambda <= UNDAMPED {
                let cost = e.cost + 2.0 * step.dot(&e.gradient) + step.dot(&(e.hessian * step));
                let cost = cost.max(0.0);
                e.max_abs = e.max_abs.min(cost.sqrt());
                e.cost = cost;
                return (candidate, iteration, true, e);
            }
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
                return (p, iteration, true, e);
            }
        }
        (p, max_iterations, false, e)
    }

    /// [`Self::iterate`] from `start`, and again from the mirror image of its end across the
    /// anchors' best-fit plane when that end is not admissible or its mirror image is; the
    /// minimum kept and the warning it carries (see the type's docs).
    fn descend(&self, readings: &[f64], start: Vector3<f64>) -> Descent {
        let geometry = &self.start.geometry;
        let region = &geometry.region;
        let first = self.iterate(readings, start);
        let p = first.p;
        let mirror = self.plane.mirror(&p);
        let admissible = region.supports(&p);
        // Pulleys break the mirror symmetry by about their radii: near the anchors' plane the
        // other minimum may be admissible though the mirror image is not.
        let near_plane = self
            .pulley_band
            .is_some_and(|band| self.plane.height(&p).abs() <= band);
        if admissible && !region.supports(&mirror) && !near_plane {
            return first;
        }
        let mut second = self.iterate(readings, mirror);
        let mut iterations = first.iterations + second.iterations;
        let same = |q: &Vector3<f64>| (q - p).norm() <= SAME_MINIMUM * self.step_tolerance;
        // Near the plane with pulleys, the other minimum need not be near the mirror image:
        // a start a band's width below and above the pose looks for it too.
        if let Some(band) = self.pulley_band.filter(|_| near_plane) {
            for side in [-1.0, 1.0] {
                if !same(&second.p) {
                    break;
                }
                second = self.iterate(readings, p + self.plane.normal * (side * band));
                iterations += second.iterations;
            }
        }
        if same(&second.p) {
            return Descent {
                iterations,
                ..first
            };
        }
        let q = second.p;
        let second = Descent {
            iterations,
            ..second
        };
        let first = Descent {
            iterations,
            ..first
        };
        match (admissible, region.supports(&q)) {
            (true, false) => first,
            (false, true) => second,
            _ => {
                let n = geometry.cable_count();
                let (e_first, e_second) = (first.evaluation, second.evaluation);
                let round_off = n as f64 * self.step_tolerance.powi(2);
                let (chosen, other) = if e_second.cost + round_off < e_first.cost {
                    (second, e_first)
                } else {
                    (first, e_second)
                };
                let fits = other.max_abs <= geometry.options.consistency_limit();
                Descent {
                    warnings: Warnings::NONE.with_if(Warning::AmbiguousMirror, fits),
                    ..chosen
                }
            }
        }
    }

    /// The best least-squares fit of checked `readings` anywhere, admissible or not: the
    /// position (m), and the cable (from 1) with the largest absolute residual there and that
    /// residual (m); `None` when the fit is not finite.
    pub(crate) fn best_fit(&self, readings: &[f64]) -> Option<(Vector3<f64>, usize, f64)> {
        let geometry = &self.start.geometry;
        let first = self.iterate(readings, self.cold_start(readings));
        let second = self.iterate(readings, self.plane.mirror(&first.p));
        let best = if second.evaluation.cost < first.evaluation.cost {
            second.p
        } else {
            first.p
        };
        let (cable, residual) = geometry
            .lengths(readings)
            .enumerate()
            .map(|(i, l)| (geometry.model_length(i, &best) - l).abs())
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |worst, (i, r)| {
                if r > worst.1 { (i + 1, r) } else { worst }
            });
        let position = best + geometry.origin;
        (position.iter().all(|c| c.is_finite()) && residual.is_finite())
            .then_some((position, cable, residual))
    }

    fn finish(&self, descent: Descent) -> Result<FkSolution> {
        let solution = self.start.geometry.finish_evaluated(
            Method::Nonlinear,
            &descent.p,
            &descent.evaluation,
            descent.iterations,
            descent.converged,
            descent.warnings,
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
        let descent = self.descend(readings, self.cold_start(readings));
        self.finish(descent)
    }

    /// Starts from `previous` (m) and falls back to a cold start when that does not converge
    /// to a consistent position that fits the readings within the length tolerance (RMS) or
    /// at least as well as where a cold start begins.
    fn solve_near(&self, readings: &[f64], previous: &Vector3<f64>) -> Result<FkSolution> {
        let geometry = &self.start.geometry;
        geometry.check(readings)?;
        let start = previous - geometry.origin;
        if start.iter().all(|c| c.is_finite()) {
            let descent = self.descend(readings, start);
            // From a poor start the iteration can stop in another local minimum, or in the
            // plane of coplanar anchors (a stationary set); either is worse than the cold
            // start's own starting point.
            // A fit within the length tolerance (RMS) is no such trap: it explains the readings,
            // and the check, which costs as much as the warm solve itself, is skipped.
            let n = geometry.cable_count();
            let warm = descent.evaluation.cost;
            let fits = warm <= n as f64 * geometry.options.length_tolerance().powi(2);
            let round_off = n as f64 * self.step_tolerance.powi(2);
            if descent.converged
                && (fits
                    || warm
                        <= geometry
                            .evaluate(&self.cold_start(readings), readings, n)
                            .cost
                            + round_off)
                && let Ok(solution) = self.finish(descent)
            {
                return Ok(solution);
            }
        }
        self.solve(readings)
    }
}
