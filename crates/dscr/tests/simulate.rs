//! The simulation of the paper's Section V: the anchor-error model, the spiral path, the runs
//! of every method, the statistics and the errors.

use std::sync::atomic::{AtomicUsize, Ordering};

use dscr::fk::{FkOptions, ForwardKinematics, Geometric};
use dscr::sim::{
    AnchorError, Estimator, MethodRun, SimConfig, SimRun, simulate, simulate_trials, spiral_path,
};
use dscr::{Error, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A short spiral through ARAS-CAM's workspace: fast in debug builds.
fn short_path(robot: &Robot) -> Vec<Vector3<f64>> {
    spiral_path(&robot.workspace_or_default(), 20)
}

fn method<'a>(run: &'a SimRun, name: &str) -> &'a MethodRun {
    run.methods
        .iter()
        .find(|m| m.name() == name)
        .unwrap_or_else(|| panic!("no method {name}"))
}

fn exact_config() -> SimConfig {
    SimConfig::default()
        .with_anchor_error(AnchorError::Bound(0.0))
        .expect("no error is a valid model")
}

#[test]
fn anchor_error_bounds_and_radius_by_hand_on_aras_cam() {
    let robot = dscr::robots::aras_cam();
    // Every corner of the 8 m x 6 m rectangle is 5 m from its centre: 5 % of it is 0.25 m.
    let five_percent = AnchorError::Fraction(0.05);
    assert_eq!(AnchorError::default(), five_percent);
    for b in five_percent.bounds(&robot) {
        assert!((b - 0.25).abs() < 1e-15, "{b}");
    }
    assert!((five_percent.radius(&robot) - 0.25 * 3f64.sqrt()).abs() < 1e-15);
    assert_eq!(AnchorError::Bound(0.1).bounds(&robot), vec![0.1; 4]);
    assert_eq!(AnchorError::Bound(0.1).radius(&robot), 0.1 * 3f64.sqrt());
    assert_eq!(AnchorError::Bound(0.0).radius(&robot), 0.0);
}

#[test]
fn fraction_uses_the_horizontal_distance_from_the_centroid() {
    // Heights differ, so a 3-D distance would not give these bounds.
    let robot = Robot::from_anchors(
        "uneven",
        &[
            [0.0, 0.0, 1.0],
            [4.0, 0.0, 5.0],
            [0.0, 4.0, 3.0],
            [4.0, 4.0, 7.0],
        ],
    )
    .expect("valid layout");
    let bounds = AnchorError::Fraction(0.1).bounds(&robot);
    for b in bounds {
        assert!((b - 0.1 * 8f64.sqrt()).abs() < 1e-15, "{b}");
    }
}

proptest! {
    #[test]
    fn drawn_anchors_lie_within_their_bounds(seed in any::<u64>(), fraction in 0.0..0.2f64) {
        let nominal = dscr::robots::aras_cam();
        let error = AnchorError::Fraction(fraction);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let truth = error.draw(&nominal, &mut rng).expect("a small error keeps the layout valid");
        prop_assert_eq!(truth.name(), nominal.name());
        prop_assert_eq!(truth.workspace(), nominal.workspace());
        prop_assert_eq!(truth.anchor_radius(), nominal.anchor_radius());
        let bounds = error.bounds(&nominal);
        for ((t, n), b) in truth.cables().iter().zip(nominal.cables()).zip(bounds) {
            prop_assert_eq!(t.length_offset, n.length_offset);
            for k in 0..3 {
                prop_assert!((t.anchor[k] - n.anchor[k]).abs() <= b);
            }
            prop_assert!((t.anchor - n.anchor).norm() <= error.radius(&nominal));
        }
    }
}

#[test]
fn same_seed_and_trial_give_the_same_run() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let config = SimConfig::default()
        .with_length_noise(0.002)
        .expect("a valid noise");
    let first = simulate(&robot, &path, &config, 3).expect("runs");
    let second = simulate(&robot, &path, &config, 3).expect("runs");
    // Debug text compares NaN errors (failed points) as equal too.
    assert_eq!(format!("{first:?}"), format!("{second:?}"));
    assert_eq!(
        first
            .methods
            .iter()
            .map(|m| m.estimator)
            .collect::<Vec<_>>(),
        Estimator::ALL
    );

    let other_trial = simulate(&robot, &path, &config, 4).expect("runs");
    assert_ne!(other_trial.true_robot.cables(), first.true_robot.cables());
    assert_ne!(other_trial.readings, first.readings);
    let other_seed = config.clone().with_seed(2);
    let other = simulate(&robot, &path, &other_seed, 3).expect("runs");
    assert_ne!(other.true_robot.cables(), first.true_robot.cables());
}

