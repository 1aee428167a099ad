//! Inverse kinematics with sagging, stretching cables ([`dscr::sag::SagModel::inverse_kinematics`]):
//! the state it finds holds the platform (equilibrium to round-off, each catenary through its
//! span, checked by the catenary's own forward profile), its horizontal forces follow the
//! criterion (a common multiple of the least-norm chord tensions' horizontal parts, computed
//! here where no limit is active), weightless cables give the straight statics with Hooke's
//! law, and the sag forward kinematics brings its readings back to the pose, on random robots.

mod common;

use common::sag_robot;
use dscr::catenary::ElasticCatenary;
use dscr::sag::{SagCable, SagModel};
use dscr::{Error, Platform, Robot, TensionLimits};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

/// The least-norm tensions `U^T (U U^T)^-1 (W z)` for unit directions `u` (the distribution
/// when no limit is active).
fn least_norm(u: &[Vector3<f64>], weight: f64) -> Option<Vec<f64>> {
    let gram: Matrix3<f64> = u.iter().map(|u| u * u.transpose()).sum();
    let y = gram.try_inverse()? * Vector3::new(0.0, 0.0, weight);
    Some(u.iter().map(|u| u.dot(&y)).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn the_state_holds_the_platform_and_the_forward_kinematics_finds_the_pose(
        (cables, weight, p, r) in sag_robot(0.4)
    ) {
        let model = SagModel::new(&cables, weight).unwrap();
        let pose = match model.inverse_kinematics(&p) {
            Ok(pose) => pose,
            // A pose where some cable would go slack has no state: said, not solved.
            Err(Error::NoTensionDistribution { .. }) => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        };
        let scale = weight + cables.iter().map(|c| c.weight * (c.exit - p).norm()).sum::<f64>();
        // Equilibrium: the cables' pulls and the weight cancel.
        let mut net = Vector3::new(0.0, 0.0, -weight);
        for ((cable, f), l0) in cables.iter().zip(pose.forces()).zip(pose.unstrained_lengths()) {
            let d = p - cable.exit;
            let e = Vector3::new(d.x, d.y, 0.0) / d.x.hypot(d.y);
            let pull = Vector3::new(0.0, 0.0, f.vertical) - e * f.horizontal;
            net += pull;
            // The catenary with these forces and this length reaches the end effector.
            let profile = ElasticCatenary::new(cable.weight, cable.ea)
                .unwrap()
                .profile(*f, *l0)
                .unwrap();
            let span = profile.span();
            prop_assert!((span.horizontal - d.x.hypot(d.y)).abs() <= 1e-11 * r, "{span:?} vs {d}");
            prop_assert!((span.height + d.z).abs() <= 1e-11 * r, "{span:?} vs {d}");
        }
        prop_assert!(net.norm() <= 1e-10 * scale, "net force {net} N");
        // The criterion: the horizontal forces are a common multiple of those of the
        // least-norm tensions along the chords holding the platform and half of each cable
        // (where no limit is active).
        let chords: Vec<Vector3<f64>> = cables.iter().map(|c| (c.exit - p).normalize()).collect();
        let carried = weight + cables.iter().map(|c| 0.5 * c.weight * (c.exit - p).norm()).sum::<f64>();
        if let Some(t) = least_norm(&chords, carried)
            && t.iter().all(|&t| t > TensionLimits::DEFAULT_MIN + 1e-6 * scale)
        {
            let h0: Vec<f64> = t.iter().zip(&chords).map(|(t, u)| t * u.x.hypot(u.y)).collect();
            let s = pose.forces()[0].horizontal / h0[0];
            for (f, h0) in pose.forces().iter().zip(&h0) {
                prop_assert!((f.horizontal - s * h0).abs() <= 1e-9 * scale, "{} vs {}", f.horizontal, s * h0);
            }
        }
        // The sag forward kinematics of the readings, from 1 % of the size away.
        let start = p + Vector3::new(0.006, -0.005, 0.007) * r;
        let found = model.solve(pose.readings(), &start).unwrap();
        prop_assert!((found.position - p).norm() <= 1e-9 * r, "{} m off", (found.position - p).norm());
    }
}

#[test]
fn weightless_cables_give_the_straight_statics_and_hookes_law() {
    let robot = dscr::robots::aras_cam().with_platform(Platform::new(2.0).unwrap());
    let ea = 200e3;
    let cables: Vec<SagCable> = robot
        .anchors()
        .map(|exit| SagCable {
            exit,
            ea,
            weight: 0.0,
        })
        .collect();
    let model = SagModel::new(&cables, 2.0 * dscr::STANDARD_GRAVITY).unwrap();
    for p in [
        Vector3::new(0.0, 0.0, -2.0),
        Vector3::new(1.5, -1.0, -3.0),
        Vector3::new(-3.0, 2.0, -0.8),
    ] {
        let pose = model.inverse_kinematics(&p).unwrap();
        let statics = robot.tension_distribution(&p).unwrap();
        for ((t, expected), (l0, a)) in pose
            .tensions()
            .iter()
            .zip(statics.tensions())
            .zip(pose.unstrained_lengths().iter().zip(robot.anchors()))
        {
            assert!((t - expected).abs() <= 1e-9 * expected, "{t} vs {expected}");
            let chord = (p - a).norm();
            let hooke = chord / (1.0 + expected / ea);
            assert!((l0 - hooke).abs() <= 1e-12 * chord, "{l0} vs {hooke}");
        }
    }
}

#[test]
fn the_built_in_robot_with_sag_and_its_errors() {
    let robot = dscr::robots::aras_cam();
    let cables: Vec<SagCable> = robot
        .anchors()
        .map(|exit| SagCable {
            exit,
            ea: 200e3,
            weight: 0.015 * 9.81,
        })
        .collect();
    let model = SagModel::new(&cables, 2.0 * 9.81).unwrap();
    // Mid-workspace the unstrained lengths stay within a centimetre of the chords (stretch
    // shortens them, sag lengthens them).
    let p = Vector3::new(0.5, 1.0, -2.5);
    let pose = model.inverse_kinematics(&p).unwrap();
    let chords: Vec<f64> = robot.anchors().map(|a| (p - a).norm()).collect();
    for (l0, chord) in pose.unstrained_lengths().iter().zip(&chords) {
        assert!((l0 - chord).abs() < 0.01, "{l0} vs {chord}");
    }
    assert!(pose.margin > 0.0 && pose.iterations < 30, "{pose:?}");
    // Outside the anchors' footprint a cable would have to push.
    let outside = model.inverse_kinematics(&Vector3::new(6.0, 0.0, -2.0));
    assert!(
        matches!(outside, Err(Error::NoTensionDistribution { .. })),
        "{outside:?}"
    );
    let nan = model.inverse_kinematics(&Vector3::new(f64::NAN, 0.0, -2.0));
    assert!(
        matches!(nan, Err(Error::NonFinitePosition { .. })),
        "{nan:?}"
    );
}

#[test]
fn the_robots_sag_model_comes_from_its_file() {
    let text = dscr::robots::aras_cam().to_toml_string();
    // No [platform], no cable materials: no sag model.
    let plain = Robot::from_toml_str(&text).unwrap();
    assert!(SagModel::for_robot(&plain).unwrap().is_none());
    let with_mass = format!("{text}\n[platform]\nmass = 2.0\n");
    let robot = Robot::from_toml_str(&with_mass).unwrap();
    assert!(SagModel::for_robot(&robot).unwrap().is_none());
    // Every cable steel: a model whose weights are the mass per metre in the robot's gravity.
    let steel = with_mass
        .replace(
            "[[cables]]\n",
            "[[cables]]\nea = 200000.0\nmass_per_length = 0.015\n",
        )
        .replace("length_offset = 0.0", "length_offset = 0.25");
    let robot = Robot::from_toml_str(&steel).unwrap();
    let model = SagModel::for_robot(&robot).unwrap().unwrap();
    assert_eq!(model.cable_count(), 4);
    assert!((model.platform_weight() - 2.0 * 9.81).abs() < 1e-12);
    for cable in model.cables() {
        assert_eq!(cable.ea(), 200e3);
        assert!((cable.weight() - 0.015 * 9.81).abs() < 1e-15);
    }
    // The readings carry the encoders' offsets.
    let pose = model
        .inverse_kinematics(&Vector3::new(0.0, 0.0, -2.0))
        .unwrap();
    for (reading, l0) in pose.readings().iter().zip(pose.unstrained_lengths()) {
        assert_eq!(*reading, l0 + 0.25);
    }
    // One cable without a material among sagging ones is straight and inextensible: the
    // inverse kinematics gives it its chord, the forward kinematics refuses it, naming it.
    let one_rigid = with_mass.replacen(
        "[[cables]]\n",
        "[[cables]]\nea = 200000.0\nmass_per_length = 0.015\n",
        3,
    );
    let robot = Robot::from_toml_str(&one_rigid).unwrap();
    let model = SagModel::for_robot(&robot).unwrap().unwrap();
    let p = Vector3::new(0.5, -1.0, -2.0);
    let pose = model.inverse_kinematics(&p).unwrap();
    let chord = (p - Vector3::new(4.0, -3.0, 0.0)).norm();
    assert!((pose.unstrained_lengths()[3] - chord).abs() <= 1e-12 * chord);
    let e = model.solve(pose.readings(), &p).unwrap_err();
    assert!(matches!(e, Error::RigidCable { cable: 4 }), "{e}");
}
