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
