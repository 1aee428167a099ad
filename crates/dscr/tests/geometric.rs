//! The geometric method against references computed here: rejection sampling of the shells'
//! intersection with a membership test of its own, true poses and anchors drawn within the
//! anchor radius, symmetry, the home mapping, and the errors a caller relies on.

mod common;

use dscr::fk::{FkOptions, ForwardKinematics, Geometric, Method, Warning};
use dscr::{Error, Robot, robots};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random robot with anchor radius `R`, true anchors within `R` of the nominal ones, a true
/// pose below the anchors and the lengths from the true anchors to it.
#[derive(Debug, Clone)]
struct Case {
    robot: Robot,
    radius: f64,
    truth: Vector3<f64>,
    lengths: Vec<f64>,
}

/// `R` from `radius.start` to `radius.end` spans; the true anchors displaced by up to `R`.
fn case(radius: std::ops::Range<f64>) -> impl Strategy<Value = Case> {
    common::layout().prop_flat_map(move |layout| {
        let n = layout.anchors.len();
        let truth = common::position_below(&layout, 0.2..1.0);
        let errors =
            proptest::collection::vec((proptest::array::uniform3(-1.0f64..1.0), 0.0f64..1.0), n);
        (Just(layout), truth, radius.clone(), errors).prop_map(
            |(layout, truth, fraction, errors)| {
                let span = layout.span();
                let radius = fraction * span;
                let robot = layout
                    .robot()
                    .with_anchor_radius(radius)
                    .expect("a positive radius");
                let lengths = robot
                    .anchors()
                    .zip(&errors)
                    .map(|(a, (direction, size))| {
                        let d = Vector3::from(*direction);
                        let offset = if d.norm() > 1e-9 {
                            d.normalize() * (size * radius)
                        } else {
                            Vector3::zeros()
                        };
                        (truth - (a + offset)).norm()
                    })
                    .collect();
                Case {
                    robot,
                    radius,
                    truth,
                    lengths,
                }
            },
        )
    })
}

/// Whether `p` is in every lower half-shell, computed here.
fn inside(robot: &Robot, lengths: &[f64], radius: f64, p: &Vector3<f64>) -> bool {
    robot.anchors().zip(lengths).all(|(a, l)| {
        let d = ((p.x - a.x).powi(2) + (p.y - a.y).powi(2) + (p.z - a.z).powi(2)).sqrt();
        p.z <= a.z && d <= l + radius && d >= l - radius
    })
}

/// Rejection sampling in the box `[lo, hi]`: the accepted points.
fn samples(
    case: &Case,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    count: usize,
    seed: u64,
) -> Vec<Vector3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| Vector3::from_fn(|k, _| rng.random_range(lo[k]..hi[k])))
        .filter(|p| inside(&case.robot, &case.lengths, case.radius, p))
        .collect()
}

