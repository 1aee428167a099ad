//! The calibration driver: checks, starts, restarts, and the report.

use nalgebra::Vector3;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::calibration::alternation::{
    alternate, anchors_from_marks, initial_state, poses_from_anchors, refine_poses, rescue_poses,
};
use crate::calibration::frame::shape_then_frame;
use crate::calibration::model_fit::{explained, model_fit};
use crate::calibration::observability::{
    Spectrum, angle_span, spectrum, weak_direction, weak_directions,
};
use crate::calibration::options::{CalibrationOptions, Loss, Measurement};
use crate::calibration::parameters::{Layout, Parameter, describe};
use crate::calibration::problem::{Problem, State};
use crate::calibration::report::Calibration;
use crate::calibration::schur::{Normal, Solved, levenberg_marquardt};
use crate::error::{Error, Result};
use crate::linalg::symmetric_eigen;
use crate::robot::{Cable, MAX_MAGNITUDE, Robot};

/// Prior radius of the anchors (m) when the nominal robot has none.
const DEFAULT_PRIOR_RADIUS: f64 = 0.25;

/// Rounds of alternation before the joint solve.
const ALTERNATION_ROUNDS: u32 = 8;

/// Smallest scaled singular value (no unit) below which the poses do not fix the anchors.
const DEGENERACY_LIMIT: f64 = 1e-3;

/// Distance (as a share of the workspace's diagonal) within which known positions count as at
/// one point or on one line for the frame's degrees of freedom: closer than that, the
/// readings fix the rotation about them too weakly to matter.
const FRAME_TOLERANCE: f64 = 1e-3;

