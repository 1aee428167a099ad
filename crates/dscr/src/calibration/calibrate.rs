//! The calibration driver: checks, starts, restarts, and the report.

use nalgebra::{DMatrix, Vector3};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::calibration::alternation::{
    alternate, anchors_from_marks, initial_state, poses_from_anchors, refine_poses, rescue_poses,
};
use crate::calibration::frame::shape_then_frame;
use crate::calibration::options::{CalibrationOptions, Loss, Measurement};
use crate::calibration::problem::{Problem, State};
use crate::calibration::report::Calibration;
use crate::calibration::schur::{Normal, Solved, levenberg_marquardt};
use crate::error::{Error, Result};
use crate::linalg::symmetric_eigenvalues;
use crate::robot::{Cable, MAX_MAGNITUDE, Robot, check_position, length_setting};

/// Prior radius of the anchors (m) when the nominal robot has none.
const DEFAULT_PRIOR_RADIUS: f64 = 0.25;

/// Smallest length noise (m) a calibration accepts: the residuals are divided by it.
const MIN_LENGTH_NOISE: f64 = 1e-12;

/// Rounds of alternation before the joint solve.
const ALTERNATION_ROUNDS: u32 = 8;

/// Chi-square per degree of freedom above which the fit is reported as failed.
const CHI_SQUARE_LIMIT: f64 = 3.0;

/// Smallest scaled singular value (no unit) below which the poses do not fix the anchors.
const DEGENERACY_LIMIT: f64 = 1e-3;

/// Smallest anchor radius given to the calibrated robot (m).
const ANCHOR_RADIUS_FLOOR: f64 = 1e-6;

/// Residual RMS of a pose, in standard deviations, above which it is an outlier.
const OUTLIER_LIMIT: f64 = 3.0;

/// Seeded restarts from anchors moved at random within the prior radius, tried only when every
/// start above leaves a fit the noise model cannot explain (a wrong local minimum).
const RANDOM_RESTARTS: u32 = 16;

/// Seed of those restarts: the same data always gives the same calibration.
const RESTART_SEED: u64 = 0x5eed;

