//! Self-calibration on the built-in ARAS-CAM: anchors installed with the paper's 5 % error,
//! random poses in the workspace, Gaussian reading noise; and on random robots.

mod common;

use dscr::calibration::{
    Calibration, CalibrationOptions, FitVerdict, FramePrior, Loss, Measurement, Parameter,
    calibrate, plan_calibration, plan_poses, predicted_fk_ratio,
};
use dscr::fk::{ForwardKinematics, LeastSquares, Nonlinear};
use dscr::sim::spiral_path;
use dscr::testing::{self, largest_anchor_error as anchor_error, marks_and_random, random_poses};
use dscr::{Error, Robot};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Reading noise of the simulated encoders (m).
const NOISE: f64 = testing::READING_NOISE;

/// A true robot drawn from trial `seed`'s stream: the paper's 5 % installation error.
fn true_robot(nominal: &Robot, seed: u64) -> Robot {
    testing::true_robot(nominal, seed).expect("the 5 % model is valid")
}

/// The poses of `plan_calibration` (m): `count` of them, the first three the reference marks.
fn planned(robot: &Robot, count: usize, offsets: bool) -> Vec<Vector3<f64>> {
    let plan = plan_calibration(robot, count, 3, offsets).expect("a plan");
    assert_eq!(plan.marks, [0, 1, 2]);
    plan.poses
}

/// The readings of `truth` at `poses` with Gaussian noise `noise` (m) added; the first
/// `known` poses carry their position.
fn measure(
    truth: &Robot,
    poses: &[Vector3<f64>],
    known: usize,
    noise: f64,
    seed: u64,
) -> Vec<Measurement> {
    testing::measure(truth, poses, known, noise, seed).expect("poses are finite")
}

/// Mean error (m) of `solver` along a 100-point spiral, on lengths read by `truth` with
/// noise; points the solver rejects are left out.
fn spiral_error(solver: &dyn ForwardKinematics, truth: &Robot, seed: u64) -> f64 {
    let path = spiral_path(&truth.workspace_or_default(), 100);
    let measurements = measure(truth, &path, 0, NOISE, seed ^ 0x5917);
    let (sum, count) = path
        .iter()
        .zip(&measurements)
        .filter_map(|(p, m)| {
            solver
                .solve(&m.readings)
                .ok()
                .map(|s| (s.position - p).norm())
        })
        .fold((0.0, 0usize), |(sum, count), e| (sum + e, count + 1));
    sum / count.max(1) as f64
}

fn largest_std(calibration: &Calibration) -> f64 {
    calibration
        .anchor_std
        .iter()
        .map(|s| s.amax())
        .fold(0.0, f64::max)
}

/// The targets on the planned run: 30 poses, 3 of them the plan's reference marks,
/// 5 % anchor error, 0.5 mm noise.
#[test]
fn recovers_anchors_within_10_mm_and_fk_near_the_noise_floor() {
    let nominal = dscr::robots::aras_cam();
    let poses = planned(&nominal, 30, false);
    for trial in 0..4 {
        let truth = true_robot(&nominal, trial);
        let measurements = measure(&truth, &poses, 3, NOISE, trial);
        let calibration = calibrate(&nominal, &measurements, &CalibrationOptions::default())
            .expect("calibration succeeds");
        let error = anchor_error(&calibration.anchors, &truth);
        assert!(error < 0.010, "trial {trial}: anchor error {error} m");
        assert!(!calibration.frame_from_prior);
        assert!(calibration.converged);
        assert!(calibration.outliers.is_empty());
        let chi2 = calibration.chi_square / calibration.degrees_of_freedom as f64;
        assert!(chi2 > 0.3 && chi2 < 2.0, "trial {trial}: chi2/dof {chi2}");
        // The covariance is honest: the error is within 5 standard deviations.
        assert!(error < 5.0 * 3f64.sqrt() * largest_std(&calibration));
        let floor = spiral_error(&Nonlinear::new(&truth).expect("valid"), &truth, trial);
        let calibrated = spiral_error(
            &Nonlinear::new(&calibration.robot).expect("valid"),
            &truth,
            trial,
        );
        let paper = spiral_error(&LeastSquares::new(&nominal).expect("valid"), &truth, trial);
        assert!(
            calibrated < 2.5 * floor,
            "trial {trial}: {calibrated} m vs floor {floor} m"
        );
        assert!(
            50.0 * calibrated < paper,
            "trial {trial}: {calibrated} m vs paper {paper} m"
        );
    }
}

#[test]
fn noiseless_readings_recover_the_anchors_to_a_micrometre() {
    let nominal = dscr::robots::aras_cam();
    let options = CalibrationOptions::default()
        .with_length_noise(1e-9)
        .expect("valid options");
    for trial in 0..3 {
        let truth = true_robot(&nominal, 100 + trial);
        let poses = marks_and_random(&nominal, 30, trial);
        let measurements = measure(&truth, &poses, 3, 0.0, trial);
        let calibration = calibrate(&nominal, &measurements, &options).expect("calibration");
        let error = anchor_error(&calibration.anchors, &truth);
        assert!(error < 1e-6, "trial {trial}: anchor error {error} m");
        assert!(calibration.residual_rms < 1e-8);
    }
}

/// The targets with unknown offsets: 40 planned poses (the plan made for offsets),
/// offsets up to 20 mm.
#[test]
fn estimates_length_offsets_with_40_poses() {
    let nominal = dscr::robots::aras_cam();
    let options = CalibrationOptions::default().with_estimate_offsets(true);
    let poses = planned(&nominal, 40, true);
    for trial in 0..3 {
        let mut rng = ChaCha8Rng::seed_from_u64(200 + trial);
        let drawn = true_robot(&nominal, 200 + trial);
        let cables = drawn
            .cables()
            .iter()
            .map(|c| c.clone().with_length_offset(rng.random_range(-0.02..0.02)))
            .collect();
        let truth = Robot::new("true", cables)
            .expect("valid")
            .with_workspace(nominal.workspace_or_default())
            .expect("below the anchors");
        let measurements = measure(&truth, &poses, 3, NOISE, trial);
        let calibration = calibrate(&nominal, &measurements, &options).expect("calibration");
        let error = anchor_error(&calibration.anchors, &truth);
        assert!(error < 0.025, "trial {trial}: anchor error {error} m");
        for (o, c) in calibration.length_offsets.iter().zip(truth.cables()) {
            assert!(
                (o - c.length_offset).abs() < 0.025,
                "trial {trial}: offset {o}"
            );
        }
        assert!(calibration.offset_std.iter().all(|s| *s > 0.0));
        let floor = spiral_error(&Nonlinear::new(&truth).expect("valid"), &truth, trial);
        let calibrated = spiral_error(
            &Nonlinear::new(&calibration.robot).expect("valid"),
            &truth,
            trial,
        );
        assert!(
            calibrated < 5.0 * floor,
            "trial {trial}: {calibrated} m vs floor {floor} m"
        );
    }
}