#[test]
fn without_anchor_error_or_noise_the_point_methods_are_exact() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let run = simulate(&robot, &path, &exact_config(), 0).expect("runs");
    assert_eq!(run.true_robot.cables(), robot.cables());
    for m in &run.methods {
        assert!(m.failures.is_empty(), "{}: {:?}", m.name(), m.failures);
        let limit = if m.name().starts_with("geometric") {
            // The shells keep a thickness (the smallest R); the centroid stays inside them.
            run.anchor_radius
        } else {
            1e-9
        };
        for (k, e) in m.errors.iter().enumerate() {
            assert!(*e <= limit, "{} at point {k}: error {e} m", m.name());
        }
    }
    assert!(run.anchor_radius > 0.0);
}

#[test]
fn geometric_with_home_is_exact_at_the_home_point() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let config = SimConfig::default()
        .with_home(path[0])
        .expect("a finite home");
    for trial in 0..2 {
        let run = simulate(&robot, &path, &config, trial).expect("runs");
        assert_eq!(run.home, path[0]);
        let home = method(&run, "geometric+home");
        assert!(home.errors[0] < 1e-12, "{}", home.errors[0]);
        // The correction is one offset for the whole path.
        let geometric = method(&run, "geometric");
        let offset = path[0] - geometric.estimates[0].expect("solved");
        for (g, h) in geometric.estimates.iter().zip(&home.estimates) {
            if let (Some(g), Some(h)) = (g, h) {
                assert!((g + offset - h).norm() < 1e-12);
            }
        }
    }
}

/// The default home is the centre of the workspace (the robot file's [home] position when it
/// has one), and the correction is the offset from the geometric centroid of the readings
/// there, taken with the true anchors, to it.
#[test]
fn the_default_home_is_the_workspace_centre_or_the_robots_home() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let run = simulate(&robot, &path, &SimConfig::default(), 3).expect("runs");
    assert_eq!(run.home, Vector3::new(0.0, 0.0, -1.9));
    let geometric = Geometric::with_options(
        &robot,
        FkOptions::for_robot(&robot)
            .with_anchor_radius(run.anchor_radius)
            .unwrap(),
    )
    .unwrap()
    .with_tolerance(dscr::sim::SIMULATION_CENTROID_TOLERANCE)
    .unwrap();
    let readings = run.true_robot.inverse_kinematics(&run.home).unwrap();
    let offset = run.home - geometric.solve(&readings).unwrap().position;
    let (g, h) = (method(&run, "geometric"), method(&run, "geometric+home"));
    for (g, h) in g.estimates.iter().zip(&h.estimates) {
        let (Some(g), Some(h)) = (g, h) else {
            panic!("every point solved");
        };
        assert!((g + offset - h).norm() < 1e-12);
    }
    // With a [home] in the robot, its position.
    let home = Vector3::new(1.0, -0.5, -2.5);
    let parked = robot
        .clone()
        .with_home(home.into(), robot.inverse_kinematics(&home).unwrap())
        .unwrap();
    let run = simulate(&parked, &path, &SimConfig::default(), 3).expect("runs");
    assert_eq!(run.home, home);
    assert_eq!(
        SimConfig::default().home_origin(&parked),
        "the robot's [home]"
    );
}

#[test]
fn the_truth_lies_in_the_geometric_bounding_box_at_every_point() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    for trial in 0..3 {
        let run = simulate(&robot, &path, &SimConfig::default(), trial).expect("runs");
        assert_eq!(run.anchor_radius, AnchorError::default().radius(&robot));
        let options = FkOptions::for_robot(&robot)
            .with_anchor_radius(run.anchor_radius)
            .expect("valid radius");
        let solver = Geometric::with_options(&robot, options)
            .expect("valid solver")
            .with_home_correction(false)
            .with_tolerance(dscr::sim::SIMULATION_CENTROID_TOLERANCE)
            .expect("valid tolerance");
        let geometric = method(&run, "geometric");
        for (k, (l, truth)) in run.readings.iter().zip(&run.path).enumerate() {
            let solution = solver.solve(l).expect("the truth is in the region");
            let region = solution.region.expect("geometric describes its region");
            assert!(
                (0..3).all(|i| region.min[i] <= truth[i] && truth[i] <= region.max[i]),
                "trial {trial}, point {k}: {truth:?} outside {:?}..{:?}",
                region.min,
                region.max
            );
            assert!(geometric.errors[k] <= region.max_distance);
            assert_eq!(geometric.estimates[k], Some(solution.position));
        }
    }
}