fn solver(case: &Case) -> Geometric {
    // A tolerance relative to R keeps large robots as quick as small ones.
    Geometric::new(&case.robot)
        .and_then(|g| g.with_tolerance(1e-3 * case.radius))
        .expect("the robot has a radius")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Centroid and volume agree with rejection sampling within 5 standard errors, and no
    /// sample of the region falls outside the guaranteed box or beyond the guaranteed
    /// distance. The sampling box is the guaranteed box grown by half its size on every side,
    /// so points the box misses would be found.
    #[test]
    fn centroid_and_volume_match_rejection_sampling(c in case(0.005..0.03), seed in any::<u64>()) {
        let solution = solver(&c).solve(&c.lengths)?;
        let region = solution.region.expect("geometric describes its region");
        prop_assert!(solution.converged, "{solution:?}");
        prop_assert!(region.centroid_error <= region.tolerance, "{region:?}");
        let size = region.max - region.min;
        let (lo, hi) = (region.min - size / 2.0, region.max + size / 2.0);
        // A thin region fills little of its box: draw until enough points fall inside.
        let mut count = 0;
        let mut points = Vec::new();
        while points.len() < 2_000 && count < 4_000_000 {
            points.extend(samples(&c, lo, hi, 100_000, seed.wrapping_add(count as u64)));
            count += 100_000;
        }
        let k = points.len() as f64;
        for p in &points {
            prop_assert!((0..3).all(|i| region.min[i] <= p[i] && p[i] <= region.max[i]), "{p:?} outside {region:?}");
            prop_assert!((p - solution.position).norm() <= region.max_distance);
        }
        // A sliver (a few in a million of its box) leaves too few samples for statistics.
        prop_assume!(k >= 200.0);
        let mean = points.iter().sum::<Vector3<f64>>() / k;
        for i in 0..3 {
            let variance = points.iter().map(|p| (p[i] - mean[i]).powi(2)).sum::<f64>() / (k - 1.0);
            let error = (variance / k).sqrt();
            let gap = (region.centroid[i] - mean[i]).abs();
            prop_assert!(gap <= 5.0 * error + 1e-3 * c.radius, "axis {i}: {gap:e} m, standard error {error:e} m");
        }
        let box_volume = (hi - lo).product();
        let fraction = k / count as f64;
        let volume = box_volume * fraction;
        let error = box_volume * (fraction * (1.0 - fraction) / count as f64).sqrt();
        prop_assert!((region.volume - volume).abs() <= 5.0 * error, "{} vs {volume} +- {error}", region.volume);
        // Without a home pose the position is the centroid.
        prop_assert_eq!(region.home_offset, Vector3::zeros());
        prop_assert_eq!(solution.position, region.centroid);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// The truth is always in the guaranteed box and within the guaranteed distance.
    #[test]
    fn the_truth_is_within_the_guaranteed_bounds(c in case(0.002..0.05)) {
        let s = Geometric::new(&c.robot)?.with_tolerance(1e-2 * c.radius)?;
        let solution = s.solve(&c.lengths)?;
        let region = solution.region.expect("geometric describes its region");
        let t = c.truth;
        prop_assert!((0..3).all(|i| region.min[i] <= t[i] && t[i] <= region.max[i]), "{t:?} outside {region:?}");
        let error = (solution.position - t).norm();
        prop_assert!(error <= region.max_distance, "{error} > {}", region.max_distance);
        prop_assert!(s.contains(&c.lengths, &t)?);
        prop_assert!(region.volume > 0.0 && region.volume.is_finite());
        prop_assert!(solution.position.iter().all(|v| v.is_finite()));
    }

    /// Exact lengths and a tiny radius: the region shrinks onto the pose.
    #[test]
    fn a_tiny_radius_gives_the_pose((robot, truth) in common::robot_and_position()) {
        let radius = 1e-6 * robot.span();
        let robot = robot.with_anchor_radius(radius)?;
        let lengths = robot.inverse_kinematics(&truth)?;
        let s = Geometric::new(&robot)?.with_tolerance(1e-2 * radius)?;
        let solution = s.solve(&lengths)?;
        let region = solution.region.expect("geometric describes its region");
        let error = (solution.position - truth).norm();
        prop_assert!(error <= region.max_distance, "{error:e} > {:e}", region.max_distance);
        // To first order the region's size is R times the condition; near a singularity it is
        // not (the shells meet at a grazing angle, and with three tilted anchors the mirror
        // pose can be below the anchors too), and the solution must say so.
        let condition = solution.condition.max(1.0);
        let mirror = solution.warnings.contains(Warning::AmbiguousMirror);
        // A region thinner than the finest grid is not resolved: flagged, never silent.
        if !solution.converged {
            prop_assert!(solution.warnings.contains(Warning::NotConverged));
        } else if condition <= dscr::fk::DEFAULT_CONDITION_LIMIT && !mirror {
            prop_assert!(error <= 3.0 * radius * condition, "{error:e} m, R {radius:e} m, condition {condition}: {solution:?} truth {truth:?}");
        } else if !mirror {
            prop_assert!(solution.warnings.contains(Warning::NearSingular), "{solution:?}");
        }

    }
}

#[test]
fn symmetric_lengths_put_the_centroid_on_the_axis() {
    let robot = robots::aras_cam();
    let s = Geometric::new(&robot).unwrap();
    for z in [-0.5, -1.0, -2.0, -3.5] {
        let lengths = robot
            .inverse_kinematics(&Vector3::new(0.0, 0.0, z))
            .unwrap();
        let solution = s.solve(&lengths).unwrap();
        assert!(solution.converged, "{solution:?}");
        let p = solution.position;
        assert!(p.x.abs() <= 1e-4 && p.y.abs() <= 1e-4, "z = {z}: {p:?}");
        // The region is symmetric about the axis, so is its guaranteed box.
        let region = solution.region.unwrap();
        assert!((region.min.x + region.max.x).abs() <= 1e-9, "{region:?}");
        assert!((region.min.y + region.max.y).abs() <= 1e-9, "{region:?}");
    }
}

/// `count` seeded random poses below `robot` with their lengths read with true anchors drawn
/// within `R` of the nominal ones: (x, y) within 40 % of the anchors' extent around their
/// centroid, from 10 % to 60 % of the span below the lowest anchor.
fn random_readings(robot: &Robot, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let radius = robot.anchor_radius().expect("the robot has a radius");
    let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
    let centre = robot.anchor_centroid();
    let extent = anchors.iter().map(|a| (a - centre).xy().abs()).fold(
        nalgebra::Vector2::zeros(),
        |m: nalgebra::Vector2<f64>, d| m.sup(&d),
    );
    let lowest = anchors.iter().map(|a| a.z).fold(f64::INFINITY, f64::min);
    let span = robot.span();
    (0..count)
        .map(|_| {
            let p = Vector3::new(
                centre.x + 0.4 * extent.x * rng.random_range(-1.0..1.0),
                centre.y + 0.4 * extent.y * rng.random_range(-1.0..1.0),
                lowest - span * rng.random_range(0.1..0.6),
            );
            anchors
                .iter()
                .map(|a| {
                    // A direction uniform on the sphere, a distance up to R.
                    let d = loop {
                        let d = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
                        if d.norm() > 1e-3 && d.norm() <= 1.0 {
                            break d.normalize();
                        }
                    };
                    (p - (a + d * (radius * rng.random_range(0.0..1.0)))).norm()
                })
                .collect()
        })
        .collect()
}

/// A seeded random robot of 3 to 8 cables: anchors on a jittered ellipse 4 m to 40 m across,
/// at one height or spread over 30 % of the span, and `R` from 0.5 % to 3 % of the span.
fn random_robot(seed: u64) -> Robot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(3..=8usize);
    let span: f64 = rng.random_range(4.0..40.0);
    let aspect = rng.random_range(0.6..1.0);
    let spread = if rng.random_bool(0.5) {
        0.3 * span
    } else {
        0.0
    };
    let anchors: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let angle = (k as f64 + rng.random_range(-0.3..0.3)) * std::f64::consts::TAU / n as f64;
            [
                span / 2.0 * angle.cos(),
                span / 2.0 * aspect * angle.sin(),
                spread * rng.random_range(-0.5..0.5),
            ]
        })
        .collect();
    Robot::from_anchors("random", &anchors)
        .and_then(|r| r.with_anchor_radius(span * rng.random_range(0.005..0.03)))
        .expect("a valid robot")
}