#[test]
fn without_known_positions_the_frame_comes_from_the_prior() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 7);
    let poses = random_poses(&nominal, 30, 7);
    let measurements = measure(&truth, &poses, 0, NOISE, 7);
    let calibration =
        calibrate(&nominal, &measurements, &CalibrationOptions::default()).expect("calibration");
    assert!(calibration.frame_from_prior);
    // The shape is fixed, the placement only to the prior: the std says so.
    assert!(largest_std(&calibration) > 0.01);
    let distances = |anchors: &[Vector3<f64>]| (anchors[0] - anchors[2]).norm();
    let truth_anchors: Vec<Vector3<f64>> = truth.anchors().collect();
    assert!((distances(&calibration.anchors) - distances(&truth_anchors)).abs() < 0.02);
}

#[test]
fn huber_loss_flags_a_bad_pose_that_least_squares_cannot_explain() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 3);
    let poses = marks_and_random(&nominal, 30, 3);
    let mut measurements = measure(&truth, &poses, 3, NOISE, 3);
    measurements[10].readings[1] += 0.05; // a slipped cable
    let squared = calibrate(&nominal, &measurements, &CalibrationOptions::default());
    assert!(
        matches!(squared, Err(Error::CalibrationFailed { chi_square_per_dof, .. }) if chi_square_per_dof > 3.0),
        "{squared:?}"
    );
    let options = CalibrationOptions::default()
        .with_loss(Loss::Huber(1.345))
        .expect("valid options");
    let robust = calibrate(&nominal, &measurements, &options).expect("robust calibration");
    assert_eq!(robust.outliers, vec![10]);
    assert!(anchor_error(&robust.anchors, &truth) < 0.010);
}

#[test]
fn too_few_poses_say_how_many_more_are_needed() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 1);
    let poses = random_poses(&nominal, 4, 1);
    let measurements = measure(&truth, &poses, 0, NOISE, 1);
    let error = calibrate(&nominal, &measurements, &CalibrationOptions::default()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "4 poses give 4 equations for 6 robot parameters: at least 2 more poses are needed"
    );
    let tripod = dscr::robots::tripod();
    let measurements = measure(&tripod, &random_poses(&tripod, 10, 1), 0, NOISE, 1);
    let error = calibrate(&tripod, &measurements, &CalibrationOptions::default()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "10 poses give 0 equations for 3 robot parameters: at least 1 more poses with known positions are needed"
    );
}

#[test]
fn poses_at_one_point_or_on_one_line_are_degenerate() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 1);
    let point = vec![Vector3::new(0.3, -0.2, -2.0); 30];
    let line: Vec<Vector3<f64>> = (0..30)
        .map(|k| {
            Vector3::new(
                0.1 * k as f64 - 1.5,
                0.05 * k as f64,
                -1.0 - 0.05 * k as f64,
            )
        })
        .collect();
    for (name, poses) in [("point", point), ("line", line)] {
        let measurements = measure(&truth, &poses, 0, NOISE, 1);
        let result = calibrate(&nominal, &measurements, &CalibrationOptions::default());
        assert!(
            matches!(result, Err(Error::DegeneratePoses { .. })),
            "{name}: {result:?}"
        );
    }
}

#[test]
fn bad_measurements_are_errors_naming_the_pose() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 1);
    let mut measurements = measure(&truth, &random_poses(&nominal, 30, 1), 0, NOISE, 1);
    measurements[5].readings.pop();
    let error = calibrate(&nominal, &measurements, &CalibrationOptions::default()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "measurement 6: 3 readings but the robot has 4 cables"
    );
    measurements[5].readings.push(f64::NAN);
    let error = calibrate(&nominal, &measurements, &CalibrationOptions::default()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "measurement 6: cable 4 reading NaN is not finite"
    );
    measurements[5].readings[3] = 5.0;
    // A zero noise cannot even be set: the builder refuses it before any calibration.
    let error = CalibrationOptions::default()
        .with_length_noise(0.0)
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "length_noise must be a finite standard deviation > 0 (got 0)"
    );
    assert_eq!(error.measurement(), None);
}

/// Messages number measurements and poses from 1, fields and `Error::measurement` from 0,
/// and every message about a measurement starts with `measurement N: ` (which the CLI turns
/// into `row N (line M): `).
#[test]
fn measurements_are_numbered_from_1_in_words_and_from_0_in_fields() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 1);
    let good = measure(&truth, &random_poses(&nominal, 30, 1), 0, NOISE, 1);
    type Breaking = Box<dyn Fn(&mut Measurement)>;
    let broken: [(usize, Breaking); 4] = [
        (0, Box::new(|m| m.readings.truncate(2))),
        (7, Box::new(|m| m.readings[1] = f64::INFINITY)),
        (
            12,
            Box::new(|m| m.known_position = Some(Vector3::new(f64::NAN, 0.0, 0.0))),
        ),
        (
            29,
            Box::new(|m| m.known_position = Some(Vector3::new(0.0, -2e9, -1.0))),
        ),
    ];
    for (k, breaking) in &broken {
        let mut measurements = good.clone();
        breaking(&mut measurements[*k]);
        let error = calibrate(&nominal, &measurements, &CalibrationOptions::default())
            .expect_err("a bad measurement");
        assert_eq!(error.measurement(), Some(*k), "{error}");
        assert!(
            error
                .to_string()
                .starts_with(&format!("measurement {}: ", k + 1)),
            "{error}"
        );
    }
    let anchor = Vector3::new(-4.0, -3.0, 0.0);
    assert_eq!(
        predicted_fk_ratio(
            &nominal,
            &[Vector3::new(0.0, 0.0, -2.0), anchor],
            &[0],
            false
        )
        .unwrap_err()
        .to_string(),
        "pose 2 [-4.0, -3.0, 0.0] is at the anchor of cable 1; a pose must hang below the anchors"
    );
}