#[test]
fn readings_carry_the_unknown_offsets() {
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 5);
    let offsets = vec![0.01, 0.0, -0.02, 0.0];
    let config = SimConfig::default()
        .with_length_offsets(offsets.clone())
        .expect("finite offsets");
    let run = simulate(&robot, &path, &config, 0).expect("runs");
    for (p, l) in path.iter().zip(&run.readings) {
        let ik = run.true_robot.inverse_kinematics(p).expect("finite");
        for ((r, i), o) in l.iter().zip(ik).zip(&offsets) {
            assert!((r - i - o).abs() < 1e-12);
        }
    }
}

#[test]
fn noisy_runs_never_give_a_nan_estimate() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let config = SimConfig::default()
        .with_length_noise(0.05)
        .expect("a valid noise");
    let run = simulate(&robot, &path, &config, 0).expect("runs");
    for m in &run.methods {
        assert_eq!(m.estimates.len(), path.len());
        for (k, (estimate, error)) in m.estimates.iter().zip(&m.errors).enumerate() {
            match estimate {
                Some(p) => assert!(p.iter().all(|c| c.is_finite()) && error.is_finite()),
                None => {
                    assert!(error.is_nan());
                    assert!(m.failures.iter().any(|(i, _)| *i == k));
                }
            }
        }
        assert_eq!(m.stats().failures, m.failures.len());
    }
}

#[test]
fn spiral_path_runs_from_the_top_centre_to_the_bottom_inside_the_workspace() {
    let workspace = dscr::robots::aras_cam().workspace_or_default();
    let path = spiral_path(&workspace, 200);
    assert_eq!(path.len(), 200);
    assert!(path.iter().all(|p| workspace.contains(p)));
    let centre = workspace.centre();
    let half = (workspace.max - workspace.min) / 2.0;
    let start = path[0];
    assert_eq!(start.z, workspace.max.z);
    assert!((start.xy() - centre.xy()).norm() <= 0.1 * half.x.max(half.y) + 1e-12);
    let end = path[199];
    assert_eq!(end.z, workspace.min.z);
    // Three full turns end on the ellipse of the full half-extents, at angle 0.
    assert!((end.x - workspace.max.x).abs() < 1e-12 && (end.y - centre.y).abs() < 1e-9);
    assert!(path.windows(2).all(|w| w[1].z < w[0].z));
    assert_eq!(spiral_path(&workspace, 7).len(), 7);
    assert_eq!(spiral_path(&workspace, 1).len(), 1);
    assert!(spiral_path(&workspace, 0).is_empty());
}

#[test]
fn stats_by_hand() {
    let run = MethodRun {
        estimator: Estimator::Nonlinear,
        estimates: vec![None; 4],
        errors: vec![0.3, f64::NAN, 0.4, 0.5],
        failures: vec![(1, Error::EmptyPath)],
    };
    let stats = run.stats();
    assert!((stats.mean - 0.4).abs() < 1e-15);
    assert!((stats.rms - (0.5f64 / 3.0).sqrt()).abs() < 1e-15);
    assert_eq!(stats.max, 0.5);
    assert_eq!(stats.failures, 1);

    let failed = MethodRun {
        estimator: Estimator::Nonlinear,
        estimates: vec![None],
        errors: vec![f64::NAN],
        failures: vec![(0, Error::EmptyPath)],
    };
    let stats = failed.stats();
    assert!(stats.mean.is_nan() && stats.rms.is_nan() && stats.max.is_nan());
    assert_eq!(stats.failures, 1);
}