/// Finds the anchors (and, with [`CalibrationOptions::estimate_offsets`], the length offsets)
/// of `nominal` that best explain `measurements`, with the pose of every measurement.
///
/// The unknowns are the 3n anchor coordinates (plus n offsets) and 3 coordinates per pose of
/// unknown position. The residuals are `(|P_k - A_i| + o_i - reading_ki) / sigma` for every
/// pose k and cable i, plus a prior `(A_i - A_i,nominal) / R` per coordinate, with `R` the
/// nominal robot's anchor radius (0.25 m without one), and `(o_i - o_i,nominal) / 1 m` per
/// estimated offset. The poses start from `nonlinear` forward kinematics with the nominal
/// robot; a few rounds of alternation (poses with the anchors fixed, then anchors with the
/// poses fixed) precede a joint Levenberg-Marquardt solve that eliminates the poses by the
/// Schur complement. When that fit leaves a chi-square per degree of freedom above 3,
/// restarts follow (a joint solve straight from the nominal robot; the shape solved with
/// every position unknown then moved rigidly onto the known positions; and, with three or
/// more known positions, every anchor multilaterated from the known poses alone, the other
/// poses solved afresh with those anchors) and the lowest end is kept; then seeded random
/// restarts while the check still fails.
///
/// Without any known position the readings fix the anchors only up to a rigid motion, which
/// the prior then fixes ([`Calibration::frame_from_prior`]).
///
/// Fails on a reading count other than n, a non-finite reading or known position, an invalid
/// option, too few poses ([`Error::TooFewPoses`] says how many more), poses that do not fix
/// the anchors ([`Error::DegeneratePoses`]), a diverged solve, and a best fit whose
/// chi-square per degree of freedom exceeds 3 ([`Error::CalibrationFailed`]): it never
/// returns a confident wrong answer for readings its noise model cannot explain.
///
/// # Example
///
/// ```
/// use dscr::calibration::{CalibrationOptions, Measurement, calibrate};
/// use nalgebra::Vector3;
///
/// let nominal = dscr::robots::aras_cam();
/// let anchors: Vec<Vector3<f64>> = nominal
///     .anchors()
///     .enumerate()
///     .map(|(i, a)| a + Vector3::new(0.05, -0.03, 0.02 * i as f64))
///     .collect();
/// let truth = dscr::Robot::from_anchors("true", &anchors.iter().map(|a| [a.x, a.y, a.z]).collect::<Vec<_>>())?;
/// let mut measurements = Vec::new();
/// for k in 0..30 {
///     let t = k as f64;
///     let p = Vector3::new(3.0 * (0.7 * t).sin(), 2.0 * (1.3 * t).cos(), -0.5 - 2.5 * (0.37 * t).sin().abs());
///     let readings = truth.inverse_kinematics(&p)?;
///     measurements.push(if k < 3 { Measurement::at(p, readings) } else { Measurement::new(readings) });
/// }
/// let calibration = calibrate(&nominal, &measurements, &CalibrationOptions::default())?;
/// for (a, t) in calibration.anchors.iter().zip(&anchors) {
///     assert!((a - t).norm() < 1e-3);
/// }
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn calibrate(
    nominal: &Robot,
    measurements: &[Measurement],
    options: &CalibrationOptions,
) -> Result<Calibration> {
    let problem = problem(nominal, measurements, options)?;
    check_count(&problem)?;
    let start = initial_state(&problem, nominal);
    let mut alternated = start.clone();
    alternate(&problem, &mut alternated, ALTERNATION_ROUNDS);
    let mut best = levenberg_marquardt(&problem, alternated, options.max_iterations)?;
    // A fit the noise model explains needs no restart; otherwise try the nominal start and
    // the shape-then-frame start, and keep the lowest.
    if best.cost > CHI_SQUARE_LIMIT * problem.degrees_of_freedom().max(1) as f64 {
        let mut restarts = vec![start.clone()];
        if problem.known.iter().any(Option::is_some) {
            restarts.push(shape_then_frame(
                &problem,
                &start,
                ALTERNATION_ROUNDS,
                options.max_iterations,
            )?);
        }
        let mut marks = start.clone();
        if anchors_from_marks(&problem, &mut marks) {
            poses_from_anchors(&problem, nominal, &mut marks);
            alternate(&problem, &mut marks, ALTERNATION_ROUNDS);
            restarts.push(marks);
        }
        for restart in restarts {
            let solved = levenberg_marquardt(&problem, restart, options.max_iterations)?;
            if solved.cost < best.cost {
                best = solved;
            }
        }
    }
    // Poses stuck in a wrong minimum of their own readings show as outliers: free them and
    // solve again.
    let mut rescued = best.state.clone();
    if rescue_poses(
        &problem,
        &mut rescued,
        &nominal.workspace_or_default(),
        OUTLIER_LIMIT,
    ) {
        let solved = levenberg_marquardt(&problem, rescued, options.max_iterations)?;
        if solved.cost < best.cost {
            best = solved;
        }
    }
    let limit = CHI_SQUARE_LIMIT * problem.degrees_of_freedom().max(1) as f64;
    if best.cost > limit {
        let mut rng = ChaCha8Rng::seed_from_u64(RESTART_SEED);
        for _ in 0..RANDOM_RESTARTS {
            let mut state = start.clone();
            for coordinate in state.anchors.iter_mut().flat_map(|a| a.iter_mut()) {
                *coordinate += rng.random_range(-1.0..=1.0) * problem.prior_radius;
            }
            refine_poses(&problem, &mut state);
            alternate(&problem, &mut state, ALTERNATION_ROUNDS);
            if let Ok(solved) = levenberg_marquardt(&problem, state, options.max_iterations)
                && solved.cost < best.cost
            {
                best = solved;
            }
            if best.cost <= limit {
                break;
            }
        }
    }
    report(nominal, &problem, best)
}