/// The plan against 30 random poses of which 3 are known (the data model) and
/// against 3 spread marks plus 27 random poses: smaller anchor standard deviations and a
/// smaller FK error along the spiral, on the same installations and noise.
#[test]
fn planned_poses_observe_the_anchors_better_than_random_ones() {
    let nominal = dscr::robots::aras_cam();
    let poses = planned(&nominal, 30, false);
    let workspace = nominal.workspace_or_default();
    assert!(poses.iter().all(|p| workspace.contains(p)));
    let run = |truth: &Robot, poses: &[Vector3<f64>], seed: u64| {
        let measurements = measure(truth, poses, 3, NOISE, seed);
        let calibration = calibrate(&nominal, &measurements, &CalibrationOptions::default())
            .expect("calibration");
        let fk = spiral_error(
            &Nonlinear::new(&calibration.robot).expect("valid"),
            truth,
            seed,
        );
        (largest_std(&calibration), fk)
    };
    for seed in 0..3 {
        let truth = true_robot(&nominal, 300 + seed);
        let (plan_std, plan_fk) = run(&truth, &poses, seed);
        for other in [
            random_poses(&nominal, 30, seed),
            marks_and_random(&nominal, 30, seed),
        ] {
            let (std, fk) = run(&truth, &other, seed);
            assert!(plan_std < std, "seed {seed}: std {plan_std} m vs {std} m");
            assert!(plan_fk < fk, "seed {seed}: FK {plan_fk} m vs {fk} m");
        }
    }
    assert_eq!(
        plan_poses(&nominal, 0).unwrap_err().to_string(),
        "count = 0 must be a finite number > 0"
    );
    assert_eq!(
        plan_calibration(&nominal, 2, 3, false)
            .unwrap_err()
            .to_string(),
        "cannot make 3 of 2 poses reference marks; give at most 2 marks, or more poses"
    );
}