/// Spread of the poses (as a share of their largest spread) below which they count as on a
/// line or in a plane, in the advice of a degenerate calibration.
const LAYOUT_SHARE: f64 = 1e-2;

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
/// The unknowns are the 3n anchor coordinates (plus n offsets, the pulley radii and the spool
/// radii as [`CalibrationOptions`] asks) and 3 coordinates per pose of unknown position. The
/// residuals are `(l_i(P_k; A_i, r_i) + o_i - reading_ki) / sigma` for every pose k and cable
/// i, with `l_i` the cable's model length (m): `|P_k - A_i|` for a straight cable, over the
/// pulley of radius `r_i` swivelling about its fixed axis through `A_i` for a cable with one
/// ([`crate::winch`]); with motor angles (degrees) the reading is the spool's length
/// `reference_length + (r0 phi + k phi^2 / 4) / M` plus the nominal length offset. Their
/// derivatives are the unit vector from the exit point to the pose (with respect to the pose;
/// its negative with respect to the anchor), 1 (offset), the pulley path's derivative in the
/// radius, and `-phi / M` (spool radius). A prior adds `(A_i - A_i,nominal) / R` per
/// coordinate, with `R` the nominal robot's anchor radius (0.25 m without one),
/// `(o_i - o_i,nominal) / 1 m` per estimated offset and `(r_i - r_i,nominal) / 0.1 m` per
/// estimated pulley or spool radius. Estimating a pulley radius on a robot without pulleys, or
/// a spool radius without spools or from lengths, fails with [`Error::NotEstimable`]; motor
/// angles on a cable without a spool with [`Error::NoSpool`], an angle the spool cannot turn
/// into a length with [`Error::MotorAngleReading`]. The poses start from `nonlinear` forward kinematics with the nominal
/// robot; a few rounds of alternation (poses with the anchors fixed, then anchors with the
/// poses fixed) precede a joint Levenberg-Marquardt solve that eliminates the poses by the
/// Schur complement. When that fit leaves a chi-square per degree of freedom above 3,
/// restarts follow (a joint solve straight from the nominal robot; the shape solved with
/// every position unknown then moved rigidly onto the known positions; and, with three or
/// more known positions, every anchor multilaterated from the known poses alone, the other
/// poses solved afresh with those anchors) and the lowest end is kept; then seeded random
/// restarts while the check still fails.
///
/// Without three known positions off one line the readings fix the anchors only up to a
/// rigid motion (all six degrees of freedom without known positions, the three rotations
/// about one, the rotation about the line through two), which the prior then fixes
/// ([`Calibration::frame_prior`]).
///
/// The report tests the fit against the noise model ([`Calibration::model_fit`]): a fit that
/// the stated noise explains with a p-value below 0.001 is poor, and its standard deviations
/// are widened by `sqrt(chi2 / dof)`. It names the directions in the parameters that the
/// readings determine poorly ([`Calibration::weak_directions`]).
///
/// Fails on a reading count other than n, a non-finite or too large reading or known
/// position, an invalid option, too few poses ([`Error::TooFewPoses`] says how many more),
/// poses that do not fix some parameters ([`Error::DegeneratePoses`] names them), a diverged
/// solve, and a best fit whose chi-square per degree of freedom exceeds 3
/// ([`Error::CalibrationFailed`]): it never returns a confident wrong answer for readings its
/// noise model cannot explain.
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
    if !explained(&problem, &best.state, best.cost) {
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
    if !explained(&problem, &best.state, best.cost) {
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
            if explained(&problem, &best.state, best.cost) {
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
    options.check()?;
    let layout = layout(nominal, options)?;
    let huber = match options.loss {
        Loss::Squared => f64::INFINITY,
        Loss::Huber(c) => c,
    };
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
            return Err(Error::MeasurementOutOfRange {
                pose,
                what: format!("cable {} reading", i + 1),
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
            if let Some(&value) = p.iter().find(|c| c.abs() > MAX_MAGNITUDE) {
                return Err(Error::MeasurementOutOfRange {
                    pose,
                    what: "known position".to_owned(),
                    value,
                });
            }
        }
        readings.extend_from_slice(&m.readings);
    }
    let spool_slopes = if options.motor_angles {
        lengths_from_motor_angles(nominal, &mut readings)?
    } else {
        Vec::new()
    };
    let cables = nominal.cables();
    Ok(Problem {
        n,
        sigma: options.length_noise,
        huber,
        layout,
        readings,
        spool_slopes,
        pulleys: cables.iter().map(|c| c.pulley).collect(),
        spools: cables.iter().map(|c| c.spool).collect(),
        known: measurements.iter().map(|m| m.known_position).collect(),
        nominal_anchors: nominal.anchors().collect(),
        nominal_offsets: cables.iter().map(|c| c.length_offset).collect(),
        nominal_pulley_radii: cables
            .iter()
            .map(|c| c.pulley.map_or(0.0, |p| p.radius()))
            .collect(),
        nominal_spool_radii: cables
            .iter()
            .map(|c| c.spool.map_or(0.0, |s| s.radius()))
            .collect(),
        prior_radius: nominal
            .anchor_radius()
            .filter(|r| *r > 0.0)
            .unwrap_or(DEFAULT_PRIOR_RADIUS),
        span: nominal.span(),
        workspace_size: {
            let w = nominal.workspace_or_default();
            (w.max - w.min).norm()
        },
    })
}

/// The parameters `options` estimates on `nominal`; [`Error::NotEstimable`] for a pulley
/// radius without a pulley, a spool radius without spools or from lengths, and
/// [`Error::NoSpool`] for motor angles on a cable without a spool.
pub(super) fn layout(nominal: &Robot, options: &CalibrationOptions) -> Result<Layout> {
    let cables = nominal.cables();
    if options.estimate_pulley_radius && !nominal.has_pulleys() {
        return Err(Error::NotEstimable {
            parameter: "pulley radii",
            missing: "no cable has a pulley ([cables.pulley])",
        });
    }
    if options.motor_angles
        && let Some(i) = cables.iter().position(|c| c.spool.is_none())
    {
        return Err(Error::NoSpool { cable: i + 1 });
    }
    if options.estimate_spool_radius && !nominal.has_spools() {
        return Err(Error::NotEstimable {
            parameter: "spool radii",
            missing: "not every cable has a spool ([cables.spool])",
        });
    }
    if options.estimate_spool_radius && !options.motor_angles {
        return Err(Error::NotEstimable {
            parameter: "spool radii",
            missing: "the readings are lengths; only motor angles show the spool radius",
        });
    }
    let pulleys: Vec<bool> = cables
        .iter()
        .map(|c| options.estimate_pulley_radius && c.pulley.is_some())
        .collect();
    let spools = vec![options.estimate_spool_radius; cables.len()];
    Ok(Layout::new(
        cables.len(),
        options.estimate_offsets,
        &pulleys,
        &spools,
    ))
}

/// Turns the motor angles `readings` (degrees, n per pose) into the readings the nominal
/// robot gives for them (m: each spool's length plus the cable's length offset), and returns
/// each reading's derivative with respect to its spool's radius (m/m). Fails naming the
/// measurement and cable of an angle the spool cannot turn into a length.
fn lengths_from_motor_angles(nominal: &Robot, readings: &mut [f64]) -> Result<Vec<f64>> {
    let n = nominal.cable_count();
    let mut slopes = Vec::with_capacity(readings.len());
    for (index, reading) in readings.iter_mut().enumerate() {
        let (pose, i) = (index / n.max(1), index % n.max(1));
        let cable = nominal
            .cables()
            .get(i)
            .ok_or(Error::NoSpool { cable: i + 1 })?;
        let spool = cable.spool.ok_or(Error::NoSpool { cable: i + 1 })?;
        let angle = *reading;
        let length = spool
            .length(angle)
            .map_err(|source| Error::MotorAngleReading {
                pose,
                cable: i + 1,
                source: Box::new(source),
            })?;
        *reading = length + cable.length_offset;
        slopes.push(spool.d_length_d_radius(angle));
    }
    Ok(slopes)
}

/// Fails unless the readings carry at least as many equations as there are parameters: each
/// pose of unknown position gives n - 3 (three fix the pose), each known pose n; the
/// parameters are 3n (plus the offsets and radii estimated) less the rigid motions no reading
/// sees.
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

/// The error of a calibration whose readings leave some directions undetermined: the
/// parameters those directions move, and advice from the layout of the poses.
fn degenerate(problem: &Problem, state: &State, spectrum: &Spectrum) -> Error {
    let undetermined: Vec<&nalgebra::DVector<f64>> = spectrum
        .scaled
        .iter()
        .take_while(|(s, _)| !(*s > DEGENERACY_LIMIT))
        .map(|(_, d)| d)
        .collect();
    let parameters = match undetermined.as_slice() {
        [] => "the anchors".to_owned(),
        // One direction: its parameters, and the frame motion it is.
        [one] => weak_direction(problem, one, 0.0, &state.anchors).to_string(),
        // Several: any basis of their span is as good as another, so the union is named.
        several => {
            let mut named: Vec<Parameter> = several
                .iter()
                .flat_map(|d| {
                    crate::calibration::parameters::named_parameters(d.as_slice(), &problem.layout)
                })
                .collect();
            named.sort();
            named.dedup();
            describe(&named)
        }
    };
    let offsets_named = parameters.contains("offset");
    Error::DegeneratePoses {
        smallest_singular_value: spectrum.smallest,
        parameters,
        advice: advice(problem, &state.poses, &state.anchors, offsets_named),
    }
}

/// RMS spreads (m) of `points` along their principal axes, widest first.
fn spreads(points: &[Vector3<f64>]) -> [f64; 3] {
    let count = points.len().max(1) as f64;
    let centre = points.iter().sum::<Vector3<f64>>() / count;
    let scatter: nalgebra::Matrix3<f64> = points
        .iter()
        .map(|p| (p - centre) * (p - centre).transpose())
        .sum::<nalgebra::Matrix3<f64>>()
        / count;
    let mut spread = [0.0; 3];
    if let Some(eigen) = symmetric_eigen(scatter) {
        for (s, value) in spread.iter_mut().zip(eigen.eigenvalues.iter()) {
            *s = value.max(0.0).sqrt();
        }
    }
    spread.sort_by(|a, b| b.total_cmp(a));
    spread
}

/// What would fix a degenerate calibration, from the layout of `poses` and `anchors` (m):
/// spread poses that lie at one point, on one line or in one plane; known positions for
/// anchors in one plane (whose layout in it the readings of poses of unknown position leave
/// free: the squared lengths are bilinear in the poses' and anchors' in-plane coordinates);
/// otherwise poses where the parameters act differently, or known offsets when the offsets
/// are among them.
fn advice(
    problem: &Problem,
    poses: &[Vector3<f64>],
    anchors: &[Vector3<f64>],
    offsets_named: bool,
) -> String {
    let [widest, middle, thinnest] = spreads(poses);
    let [anchors_widest, _, anchors_thinnest] = spreads(anchors);
    let known = problem.known.iter().flatten().count();
    if !(widest > FRAME_TOLERANCE * problem.workspace_size) {
        "the poses are (nearly) all at one point: spread them through the workspace".to_owned()
    } else if !(middle > LAYOUT_SHARE * widest) {
        "the poses lie (nearly) on one line: spread them through the workspace".to_owned()
    } else if !(thinnest > LAYOUT_SHARE * widest) {
        "the poses lie (nearly) in one plane: add poses off it".to_owned()
    } else if known < 3 && !(anchors_thinnest > LAYOUT_SHARE * anchors_widest) {
        let known = match known {
            0 => "no known position".to_owned(),
            1 => "1 known position".to_owned(),
            k => format!("{k} known positions"),
        };
        format!(
            "the anchors lie (nearly) in one plane, and with {known} the readings leave their layout in it free: give at least 3 poses of known position, spread through the workspace"
        )
    } else if offsets_named && problem.layout.spool_radii.iter().any(Option::is_some) {
        let spans: Vec<String> = (0..problem.n)
            .map(|i| format!("{:.0}", angle_span(problem, i)))
            .collect();
        format!(
            "a spool radius, its cable's offset and its anchor act on the readings almost alike unless the motor angles span a wide range (here {} degrees for cables 1..{}): add reference marks (10 of 40 poses serve on the built-in robot), spread the poses over a wider range of cable lengths, or home the encoders and give the reference lengths rather than estimate the offsets",
            spans.join(", "),
            problem.n
        )
    } else if offsets_named && problem.layout.estimates_offsets() {
        "at these poses they trade against each other: add poses where they change the readings differently, or give the length offsets rather than estimate them".to_owned()
    } else {
        "at these poses they trade against each other: add poses where they change the readings differently, or poses of known position".to_owned()
    }
}

/// Cable `i` of the calibrated robot: `nominal` with the anchor, offset, pulley radius and
/// spool radius of `state`. With motor angles the offset's change moves the spool's
/// reference length instead (a reading from an angle does not depend on the offset).
fn calibrated_cable(problem: &Problem, state: &State, i: usize, nominal: &Cable) -> Result<Cable> {
    let at = |v: &[f64]| v.get(i).copied().unwrap_or(0.0);
    let mut cable = Cable {
        anchor: state.anchors.get(i).copied().unwrap_or_default(),
        length_offset: at(&state.offsets),
        ..nominal.clone()
    };
    if let Some(pulley) = nominal.pulley
        && at(&state.pulley_radii) != pulley.radius()
    {
        cable.pulley = Some(pulley.with_radius(at(&state.pulley_radii))?);
    }
    if let Some(spool) = nominal.spool {
        let mut spool = spool.with_radius(at(&state.spool_radii))?;
        if !problem.spool_slopes.is_empty() {
            cable.length_offset = nominal.length_offset;
            spool = spool.with_reference_length(
                spool.reference_length() + nominal.length_offset - at(&state.offsets),
            )?;
        }
        cable.spool = Some(spool);
    }
    Ok(cable)
}

/// The report of the best solve, or the error that it is not good enough.
fn report(nominal: &Robot, problem: &Problem, best: Solved) -> Result<Calibration> {
    let n = problem.n;
    let state = best.state;
    let mut normal = Normal::new(problem);
    normal.linearise(problem, &state, true);
    let singular = Error::DegeneratePoses {
        smallest_singular_value: 0.0,
        parameters: "the anchors".to_owned(),
        advice: "a pose's readings do not fix its position: spread the poses through the workspace"
            .to_owned(),
    };
    let (information, _) = normal.schur_complement(0.0).ok_or(singular.clone())?;
    let frame_prior = problem.frame_prior(FRAME_TOLERANCE * problem.workspace_size);
    let spectrum = spectrum(problem, &state, &information, &frame_prior).ok_or(singular.clone())?;
    if !(spectrum.smallest > DEGENERACY_LIMIT) {
        return Err(degenerate(problem, &state, &spectrum));
    }
    let covariance = information.cholesky().ok_or(singular)?.inverse();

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
    let model_fit = model_fit(problem, &state, best.cost, &outliers)?;

    let std = |d: usize| {
        covariance
            .get((d, d))
            .copied()
            .unwrap_or(0.0)
            .max(0.0)
            .sqrt()
            * model_fit.std_scale
    };
    let anchor_std: Vec<Vector3<f64>> = (0..n)
        .map(|i| Vector3::from_fn(|c, _| std(3 * i + c)))
        .collect();
    let column_std = |columns: &[Option<usize>]| -> Vec<f64> {
        columns.iter().map(|c| c.map_or(0.0, std)).collect()
    };
    let offset_std = column_std(&problem.layout.offsets);
    let pulley_radius_std = column_std(&problem.layout.pulley_radii);
    let spool_radius_std = column_std(&problem.layout.spool_radii);
    let weak_directions = weak_directions(
        problem,
        &state,
        &covariance,
        model_fit.std_scale,
        &frame_prior,
    );

    let largest_std = anchor_std.iter().map(|s| s.amax()).fold(0.0, f64::max);
    let cables = nominal
        .cables()
        .iter()
        .enumerate()
        .map(|(i, c)| calibrated_cable(problem, &state, i, c))
        .collect::<Result<Vec<Cable>>>()?;
    let mut robot = Robot::new(nominal.name(), cables)?
        .with_anchor_radius((3.0 * largest_std).max(ANCHOR_RADIUS_FLOOR))?;
    if let Some(tolerance) = nominal.length_tolerance() {
        robot = robot.with_length_tolerance(tolerance)?;
    }
    if let Some(workspace) = nominal.workspace() {
        robot = robot.with_workspace_unchecked(*workspace);
    }
    // The platform is the nominal one's: the readings say nothing about its mass.
    if let Some(platform) = nominal.platform() {
        robot = robot.with_platform(*platform);
    }
    let radii = |cable_radius: fn(&Cable) -> Option<f64>| -> Vec<Option<f64>> {
        robot.cables().iter().map(cable_radius).collect()
    };
    let pulley_radii = radii(|c| c.pulley.map(|p| p.radius()));
    let spool_radii = radii(|c| c.spool.map(|s| s.radius()));
    Ok(Calibration {
        robot,
        anchors: state.anchors.clone(),
        length_offsets: state.offsets.clone(),
        anchor_std,
        offset_std,
        pulley_radii,
        pulley_radius_std,
        spool_radii,
        spool_radius_std,
        poses: state.poses.clone(),
        residual_rms,
        pose_residuals,
        outliers,
        chi_square: best.cost,
        degrees_of_freedom: problem.degrees_of_freedom(),
        model_fit,
        smallest_singular_value: spectrum.smallest,
        condition_number: spectrum.condition_number,
        weak_directions,
        iterations: best.iterations,
        converged: best.converged,
        frame_from_prior: frame_prior != crate::calibration::report::FramePrior::None,
        frame_prior,
    })
}