/// The validated problem.
pub(super) fn problem(
    nominal: &Robot,
    measurements: &[Measurement],
    options: &CalibrationOptions,
) -> Result<Problem> {
    if !(options.length_noise > 0.0) || !options.length_noise.is_finite() {
        return Err(Error::NonPositiveSetting {
            key: "length_noise",
            value: options.length_noise,
        });
    }
    // Residuals are divided by the noise: below a picometre they overflow.
    if options.length_noise < MIN_LENGTH_NOISE {
        return Err(Error::InvalidSetting {
            key: "length_noise (at least 1e-12 m)",
            value: options.length_noise,
        });
    }
    length_setting("length_noise", options.length_noise)?;
    let huber = match options.loss {
        Loss::Squared => f64::INFINITY,
        Loss::Huber(c) if c > 0.0 && c.is_finite() => c,
        Loss::Huber(c) => {
            return Err(Error::NonPositiveSetting {
                key: "huber threshold",
                value: c,
            });
        }
    };
    if options.max_iterations == 0 {
        return Err(Error::NonPositiveSetting {
            key: "max_iterations",
            value: 0.0,
        });
    }
    let n = nominal.cable_count();
    let mut readings = Vec::with_capacity(n * measurements.len());
    for (pose, m) in measurements.iter().enumerate() {
        if m.readings.len() != n {
            return Err(Error::ReadingCount {
                pose,
                expected: n,
                found: m.readings.len(),
            });
        }
        if let Some((i, &value)) = m.readings.iter().enumerate().find(|(_, r)| !r.is_finite()) {
            return Err(Error::NonFiniteReading {
                pose,
                cable: i + 1,
                value,
            });
        }
        if let Some((i, &value)) = m
            .readings
            .iter()
            .enumerate()
            .find(|(_, r)| r.abs() > MAX_MAGNITUDE)
        {
            return Err(Error::OutOfRange {
                what: format!("measurement {pose}, cable {} reading", i + 1),
                value,
            });
        }
        if let Some(p) = m.known_position {
            if p.iter().any(|c| !c.is_finite()) {
                return Err(Error::NonFiniteKnownPosition {
                    pose,
                    position: p.into(),
                });
            }
            check_position("known position", &p)?;
        }
        readings.extend_from_slice(&m.readings);
    }
    Ok(Problem {
        n,
        sigma: options.length_noise,
        huber,
        estimate_offsets: options.estimate_offsets,
        readings,
        known: measurements.iter().map(|m| m.known_position).collect(),
        nominal_anchors: nominal.anchors().collect(),
        nominal_offsets: nominal.cables().iter().map(|c| c.length_offset).collect(),
        prior_radius: nominal
            .anchor_radius()
            .filter(|r| *r > 0.0)
            .unwrap_or(DEFAULT_PRIOR_RADIUS),
        span: nominal.span(),
    })
}

/// Fails unless the readings carry at least as many equations as there are parameters: each
/// pose of unknown position gives n - 3 (three fix the pose), each known pose n; the
/// parameters are 3n (4n with offsets) less the rigid motions no reading sees.
fn check_count(problem: &Problem) -> Result<()> {
    let n = problem.n;
    let known = problem.known.iter().filter(|k| k.is_some()).count();
    let unknown = problem.pose_count() - known;
    let equations = unknown * (n - 3) + known * n;
    let parameters = problem
        .parameter_count()
        .saturating_sub(problem.gauge_dimension());
    if equations >= parameters {
        return Ok(());
    }
    let deficit = parameters - equations;
    let need_known = n == 3;
    let per_pose = if need_known { n } else { n - 3 };
    Err(Error::TooFewPoses {
        poses: problem.pose_count(),
        equations,
        parameters,
        more_poses: deficit.div_ceil(per_pose),
        need_known,
    })
}

/// Observability of the parameters: the smallest and largest singular values of the
/// Jacobi-scaled Jacobian of the readings after the poses are eliminated, ignoring the
/// smallest `gauge` (the free rigid motions). `prior_diagonal` scales the columns.
fn observability(
    problem: &Problem,
    state: &State,
    prior_schur: &DMatrix<f64>,
) -> Result<(f64, f64)> {
    let mut normal = Normal::new(problem);
    normal.linearise(problem, state, false);
    let degenerate = Error::DegeneratePoses {
        smallest_singular_value: 0.0,
    };
    let (data, _) = normal.schur_complement(0.0).ok_or(degenerate.clone())?;
    let scale: Vec<f64> = prior_schur
        .diagonal()
        .iter()
        .map(|d| 1.0 / d.max(f64::MIN_POSITIVE).sqrt())
        .collect();
    let mut scaled = data;
    for (mut column, scale_c) in scaled.column_iter_mut().zip(&scale) {
        for (value, scale_r) in column.iter_mut().zip(&scale) {
            *value = *value * scale_r * scale_c;
        }
    }
    // A decomposition that does not converge (non-finite data) counts as no information.
    let mut eigenvalues: Vec<f64> = symmetric_eigenvalues(scaled)
        .map(|e| e.iter().copied().collect())
        .unwrap_or_default();
    eigenvalues.sort_by(f64::total_cmp);
    let smallest = eigenvalues
        .get(problem.gauge_dimension())
        .copied()
        .unwrap_or(0.0)
        .max(0.0)
        .sqrt();
    let largest = eigenvalues.last().copied().unwrap_or(0.0).max(0.0).sqrt();
    Ok((smallest, largest / smallest))
}

