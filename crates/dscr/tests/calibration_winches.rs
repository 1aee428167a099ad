//! Calibration with the winch models: pulleys whose radius is estimated with the anchors,
//! spools whose radius is estimated from motor angles, and what the straight-cable model
//! leaves when the robot has pulleys.

mod common;

use dscr::calibration::{
    CalibrationOptions, FitVerdict, Measurement, calibrate, plan_calibration_for,
};
use dscr::testing::{self, largest_anchor_error as anchor_error};
use dscr::winch::{Pulley, Spool};
use dscr::{Cable, Error, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;

/// `robot` with a pulley of `radius` (m) about `axis` on every cable.
fn with_pulleys(robot: &Robot, radius: &[f64], axis: &[[f64; 3]]) -> Robot {
    let cables = robot
        .cables()
        .iter()
        .zip(radius.iter().zip(axis))
        .map(|(c, (&r, &a))| {
            c.clone()
                .with_pulley(Pulley::new(r, a).expect("a valid pulley"))
        })
        .collect();
    let robot_with = Robot::new(robot.name(), cables).expect("valid");
    match robot.workspace() {
        Some(w) => robot_with.with_workspace(*w).expect("below the anchors"),
        None => robot_with,
    }
}

/// The built-in robot with 30 mm pulleys (axis up) and a spool of radius `r0` (m), buildup
/// of a 1 mm line on a 20 mm wide spool, on every cable; each spool's reference length the
/// cable's length at the workspace's centre.
fn aras_cam_with_winches(r0: f64) -> Robot {
    let nominal = dscr::robots::aras_cam();
    let pulleys = with_pulleys(&nominal, &[0.03; 4], &[[0.0, 0.0, 1.0]; 4]);
    let centre = nominal.workspace_or_default().centre();
    let cables = pulleys
        .cables()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let length = pulleys.cable_path(i, &centre).expect("a path").length;
            let spool = Spool::new(r0, length)
                .and_then(|s| s.with_buildup(BUILDUP))
                .expect("a valid spool");
            c.clone().with_spool(spool)
        })
        .collect();
    Robot::new("winches", cables)
        .expect("valid")
        .with_workspace(nominal.workspace_or_default())
        .expect("below the anchors")
}

/// Buildup of a 1 mm line (area pi (0.5 mm)^2) on a 20 mm wide spool (m).
const BUILDUP: f64 = 0.25e-6 / 0.02;

/// `robot` with its anchors moved by `moves` (m) and its pulley and spool radii set to
/// `pulley` and `spool` (m) where given.
fn installed(
    robot: &Robot,
    moves: &[Vector3<f64>],
    pulley: Option<&[f64]>,
    spool: Option<f64>,
) -> Robot {
    let cables = robot
        .cables()
        .iter()
        .zip(moves)
        .enumerate()
        .map(|(i, (c, m))| {
            let mut cable = Cable {
                anchor: c.anchor + m,
                ..c.clone()
            };
            if let (Some(p), Some(r)) = (cable.pulley, pulley.and_then(|r| r.get(i))) {
                cable.pulley = Some(p.with_radius(*r).expect("a valid radius"));
            }
            if let (Some(s), Some(r)) = (cable.spool, spool) {
                cable.spool = Some(s.with_radius(r).expect("a valid radius"));
            }
            cable
        })
        .collect();
    let moved = Robot::new("installed", cables).expect("valid");
    match robot.workspace() {
        Some(w) => moved.with_workspace(*w).expect("below the anchors"),
        None => moved,
    }
}