/// The plan's first-order prediction against simulated calibrations of it: FK errors of
/// noise and of the calibrated parameters add in quadrature, so the FK error over the noise
/// floor should be about `sqrt(1 + predicted^2)`.
#[test]
fn the_plans_predicted_accuracy_matches_simulated_calibrations() {
    let nominal = dscr::robots::aras_cam();
    for (count, offsets) in [(30, false), (40, true)] {
        let plan = plan_calibration(&nominal, count, 3, offsets).expect("a plan");
        let mut ratios = Vec::new();
        for trial in 0..8 {
            let truth = true_robot(&nominal, 400 + trial);
            let measurements = measure(&truth, &plan.poses, 3, NOISE, trial);
            let options = CalibrationOptions::default().with_estimate_offsets(offsets);
            let calibration = calibrate(&nominal, &measurements, &options).expect("calibration");
            let floor = spiral_error(&Nonlinear::new(&truth).expect("valid"), &truth, trial);
            let calibrated = spiral_error(
                &Nonlinear::new(&calibration.robot).expect("valid"),
                &truth,
                trial,
            );
            ratios.push((calibrated / floor).powi(2));
        }
        let measured = (ratios.iter().sum::<f64>() / ratios.len() as f64).sqrt();
        let predicted = (1.0 + plan.predicted_fk_ratio.powi(2)).sqrt();
        assert!(
            (measured / predicted - 1.0).abs() < 0.3,
            "{count} poses: measured {measured} vs predicted {predicted}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// On random robots (3 to 8 cables, flat or not, 2 m to 100 m), a plan of 12 poses with 3
    /// marks stays in the workspace, marks three different poses, and promises a better FK
    /// accuracy than three random runs of 12 poses in the same workspace (first three known),
    /// judged by the same model; re-evaluating the plan gives its own prediction.
    #[test]
    fn plans_beat_random_runs_on_random_robots(
        (layout, offsets, seed) in (common::layout_with(3..=8, common::Heights::Any), any::<bool>(), any::<u64>())
    ) {
        let robot = layout.robot();
        let plan = plan_calibration(&robot, 12, 3, offsets)?;
        let workspace = robot.workspace_or_default();
        prop_assert_eq!(plan.poses.len(), 12);
        prop_assert_eq!(&plan.marks, &[0, 1, 2]);
        prop_assert!(plan.poses.iter().all(|p| workspace.contains(p)));
        prop_assert!(plan.poses[0] != plan.poses[1] && plan.poses[1] != plan.poses[2] && plan.poses[0] != plan.poses[2]);
        prop_assert!(plan.predicted_fk_ratio.is_finite() && plan.predicted_fk_ratio > 0.0);
        let again = predicted_fk_ratio(&robot, &plan.poses, &plan.marks, offsets)?;
        prop_assert!((again / plan.predicted_fk_ratio - 1.0).abs() < 1e-6);
        for k in 0..3 {
            let random = random_poses(&robot, 12, seed.wrapping_add(k));
            let ratio = predicted_fk_ratio(&robot, &random, &[0, 1, 2], offsets)?;
            prop_assert!(
                plan.predicted_fk_ratio <= ratio,
                "plan {} vs random {}", plan.predicted_fk_ratio, ratio
            );
        }
    }

    /// On random robots (4 to 6 cables, flat or not, 2 m to 100 m, off the origin), anchors
    /// installed up to 3 % of the span off, 30 poses hanging below them of which 3 are known:
    /// exact readings give back the true anchors.
    #[test]
    fn noiseless_readings_recover_the_anchors_of_random_robots(
        (layout, poses, errors) in common::layout_with(4..=6, common::Heights::Any).prop_flat_map(|l| {
            let n = l.anchors.len();
            let poses = proptest::collection::vec(common::position_below(&l, 0.1..0.8), 30);
            let errors = proptest::collection::vec(proptest::array::uniform3(-0.03f64..0.03), n);
            (Just(l), poses, errors)
        })
    ) {
        let span = layout.span();
        let nominal = layout.robot().with_anchor_radius(0.05 * span)?;
        let truth = layout.installed(&errors)?;
        let measurements = measure(&truth, &poses, 3, 0.0, 0);
        let options = CalibrationOptions::default().with_length_noise(1e-9 * span)?;
        match calibrate(&nominal, &measurements, &options) {
            Ok(calibration) => {
                let error = anchor_error(&calibration.anchors, &truth);
                prop_assert!(error < 1e-6 * span, "anchor error {error} m on a {span} m robot");
            }
            // Three random marks can be nearly collinear: then the data do not fix the
            // anchors, and saying so is the right answer.
            Err(Error::DegeneratePoses { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// On random robots (4 to 6 cables, heights spread over 30 % of the span, 2 m to 100 m),
    /// anchors installed up to 3 % of the span off, exact readings at 30 poses of which the
    /// first 0, 1 or 2 are known: the report says which degrees of freedom of the frame came
    /// from the prior (6, 3, 1), and the calibrated anchors are the true ones moved by just
    /// such a motion (a rigid motion; a rotation about the known pose; a rotation about the
    /// line through the two), computed here.
    #[test]
    fn the_frame_from_the_prior_is_the_motion_between_calibration_and_truth(
        (layout, poses, errors, known) in common::layout_with(4..=6, common::Heights::Spread(0.3)).prop_flat_map(|l| {
            let n = l.anchors.len();
            let poses = proptest::collection::vec(common::position_below(&l, 0.1..0.8), 30);
            let errors = proptest::collection::vec(proptest::array::uniform3(-0.03f64..0.03), n);
            (Just(l), poses, errors, 0usize..3)
        })
    ) {
        let span = layout.span();
        let nominal = layout.robot().with_anchor_radius(0.05 * span)?;
        let truth = layout.installed(&errors)?;
        let true_anchors: Vec<Vector3<f64>> = truth.anchors().collect();
        let options = CalibrationOptions::default().with_length_noise(1e-9 * span)?;
        match calibrate(&nominal, &measure(&truth, &poses, known, 0.0, 0), &options) {
            Ok(calibration) => {
                let frame = calibration.frame_prior;
                prop_assert_eq!(frame.degrees_of_freedom(), [6, 3, 1][known]);
                prop_assert!(calibration.frame_from_prior);
                let found = &calibration.anchors;
                let shape = match frame {
                    FramePrior::RigidMotion => {
                        let centroid = |v: &[Vector3<f64>]| v.iter().sum::<Vector3<f64>>() / v.len() as f64;
                        let (from, to) = (centroid(found), centroid(&true_anchors));
                        let moved: Vec<Vector3<f64>> = found.iter().map(|a| a - from + to).collect();
                        let rotation = best_rotation_about(&to, None, &moved, &true_anchors);
                        error_after(&rotation, &to, &moved, &true_anchors)
                    }
                    FramePrior::RotationsAboutPoint { at } => {
                        prop_assert_eq!(at, 0);
                        let rotation = best_rotation_about(&poses[0], None, found, &true_anchors);
                        error_after(&rotation, &poses[0], found, &true_anchors)
                    }
                    FramePrior::RotationAboutLine { through, axis } => {
                        prop_assert_eq!(through, [0, 1]);
                        let rotation = best_rotation_about(&poses[0], Some(&axis), found, &true_anchors);
                        error_after(&rotation, &poses[0], found, &true_anchors)
                    }
                    FramePrior::None => f64::INFINITY,
                };
                prop_assert!(shape < 1e-6 * span, "{} m on a {} m robot ({:?})", shape, span, frame);
            }
            Err(Error::DegeneratePoses { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Anchors in one plane and no known position: the squared lengths are bilinear in the
    /// in-plane coordinates of poses and anchors, so an affine map of the anchors' layout in
    /// their plane (the poses' heights taking up the rest) leaves every reading as it is, for
    /// 4 or 5 anchors (every 5 points lie on a conic). On random flat robots the error names
    /// in-plane coordinates only, and says what fixes them.
    #[test]
    fn flat_robots_without_known_positions_leave_their_layout_free(
        (layout, poses, errors) in common::layout_with(4..=5, common::Heights::Flat).prop_flat_map(|l| {
            let n = l.anchors.len();
            let poses = proptest::collection::vec(common::position_below(&l, 0.1..0.8), 30);
            let errors = proptest::collection::vec(proptest::array::uniform2(-0.03f64..0.03), n);
            (Just(l), poses, errors)
        })
    ) {
        let span = layout.span();
        let nominal = layout.robot().with_anchor_radius(0.05 * span)?;
        let in_plane: Vec<[f64; 3]> = errors.iter().map(|e| [e[0], e[1], 0.0]).collect();
        let truth = layout.installed(&in_plane)?;
        let options = CalibrationOptions::default().with_length_noise(1e-9 * span)?;
        let result = calibrate(&nominal, &measure(&truth, &poses, 0, 0.0, 0), &options);
        let Err(Error::DegeneratePoses { parameters, advice, .. }) = &result else {
            return Err(TestCaseError::fail(format!("{:?}", result.map(|c| c.smallest_singular_value))));
        };
        prop_assert!(parameters.contains(" x") || parameters.contains(" y"), "{}", parameters);
        prop_assert!(!parameters.contains(" z") && !parameters.contains("offset"), "{}", parameters);
        prop_assert!(advice.contains("anchors lie (nearly) in one plane"), "{}", advice);
    }
}

/// The calibration figures of `docs/findings.md` ("Calibration over 200 trials"; `scripts/findings
/// calibration-200`): `cargo test --release -p dscr --test calibration -- --ignored --nocapture`.
/// Per data model, over 200 trials: the largest anchor error (m) and FK along the spiral over
/// the noise floor, as median and maximum, and how many trials miss the targets.
/// Where the poses of a measured calibration run come from.
#[derive(Clone, Copy)]
enum Design {
    /// `plan_calibration` with three marks (first).
    Plan,
    /// Three spread reference marks, the rest random.
    Spread,
    /// Random poses, the first three known.
    Random,
}

#[test]
#[ignore = "a measurement that takes a few seconds in release; run it by name"]
fn measure_calibration_over_200_trials() {
    let nominal = dscr::robots::aras_cam();
    let floor_solver = |truth: &Robot| Nonlinear::new(truth).expect("valid");
    for (label, design, offsets, count) in [
        (
            "planned run (30 poses, the plan's 3 marks)",
            Design::Plan,
            false,
            30,
        ),
        ("spread marks, 30 poses", Design::Spread, false, 30),
        ("random marks, 30 poses", Design::Random, false, 30),
        (
            "planned run for offsets (40 poses, the plan's 3 marks)",
            Design::Plan,
            true,
            40,
        ),
        ("spread marks, offsets, 40 poses", Design::Spread, true, 40),
    ] {
        let plan = plan_calibration(&nominal, count, 3, offsets).expect("plannable");
        let mut anchors = Vec::new();
        let mut ratios = Vec::new();
        let mut paper_factor = f64::INFINITY;
        let mut failed = 0;
        for trial in 0..200 {
            let truth = true_robot(&nominal, trial);
            let poses = match design {
                Design::Plan => plan.poses.clone(),
                Design::Spread => marks_and_random(&nominal, count, trial),
                Design::Random => random_poses(&nominal, count, trial),
            };
            let mut measurements = measure(&truth, &poses, 3, NOISE, trial);
            let true_offsets: Vec<f64> = (0..4).map(|i| 0.05 * (i as f64 - 1.5)).collect();
            if offsets {
                for m in &mut measurements {
                    for (r, o) in m.readings.iter_mut().zip(&true_offsets) {
                        *r += o;
                    }
                }
            }
            let options = CalibrationOptions::default().with_estimate_offsets(offsets);
            let Ok(calibration) = calibrate(&nominal, &measurements, &options) else {
                failed += 1;
                continue;
            };
            anchors.push(anchor_error(&calibration.anchors, &truth));
            let installed = if offsets {
                let cables = truth
                    .anchors()
                    .zip(&true_offsets)
                    .map(|(a, &o)| dscr::Cable::new([a.x, a.y, a.z]).with_length_offset(o))
                    .collect();
                Robot::new("installed", cables)
                    .expect("valid")
                    .with_workspace(nominal.workspace_or_default())
                    .expect("below the anchors")
            } else {
                truth.clone()
            };
            let floor = spiral_error(&floor_solver(&installed), &installed, trial);
            let calibrated = spiral_error(&floor_solver(&calibration.robot), &installed, trial);
            ratios.push(calibrated / floor);
            let paper = spiral_error(
                &LeastSquares::new(&nominal).expect("valid"),
                &installed,
                trial,
            );
            paper_factor = paper_factor.min(paper / calibrated);
        }
        let summary = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            (v[v.len() / 2], v[v.len() - 1])
        };
        let over_2_5 = ratios.iter().filter(|r| **r > 2.5).count();
        let over_5 = ratios.iter().filter(|r| **r > 5.0).count();
        let over_25mm = anchors.iter().filter(|a| **a > 0.025).count();
        let over_10mm = anchors.iter().filter(|a| **a > 0.010).count();
        let (a_med, a_max) = summary(&mut anchors);
        let (r_med, r_max) = summary(&mut ratios);
        println!(
            "{label}: failed {failed}; anchors median {:.1} mm max {:.1} mm ({over_10mm} over 10 mm, {over_25mm} over 25 mm); FK/floor median {r_med:.2} max {r_max:.2} ({over_2_5} over 2.5, {over_5} over 5; the plan predicts {:.2}); paper's least-squares at least {paper_factor:.1}x worse",
            a_med * 1e3,
            a_max * 1e3,
            (1.0 + plan.predicted_fk_ratio.powi(2)).sqrt()
        );
    }
}

/// Regression (fuzzing, `fuzz/regressions/calibration/huber-tiny-noise-ok-with-inf-rms`): a
/// stated noise of 1e-300 m made the whitened residuals overflow, and a Huber calibration
/// came back `Ok` with an infinite residual RMS. The noise must now lie in [1e-12, 1e9] m, and
/// readings and known positions within 1e9 m.
#[test]
fn settings_and_readings_out_of_range_are_errors() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 7);
    let poses = marks_and_random(&nominal, 30, 7);
    let measurements = measure(&truth, &poses, 3, 0.0, 7);
    for noise in [1e-300, 1e-13, 1e10] {
        // Such a noise cannot even be set: the builder refuses it before any calibration.
        let result = CalibrationOptions::default()
            .with_loss(Loss::Huber(1.5))
            .and_then(|options| options.with_length_noise(noise));
        assert!(
            matches!(
                result,
                Err(Error::InvalidSetting { .. } | Error::OutOfRange { .. })
            ),
            "noise {noise}: {result:?}"
        );
    }
    let mut huge = measurements.clone();
    huge[5].readings[2] = 1e300;
    let result = calibrate(&nominal, &huge, &CalibrationOptions::default());
    assert!(
        matches!(&result, Err(Error::MeasurementOutOfRange { pose: 5, what, .. }) if what == "cable 3 reading"),
        "{:?}",
        result.map(|c| c.residual_rms)
    );
    let mut far = measurements;
    far[0].known_position = Some(Vector3::new(1e300, 0.0, -1.0));
    assert!(matches!(
        calibrate(&nominal, &far, &CalibrationOptions::default()),
        Err(Error::MeasurementOutOfRange { pose: 0, .. })
    ));
}

/// Regression (fuzzing, `fuzz/regressions/calibration/huber-every-pose-outlier-ok`): with a
/// Huber loss every pose came out an outlier, the chi-square test then looked at the prior
/// alone, and the calibration returned `Ok` with a 36 m residual RMS. A robust fit that calls
/// half the poses or more outliers now fails.
#[test]
fn a_huber_fit_that_rejects_every_pose_fails() {
    let nominal = dscr::robots::aras_cam();
    let measurements = vec![
        Measurement::at(
            Vector3::new(29.298, 29.298, 29.298),
            vec![7.211, 6.064, 2.903, 4.882],
        ),
        Measurement::at(
            Vector3::new(29.298, 29.298, 0.114),
            vec![10.000000114, 8.002, 0.2498, 6.005],
        ),
        Measurement::at(
            Vector3::new(29.298, 0.0, 0.0),
            vec![10.0, 8.002, 0.2498, 6.005],
        ),
    ];
    let options = CalibrationOptions::default()
        .with_length_noise(6.717)
        .and_then(|o| o.with_loss(Loss::Huber(1.345)))
        .and_then(|o| o.with_max_iterations(8))
        .expect("valid options");
    let result = calibrate(&nominal, &measurements, &options);
    assert!(
        matches!(result, Err(Error::CalibrationFailed { .. })),
        "{:?}",
        result.map(|c| (c.residual_rms, c.outliers))
    );
}

/// The upper tail of chi-square with `dof` degrees of freedom at `chi2`, computed here by the
/// Wilson-Hilferty normal approximation (relative error a few percent at these tails), with
/// `erfc` from Numerical Recipes' Chebyshev fit (`erfcc`, relative error below 1.2e-7): an
/// independent check of the library's incomplete gamma function.
fn wilson_hilferty_tail(chi2: f64, dof: usize) -> f64 {
    let k = dof as f64;
    let z = ((chi2 / k).cbrt() - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt();
    let x = z / 2f64.sqrt();
    let t = 1.0 / (1.0 + 0.5 * x.abs());
    let poly = -x * x - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398
                                + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let erfc = t * poly.exp();
    0.5 * if x >= 0.0 { erfc } else { 2.0 - erfc }
}

/// Stretch coefficient of the unmodelled error (1/m): `STRETCH l^2` is 0.9 mm at 5 m and
/// 3.4 mm on ARAS-CAM's longest cable (9.9 m).
const STRETCH: f64 = 3.5e-5;

/// Readings with an error the model lacks: every cable stretches by `k l^2` (m, `l` its
/// length).
fn stretched(measurements: &[Measurement], k: f64) -> Vec<Measurement> {
    measurements
        .iter()
        .map(|m| Measurement {
            readings: m.readings.iter().map(|l| l + k * l * l).collect(),
            known_position: m.known_position,
        })
        .collect()
}

/// Issue 11, section 5: a fit far above its degrees of freedom (there chi-square 79.7 for 34)
/// passed without saying the model does not fit. Cable stretch the model lacks, on the
/// planned run, leaves chi-square per degree of freedom near 2.3: below the failure limit of
/// 3, but a p-value far below 0.001. The fit is poor, and its standard deviations are widened
/// by sqrt(chi2 / dof): as if the noise had been stated that much larger, which a second
/// calibration with that noise confirms.
#[test]
fn unmodelled_stretch_makes_a_poor_fit_with_widened_standard_deviations() {
    let nominal = dscr::robots::aras_cam();
    let poses = planned(&nominal, 30, false);
    let truth = true_robot(&nominal, 3);
    let exact = measure(&truth, &poses, 3, NOISE, 3);
    let options = CalibrationOptions::default();
    let control = calibrate(&nominal, &exact, &options).expect("calibration");
    assert_eq!(control.model_fit.verdict, FitVerdict::Good);
    assert_eq!(control.model_fit.std_scale, 1.0);

    let poor = calibrate(&nominal, &stretched(&exact, STRETCH), &options).expect("calibration");
    let fit = poor.model_fit;
    let per_dof = fit.chi_square_per_dof();
    assert!(per_dof > 1.8 && per_dof < 2.8, "chi2/dof {per_dof}");
    // The statistic is the readings' chi-square, recomputed here from the poses' residuals,
    // over 120 readings less 3 per unknown pose (27) less the 12 anchor coordinates.
    let readings: f64 = poor
        .pose_residuals
        .iter()
        .map(|r| 4.0 * (r / NOISE).powi(2))
        .sum();
    assert!(
        (fit.chi_square / readings - 1.0).abs() < 1e-9,
        "{} vs {readings}",
        fit.chi_square
    );
    assert_eq!(fit.degrees_of_freedom, 120 - 3 * 27 - 12);
    assert_eq!(fit.verdict, FitVerdict::Poor);
    let independent = wilson_hilferty_tail(fit.chi_square, fit.degrees_of_freedom);
    assert!(fit.p_value < 1e-3, "p {}", fit.p_value);
    assert!(
        (fit.p_value / independent - 1.0).abs() < 0.25,
        "p {} vs Wilson-Hilferty {independent}",
        fit.p_value
    );
    assert!((fit.std_scale - per_dof.sqrt()).abs() < 1e-12);
    println!(
        "stretch {STRETCH} l^2: chi-square {:.1} for {} degrees of freedom, p = {:.1e}, standard deviations widened by {:.2}; anchor error {:.1} mm, largest std {:.1} mm (unwidened {:.1} mm); without the stretch p = {:.2}",
        fit.chi_square,
        fit.degrees_of_freedom,
        fit.p_value,
        fit.std_scale,
        1e3 * anchor_error(&poor.anchors, &truth),
        1e3 * largest_std(&poor),
        1e3 * largest_std(&poor) / fit.std_scale,
        control.model_fit.p_value
    );

    let restated = options
        .with_length_noise(NOISE * fit.std_scale)
        .expect("valid options");
    let honest = calibrate(&nominal, &stretched(&exact, STRETCH), &restated).expect("calibration");
    assert_eq!(honest.model_fit.verdict, FitVerdict::Good);
    for (widened, restated) in poor.anchor_std.iter().zip(&honest.anchor_std) {
        for c in 0..3 {
            assert!(
                (widened[c] / restated[c] - 1.0).abs() < 0.05,
                "{widened} vs {restated}"
            );
        }
    }
    let largest = |c: &Calibration| c.anchor_std.iter().map(|s| s.amax()).fold(0.0, f64::max);
    assert!((poor.robot.anchor_radius().unwrap_or(0.0) - 3.0 * largest(&poor)).abs() < 1e-12);
}

/// When the noise model holds, the p-values are spread over [0, 1] and a poor verdict (p
/// below 0.001) is rare: over 40 planned runs with the stated noise, at most one, and about
/// half the p-values below 0.5.
#[test]
fn the_model_fit_test_rarely_calls_a_correct_model_poor() {
    let nominal = dscr::robots::aras_cam();
    let poses = planned(&nominal, 30, false);
    let mut poor = 0;
    let mut below_half = 0;
    let trials = 40;
    for trial in 0..trials {
        let truth = true_robot(&nominal, 500 + trial);
        let measurements = measure(&truth, &poses, 3, NOISE, 500 + trial);
        let calibration = calibrate(&nominal, &measurements, &CalibrationOptions::default())
            .expect("calibration");
        let p = calibration.model_fit.p_value;
        assert!((0.0..=1.0).contains(&p), "{p}");
        poor += usize::from(calibration.model_fit.verdict == FitVerdict::Poor);
        below_half += usize::from(p < 0.5);
    }
    println!("{poor} poor verdicts, {below_half} of {trials} p-values below 0.5");
    assert!(poor <= 1, "{poor} poor verdicts");
    assert!(
        (10..=30).contains(&below_half),
        "{below_half} of {trials} p-values below 0.5"
    );
}

/// Issue 11, section 5: coplanar anchors with estimated offsets were reported as "poses all at
/// one point or on one line?" for poses spread in 3-D. On a tall, narrow robot with its
/// anchors in one plane the cables hang nearly vertical, so raising every anchor changes every
/// reading by nearly the same amount, which the offsets take up: the error names the anchors'
/// heights and the offsets, and gives no guess about the poses' layout.
#[test]
fn coplanar_anchors_with_offsets_name_the_heights_and_offsets() {
    let workspace = dscr::Workspace {
        min: Vector3::new(-0.1, -0.1, -3.0),
        max: Vector3::new(0.1, 0.1, -1.0),
    };
    let corners = [
        [-0.2, -0.2, 0.0],
        [-0.2, 0.2, 0.0],
        [0.2, 0.2, 0.0],
        [0.2, -0.2, 0.0],
    ];
    let nominal = Robot::from_anchors("tall printer", &corners)
        .expect("valid")
        .with_anchor_radius(0.02)
        .expect("valid")
        .with_workspace(workspace)
        .expect("below the anchors");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let cables = corners
        .iter()
        .enumerate()
        .map(|(i, a)| {
            dscr::Cable::new([
                a[0] + rng.random_range(-0.01..0.01),
                a[1] + rng.random_range(-0.01..0.01),
                0.0,
            ])
            .with_length_offset(0.01 * i as f64)
        })
        .collect();
    let truth = Robot::new("installed", cables)
        .expect("valid")
        .with_workspace(workspace)
        .expect("below the anchors");
    let mut poses = vec![
        Vector3::new(-0.1, -0.1, -1.5),
        Vector3::new(0.1, -0.1, -1.0),
        Vector3::new(0.0, 0.1, -3.0),
    ];
    poses.extend(random_poses(&truth, 37, 4));
    let options = CalibrationOptions::default()
        .with_estimate_offsets(true)
        .with_length_noise(1e-4)
        .expect("valid options");
    let result = calibrate(&nominal, &measure(&truth, &poses, 3, 1e-4, 1), &options);
    let Err(Error::DegeneratePoses {
        parameters, advice, ..
    }) = &result
    else {
        panic!("{:?}", result.map(|c| c.smallest_singular_value));
    };
    assert_eq!(parameters, "anchors 1-4 z together with offsets 1-4");
    assert!(advice.contains("give the length offsets"), "{advice}");
    let message = result.unwrap_err().to_string();
    assert!(
        !message.contains("line") && !message.contains("one point"),
        "{message}"
    );
    // Without offsets the same poses fix every parameter.
    let fixed = calibrate(
        &nominal,
        &measure(
            &Robot::from_anchors(
                "installed",
                &truth.anchors().map(Into::into).collect::<Vec<[f64; 3]>>(),
            )
            .expect("valid")
            .with_workspace(workspace)
            .expect("below the anchors"),
            &poses,
            3,
            1e-4,
            1,
        ),
        &CalibrationOptions::default()
            .with_length_noise(1e-4)
            .expect("valid options"),
    );
    assert!(
        fixed.is_ok(),
        "{:?}",
        fixed.map(|c| c.smallest_singular_value)
    );
}

/// The poses' layout is named only when it is true: at one point, on one line.
#[test]
fn degenerate_poses_say_how_they_lie() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 1);
    let point = vec![Vector3::new(0.3, -0.2, -2.0); 30];
    let line: Vec<Vector3<f64>> = (0..30)
        .map(|k| {
            Vector3::new(
                0.1 * k as f64 - 1.5,
                0.05 * k as f64,
                -1.0 - 0.05 * k as f64,
            )
        })
        .collect();
    for (poses, says) in [
        (point, "(nearly) all at one point"),
        (line, "(nearly) on one line"),
    ] {
        let measurements = measure(&truth, &poses, 0, NOISE, 1);
        let error = calibrate(&nominal, &measurements, &CalibrationOptions::default())
            .expect_err("degenerate");
        assert!(
            matches!(&error, Error::DegeneratePoses { advice, .. } if advice.contains(says)),
            "{error}"
        );
    }
}

/// The rotation about `centre` that best maps `from` onto `to` (least squares), computed
/// here: about the unit `axis` through `centre` when given (the angle in closed form, from
/// the components perpendicular to the axis), else any rotation (Kabsch, by SVD).
fn best_rotation_about(
    centre: &Vector3<f64>,
    axis: Option<&Vector3<f64>>,
    from: &[Vector3<f64>],
    to: &[Vector3<f64>],
) -> Matrix3<f64> {
    match axis {
        Some(axis) => {
            let (mut sine, mut cosine) = (0.0, 0.0);
            for (f, t) in from.iter().zip(to) {
                let u = (f - centre) - axis * axis.dot(&(f - centre));
                let v = (t - centre) - axis * axis.dot(&(t - centre));
                sine += axis.dot(&u.cross(&v));
                cosine += u.dot(&v);
            }
            *Rotation3::from_axis_angle(&Unit::new_normalize(*axis), sine.atan2(cosine)).matrix()
        }
        None => {
            let h: Matrix3<f64> = from
                .iter()
                .zip(to)
                .map(|(f, t)| (f - centre) * (t - centre).transpose())
                .sum();
            let svd = h.svd(true, true);
            let (u, v_t) = (svd.u.expect("u"), svd.v_t.expect("v_t"));
            let d = (v_t.transpose() * u.transpose()).determinant().signum();
            v_t.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose()
        }
    }
}

/// Largest distance (m) between `to` and `from` turned by `rotation` about `centre`.
fn error_after(
    rotation: &Matrix3<f64>,
    centre: &Vector3<f64>,
    from: &[Vector3<f64>],
    to: &[Vector3<f64>],
) -> f64 {
    from.iter()
        .zip(to)
        .map(|(f, t)| (rotation * (f - centre) + centre - t).norm())
        .fold(0.0, f64::max)
}

/// Issue 11, section 5: with 1 or 2 known poses the report said `frame_from_prior: false`
/// while the frame's rotation still came from the prior (29.5 mm absolute error against
/// 0.23 mm shape error on exact lengths). Now it names what the prior fixed: with one known
/// position the three rotations about it, with two the rotation about the line through
/// them. On exact lengths the calibrated anchors are then off the truth by just such a
/// rotation: undone, the error is below a micrometre, while a rotation of another kind
/// cannot undo it.
#[test]
fn one_or_two_known_positions_leave_rotations_to_the_prior() {
    let nominal = dscr::robots::aras_cam();
    let options = CalibrationOptions::default()
        .with_length_noise(1e-9)
        .expect("valid options");
    for trial in 0..3 {
        let truth = true_robot(&nominal, 600 + trial);
        let true_anchors: Vec<Vector3<f64>> = truth.anchors().collect();
        let poses = random_poses(&nominal, 30, 600 + trial);
        for known in [1, 2] {
            let calibration =
                calibrate(&nominal, &measure(&truth, &poses, known, 0.0, 0), &options)
                    .expect("calibration");
            assert!(calibration.frame_from_prior);
            let frame = calibration.frame_prior;
            assert_eq!(frame.degrees_of_freedom(), if known == 1 { 3 } else { 1 });
            assert_eq!(frame.translations(), 0);
            let centre = poses[0];
            let axis = match frame {
                FramePrior::RotationsAboutPoint { at } => {
                    assert_eq!(at, 0);
                    None
                }
                FramePrior::RotationAboutLine { through, axis } => {
                    assert_eq!(through, [0, 1]);
                    let line = (poses[1] - poses[0]).normalize();
                    assert!(axis.cross(&line).norm() < 1e-12, "{axis} vs {line}");
                    Some(axis)
                }
                other => panic!("{other:?}"),
            };
            let anchors = &calibration.anchors;
            let absolute = anchor_error(anchors, &truth);
            assert!(
                absolute > 1e-3,
                "trial {trial}, {known} known: {absolute} m"
            );
            let rotation = best_rotation_about(&centre, axis.as_ref(), anchors, &true_anchors);
            let shape = error_after(&rotation, &centre, anchors, &true_anchors);
            assert!(
                shape < 1e-6,
                "trial {trial}, {known} known: {shape} m after the rotation"
            );
            println!(
                "trial {trial}, {known} known: anchors {:.1} mm off the truth, {shape:.1e} m after the rotation the prior fixed",
                1e3 * absolute
            );
            if let Some(axis) = axis {
                let across = axis.cross(&Vector3::z()).normalize();
                let other = best_rotation_about(&centre, Some(&across), anchors, &true_anchors);
                let left = error_after(&other, &centre, anchors, &true_anchors);
                assert!(left > 1e-3, "trial {trial}: {left} m about another axis");
            }
            let words = calibration.frame_prior.to_string();
            assert!(
                words.contains(if known == 1 {
                    "measurement 1 "
                } else {
                    "measurements 1 and 2 "
                }),
                "{words}"
            );
        }
    }
}

/// Issue 11, section 5: three coplanar anchors with poses in their plane gave anchor heights
/// with standard deviations of 15 to 90 mm that the observability summary did not flag. A
/// printer-style robot (three anchors low, one high) with every pose in the plane of the low
/// three: their cables run in that plane, so the readings barely see those anchors' heights.
/// The report names them among its weak directions (standard deviation above 10 times the
/// reading noise), and the heights' standard deviations cover their errors. With poses 20 cm
/// off the plane the heights are fixed.
#[test]
fn anchors_in_one_plane_with_poses_in_it_have_their_heights_named() {
    let corners = [
        [0.0, -0.9, 0.0],
        [0.8, 0.45, 0.0],
        [-0.8, 0.45, 0.0],
        [0.0, 0.0, 2.0],
    ];
    let nominal = Robot::from_anchors("printer", &corners)
        .expect("valid")
        .with_anchor_radius(0.05)
        .expect("valid");
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let installed: Vec<[f64; 3]> = corners
        .iter()
        .map(|a| a.map(|c| c + rng.random_range(-0.02..0.02)))
        .collect();
    let truth = Robot::from_anchors("installed", &installed).expect("valid");
    let low: Vec<Vector3<f64>> = truth.anchors().take(3).collect();
    let normal = (low[1] - low[0]).cross(&(low[2] - low[0])).normalize();
    let noise = 1e-4;
    let options = CalibrationOptions::default()
        .with_length_noise(noise)
        .expect("valid options");
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let in_plane: Vec<Vector3<f64>> = (0..40)
        .map(|_| {
            let p = Vector3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                0.0,
            );
            p - normal * (p - low[0]).dot(&normal)
        })
        .collect();
    let calibration = calibrate(&nominal, &measure(&truth, &in_plane, 3, noise, 1), &options)
        .expect("calibration");
    let mut named: Vec<Parameter> = calibration
        .weak_directions
        .iter()
        .flat_map(|w| w.parameters.clone())
        .collect();
    named.sort();
    named.dedup();
    for cable in 1..=3 {
        assert!(
            named.contains(&Parameter::Anchor { cable, axis: 2 }),
            "anchor {cable} z not named: {:?}",
            calibration.weak_directions
        );
    }
    assert!(
        calibration
            .weak_directions
            .iter()
            .all(|w| w.std > 10.0 * noise)
    );
    let heights = calibration
        .weak_directions
        .iter()
        .find(|w| {
            w.parameters == [Parameter::Anchor { cable: 3, axis: 2 }]
                || w.parameters.len() <= 3
                    && w.parameters
                        .iter()
                        .all(|p| matches!(p, Parameter::Anchor { axis: 2, .. }))
        })
        .expect("a direction of heights alone");
    for w in &calibration.weak_directions {
        println!(
            "in the plane: weakly determined {w}, std {:.1} mm",
            1e3 * w.std
        );
    }
    assert!(
        heights.std > 5e-3 && heights.std <= heights.prior_std,
        "{heights:?}"
    );
    for (i, (a, t)) in calibration
        .anchors
        .iter()
        .zip(truth.anchors())
        .take(3)
        .enumerate()
    {
        let s = calibration.anchor_std[i];
        assert!(
            s.z > 5e-3 && s.x < 1e-3 && s.y < 1e-3,
            "anchor {}: std {s}",
            i + 1
        );
        assert!(
            (a.z - t.z).abs() < 4.0 * s.z,
            "anchor {}: {} vs std {}",
            i + 1,
            a.z - t.z,
            s.z
        );
    }

    let off_plane: Vec<Vector3<f64>> = in_plane
        .iter()
        .enumerate()
        .map(|(k, p)| p + normal * (0.2 * (k % 3) as f64 - 0.2))
        .collect();
    let fixed = calibrate(
        &nominal,
        &measure(&truth, &off_plane, 3, noise, 1),
        &options,
    )
    .expect("calibration");
    for s in fixed.anchor_std.iter().take(3) {
        assert!(s.z < 2e-3, "std {s}");
    }
}

/// Issue 11, section 5: a Huber fit printed "chi-square per degree of freedom is inf" for
/// thresholds 1 to 10, and a failed one advised "or use a Huber loss". With one slipped
/// cable every threshold gives a finite chi-square of the inlier poses, the outlier flagged
/// and a good verdict; with the noise stated 5 times too small every threshold fails with a
/// finite chi-square and no advice to use the loss it used.
#[test]
fn huber_fits_test_a_finite_chi_square_at_every_threshold() {
    let nominal = dscr::robots::aras_cam();
    let truth = true_robot(&nominal, 3);
    let poses = marks_and_random(&nominal, 30, 3);
    let mut measurements = measure(&truth, &poses, 3, NOISE, 3);
    measurements[10].readings[1] += 0.05;
    for k in 1..=10 {
        let options = CalibrationOptions::default()
            .with_loss(Loss::Huber(k as f64))
            .expect("valid options");
        let robust = calibrate(&nominal, &measurements, &options).expect("robust calibration");
        assert_eq!(robust.outliers, vec![10], "huber {k}");
        let fit = robust.model_fit;
        // 120 readings less 3 per unknown pose, less 12 anchor coordinates, less the
        // outlier's 4 readings (of unknown position, so 1 degree of freedom).
        assert_eq!(fit.degrees_of_freedom, 120 - 3 * 27 - 12 - 1, "huber {k}");
        assert!(fit.chi_square.is_finite(), "huber {k}: {fit:?}");
        assert!((0.0..=1.0).contains(&fit.p_value), "huber {k}: {fit:?}");
        // A small threshold bounds the slipped cable's pull; a large one lets it pull up to
        // k standard deviations' worth, which the other poses' residuals show.
        if k <= 3 {
            assert_eq!(fit.verdict, FitVerdict::Good, "huber {k}: {fit:?}");
        }
        println!(
            "huber {k}: chi2 {:.1} for {} dof, p {:.2e}, {}",
            fit.chi_square,
            fit.degrees_of_freedom,
            fit.p_value,
            fit.verdict.name()
        );
        let understated = options
            .with_length_noise(NOISE / 5.0)
            .expect("valid options");
        let error = calibrate(&nominal, &measurements, &understated).expect_err("fails");
        let message = error.to_string();
        assert!(
            matches!(error, Error::CalibrationFailed { chi_square_per_dof, robust: true, .. } if chi_square_per_dof.is_finite() && chi_square_per_dof > 3.0),
            "huber {k}: {message}"
        );
        assert!(
            !message.contains("inf") && !message.contains("NaN"),
            "{message}"
        );
        assert!(!message.contains("Huber loss"), "{message}");
    }
}
