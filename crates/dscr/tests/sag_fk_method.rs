//! The sag forward kinematics as a method ([`dscr::fk::Sag`], `Method::Sag`): on random robots
//! built as robot files describe them (a platform, cable materials, length offsets), the
//! readings of the sag inverse kinematics at a random pose give the pose back to round-off
//! with residuals at round-off, and the straight-cable methods on the same readings say that
//! they ignore the sag.

use dscr::fk::{FkOptions, ForwardKinematics, Method, Sag, Warning};
use dscr::sag::SagModel;
use dscr::{Cable, CableMaterial, Error, Platform, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A random robot: 3 to 8 anchors around a circle of radius `r` (3 to 30 m) at heights up to
/// 0.3 r, each with a length offset of up to 5 cm, an EA of 1e4 to 1e7 N and a mass of 0 to
/// 0.1 kg/m; a platform of 0.5 to 30 kg; and a pose below and inside the anchors.
fn robot() -> impl Strategy<Value = (Robot, Vector3<f64>, f64)> {
    (3usize..=8, 3.0..30.0f64, 0.5..30.0f64).prop_flat_map(|(n, r, mass)| {
        (
            proptest::collection::vec(
                (
                    -0.3..0.3f64,
                    0.0..0.3f64,
                    0.0..0.1f64,
                    4.0..7.0f64,
                    -0.05..0.05f64,
                ),
                n,
            ),
            (-0.4..0.4f64, -0.4..0.4f64, 0.2..1.0f64),
            Just((r, mass)),
        )
            .prop_map(move |(per_cable, (px, py, depth), (r, mass))| {
                let cables: Vec<Cable> = per_cable
                    .iter()
                    .enumerate()
                    .map(|(k, &(jitter, height, kg_per_m, log_ea, offset))| {
                        let angle = (k as f64 + jitter) * std::f64::consts::TAU / n as f64;
                        let material = CableMaterial::default()
                            .with_ea(10f64.powf(log_ea))
                            .and_then(|m| m.with_mass_per_length(kg_per_m))
                            .expect("valid material");
                        Cable::new([r * angle.cos(), r * angle.sin(), height * r])
                            .with_material(material)
                            .with_length_offset(offset)
                    })
                    .collect();
                let robot = Robot::new("random", cables)
                    .expect("a valid robot")
                    .with_platform(Platform::new(mass).expect("a valid mass"));
                (robot, Vector3::new(px * r, py * r, -depth * r), r)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn sag_recovers_the_pose_of_sag_readings_and_the_straight_methods_warn(
        (robot, p, r) in robot()
    ) {
        let model = SagModel::for_robot(&robot).unwrap().expect("a sagging robot");
        let pose = match model.inverse_kinematics(&p) {
            Ok(pose) => pose,
            // A pose where some cable would go slack has no readings.
            Err(Error::NoTensionDistribution { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        let readings = pose.readings();
        // The readings are the unstrained lengths plus the offsets, not the chords.
        for ((reading, cable), l0) in readings.iter().zip(robot.cables()).zip(pose.unstrained_lengths()) {
            prop_assert_eq!(*reading, l0 + cable.length_offset);
        }
        let options = FkOptions::for_robot(&robot);
        let sag = Method::Sag.solver(&robot, options).unwrap();
        let solution = sag.solve(readings).unwrap();
        prop_assert!(solution.converged, "{solution:?}");
        prop_assert_eq!(solution.method, Method::Sag);
        let error = (solution.position - p).norm();
        prop_assert!(error <= 1e-9 * r, "{error} m off: {solution:?}");
        prop_assert!(solution.residual_rms <= 1e-11 * r, "{solution:?}");
        prop_assert!(solution.residual_max <= 1e-10 * r, "{solution:?}");
        prop_assert!(!solution.warnings.contains(Warning::StraightCableModel));
        prop_assert!(!solution.warnings.contains(Warning::NotConverged));
        // The check for other equilibria keeps the position it reached first.
        let checked = Method::Sag
            .solver(&robot, options.with_equilibrium_check(true))
            .unwrap()
            .solve(readings)
            .unwrap();
        prop_assert!((checked.position - p).norm() <= 1e-9 * r, "{checked:?}");
        prop_assert!(checked.iterations >= solution.iterations);
        // Warm from a point 1 % of the size away, as a tracker starts.
        let near = sag.solve_near(readings, &(p + Vector3::new(0.01, -0.01, 0.01) * r)).unwrap();
        prop_assert!((near.position - p).norm() <= 1e-9 * r, "{near:?}");
        // The straight-cable methods ignore the sag: each solution they find says so (or
        // they find the readings inconsistent with straight cables).
        for method in [Method::Nonlinear, Method::LeastSquares] {
            match method.solver(&robot, options).unwrap().solve(readings) {
                Ok(straight) => prop_assert!(
                    straight.warnings.contains(Warning::StraightCableModel),
                    "{method}: {straight:?}"
                ),
                Err(Error::InconsistentLengths { .. }) => {}
                Err(e) => return Err(TestCaseError::fail(format!("{method}: {e}"))),
            }
        }
    }
}

/// A robot without a platform or without cable materials is refused by the method, naming
/// what its robot file lacks.
#[test]
fn sag_names_the_missing_robot_file_keys() {
    let steel = CableMaterial::default()
        .with_ea(2e5)
        .unwrap()
        .with_mass_per_length(0.015)
        .unwrap();
    let bare = dscr::robots::aras_cam();
    let heavy = Robot::new(
        "steel",
        bare.cables()
            .iter()
            .map(|c| c.clone().with_material(steel))
            .collect(),
    )
    .unwrap();
    let loaded = bare.clone().with_platform(Platform::new(2.0).unwrap());
    let keys = "the cables' `ea` (N) and `mass_per_length` (kg/m) or `weight` (N/m)";
    for (robot, missing) in [
        (
            &bare,
            "`[platform] mass` (kg) and the cables' `ea` (N) and `mass_per_length` (kg/m) or `weight` (N/m)",
        ),
        (&heavy, "`[platform] mass` (kg)"),
        (&loaded, keys),
    ] {
        let error = Sag::new(robot).unwrap_err();
        assert_eq!(error, Error::SagModelMissing { missing });
        assert_eq!(
            error.to_string(),
            format!(
                "method sag needs {missing} in the robot file (the sag model is the platform's \
                 weight held by cables that sag and stretch)"
            )
        );
    }
    // A robot with a platform alone is the straight cables': no warning there.
    let options = FkOptions::for_robot(&loaded);
    let lengths = loaded
        .inverse_kinematics(&Vector3::new(0.5, 1.0, -2.0))
        .unwrap();
    for method in Method::STRAIGHT_CABLE {
        let solution = method
            .solver(&loaded, options)
            .unwrap()
            .solve(&lengths)
            .unwrap();
        assert!(
            !solution.warnings.contains(Warning::StraightCableModel),
            "{method}"
        );
    }
}

/// Bad readings are refused as by the other methods, naming the cable.
#[test]
fn sag_refuses_bad_readings_naming_the_cable() {
    let steel = CableMaterial::default()
        .with_ea(2e5)
        .unwrap()
        .with_mass_per_length(0.015)
        .unwrap();
    let robot = Robot::new(
        "steel",
        dscr::robots::aras_cam()
            .cables()
            .iter()
            .map(|c| c.clone().with_material(steel).with_length_offset(0.1))
            .collect(),
    )
    .unwrap()
    .with_platform(Platform::new(2.0).unwrap());
    let sag = Sag::new(&robot).unwrap();
    assert_eq!(
        sag.solve(&[5.0; 3]).unwrap_err(),
        Error::CableCount {
            expected: 4,
            found: 3
        }
    );
    assert_eq!(
        sag.solve(&[5.0, 5.0, 0.1, 5.0]).unwrap_err(),
        Error::InvalidCableLength {
            cable: 3,
            reading: 0.1,
            offset: 0.1
        }
    );
    assert!(matches!(
        sag.solve(&[5.0, f64::NAN, 5.0, 5.0]),
        Err(Error::InvalidCableLength { cable: 2, .. })
    ));
}

/// On the built-in robot with a 2 kg camera on 2 mm steel cable, every pose of a grid over its
/// workspace box is recovered to round-off from its sag readings, and the check for other
/// equilibria (six extra starts) finds none, and the straight cables are 0.1 mm to a few cm off.
#[test]
fn the_steel_camera_robot_is_recovered_over_its_workspace() {
    let steel = CableMaterial::default()
        .with_ea(2e5)
        .unwrap()
        .with_mass_per_length(0.015)
        .unwrap();
    let builtin = dscr::robots::aras_cam();
    let robot = Robot::new(
        "steel",
        builtin
            .cables()
            .iter()
            .map(|c| c.clone().with_material(steel))
            .collect(),
    )
    .unwrap()
    .with_platform(Platform::new(2.0).unwrap());
    let model = SagModel::for_robot(&robot).unwrap().unwrap();
    let options = FkOptions::for_robot(&robot);
    let sag = Method::Sag
        .solver(&robot, options.with_equilibrium_check(true))
        .unwrap();
    let straight = Method::Nonlinear.solver(&robot, options).unwrap();
    let w = builtin.workspace_or_default();
    let mut poses = 0;
    let mut offs: Vec<(f64, Vector3<f64>)> = Vec::new();
    for i in 0..=8 {
        for j in 0..=6 {
            for k in 0..=4 {
                let t = Vector3::new(i as f64 / 8.0, j as f64 / 6.0, k as f64 / 4.0);
                let p = w.min + (w.max - w.min).component_mul(&t);
                let Ok(pose) = model.inverse_kinematics(&p) else {
                    continue;
                };
                poses += 1;
                let solution = sag.solve(pose.readings()).unwrap();
                assert!((solution.position - p).norm() < 1e-9, "{p}: {solution:?}");
                assert!(
                    !solution.warnings.contains(Warning::OtherEquilibrium),
                    "{p}: {solution:?}"
                );
                if let Ok(s) = straight.solve(pose.readings()) {
                    offs.push(((s.position - p).norm(), p));
                }
            }
        }
    }
    assert!(poses > 250, "{poses} poses");
    offs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let quantile = |q: f64| offs[((offs.len() - 1) as f64 * q) as usize];
    eprintln!(
        "{poses} poses, straight-cable error: min {:?}, median {:?}, p90 {:?}, max {:?}",
        quantile(0.0),
        quantile(0.5),
        quantile(0.9),
        quantile(1.0)
    );
    assert!(quantile(0.0).0 > 1e-4);
    assert!(quantile(1.0).0 < 0.5);
}

/// Regression (13 of `dscr bench`'s 10,000 poses): near the workspace's low-tension corners the
/// straight cables miss the sag readings by more than their consistency limit (1 cm), the
/// straight `nonlinear` rejects them, and the sag solve had started from its far best fit and
/// not converged. The start now takes the straight cables' fit whatever its residuals.
#[test]
fn readings_the_straight_cables_call_inconsistent_are_solved() {
    let steel = CableMaterial::default()
        .with_ea(2e5)
        .unwrap()
        .with_mass_per_length(0.015)
        .unwrap();
    let robot = Robot::new(
        "steel",
        dscr::robots::aras_cam()
            .cables()
            .iter()
            .map(|c| c.clone().with_material(steel))
            .collect(),
    )
    .unwrap()
    .with_platform(Platform::new(2.0).unwrap());
    let model = SagModel::for_robot(&robot).unwrap().unwrap();
    let options = FkOptions::for_robot(&robot);
    for p in [
        Vector3::new(2.444096910092064, 1.877363246489625, -2.7293261186996114),
        Vector3::new(2.5248161992969376, -2.2484830356935026, -2.6229666570757346),
    ] {
        let pose = model.inverse_kinematics(&p).unwrap();
        assert!(matches!(
            Method::Nonlinear
                .solver(&robot, options)
                .unwrap()
                .solve(pose.readings()),
            Err(Error::InconsistentLengths { .. })
        ));
        let solution = Sag::new(&robot).unwrap().solve(pose.readings()).unwrap();
        assert!(solution.converged, "{solution:?}");
        assert!((solution.position - p).norm() < 1e-9, "{solution:?}");
        assert!(solution.iterations < 10, "{solution:?}");
    }
}
