//! Regression: a calibration where a plain joint Levenberg-Marquardt solve from the nominal
//! robot ends in a wrong local minimum, and `calibrate` (alternation, restarts) does not.

use nalgebra::Vector3;

use crate::calibration::alternation::initial_state;
use crate::calibration::calibrate::problem;
use crate::calibration::problem::State;
use crate::calibration::schur::levenberg_marquardt;
use crate::calibration::{CalibrationOptions, Measurement, calibrate};
use crate::robot::Robot;
use crate::testing;

/// Trial of the same data model as `tests/calibration.rs` (5 % anchor error, three reference
/// marks and 27 random poses, 0.5 mm noise), found by a seed search: the plain solve from the
/// nominal robot ends with chi-square per degree of freedom far above 1 (60000 with Gauss-Newton
/// pose starts, 83 with Newton's).
const HARD_SEED: u64 = 2;

/// One trial of the data model: the true robot, and 30 measurements with 0.5 mm noise of
/// which the first 3 carry their known position; with `marks`, those 3 are spread over the
/// workspace as a surveyor would place them, otherwise all 30 poses are random.
fn trial(seed: u64, marks: bool) -> (Robot, Vec<Vector3<f64>>, Vec<Measurement>) {
    let nominal = crate::robots::aras_cam();
    let truth = testing::true_robot(&nominal, seed).expect("valid model");
    let poses = if marks {
        testing::marks_and_random(&nominal, 30, seed)
    } else {
        testing::random_poses(&nominal, 30, seed)
    };
    let measurements =
        testing::measure(&truth, &poses, 3, testing::READING_NOISE, seed).expect("finite");
    (truth, poses, measurements)
}

#[test]
fn plain_levenberg_marquardt_fails_where_calibrate_succeeds() {
    let nominal = crate::robots::aras_cam();
    let (truth, _, measurements) = trial(HARD_SEED, true);
    let options = CalibrationOptions::default();

    let problem = problem(&nominal, &measurements, &options).expect("valid");
    let plain =
        levenberg_marquardt(&problem, initial_state(&problem, &nominal), 100).expect("finite");
    let plain_chi2 = plain.cost / problem.degrees_of_freedom() as f64;
    // At the optimum chi-square per degree of freedom is about 1; `calibrate` gives up
    // above 3.
    assert!(
        plain_chi2 > 10.0,
        "plain solve found the minimum: {plain_chi2}"
    );

    let calibration = calibrate(&nominal, &measurements, &options).expect("calibration");
    let chi2 = calibration.chi_square / calibration.degrees_of_freedom as f64;
    assert!(chi2 < 2.0, "{chi2}");
    for (a, t) in calibration.anchors.iter().zip(truth.anchors()) {
        assert!((a - t).norm() < 0.010);
    }
}

/// The hardest of 100 trials with all 30 poses random (the 3 known ones too), by anchor
/// error: 55, 40, 39 and 17 mm. That is what the data allows, not a local minimum:
/// `calibrate` ends where a solve started at the true anchors and poses ends, its reported
/// standard deviations cover the error, and its weakest direction is of the error's size.
#[test]
fn random_marks_reach_the_optimum_the_truth_leads_to() {
    let nominal = crate::robots::aras_cam();
    let options = CalibrationOptions::default();
    for seed in [67, 84, 56, 11] {
        let (truth, poses, measurements) = trial(seed, false);
        let calibration = calibrate(&nominal, &measurements, &options).expect("calibration");
        let problem = problem(&nominal, &measurements, &options).expect("valid");
        let start = State {
            anchors: truth.anchors().collect(),
            offsets: vec![0.0; truth.cable_count()],
            pulley_radii: vec![0.0; truth.cable_count()],
            spool_radii: vec![0.0; truth.cable_count()],
            poses,
        };
        let from_truth = levenberg_marquardt(&problem, start, 200).expect("finite");
        assert!(
            (calibration.chi_square - from_truth.cost).abs() <= 1e-6 * from_truth.cost,
            "seed {seed}: chi-square {} against {} from the truth",
            calibration.chi_square,
            from_truth.cost
        );
        let mut worst: f64 = 0.0;
        for ((a, b), (t, s)) in calibration
            .anchors
            .iter()
            .zip(&from_truth.state.anchors)
            .zip(truth.anchors().zip(&calibration.anchor_std))
        {
            assert!((a - b).norm() < 1e-6, "seed {seed}: {a} vs {b}");
            let error = a - t;
            worst = worst.max(error.norm());
            for k in 0..3 {
                assert!(
                    error[k].abs() <= 4.0 * s[k],
                    "seed {seed}: {error} against std {s}"
                );
            }
        }
        assert!(
            worst > 0.010,
            "seed {seed}: {worst} m is not one of the hard trials"
        );
        // The report flags what the data leave open: its weakest direction's standard
        // deviation is of the size of the error.
        let weakest = calibration.weak_directions.first().map_or(0.0, |w| w.std);
        assert!(
            weakest > worst / 2.0,
            "seed {seed}: {worst} m off, weakest direction {weakest} m"
        );
    }
}