/// The accuracy: at the default tolerance (0.1 mm) the centroid is within 0.1 mm of
/// the converged one, here a solve at a 20 times tighter tolerance, on 60 poses of the
/// built-in robot and 20 of each of three random robots (a regression test: the earlier rule,
/// "the centroid moved less than the tolerance between two levels", missed by up to 0.17 mm).
#[test]
fn the_default_tolerance_is_met_on_many_poses() {
    let robots = [
        (robots::aras_cam(), 60),
        (random_robot(1), 20),
        (random_robot(2), 20),
        (random_robot(3), 20),
    ];
    for (seed, (robot, count)) in robots.iter().enumerate() {
        let default = Geometric::new(robot).unwrap();
        assert_eq!(default.tolerance(), 1e-4);
        let reference = default.clone().with_tolerance(5e-6).unwrap();
        for lengths in random_readings(robot, *count, seed as u64) {
            let a = default.solve(&lengths).unwrap();
            let b = reference.solve(&lengths).unwrap();
            let (ra, rb) = (a.region.unwrap(), b.region.unwrap());
            assert!(a.converged && b.converged, "{a:?} {b:?}");
            assert!(
                ra.centroid_error <= 1e-4 && rb.centroid_error <= 5e-6,
                "{ra:?} {rb:?}"
            );
            let gap = (a.position - b.position).norm();
            assert!(gap <= 1e-4, "{}: {lengths:?}: {gap:e} m", robot.name());
        }
    }
}

/// The pose the audit found 0.115 mm off at the default tolerance (true anchors within R of
/// the built-in robot's).
#[test]
fn the_audit_pose_is_within_the_default_tolerance() {
    let robot = robots::aras_cam();
    let lengths = [
        3.467841090641982,
        5.596715240267288,
        6.858245363978344,
        4.892557564293156,
    ];
    let default = Geometric::new(&robot).unwrap();
    let a = default.solve(&lengths).unwrap();
    let b = default
        .with_tolerance(2e-6)
        .unwrap()
        .solve(&lengths)
        .unwrap();
    assert!(a.converged && b.converged);
    let gap = (a.position - b.position).norm();
    assert!(gap <= 1e-4, "{gap:e} m");
}

#[test]
fn the_home_mapping_recovers_the_home_position() {
    let home = Vector3::new(0.7, -0.4, -1.8);
    let plain = robots::aras_cam();
    let lengths = plain.inverse_kinematics(&home).unwrap();
    let robot = plain
        .clone()
        .with_home(home.into(), lengths.clone())
        .unwrap();
    let mapped = Geometric::new(&robot).unwrap();
    let solution = mapped.solve(&lengths).unwrap();
    assert!((solution.position - home).norm() <= 1e-12, "{solution:?}");
    let region = solution.region.unwrap();
    assert_eq!(region.home_offset, mapped.home_offset().unwrap());
    assert!((region.centroid + region.home_offset - solution.position).norm() <= 1e-15);
    // The centroid is the same with or without a home: the mapping only adds the offset.
    let raw = Geometric::new(&plain).unwrap().solve(&lengths).unwrap();
    assert_eq!(region.centroid, raw.position);
    assert!(
        (raw.position - home).norm() > 1e-3,
        "the raw centroid is off the pose"
    );
    assert!(
        (region.home_offset - (home - raw.position)).norm() <= 1e-15,
        "{region:?}"
    );
    // Off: the raw centroid, and no offset.
    let off = mapped.with_home_correction(false);
    assert_eq!(off.home_offset(), Ok(Vector3::zeros()));
    let solution = off.solve(&lengths).unwrap();
    assert_eq!(solution.position, raw.position);
    assert_eq!(solution.region.unwrap().home_offset, Vector3::zeros());
    // Near home the correction moves the estimate by the same offset.
    let near = robot
        .inverse_kinematics(&Vector3::new(0.9, -0.3, -1.9))
        .unwrap();
    let corrected = Geometric::new(&robot).unwrap().solve(&near).unwrap();
    let uncorrected = off.solve(&near).unwrap();
    assert!((corrected.position - uncorrected.position - (home - raw.position)).norm() <= 1e-12);
}

