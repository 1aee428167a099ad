//! Self-calibration on the built-in ARAS-CAM: anchors installed with the paper's 5 % error,
//! random poses in the workspace, Gaussian reading noise; and on random robots.

mod common;

use dscr::calibration::{
    Calibration, CalibrationOptions, Loss, Measurement, calibrate, plan_calibration, plan_poses,
    predicted_fk_ratio,
};
use dscr::fk::{ForwardKinematics, LeastSquares, Nonlinear};
use dscr::sim::{AnchorError, spiral_path};
use dscr::{Error, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Reading noise of the simulated encoders (m).
const NOISE: f64 = 0.5e-3;

/// A true robot drawn from trial `seed`'s stream: the paper's 5 % installation error.
fn true_robot(nominal: &Robot, seed: u64) -> Robot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    AnchorError::Fraction(0.05)
        .draw(nominal, &mut rng)
        .expect("the 5 % model is valid")
}

/// Three reference marks spread over the workspace (m), in x, y and height, as a surveyor
/// would place them.
fn reference_marks(robot: &Robot) -> Vec<Vector3<f64>> {
    let w = robot.workspace_or_default();
    let c = w.centre();
    vec![
        Vector3::new(w.min.x, w.min.y, c.z),
        Vector3::new(w.max.x, w.min.y, w.max.z),
        Vector3::new(c.x, w.max.y, w.min.z),
    ]
}

/// `count` poses drawn uniformly from the workspace (m).
fn random_poses(robot: &Robot, count: usize, seed: u64) -> Vec<Vector3<f64>> {
    let w = robot.workspace_or_default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    (0..count)
        .map(|_| Vector3::from_fn(|k, _| rng.random_range(w.min[k]..w.max[k])))
        .collect()
}

/// The poses of `plan_calibration` (m): `count` of them, the first three the reference marks.
fn planned(robot: &Robot, count: usize, offsets: bool) -> Vec<Vector3<f64>> {
    let plan = plan_calibration(robot, count, 3, offsets).expect("a plan");
    assert_eq!(plan.marks, [0, 1, 2]);
    plan.poses
}

/// The reference marks, then `count - 3` random poses (m).
fn marks_and_random(robot: &Robot, count: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut poses = reference_marks(robot);
    poses.extend(random_poses(robot, count - 3, seed));
    poses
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
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xa015e);
    let normal = Normal::new(0.0, noise.max(f64::MIN_POSITIVE)).expect("noise is finite");
    poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let readings: Vec<f64> = truth
                .inverse_kinematics(p)
                .expect("poses are finite")
                .into_iter()
                .map(|l| {
                    if noise > 0.0 {
                        l + normal.sample(&mut rng)
                    } else {
                        l
                    }
                })
                .collect();
            Measurement {
                readings,
                known_position: (k < known).then_some(*p),
            }
        })
        .collect()
}

/// Largest anchor error (m) against the truth.
fn anchor_error(anchors: &[Vector3<f64>], truth: &Robot) -> f64 {
    anchors
        .iter()
        .zip(truth.anchors())
        .map(|(a, t)| (a - t).norm())
        .fold(0.0, f64::max)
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
    let options = CalibrationOptions {
        length_noise: 1e-9,
        ..CalibrationOptions::default()
    };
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
    let options = CalibrationOptions {
        estimate_offsets: true,
        ..CalibrationOptions::default()
    };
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
    let options = CalibrationOptions {
        loss: Loss::Huber(1.345),
        ..CalibrationOptions::default()
    };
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
        "measurement 5: 3 readings but the robot has 4 cables"
    );
    measurements[5].readings.push(f64::NAN);
    let error = calibrate(&nominal, &measurements, &CalibrationOptions::default()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "measurement 5, cable 4: reading NaN is not finite"
    );
    measurements[5].readings[3] = 5.0;
    let options = CalibrationOptions {
        length_noise: 0.0,
        ..CalibrationOptions::default()
    };
    let error = calibrate(&nominal, &measurements, &options).unwrap_err();
    assert_eq!(
        error.to_string(),
        "length_noise = 0 must be a finite number > 0"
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
            let options = CalibrationOptions {
                estimate_offsets: offsets,
                ..CalibrationOptions::default()
            };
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
        let anchors: Vec<[f64; 3]> = layout
            .anchors
            .iter()
            .zip(&errors)
            .map(|(a, e)| [a[0] + e[0] * span, a[1] + e[1] * span, a[2] + e[2] * span])
            .collect();
        let truth = Robot::from_anchors("installed", &anchors)?;
        let measurements = measure(&truth, &poses, 3, 0.0, 0);
        let options = CalibrationOptions {
            length_noise: 1e-9 * span,
            ..CalibrationOptions::default()
        };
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

/// The README's calibration figures: `cargo test --release -p dscr --test calibration --
/// --ignored --nocapture`. Per data model, over 200 trials: the largest anchor error (m) and
/// FK along the spiral over the noise floor, as median and maximum, and how many trials miss
/// the targets.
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
            let options = CalibrationOptions {
                estimate_offsets: offsets,
                ..CalibrationOptions::default()
            };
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
        let options = CalibrationOptions {
            length_noise: noise,
            loss: Loss::Huber(1.5),
            ..CalibrationOptions::default()
        };
        let result = calibrate(&nominal, &measurements, &options);
        assert!(
            matches!(
                result,
                Err(Error::InvalidSetting { .. } | Error::OutOfRange { .. })
            ),
            "noise {noise}: {:?}",
            result.map(|c| c.residual_rms)
        );
    }
    let mut huge = measurements.clone();
    huge[5].readings[2] = 1e300;
    let result = calibrate(&nominal, &huge, &CalibrationOptions::default());
    assert!(
        matches!(&result, Err(Error::OutOfRange { what, .. }) if what == "measurement 5, cable 3 reading"),
        "{:?}",
        result.map(|c| c.residual_rms)
    );
    let mut far = measurements;
    far[0].known_position = Some(Vector3::new(1e300, 0.0, -1.0));
    assert!(matches!(
        calibrate(&nominal, &far, &CalibrationOptions::default()),
        Err(Error::OutOfRange { .. })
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
    let options = CalibrationOptions {
        length_noise: 6.717,
        loss: Loss::Huber(1.345),
        max_iterations: 8,
        ..CalibrationOptions::default()
    };
    let result = calibrate(&nominal, &measurements, &options);
    assert!(
        matches!(result, Err(Error::CalibrationFailed { .. })),
        "{:?}",
        result.map(|c| (c.residual_rms, c.outliers))
    );
}