/// Chi-square per degree of freedom of the fit. A robust loss has already bounded the pull of
/// the outlier poses, which are reported, so their readings are left out of this test of the
/// noise model; least squares has not, so with it they count. A robust fit that calls half
/// the poses or more outliers, or leaves no degree of freedom among the rest, explains
/// nothing: infinite.
fn inlier_chi_square_per_dof(
    problem: &Problem,
    state: &State,
    cost: f64,
    outliers: &[usize],
) -> f64 {
    let dof = problem.degrees_of_freedom();
    if problem.huber.is_infinite() {
        return cost / dof.max(1) as f64;
    }
    let mut removed_cost = 0.0;
    let mut removed_dof = 0;
    for &k in outliers {
        if let Some(pose) = state.poses.get(k) {
            removed_cost += problem.pose_cost(state, k, pose);
            let known = problem.known.get(k).is_some_and(Option::is_some);
            removed_dof += if known { problem.n } else { problem.n - 3 };
        }
    }
    if removed_dof >= dof || 2 * outliers.len() >= problem.pose_count() {
        return f64::INFINITY;
    }
    (cost - removed_cost) / (dof - removed_dof) as f64
}

/// The report of the best solve, or the error that it is not good enough.
fn report(nominal: &Robot, problem: &Problem, best: Solved) -> Result<Calibration> {
    let n = problem.n;
    let state = best.state;
    let mut normal = Normal::new(problem);
    normal.linearise(problem, &state, true);
    let singular = Error::DegeneratePoses {
        smallest_singular_value: 0.0,
    };
    let (schur, _) = normal.schur_complement(0.0).ok_or(singular.clone())?;
    let (smallest_singular_value, condition_number) = observability(problem, &state, &schur)?;
    if !(smallest_singular_value > DEGENERACY_LIMIT) {
        return Err(Error::DegeneratePoses {
            smallest_singular_value,
        });
    }
    let covariance = schur.cholesky().ok_or(singular)?.inverse();
    let std = |d: usize| {
        covariance
            .get((d, d))
            .copied()
            .unwrap_or(0.0)
            .max(0.0)
            .sqrt()
    };
    let anchor_std: Vec<Vector3<f64>> = (0..n)
        .map(|i| Vector3::from_fn(|c, _| std(3 * i + c)))
        .collect();
    let offset_std: Vec<f64> = (0..n)
        .map(|i| {
            if problem.estimate_offsets {
                std(3 * n + i)
            } else {
                0.0
            }
        })
        .collect();

    let sigma = problem.sigma;
    let pose_residuals: Vec<f64> = state
        .poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let sum: f64 = (0..n)
                .map(|i| problem.residual(&state, k, i, p).value.powi(2))
                .sum();
            sigma * (sum / n as f64).sqrt()
        })
        .collect();
    let residual_rms = (pose_residuals.iter().map(|r| r * r).sum::<f64>()
        / pose_residuals.len().max(1) as f64)
        .sqrt();
    let outliers: Vec<usize> = pose_residuals
        .iter()
        .enumerate()
        .filter(|(_, r)| **r > OUTLIER_LIMIT * sigma)
        .map(|(k, _)| k)
        .collect();
    let dof = problem.degrees_of_freedom();
    let chi_square_per_dof = inlier_chi_square_per_dof(problem, &state, best.cost, &outliers);
    if !(chi_square_per_dof <= CHI_SQUARE_LIMIT) {
        return Err(Error::CalibrationFailed {
            chi_square_per_dof,
            outliers: outliers.len(),
        });
    }

    let largest_std = anchor_std.iter().map(|s| s.amax()).fold(0.0, f64::max);
    let cables: Vec<Cable> = nominal
        .cables()
        .iter()
        .zip(state.anchors.iter().zip(&state.offsets))
        .map(|(c, (a, o))| Cable {
            anchor: *a,
            length_offset: *o,
            name: c.name.clone(),
        })
        .collect();
    let mut robot = Robot::new(nominal.name(), cables)?
        .with_anchor_radius((3.0 * largest_std).max(ANCHOR_RADIUS_FLOOR))?;
    if let Some(tolerance) = nominal.length_tolerance() {
        robot = robot.with_length_tolerance(tolerance)?;
    }
    if let Some(workspace) = nominal.workspace() {
        robot = robot.with_workspace_unchecked(*workspace);
    }
    Ok(Calibration {
        robot,
        anchors: state.anchors.clone(),
        length_offsets: state.offsets.clone(),
        anchor_std,
        offset_std,
        poses: state.poses.clone(),
        residual_rms,
        pose_residuals,
        outliers,
        chi_square: best.cost,
        degrees_of_freedom: dof,
        smallest_singular_value,
        condition_number,
        iterations: best.iterations,
        converged: best.converged,
        frame_from_prior: problem.known.iter().all(|k| k.is_none()),
    })
}