/// The built-in robot with a home pose whose readings are 4.4 m short: they fit the home
/// position only with anchors known within 4.5 m (the robot's anchor radius), and with the
/// geometric method's R of 0.25 m (the options') no point has them.
fn unmappable_home() -> (Robot, FkOptions) {
    let robot = robots::aras_cam()
        .with_anchor_radius(4.5)
        .unwrap()
        .with_home([0.0, 0.0, -2.0], vec![1.0; 4])
        .unwrap();
    let options = FkOptions::for_robot(&robot)
        .with_anchor_radius(0.25)
        .unwrap();
    (robot, options)
}

/// A [home] whose lengths no position has cannot be mapped: the correction fails, with the
/// robot file's key in the message, and turned off it is never computed.
#[test]
fn a_home_pose_with_no_intersection_fails_unless_the_correction_is_off() {
    let plain = robots::aras_cam();
    let (robot, options) = unmappable_home();
    let expected = Error::EmptyHomeIntersection {
        position: [0.0, 0.0, -2.0],
        anchor_radius: 0.25,
    };
    assert_eq!(
        expected.to_string(),
        "home pose [0.0, 0.0, -2.0]: no point lies in all shells of its cable lengths below the anchors (anchor radius 0.25 m); check home.lengths or use a larger anchor radius"
    );
    let on = Geometric::with_options(&robot, options).unwrap();
    assert_eq!(on.home_offset(), Err(expected.clone()));
    let lengths = robot
        .inverse_kinematics(&Vector3::new(0.5, 0.5, -2.0))
        .unwrap();
    assert_eq!(on.solve(&lengths).unwrap_err(), expected);
    assert_eq!(
        Method::Geometric.solver(&robot, options).err(),
        Some(expected)
    );
    // Off, also after a new tolerance: the raw centroid, as without a home.
    let off = on.with_home_correction(false).with_tolerance(1e-3).unwrap();
    assert_eq!(off.home_offset(), Ok(Vector3::zeros()));
    let raw = Geometric::new(&plain)
        .unwrap()
        .with_tolerance(1e-3)
        .unwrap()
        .solve(&lengths)
        .unwrap();
    assert_eq!(off.solve(&lengths).unwrap(), raw);
}

#[test]
fn lengths_no_position_has_are_an_empty_intersection() {
    let robot = robots::aras_cam();
    let s = Geometric::new(&robot).unwrap();
    // Each shell reaches at most 1.25 m from its anchor, and the anchors are 6 m or more apart.
    // The best fit of four readings of 1 m (or 0 m) anywhere is the anchors' centre, 5 m from
    // every anchor (the cost grows with the distance from it, by symmetry and convexity along
    // every line through it): cable 1 is 4 m (5 m) off there, far more than R.
    for (lengths, residual) in [([1.0; 4], 4.0), ([0.0; 4], 5.0)] {
        let error = s.solve(&lengths).unwrap_err();
        let Error::ShellsDoNotMeet {
            anchor_radius,
            cable,
            residual: found,
        } = error
        else {
            panic!("{lengths:?}: {error}");
        };
        assert_eq!((anchor_radius, cable), (0.25, 1), "{lengths:?}");
        assert!((found - residual).abs() < 1e-9, "{found} vs {residual}");
    }
    let error = s.solve(&[5.0, 5.0, 5.0, 12.0]).unwrap_err();
    assert!(
        matches!(error, Error::ShellsDoNotMeet { residual, .. } if residual > 0.25),
        "{error}"
    );
    assert_eq!(
        Error::ShellsDoNotMeet {
            anchor_radius: 0.25,
            cable: 1,
            residual: 4.0
        }
        .to_string(),
        "no point lies in all shells below the anchors (anchor radius R = 0.25 m): the best fit of these readings anywhere leaves cable 1 off by 4.000000 m, more than R; a reading is wrong (a slack or slipped cable, a wrong offset) or an anchor is off by more than R: check the readings, or use a larger anchor radius"
    );
}