/// Motor angles of `truth` at `poses` (degrees), the first `known` with their position.
fn motor_angles(truth: &Robot, poses: &[Vector3<f64>], known: usize) -> Vec<Measurement> {
    poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let angles = truth.motor_angles(p).expect("reachable");
            if k < known {
                Measurement::at(*p, angles)
            } else {
                Measurement::new(angles)
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// On random robots (4 to 6 cables, 2 m to 100 m) with a pulley on every cable (radius
    /// 5 mm to 0.3 m, any axis), anchors installed up to 3 % of the span off and every pulley
    /// radius up to 30 % off its nominal value, 30 poses of which 3 are known: exact readings
    /// give back the anchors and the radii.
    #[test]
    fn exact_readings_recover_anchors_and_pulley_radii_of_random_robots(
        (layout, poses, errors, radii, axes, factors) in common::layout_with(4..=6, common::Heights::Any).prop_flat_map(|l| {
            let n = l.anchors.len();
            let poses = proptest::collection::vec(common::position_below(&l, 0.3..0.8), 30);
            let errors = proptest::collection::vec(proptest::array::uniform3(-0.03f64..0.03), n);
            let radii = proptest::collection::vec(0.005f64..0.3, n);
            let axes = proptest::collection::vec(
                proptest::array::uniform3(-1.0f64..1.0).prop_filter("non-zero", |a| a.iter().map(|v| v * v).sum::<f64>() > 0.01),
                n,
            );
            let factors = proptest::collection::vec(0.7f64..1.3, n);
            (Just(l), poses, errors, radii, axes, factors)
        })
    ) {
        let span = layout.span();
        let nominal = with_pulleys(&layout.robot(), &radii, &axes).with_anchor_radius(0.05 * span)?;
        let moves: Vec<Vector3<f64>> = errors.iter().map(|e| Vector3::from(*e) * span).collect();
        let true_radii: Vec<f64> = radii.iter().zip(&factors).map(|(r, f)| r * f).collect();
        let truth = installed(&nominal, &moves, Some(&true_radii), None);
        let Ok(measurements) = testing::measure(&truth, &poses, 3, 0.0, 0) else {
            // A pose on a swivel axis or within a pulley: no reading to take.
            return Ok(());
        };
        let options = CalibrationOptions::default()
            .with_length_noise(1e-9 * span)?
            .with_estimate_pulley_radius(true);
        match calibrate(&nominal, &measurements, &options) {
            Ok(calibration) => {
                let error = anchor_error(&calibration.anchors, &truth);
                prop_assert!(error < 1e-6 * span, "anchor error {error} m on a {span} m robot");
                for (found, expected) in calibration.pulley_radii.iter().zip(&true_radii) {
                    let found = found.expect("every cable has a pulley");
                    prop_assert!((found - expected).abs() < 1e-6 * span, "radius {found} m, true {expected} m");
                }
                for (c, expected) in calibration.robot.cables().iter().zip(&true_radii) {
                    let found = c.pulley.expect("the pulleys are kept").radius();
                    prop_assert!((found - expected).abs() < 1e-6 * span);
                }
            }
            // Three random marks can be nearly collinear, and random axes can hide a radius
            // behind an anchor: then the data do not fix them, and saying so is right.
            Err(Error::DegeneratePoses { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

/// The built-in robot with spools of r0 = 30 mm (the true ones 30.3 mm) and pulleys, its
/// anchors installed off, read by motor angles at the poses planned for the spool radii:
/// the calibration gives back r0 and the anchors from exact angles, with the reference
/// lengths' corrections as the offsets.
#[test]
fn motor_angles_recover_the_spool_radii() {
    let nominal = aras_cam_with_winches(0.03);
    let options = CalibrationOptions::default()
        .with_motor_angles(true)
        .with_estimate_spool_radius(true)
        .with_estimate_offsets(true)
        .with_length_noise(1e-7)
        .expect("valid");
    let plan = plan_calibration_for(&nominal, 40, 3, &options).expect("a plan");
    let moves: Vec<Vector3<f64>> = (0..4)
        .map(|i| Vector3::new(0.04, -0.03, 0.02) * (i as f64 - 1.5))
        .collect();
    let truth = installed(&nominal, &moves, None, Some(0.0303));
    let measurements = motor_angles(&truth, &plan.poses, 3);
    let calibration = calibrate(&nominal, &measurements, &options).expect("a calibration");
    for (found, std) in calibration
        .spool_radii
        .iter()
        .zip(&calibration.spool_radius_std)
    {
        let found = found.expect("every cable has a spool");
        assert!(
            (found - 0.0303).abs() < 1e-8,
            "spool radius {found} m, true 0.0303 m"
        );
        assert!(*std > 0.0 && *std < 1e-6, "std {std} m");
    }
    assert!(anchor_error(&calibration.anchors, &truth) < 1e-6);
    // The calibrated robot reads the same lengths from the same angles as the truth.
    for (m, p) in measurements.iter().zip(&plan.poses) {
        let found = calibration
            .robot
            .readings_from_motor_angles(&m.readings)
            .expect("valid");
        let expected = calibration.robot.inverse_kinematics(p).expect("valid");
        for (f, e) in found.iter().zip(&expected) {
            assert!((f - e).abs() < 1e-6, "{f} against {e}");
        }
    }
}

/// The point of the model: a robot with 30 mm pulleys calibrated as if its cables were
/// straight leaves a misfit that no anchor can absorb; with the pulley model the same
/// readings fit.
#[test]
fn a_straight_model_of_a_pulley_robot_does_not_fit() {
    let straight = dscr::robots::aras_cam();
    let nominal = with_pulleys(&straight, &[0.03; 4], &[[0.0, 0.0, 1.0]; 4]);
    let options = CalibrationOptions::default().with_estimate_pulley_radius(true);
    let plan = plan_calibration_for(&nominal, 30, 3, &options).expect("a plan");
    let truth = installed(&nominal, &[Vector3::new(0.03, -0.02, 0.01); 4], None, None);
    let measurements =
        testing::measure(&truth, &plan.poses, 3, testing::READING_NOISE, 3).expect("reachable");
    match calibrate(&straight, &measurements, &CalibrationOptions::default()) {
        Ok(c) => assert_eq!(c.model_fit.verdict, FitVerdict::Poor, "{:?}", c.model_fit),
        Err(e) => assert!(matches!(e, Error::CalibrationFailed { .. }), "{e}"),
    }
    let with_model = calibrate(&nominal, &measurements, &options).expect("a calibration");
    assert_eq!(with_model.model_fit.verdict, FitVerdict::Good);
    for r in with_model.pulley_radii.iter().flatten() {
        assert!((r - 0.03).abs() < 5e-3, "radius {r} m");
    }
}

/// Winch parameters the robot lacks, or readings that cannot show them, are errors that say
/// what is missing.
#[test]
fn parameters_the_robot_lacks_are_errors_naming_what_is_missing() {
    let straight = dscr::robots::aras_cam();
    let measurements = testing::measure(
        &straight,
        &testing::random_poses(&straight, 10, 1),
        3,
        0.0,
        0,
    )
    .expect("reachable");
    let winches = aras_cam_with_winches(0.03);
    let default = CalibrationOptions::default();
    let cases = [
        (
            &straight,
            default.with_estimate_pulley_radius(true),
            "cannot estimate the pulley radii: no cable has a pulley ([cables.pulley])",
        ),
        (
            &straight,
            default
                .with_estimate_spool_radius(true)
                .with_motor_angles(true),
            "cable 1 has no [cables.spool] table: its motor angle cannot be turned into a length",
        ),
        (
            &straight,
            default.with_estimate_spool_radius(true),
            "cannot estimate the spool radii: not every cable has a spool ([cables.spool])",
        ),
        (
            &winches,
            default.with_estimate_spool_radius(true),
            "cannot estimate the spool radii: the readings are lengths; only motor angles show the spool radius",
        ),
    ];
    for (robot, options, message) in cases {
        assert_eq!(
            calibrate(robot, &measurements, &options)
                .unwrap_err()
                .to_string(),
            message
        );
        assert_eq!(
            plan_calibration_for(robot, 10, 3, &options)
                .unwrap_err()
                .to_string(),
            message
        );
    }
    // An angle that winds the spool below its core names its measurement and cable.
    let mut angles = motor_angles(&winches, &testing::random_poses(&winches, 10, 1), 3);
    angles[4].readings[2] = -1e7;
    let options = default.with_motor_angles(true);
    let error = calibrate(&winches, &angles, &options).unwrap_err();
    assert_eq!(error.measurement(), Some(4));
    assert!(
        error
            .to_string()
            .starts_with("measurement 5: cable 3: motor angle -10000000 degrees"),
        "{error}"
    );
}

/// `truth`'s anchors on `nominal`'s cables (their pulleys and spools): the robot as
/// installed with the nominal winches.
fn with_anchors_of(nominal: &Robot, truth: &Robot) -> Robot {
    let moves: Vec<Vector3<f64>> = truth
        .anchors()
        .zip(nominal.anchors())
        .map(|(t, a)| t - a)
        .collect();
    installed(nominal, &moves, None, None)
}

/// The readings (m) a robot gives at point `j` of a path, at a position (m).
type Reader<'a> = dyn Fn(&Robot, usize, &Vector3<f64>) -> Vec<f64> + 'a;

/// Mean FK error (m) along a 100-point spiral of `truth`'s workspace with `solver`, on the
/// readings `read` gives at each point (seeded by the point); points it rejects left out.
fn spiral_error(solver: &dyn dscr::fk::ForwardKinematics, truth: &Robot, read: &Reader) -> f64 {
    let path = dscr::sim::spiral_path(&truth.workspace_or_default(), 100);
    let (sum, count) = path
        .iter()
        .enumerate()
        .filter_map(|(j, p)| {
            solver
                .solve(&read(truth, j, p))
                .ok()
                .map(|s| (s.position - p).norm())
        })
        .fold((0.0, 0usize), |(sum, count), e| (sum + e, count + 1));
    sum / count.max(1) as f64
}

/// Median and largest of `values`.
fn median_max(values: &mut [f64]) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    (values[values.len() / 2], values[values.len() - 1])
}

/// The first finding: the built-in robot with 30 mm pulleys (axis up) on every cable,
/// anchors installed with the paper's 5 % error, 0.5 mm length noise, the planned run (30
/// poses, the plan's 3 marks): FK with the robot calibrated with the pulley model (radius
/// known, or estimated) against the noise floor (FK with the true robot on the same noisy
/// lengths), and with the robot calibrated as if the cables were straight.
#[test]
#[ignore = "a measurement that takes a few seconds in release; run it by name"]
fn measure_pulley_calibration_over_200_trials() {
    use dscr::fk::Nonlinear;
    let straight = dscr::robots::aras_cam();
    let nominal = with_pulleys(&straight, &[0.03; 4], &[[0.0, 0.0, 1.0]; 4]);
    let noisy = |seed: u64| {
        move |truth: &Robot, j: usize, p: &Vector3<f64>| {
            testing::measure(
                truth,
                &[*p],
                0,
                testing::READING_NOISE,
                seed ^ (j as u64 + 1) << 20,
            )
            .expect("reachable")
            .remove(0)
            .readings
        }
    };
    for (label, options) in [
        ("pulley model, radius known", CalibrationOptions::default()),
        (
            "pulley model, radius estimated",
            CalibrationOptions::default().with_estimate_pulley_radius(true),
        ),
    ] {
        let plan = plan_calibration_for(&nominal, 30, 3, &options).expect("a plan");
        let (mut ratios, mut straight_ratios, mut straight_mm, mut radius_err) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut failed, mut straight_failed) = (0, 0);
        let mut stated = Vec::new();
        for trial in 0..200 {
            let truth = with_anchors_of(
                &nominal,
                &testing::true_robot(&straight, trial).expect("valid"),
            );
            let measurements =
                testing::measure(&truth, &plan.poses, 3, testing::READING_NOISE, trial)
                    .expect("reachable");
            let read = noisy(trial);
            let floor = spiral_error(&Nonlinear::new(&truth).expect("valid"), &truth, &read);
            match calibrate(&nominal, &measurements, &options) {
                Ok(c) => {
                    let e = spiral_error(&Nonlinear::new(&c.robot).expect("valid"), &truth, &read);
                    ratios.push(e / floor);
                    for r in c.pulley_radii.iter().flatten() {
                        radius_err.push((r - 0.03).abs());
                    }
                }
                Err(_) => failed += 1,
            }
            // The straight model: its fit fails the noise model's test at 0.5 mm, so the
            // stated noise is doubled until it passes, as a user would have to.
            let mut noise = testing::READING_NOISE;
            let result = loop {
                let o = CalibrationOptions::default()
                    .with_length_noise(noise)
                    .expect("valid");
                match calibrate(&straight, &measurements, &o) {
                    Err(Error::CalibrationFailed { .. }) if noise < 0.1 => noise *= 2.0,
                    other => break other,
                }
            };
            match result {
                Ok(c) => {
                    let e = spiral_error(&Nonlinear::new(&c.robot).expect("valid"), &truth, &read);
                    straight_ratios.push(e / floor);
                    straight_mm.push(e * 1e3);
                    stated.push(noise * 1e3);
                    if noise > testing::READING_NOISE {
                        straight_failed += 1;
                    }
                }
                Err(_) => straight_failed += 1,
            }
        }
        let (r_med, r_max) = median_max(&mut ratios);
        let (s_med, s_max) = median_max(&mut straight_ratios);
        let (mm_med, mm_max) = median_max(&mut straight_mm);
        let rms =
            (straight_mm.iter().map(|v| v * v).sum::<f64>() / straight_mm.len() as f64).sqrt();
        let (noise_med, noise_max) = median_max(&mut stated);
        println!(
            "{label}: failed {failed}; FK/floor median {r_med:.2} max {r_max:.2}; radius error max {:.3} mm; straight model: {straight_failed} of 200 fail the noise test at 0.5 mm (passing at a stated noise of median {noise_med:.0} mm, max {noise_max:.0} mm), then FK/floor median {s_med:.2} max {s_max:.2}, FK error median {mm_med:.2} mm max {mm_max:.2} mm, RMS over the trials {rms:.2} mm",
            radius_err.iter().fold(0.0f64, |a, b| a.max(*b)) * 1e3
        );
    }
}

/// Counts per motor turn of the simulated encoder.
const COUNTS_PER_TURN: f64 = 4096.0;

/// `angle` (degrees) as the encoder reads it: rounded to its count.
fn quantised(angle: f64) -> f64 {
    let count = 360.0 / COUNTS_PER_TURN;
    (angle / count).round() * count
}

/// The second finding: the built-in robot with 30 mm pulleys and spools of nominal
/// r0 = 30 mm (buildup of a 1 mm line on a 20 mm wide spool), the true radii up to 2 % off
/// and the reference lengths up to 50 mm off (a relative encoder), anchors with the paper's
/// 5 % error; motor angles read by a 4096-count encoder (quantisation, a standard deviation of
/// 360 / 4096 / sqrt(12) = 0.0254 degrees, 13 um of cable on a 30 mm spool), the planned run of
/// 40 poses; calibrated with the spool radii and offsets estimated: the spool radius's
/// error, and FK (from the same quantised angles) against the noise floor.
#[test]
#[ignore = "a measurement that takes a few seconds in release; run it by name"]
fn measure_spool_calibration_over_200_trials() {
    let nominal = aras_cam_with_winches(0.03);
    let angle_std = 360.0 / COUNTS_PER_TURN / 12f64.sqrt();
    let noise = 0.03 * angle_std.to_radians();
    for (label, offsets, marks) in [
        (
            "relative encoders (offsets estimated), the plan's 3 marks",
            true,
            3,
        ),
        ("relative encoders (offsets estimated), 10 marks", true, 10),
        (
            "reference lengths known (homed), the plan's 3 marks",
            false,
            3,
        ),
    ] {
        spool_trials(&nominal, label, offsets, marks, noise, angle_std);
    }
}

/// 200 trials of [`measure_spool_calibration_over_200_trials`]: offsets estimated when
/// `offsets` (the true reference lengths then up to 50 mm off), `marks` of the 40 planned poses
/// reference marks, length noise `noise` (m) stated for angles of `angle_std` (degrees).
fn spool_trials(
    nominal: &Robot,
    label: &str,
    offsets: bool,
    marks: usize,
    noise: f64,
    angle_std: f64,
) {
    use dscr::fk::Nonlinear;
    let options = CalibrationOptions::default()
        .with_motor_angles(true)
        .with_estimate_spool_radius(true)
        .with_estimate_offsets(offsets)
        .with_length_noise(noise)
        .expect("valid");
    let plan = plan_calibration_for(nominal, 40, marks, &options).expect("a plan");
    let read = |robot: &Robot, _: usize, p: &Vector3<f64>| {
        let angles: Vec<f64> = robot
            .motor_angles(p)
            .expect("reachable")
            .into_iter()
            .map(quantised)
            .collect();
        robot.readings_from_motor_angles(&angles).expect("valid")
    };
    let (mut ratios, mut radius_share) = (Vec::new(), Vec::new());
    let mut failed = 0;
    let mut weak = 0;
    for trial in 0..200 {
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(trial);
        let anchors = with_anchors_of(
            nominal,
            &testing::true_robot(&dscr::robots::aras_cam(), trial).expect("valid"),
        );
        let cables = anchors
            .cables()
            .iter()
            .map(|c| {
                let s = c.spool.expect("a spool");
                let r0 = 0.03 * (1.0 + rand::RngExt::random_range(&mut rng, -0.02..0.02));
                let shift = rand::RngExt::random_range(&mut rng, -0.05..0.05);
                let reference = s.reference_length() + if offsets { shift } else { 0.0 };
                let spool = s
                    .with_radius(r0)
                    .and_then(|s| s.with_reference_length(reference))
                    .expect("valid");
                c.clone().with_spool(spool)
            })
            .collect();
        let truth = Robot::new("true", cables)
            .expect("valid")
            .with_workspace(nominal.workspace_or_default())
            .expect("below the anchors");
        let measurements: Vec<Measurement> = motor_angles(&truth, &plan.poses, marks)
            .into_iter()
            .map(|m| Measurement {
                readings: m.readings.into_iter().map(quantised).collect(),
                ..m
            })
            .collect();
        let floor = spiral_error(&Nonlinear::new(&truth).expect("valid"), &truth, &read);
        match calibrate(nominal, &measurements, &options) {
            Ok(c) => {
                // FK from the angles the truth's encoders read, through the calibrated spools.
                let e = spiral_error(
                    &Nonlinear::new(&c.robot).expect("valid"),
                    &truth,
                    &|t: &Robot, j, p| {
                        let angles: Vec<f64> = t
                            .motor_angles(p)
                            .expect("reachable")
                            .into_iter()
                            .map(quantised)
                            .collect();
                        let _ = j;
                        c.robot.readings_from_motor_angles(&angles).expect("valid")
                    },
                );
                ratios.push(e / floor);
                for (found, t) in c.spool_radii.iter().flatten().zip(truth.cables()) {
                    let expected = t.spool.expect("a spool").radius();
                    radius_share.push((found - expected).abs() / expected);
                }
                weak += c
                    .weak_directions
                    .iter()
                    .filter(|w| w.angle_span.is_some())
                    .count();
            }
            Err(e) => {
                failed += 1;
                println!("trial {trial}: {e}");
            }
        }
    }
    let (r_med, r_max) = median_max(&mut ratios);
    let (s_med, s_max) = median_max(&mut radius_share);
    println!(
        "{label}, {COUNTS_PER_TURN} counts per turn ({angle_std:.4} degrees, {:.1} um of cable): failed {failed}; spool radius error median {:.4} % max {:.4} %; FK/floor median {r_med:.2} max {r_max:.2} (the plan predicts {:.2}); weak spool radii flagged {weak}",
        noise * 1e6,
        s_med * 100.0,
        s_max * 100.0,
        (1.0 + plan.predicted_fk_ratio.powi(2)).sqrt()
    );
}

/// Poses close together turn the spools through a small angle: a spool radius, its cable's
/// offset and its anchor then trade against each other, and the error says so, with the angle
/// span each cable's poses cover and what would fix it.
#[test]
fn a_small_angle_span_is_degenerate_and_says_why() {
    let nominal = aras_cam_with_winches(0.03);
    let centre = nominal.workspace_or_default().centre();
    let poses: Vec<Vector3<f64>> = (0..30)
        .map(|k| {
            let t = k as f64;
            centre + Vector3::new((0.7 * t).sin(), (1.3 * t).cos(), (0.37 * t).sin()) * 0.3
        })
        .collect();
    let measurements = motor_angles(&nominal, &poses, 3);
    let options = CalibrationOptions::default()
        .with_motor_angles(true)
        .with_estimate_spool_radius(true)
        .with_estimate_offsets(true)
        .with_length_noise(2e-3)
        .expect("valid");
    let Err(Error::DegeneratePoses { advice, .. }) = calibrate(&nominal, &measurements, &options)
    else {
        panic!("degenerate poses expected");
    };
    assert!(
        advice.starts_with("a spool radius, its cable's offset and its anchor act on the readings almost alike unless the motor angles span a wide range (here "),
        "{advice}"
    );
    assert!(
        advice.contains("degrees for cables 1..4): add reference marks"),
        "{advice}"
    );
}