#[test]
fn trial_k_of_simulate_trials_is_simulate_with_trial_k() {
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 8);
    let config = SimConfig::default()
        .with_length_noise(0.001)
        .expect("a valid noise")
        .with_seed(7);
    let calls = AtomicUsize::new(0);
    let summary = simulate_trials(&robot, &path, &config, 3, &|n| {
        calls.fetch_add(n, Ordering::Relaxed);
    })
    .expect("runs");
    assert_eq!(calls.load(Ordering::Relaxed), 3);
    assert_eq!(
        summary.methods.iter().map(|(e, _)| *e).collect::<Vec<_>>(),
        Estimator::ALL
    );
    assert_eq!(summary.trial_means.len(), Estimator::ALL.len());
    for trial in 0..3 {
        let run = simulate(&robot, &path, &config, trial as u64).expect("runs");
        for (m, means) in run.methods.iter().zip(&summary.trial_means) {
            let expected = m.stats().mean;
            let got = means[trial];
            assert!(
                got == expected || (got.is_nan() && expected.is_nan()),
                "{} trial {trial}: {got} != {expected}",
                m.name()
            );
        }
    }
    for (name, stats) in &summary.methods {
        assert!(
            stats.median <= stats.p95 && stats.p95 <= stats.max,
            "{name}"
        );
        assert!((0.0..=1.0).contains(&stats.beats_conventional));
    }
    assert_eq!(summary.methods[0].1.beats_conventional, 0.0);
}

#[test]
fn invalid_inputs_fail_with_messages() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let config = SimConfig::default();

    let empty = simulate(&robot, &[], &config, 0);
    assert_eq!(empty, Err(Error::EmptyPath));
    assert_eq!(
        Error::EmptyPath.to_string(),
        "the simulation path has no points; give at least one position"
    );

    let mut bad = path.clone();
    bad[2].y = f64::NAN;
    let err = simulate(&robot, &bad, &config, 0).expect_err("a NaN point fails");
    assert!(
        matches!(err, Error::NonFinitePathPoint { index: 2, .. }),
        "{err:?}"
    );
    assert!(
        err.to_string().starts_with("simulation path point 2 ["),
        "{err}"
    );

    let zero = simulate_trials(&robot, &path, &config, 0, &|_| {});
    assert_eq!(
        zero.expect_err("no trials").to_string(),
        "trials = 0 must be a finite number > 0"
    );

    assert_eq!(
        SimConfig::default()
            .with_anchor_error(AnchorError::Fraction(-0.05))
            .expect_err("a negative fraction fails")
            .to_string(),
        "anchor_error.fraction = -0.05 must be a finite number >= 0 (metres)"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert!(
        AnchorError::Bound(f64::INFINITY)
            .draw(&robot, &mut rng)
            .is_err()
    );
    assert!(AnchorError::Bound(-1.0).draw(&robot, &mut rng).is_err());

    assert_eq!(
        SimConfig::default()
            .with_length_noise(-0.001)
            .expect_err("a negative noise fails")
            .to_string(),
        "length_noise = -0.001 must be a finite number >= 0 (metres)"
    );

    let offsets = SimConfig::default()
        .with_length_offsets(vec![0.0; 3])
        .expect("finite offsets");
    assert_eq!(
        simulate(&robot, &path, &offsets, 0)
            .expect_err("three offsets for four cables fail")
            .to_string(),
        "length_offsets has 3 values but the robot has 4 cables (give none or one per cable)"
    );
}

/// Regression: in these trials (seed 1) the simulated calibration run ended in a wrong local
/// minimum (chi-square per degree of freedom 1e4 to 1e7) until seeded random restarts were
/// added; now it reaches the optimum and `calibrated` is exact on exact lengths.
#[test]
fn calibration_runs_that_needed_random_restarts_succeed() {
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 20);
    for trial in [11, 71] {
        let run = simulate(&robot, &path, &SimConfig::default(), trial).expect("runs");
        let calibrated = method(&run, "calibrated");
        assert!(
            calibrated.failures.is_empty(),
            "trial {trial}: {:?}",
            calibrated.failures.first()
        );
        assert!(
            calibrated.stats().max < 1e-6,
            "trial {trial}: {:?}",
            calibrated.stats()
        );
    }
}