/// Printer-style: three anchors low and one high, the end effector above the low ones. The
/// lower half-shells of the low anchors hold no point, and the error says that the readings
/// fit a position above an anchor (not that R is too small); with a workspace that reaches
/// above the low anchors the robot is refused up front.
#[test]
fn a_pose_above_some_anchors_is_diagnosed_not_blamed_on_r() {
    let robot = robots::printer();
    let truth = Vector3::new(0.2, 0.1, 0.8);
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    let error = Geometric::new(&robot).unwrap().solve(&lengths).unwrap_err();
    let Error::RegionAboveAnchors {
        position, cable, ..
    } = error
    else {
        panic!("{error}");
    };
    assert!(
        (Vector3::from(position) - truth).norm() < 1e-9,
        "{position:?}"
    );
    assert_eq!(cable, 1);
    assert!(error.to_string().contains("above anchor 1"), "{error}");

    let workspace = dscr::Workspace::new([-1.0, -1.0, -2.0], [1.0, 1.0, 1.5]).unwrap();
    let printer = robot.with_workspace(workspace).unwrap();
    let error = Geometric::new(&printer).unwrap_err();
    assert_eq!(
        error,
        Error::GeometricAboveAnchors {
            top: 1.5,
            lowest: 0.0,
            cable: 1
        }
    );
    assert!(error.to_string().contains("printer-style"), "{error}");
}

/// Lengths scaled down to the edge of emptiness give a tiny region: a finite answer,
/// converged or flagged, never NaN.
#[test]
fn a_vanishing_region_is_finite_and_honest() {
    let robot = robots::aras_cam();
    let s = Geometric::new(&robot).unwrap();
    let base = robot
        .inverse_kinematics(&Vector3::new(0.8, 0.5, -2.0))
        .unwrap();
    let scaled = |f: f64| base.iter().map(|l| l * f).collect::<Vec<_>>();
    let (mut ok, mut empty) = (1.0, 0.5);
    assert!(s.solve(&scaled(ok)).is_ok());
    assert!(s.solve(&scaled(empty)).is_err());
    for _ in 0..60 {
        let mid = (ok + empty) / 2.0;
        match s.solve(&scaled(mid)) {
            Ok(_) => ok = mid,
            Err(e) => {
                assert!(matches!(e, Error::ShellsDoNotMeet { .. }), "{e}");
                empty = mid;
            }
        }
    }
    let lengths = scaled(ok);
    let solution = s.solve(&lengths).unwrap();
    let region = solution.region.unwrap();
    assert!(
        solution.position.iter().all(|v| v.is_finite()),
        "{solution:?}"
    );
    assert!(region.volume >= 0.0 && region.volume.is_finite());
    assert!(region.max_distance.is_finite());
    assert_eq!(
        solution.converged,
        !solution.warnings.contains(Warning::NotConverged)
    );
    // The accuracy it reports is finite and never beyond its guaranteed box.
    assert!(
        region.centroid_error <= (region.max - region.min).norm(),
        "{region:?}"
    );
    assert_eq!(
        solution.converged,
        region.centroid_error <= region.tolerance,
        "{region:?}"
    );
    assert!(
        (0..3).all(|k| region.min[k] <= solution.position[k]
            && solution.position[k] <= region.max[k]),
        "{region:?}"
    );
    // Tiny: the shells barely meet.
    assert!(region.volume < 1e-6, "{region:?}");
}

#[test]
fn the_geometric_method_needs_an_anchor_radius() {
    let robot = Robot::from_anchors(
        "no radius",
        &[
            [-4.0, -3.0, 0.0],
            [-4.0, 3.0, 0.0],
            [4.0, 3.0, 0.0],
            [4.0, -3.0, 0.0],
        ],
    )
    .unwrap();
    let expected = Error::GeometricNeedsAnchorRadius { anchor_radius: 0.0 };
    assert_eq!(Geometric::new(&robot).unwrap_err(), expected);
    assert_eq!(
        Method::Geometric
            .solver(&robot, FkOptions::for_robot(&robot))
            .err(),
        Some(expected.clone())
    );
    assert_eq!(
        expected.to_string(),
        "the geometric method needs an anchor radius > 0 (m), got 0; set uncertainty.anchor_radius in the robot file or give one in the options"
    );
    // An explicit radius makes it work.
    let options = FkOptions::for_robot(&robot)
        .with_anchor_radius(0.1)
        .unwrap();
    let s = Geometric::with_options(&robot, options).unwrap();
    assert_eq!(s.anchor_radius(), 0.1);
    let truth = Vector3::new(0.5, 0.5, -2.0);
    let solution = s.solve(&robot.inverse_kinematics(&truth).unwrap()).unwrap();
    assert!((solution.position - truth).norm() <= solution.region.unwrap().max_distance);
}