/// Trial 985 of `dscr simulate --trials 1000` (exact lengths) once ended every start and
/// restart in a wrong minimum (chi-square per degree of freedom 7e6), with the poses of an
/// earlier planner and its 1st, 11th and 21st pose known; the restart from anchors
/// multilaterated from the marks rescued it. With today's plan the trial's true anchors are
/// the same: its calibration must still be exact.
#[test]
fn anchors_from_the_marks_rescue_a_trial_every_other_start_lost() {
    let nominal = crate::robots::aras_cam();
    let path = crate::sim::spiral_path(&nominal.workspace_or_default(), 200);
    // The true anchors depend on the trial alone; a short path keeps the test quick.
    let run = crate::sim::simulate(&nominal, &path[..3], &crate::sim::SimConfig::default(), 985)
        .expect("simulation");
    let calibrated = run
        .methods
        .iter()
        .find(|m| m.estimator == crate::sim::Estimator::Calibrated)
        .expect("calibrated is a method");
    assert!(calibrated.failures.is_empty(), "{:?}", calibrated.failures);
    for e in &calibrated.errors {
        assert!(*e < 1e-6, "{e} m");
    }
}

/// The frame's degrees of freedom the known positions leave to the prior, with the tolerance
/// the report uses (1e-3 of the workspace's diagonal, 9.2 mm on ARAS-CAM): known positions
/// within it of one point or one line count as at it.
#[test]
fn known_positions_leave_the_frame_free_by_their_layout() {
    use crate::calibration::FramePrior;
    let nominal = crate::robots::aras_cam();
    let readings = vec![5.0; 4];
    let frame = |known: &[Vector3<f64>]| {
        let mut measurements: Vec<Measurement> = known
            .iter()
            .map(|p| Measurement::at(*p, readings.clone()))
            .collect();
        measurements.push(Measurement::new(readings.clone()));
        let problem =
            problem(&nominal, &measurements, &CalibrationOptions::default()).expect("valid");
        problem.frame_prior(1e-3 * problem.workspace_size)
    };
    let a = Vector3::new(-1.0, -1.0, -2.0);
    let b = Vector3::new(2.0, 1.0, -1.0);
    let on_line = a + (b - a) * 0.4 + Vector3::new(0.0, 0.0, 0.005);
    let off_line = a + (b - a) * 0.4 + Vector3::new(0.0, 0.0, 0.02);
    assert_eq!(frame(&[]), FramePrior::RigidMotion);
    assert_eq!(frame(&[a]), FramePrior::RotationsAboutPoint { at: 0 });
    assert_eq!(
        frame(&[a, a + Vector3::new(0.004, 0.0, 0.0)]),
        FramePrior::RotationsAboutPoint { at: 0 }
    );
    let line = frame(&[a, on_line, b]);
    let FramePrior::RotationAboutLine { through, axis } = line else {
        panic!("{line:?}");
    };
    assert_eq!(through, [0, 2]);
    assert!((axis - (b - a).normalize()).norm() < 1e-12);
    assert_eq!(frame(&[a, off_line, b]), FramePrior::None);
    // The exact count the solver uses sees through the tolerance.
    let mut measurements = vec![
        Measurement::at(a, readings.clone()),
        Measurement::at(on_line, readings.clone()),
        Measurement::at(b, readings.clone()),
    ];
    measurements.push(Measurement::new(readings));
    let exact = problem(&nominal, &measurements, &CalibrationOptions::default()).expect("valid");
    assert_eq!(exact.gauge_dimension(), 0);
}