/// docs/findings.md: the simulation computes the geometric centroids to 1 mm
/// ([`dscr::sim::SIMULATION_CENTROID_TOLERANCE`]); at the method's own default of 0.1 mm every
/// `geometric` and `geometric+home` figure of the 1000-trial table (`dscr simulate --trials
/// 1000`: the built-in robot, 5 % anchor error, the 200-point spiral, seed 1) moves by less than
/// 0.3 mm. A measurement (two runs of 1000 trials, a few minutes):
/// `cargo test --release -p dscr --test simulate -- --ignored centroid_tolerance --nocapture`.
#[test]
#[ignore = "a measurement: two runs of 1000 trials"]
fn the_centroid_tolerance_moves_no_geometric_figure_by_0_3_mm() {
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 200);
    let table = |config: &SimConfig| {
        simulate_trials(&robot, &path, config, 1000, &|_| {}).expect("the simulation runs")
    };
    let coarse = table(&SimConfig::default());
    let fine = table(
        &SimConfig::default()
            .with_centroid_tolerance(1e-4)
            .expect("a valid tolerance"),
    );
    let mut largest: f64 = 0.0;
    for estimator in [Estimator::Geometric, Estimator::GeometricHome] {
        let stats = |summary: &dscr::sim::TrialsSummary| {
            let (_, s) = summary
                .methods
                .iter()
                .find(|(e, _)| *e == estimator)
                .expect("every estimator is in the table");
            [s.mean, s.median, s.p95, s.max]
        };
        let (a, b) = (stats(&coarse), stats(&fine));
        for ((name, a), b) in ["mean", "median", "p95", "max"].iter().zip(a).zip(b) {
            println!(
                "{estimator} {name}: {:.3} mm at 1 mm, {:.3} mm at 0.1 mm",
                a * 1e3,
                b * 1e3
            );
            largest = largest.max((a - b).abs());
        }
    }
    println!("largest move {:.3} mm", largest * 1e3);
    assert!(largest < 3e-4, "a figure moved by {largest} m");
}

/// `config` with straight cables on the true robot.
fn config_without_pulleys(config: &SimConfig) -> SimConfig {
    SimConfig::default()
        .with_anchor_error(config.anchor_error())
        .unwrap()
        .with_length_noise(config.length_noise())
        .unwrap()
        .with_seed(config.seed())
}

/// `--pulley-radius`: on exact anchors and lengths, the estimators that ignore the pulleys
/// are off by what the pulley model adds (checked against the nonlinear solve of the
/// straight robot on the pulley robot's own readings, an independent path), and
/// `calibrated+pulley`, which models them, is exact.
#[test]
fn pulleys_on_the_true_robot_only_calibrated_pulley_models_them() {
    let robot = dscr::robots::aras_cam();
    let path = short_path(&robot);
    let config = exact_config()
        .with_length_noise(1e-4)
        .unwrap()
        .with_pulley_radius(0.03)
        .unwrap();
    assert!(SimConfig::default().with_pulley_radius(0.0).is_err());
    assert!(SimConfig::default().with_pulley_radius(f64::NAN).is_err());
    let run = simulate(&robot, &path, &config, 0).unwrap();
    let names: Vec<&str> = run.methods.iter().map(|m| m.name()).collect();
    assert_eq!(names.last(), Some(&"calibrated+pulley"));
    assert!(run.true_robot.has_pulleys());
    // The straight nonlinear estimate of each reading, computed here.
    let straight = dscr::fk::Nonlinear::with_options(
        &robot,
        FkOptions::for_robot(&robot)
            .with_length_tolerance(0.1)
            .unwrap(),
    )
    .unwrap();
    let nonlinear = method(&run, "nonlinear");
    for ((readings, estimate), truth) in run.readings.iter().zip(&nonlinear.estimates).zip(&path) {
        let expected = straight.solve(readings).unwrap().position;
        let estimate = estimate.expect("nonlinear solves every point");
        assert!((estimate - expected).norm() < 1e-9);
        // A 30 mm pulley moves the straight estimate by millimetres to centimetres.
        assert!((estimate - truth).norm() > 1e-3, "{truth}: {estimate}");
    }
    let modelled = method(&run, "calibrated+pulley").stats();
    assert_eq!(modelled.failures, 0);
    // The same run on the straight robot (the same draws): calibrated+pulley does as well on
    // the pulley robot as calibrated does on the straight one, and the straight calibration
    // of the pulley robot fails its model-fit test.
    let straight_run = simulate(&robot, &path, &config_without_pulleys(&config), 0).unwrap();
    let reference = method(&straight_run, "calibrated").stats();
    assert!(
        modelled.mean < 1.5 * reference.mean && modelled.mean < 1e-3,
        "calibrated+pulley {} m against the straight robot's calibrated {} m",
        modelled.mean,
        reference.mean
    );
    assert_eq!(method(&run, "calibrated").stats().failures, path.len());
}