#[test]
fn invalid_tolerances_are_rejected() {
    let s = Geometric::new(&robots::aras_cam()).unwrap();
    for bad in [0.0, -1e-4, f64::NAN, f64::INFINITY] {
        let error = s.clone().with_tolerance(bad).unwrap_err();
        assert!(
            matches!(error, Error::NonPositiveSetting { key: "tolerance", value } if value.total_cmp(&bad).is_eq()),
            "{error:?}"
        );
    }
    assert_eq!(
        s.clone().with_tolerance(-1.0).unwrap_err().to_string(),
        "tolerance = -1 must be a finite number > 0"
    );
    // The floor is 1e-6 R: 0.25 um with R = 0.25 m.
    let smallest = 1e-6 * 0.25;
    assert_eq!(s.min_tolerance(), smallest);
    let below = smallest * 0.99;
    let error = s.clone().with_tolerance(below).unwrap_err();
    assert_eq!(
        error,
        Error::GeometricToleranceTooSmall {
            tolerance: below,
            smallest,
            anchor_radius: 0.25,
            points: Geometric::FINEST_GRID,
        }
    );
    assert_eq!(
        error.to_string(),
        format!(
            "tolerance = {below:e} m is below the smallest the geometric method supports with anchor radius 0.25 m: {smallest:e} m (1e-6 R; its finest grid has 8192 x 8192 points)"
        )
    );
    assert_eq!(s.with_tolerance(smallest).unwrap().tolerance(), smallest);
}

#[test]
fn invalid_readings_are_errors_as_for_the_other_methods() {
    let robot = robots::aras_cam();
    let s = Geometric::new(&robot).unwrap();
    let good = robot
        .inverse_kinematics(&Vector3::new(0.5, -1.0, -2.0))
        .unwrap();
    for cable in 0..4 {
        for bad in [f64::NAN, -0.5, f64::INFINITY] {
            let mut lengths = good.clone();
            lengths[cable] = bad;
            assert!(
                matches!(s.solve(&lengths), Err(Error::InvalidCableLength { cable: c, .. }) if c == cable + 1)
            );
            assert!(matches!(
                s.contains(&lengths, &Vector3::zeros()),
                Err(Error::InvalidCableLength { .. })
            ));
        }
    }
    assert_eq!(
        s.solve(&good[..3]).unwrap_err(),
        Error::CableCount {
            expected: 4,
            found: 3
        }
    );
}

#[test]
fn contains_tests_every_lower_half_shell() {
    let robot = robots::aras_cam();
    let s = Geometric::new(&robot).unwrap();
    let truth = Vector3::new(1.0, 0.5, -2.0);
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    assert!(s.contains(&lengths, &truth).unwrap());
    // 0.2 m off along a cable stays within R = 0.25 m of every length only inside the shells.
    assert!(
        s.contains(&lengths, &(truth + Vector3::new(0.0, 0.0, -0.1)))
            .unwrap()
    );
    assert!(
        !s.contains(&lengths, &(truth + Vector3::new(0.0, 0.0, -1.0)))
            .unwrap()
    );
    // The mirror image above the anchors has the same distances but is not below them.
    assert!(!s.contains(&lengths, &Vector3::new(1.0, 0.5, 2.0)).unwrap());
    assert!(matches!(
        s.contains(&lengths, &Vector3::new(f64::NAN, 0.0, 0.0)),
        Err(Error::NonFinitePosition { what: "point", .. })
    ));
}

#[test]
fn length_offsets_are_removed() {
    let layout = common::Layout {
        anchors: vec![
            [-4.0, -3.0, 0.0],
            [-4.0, 3.0, 0.0],
            [4.0, 3.0, 0.0],
            [4.0, -3.0, 0.0],
        ],
        centre: Vector3::zeros(),
        radii: [4.0, 3.0],
    };
    let offsets = [0.3, -0.2, 0.0, 1.5];
    let with = common::with_offsets(&layout, &offsets)
        .with_anchor_radius(0.25)
        .unwrap();
    let without = layout.robot().with_anchor_radius(0.25).unwrap();
    let truth = Vector3::new(-1.0, 0.5, -2.5);
    let readings = with.inverse_kinematics(&truth).unwrap();
    let lengths = without.inverse_kinematics(&truth).unwrap();
    let a = Geometric::new(&with).unwrap().solve(&readings).unwrap();
    let b = Geometric::new(&without).unwrap().solve(&lengths).unwrap();
    assert!((a.position - b.position).norm() <= 1e-9, "{a:?} vs {b:?}");
}

#[test]
fn the_library_monte_carlo_agrees_with_the_geometric_centroid() {
    let robot = robots::aras_cam();
    let lengths = robot
        .inverse_kinematics(&Vector3::new(-1.0, 1.0, -2.5))
        .unwrap();
    let solution = Geometric::new(&robot).unwrap().solve(&lengths).unwrap();
    let region = solution.region.unwrap();
    let (centroid, volume, error) =
        dscr::fk::monte_carlo_centroid(&robot, &lengths, 0.25, 400_000, 11).unwrap();
    assert!(
        (centroid - region.centroid).norm() <= 5.0 * error,
        "{centroid:?} vs {:?} (standard error {error})",
        region.centroid
    );
    assert!(
        (volume - region.volume).abs() <= 0.1 * region.volume,
        "{volume} vs {}",
        region.volume
    );
    // Reproducible from its seed.
    assert_eq!(
        dscr::fk::monte_carlo_centroid(&robot, &lengths, 0.25, 1000, 3).unwrap(),
        dscr::fk::monte_carlo_centroid(&robot, &lengths, 0.25, 1000, 3).unwrap()
    );
    assert!(matches!(
        dscr::fk::monte_carlo_centroid(&robot, &[1.0; 4], 0.25, 1000, 3),
        Err(Error::EmptyIntersection { .. } | Error::NoSampleInRegion { .. })
    ));
    assert!(dscr::fk::monte_carlo_centroid(&robot, &lengths, 0.25, 0, 3).is_err());
}