/// The residual's derivatives in every parameter (anchor, offset, pulley radius, spool radius)
/// and in the pose, as the normal equations use them, against central finite differences of
/// the residual itself, on a robot with pulleys about tilted axes and spools with buildup,
/// read by motor angles.
#[test]
fn the_jacobian_columns_match_finite_differences() {
    use crate::calibration::problem::parameter_row;
    use crate::winch::{Pulley, Spool};
    let base = crate::robots::aras_cam();
    let axes = [
        [0.0, 0.0, 1.0],
        [0.3, -0.2, 1.0],
        [1.0, 0.5, 0.2],
        [-0.4, 0.1, -1.0],
    ];
    let cables = base
        .cables()
        .iter()
        .zip(axes)
        .enumerate()
        .map(|(i, (c, axis))| {
            let pulley = Pulley::new(0.02 + 0.03 * i as f64, axis).expect("valid");
            let spool = Spool::new(0.03, 5.0)
                .and_then(|s| s.with_buildup(1.25e-5))
                .and_then(|s| s.with_gear_ratio(-2.0 + i as f64 * 1.5))
                .expect("valid");
            c.clone().with_pulley(pulley).with_spool(spool)
        })
        .collect();
    let robot = Robot::new("winches", cables).expect("valid");
    let poses = testing::random_poses(&base, 8, 3);
    let measurements: Vec<Measurement> = poses
        .iter()
        .map(|p| Measurement::new(robot.motor_angles(p).expect("reachable")))
        .collect();
    let options = CalibrationOptions::default()
        .with_motor_angles(true)
        .with_estimate_offsets(true)
        .with_estimate_pulley_radius(true)
        .with_estimate_spool_radius(true);
    let problem = problem(&robot, &measurements, &options).expect("valid");
    assert_eq!(problem.layout.count, 4 * 6);
    let mut state = initial_state(&problem, &robot);
    state.poses = poses;
    for (i, a) in state.anchors.iter_mut().enumerate() {
        *a += Vector3::new(0.01, -0.02, 0.015) * (i as f64 + 1.0);
    }
    for r in state.pulley_radii.iter_mut().chain(&mut state.spool_radii) {
        *r *= 1.05;
    }
    let sigma = problem.sigma;
    let h = 1e-6;
    for k in 0..state.poses.len() {
        for i in 0..problem.n {
            let value = |s: &State| {
                let pose = s.poses.get(k).copied().unwrap_or_default();
                problem.residual(s, k, i, &pose).value * sigma
            };
            let pose = state.poses[k];
            let r = problem.residual(&state, k, i, &pose);
            // Perturbs the parameter in `column` (or pose coordinate `c` for None, Some(c)).
            let moved = |column: Option<usize>, c: usize, step: f64| {
                let mut s = state.clone();
                match column {
                    Some(j) if j < 3 * problem.n => s.anchors[j / 3][j % 3] += step,
                    Some(j) => {
                        let l = &problem.layout;
                        let at = |v: &[Option<usize>]| v.iter().position(|x| *x == Some(j));
                        if let Some(i) = at(&l.offsets) {
                            s.offsets[i] += step;
                        } else if let Some(i) = at(&l.pulley_radii) {
                            s.pulley_radii[i] += step;
                        } else if let Some(i) = at(&l.spool_radii) {
                            s.spool_radii[i] += step;
                        }
                    }
                    None => s.poses[k][c] += step,
                }
                s
            };
            let fd = |column: Option<usize>, c: usize| {
                (value(&moved(column, c, h)) - value(&moved(column, c, -h))) / (2.0 * h)
            };
            for (column, derivative) in parameter_row(&problem.layout, i, &r) {
                let column = column.expect("every parameter is estimated");
                let expected = fd(Some(column), 0);
                assert!(
                    (derivative - expected).abs() < 1e-6 * (1.0 + expected.abs()),
                    "pose {k} cable {i} column {column}: {derivative} against {expected}"
                );
            }
            for c in 0..3 {
                let expected = fd(None, c);
                assert!(
                    (r.direction[c] - expected).abs() < 1e-6,
                    "pose {k} cable {i}"
                );
            }
        }
    }
}