/// Three anchors in a plane that falls 0.5 m per metre towards +x: a pose beyond the low edge
/// has its mirror image across the plane below every anchor too (here at (23.2, 5, -7.6)),
/// with the same lengths. No cable can hold the end effector above the plane of its anchors
/// (statics), so the region stops R above it: it holds the pose, not the mirror, and the
/// centroid is the pose's. A pose under the anchors has its mirror above them.
#[test]
fn a_mirror_pose_above_a_tilted_plane_of_anchors_is_cut_off() {
    let anchors = [[0.0, 0.0, 0.0], [0.0, 10.0, 0.0], [10.0, 5.0, -5.0]];
    let robot = Robot::from_anchors("tilted", &anchors)
        .unwrap()
        .with_anchor_radius(0.01)
        .unwrap();
    let s = Geometric::new(&robot)
        .unwrap()
        .with_tolerance(1e-3)
        .unwrap();
    let beyond = Vector3::new(20.0, 5.0, -14.0);
    let n = Vector3::new(1.0, 0.0, 2.0).normalize();
    let mirror = beyond + n * (2.0 * (Vector3::new(0.0, 0.0, 0.0) - beyond).dot(&n));
    assert!(mirror.z < -5.0, "{mirror:?}");
    let lengths = robot.inverse_kinematics(&beyond).unwrap();
    let mirrored = robot.inverse_kinematics(&mirror).unwrap();
    for (a, b) in lengths.iter().zip(&mirrored) {
        assert!((a - b).abs() < 1e-12, "the mirror has the same lengths");
    }
    assert!(s.contains(&lengths, &beyond).unwrap());
    assert!(!s.contains(&lengths, &mirror).unwrap());
    let solution = s.solve(&lengths).unwrap();
    assert!(solution.warnings.is_empty(), "{solution:?}");
    let region = solution.region.unwrap();
    assert!((0..3).all(|k| region.min[k] <= beyond[k] && beyond[k] <= region.max[k]));
    assert!(!(0..3).all(|k| region.min[k] <= mirror[k] && mirror[k] <= region.max[k]));
    assert!((solution.position - beyond).norm() < 0.2, "{solution:?}");

    let under = Vector3::new(4.0, 5.0, -10.0);
    let solution = s.solve(&robot.inverse_kinematics(&under).unwrap()).unwrap();
    assert!(solution.warnings.is_empty(), "{solution:?}");
    assert!((solution.position - under).norm() < 0.05, "{solution:?}");
}

/// Anchors in the vertical plane y = 0: the shells are symmetric about it, a pose and its
/// mirror image have the same lengths, both can hang there, and the centroid lies between
/// them: flagged. (A region about a vertical plane always reaches more than R to both sides:
/// across the plane the lengths change only to second order.)
#[test]
fn a_region_holding_both_mirror_poses_is_flagged() {
    let robot = robots::wall().with_anchor_radius(0.01).unwrap();
    let s = Geometric::new(&robot).unwrap();
    let truth = Vector3::new(0.0, 1.0, -2.0);
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    let solution = s.solve(&lengths).unwrap();
    assert!(
        solution.warnings.contains(Warning::AmbiguousMirror),
        "{solution:?}"
    );
    assert!(solution.position.y.abs() < 0.01, "{solution:?}");
    let region = solution.region.unwrap();
    let mirror = Vector3::new(truth.x, -truth.y, truth.z);
    for p in [truth, mirror] {
        assert!(s.contains(&lengths, &p).unwrap());
        assert!((0..3).all(|k| region.min[k] <= p[k] && p[k] <= region.max[k]));
    }
}

/// `Method::solver` is the one place a geometric solver is made from settings: it takes the
/// tolerance and the home correction from `FkOptions`, refuses a tolerance below the finest
/// grid's, and a home pose it cannot map unless the correction is off.
#[test]
fn method_solver_builds_the_geometric_settings_of_the_options() {
    let (robot, options) = unmappable_home();
    assert!(matches!(
        Method::Geometric.solver(&robot, options),
        Err(Error::EmptyHomeIntersection { .. })
    ));
    let off = options
        .with_home_correction(false)
        .with_tolerance(1e-3)
        .unwrap();
    let truth = Vector3::new(0.5, 0.5, -2.0);
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    let solution = Method::Geometric
        .solver(&robot, off)
        .unwrap()
        .solve(&lengths)
        .unwrap();
    let region = solution.region.unwrap();
    assert_eq!(region.tolerance, 1e-3);
    assert_eq!(region.home_offset, Vector3::zeros());
    assert_eq!(
        solution,
        Geometric::with_options(&robot, off)
            .unwrap()
            .solve(&lengths)
            .unwrap()
    );
    let fine = off.with_tolerance(1e-9).unwrap();
    assert_eq!(
        Method::Geometric.solver(&robot, fine).err(),
        Some(Error::GeometricToleranceTooSmall {
            tolerance: 1e-9,
            smallest: 0.25e-6,
            anchor_radius: 0.25,
            points: Geometric::FINEST_GRID,
        })
    );
}

/// docs/findings.md, "The geometric centroid's accuracy": against centroids converged far
/// beyond the tolerance (the method's smallest tolerance, `1e-6 R`), the estimate at 1 mm and
/// 0.1 mm errs by at most 0.46 of its tolerance when it says it converged; at 10 um and 1 um
/// (where the reference is at least 4 times finer) the error is measured and printed. On 6,000
/// poses: 1,500 each of the built-in robot, the tripod and a hexagon with anchors at different
/// heights, and 500 each of three random robots, the true anchors up to R off. A measurement
/// (a few minutes on 2 cores):
/// `cargo test --release -p dscr --test geometric -- --ignored --nocapture tolerance_audit`.
#[test]
#[ignore = "a measurement: 6,000 poses at four tolerances"]
fn tolerance_audit_the_error_estimate_bounds_the_centroid_error() {
    use rayon::prelude::*;
    let hexagon = Robot::from_anchors(
        "hexagon",
        &[
            [2.0, 0.0, 1.2],
            [1.0, 1.732, -0.3],
            [-1.0, 1.732, 0.5],
            [-2.0, 0.0, 0.9],
            [-1.0, -1.732, 0.0],
            [1.0, -1.732, 1.0],
        ],
    )
    .and_then(|r| r.with_anchor_radius(0.1))
    .unwrap();
    let tripod = robots::tripod();
    let tripod = match tripod.anchor_radius() {
        Some(_) => tripod,
        None => tripod.with_anchor_radius(0.1).unwrap(),
    };
    let robots = [
        (robots::aras_cam(), 1500),
        (tripod, 1500),
        (hexagon, 1500),
        (random_robot(1), 500),
        (random_robot(2), 500),
        (random_robot(3), 500),
    ];
    let mut worst: Vec<(f64, f64, usize)> = Vec::new();
    for (seed, (robot, count)) in robots.iter().enumerate() {
        let solver = Geometric::new(robot).unwrap();
        let finest = solver.min_tolerance();
        let reference = solver.clone().with_tolerance(finest).unwrap();
        let tolerances: Vec<f64> = [1e-3, 1e-4, 1e-5, 1e-6]
            .into_iter()
            .filter(|t| *t >= 4.0 * finest)
            .collect();
        let readings = random_readings(robot, *count, 100 + seed as u64);
        // Per tolerance: the largest error over the tolerance, and the poses measured.
        let ratios: Vec<Vec<f64>> = readings
            .par_iter()
            .filter_map(|lengths| {
                let exact = reference.solve(lengths).ok().filter(|s| s.converged)?;
                Some(
                    tolerances
                        .iter()
                        .map(|&t| {
                            // A solve that says it did not converge claims only its
                            // `centroid_error`; it is counted apart (NaN here).
                            let s = solver.clone().with_tolerance(t).unwrap().solve(lengths);
                            s.ok()
                                .filter(|s| s.converged)
                                .map_or(f64::NAN, |s| (s.position - exact.position).norm() / t)
                        })
                        .collect(),
                )
            })
            .collect();
        for (k, &t) in tolerances.iter().enumerate() {
            let largest = ratios.iter().map(|r| r[k]).fold(0.0, f64::max);
            let unconverged = ratios.iter().filter(|r| r[k].is_nan()).count();
            println!(
                "{}: tolerance {t:e} m, {} poses ({unconverged} not converged, as they say), \
                 largest error {largest:.3} of the tolerance",
                robot.name(),
                ratios.len()
            );
            worst.push((largest, t, ratios.len()));
        }
    }
    let measured: usize = worst.iter().filter(|w| w.1 == 1e-4).map(|w| w.2).sum();
    println!("{measured} poses");
    for t in [1e-3, 1e-4, 1e-5, 1e-6] {
        let largest = worst
            .iter()
            .filter(|w| w.1 == t)
            .map(|w| w.0)
            .fold(0.0, f64::max);
        println!("tolerance {t:e} m: largest error {largest:.3} of the tolerance");
        // At the default and coarser the estimate bounds the error with room to spare; finer
        // tolerances are reported in docs/findings.md as measured (they can exceed it).
        if t >= 1e-4 {
            assert!(largest <= 0.46, "an estimate erred by {largest} of {t} m");
        }
    }
}
