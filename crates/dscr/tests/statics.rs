//! The statics of a point mass: the tension distribution holds the load within the limits on
//! random robots, agrees with a hand solve for three cables, with a search over the null space
//! for four and with an enumeration of the feasible set's vertices for up to eight, moves
//! continuously along a line, and names the cables that go slack.

mod common;

use dscr::statics::{StructureMatrix, tension_distribution};
use dscr::{Cable, Error, Platform, Robot, TensionLimits};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

/// Unit vectors (no unit) from `p` to the anchors of `robot`, computed here.
fn directions(robot: &Robot, p: &Vector3<f64>) -> Vec<Vector3<f64>> {
    robot.anchors().map(|a| (a - p).normalize()).collect()
}

/// A robot with these limits (N) on every cable and a platform of `mass` (kg).
fn with_physics(robot: &Robot, mass: f64, limits: TensionLimits) -> Robot {
    let cables = robot
        .cables()
        .iter()
        .map(|c| c.clone().with_tension_limits(limits))
        .collect();
    Robot::new(robot.name(), cables)
        .unwrap()
        .with_platform(Platform::new(mass).unwrap())
}

/// Whether some vertex of `{t : A t = b, lo <= t <= hi}` exists within `tolerance` (N): every
/// choice of three basic cables with the others at a finite limit, solved by LU. The set is
/// bounded for a suspended robot (every column points up and `t >= lo`), so it is empty
/// exactly when it has no vertex.
fn some_vertex_is_feasible(
    columns: &[Vector3<f64>],
    b: &Vector3<f64>,
    limits: &[TensionLimits],
    tolerance: f64,
) -> bool {
    let n = columns.len();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let others: Vec<usize> = (0..n).filter(|c| ![i, j, k].contains(c)).collect();
                for sides in 0u32..1 << others.len() {
                    let mut rest = *b;
                    let mut finite = true;
                    for (bit, &c) in others.iter().enumerate() {
                        let limit = if sides >> bit & 1 == 0 {
                            limits[c].min()
                        } else {
                            limits[c].max()
                        };
                        finite &= limit.is_finite();
                        rest -= columns[c] * limit;
                    }
                    if !finite {
                        continue;
                    }
                    let basis = Matrix3::from_columns(&[columns[i], columns[j], columns[k]]);
                    let Some(t) = basis.lu().solve(&rest) else {
                        continue;
                    };
                    if [i, j, k].iter().zip(t.iter()).all(|(&c, &t)| {
                        t >= limits[c].min() - tolerance && t <= limits[c].max() + tolerance
                    }) {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// Tension limits (N) as a robot file may give them: the default, a minimum only, or both.
fn limits() -> impl Strategy<Value = TensionLimits> {
    prop_oneof![
        Just(TensionLimits::DEFAULT),
        (0.0f64..20.0).prop_map(|min| TensionLimits::new(min, f64::INFINITY).unwrap()),
        (0.0f64..20.0, 1.0f64..400.0)
            .prop_map(|(min, extra)| TensionLimits::new(min, min + extra).unwrap()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// On random robots of 3 to 8 cables: the tensions hold the weight to round-off, a
    /// feasible distribution keeps every limit, its margin is the formula's, its optimality
    /// conditions hold (it has the least 2-norm), and feasibility agrees with an enumeration
    /// of the feasible set's vertices.
    #[test]
    fn the_distribution_holds_the_load_within_the_limits(
        (layout, p) in common::layout_and_position(),
        mass in 0.1f64..100.0,
        limits in limits(),
    ) {
        let robot = with_physics(&layout.robot(), mass, limits);
        let d = robot.tension_distribution(&p).unwrap();
        let u = directions(&robot, &p);
        let t = d.tensions();
        prop_assert_eq!(t.len(), u.len());
        let weight = Vector3::new(0.0, 0.0, -mass * 9.81);
        let force: Vector3<f64> = u.iter().zip(t).map(|(u, t)| u * *t).sum();
        let size = weight.norm() + t.iter().map(|t| t.abs()).sum::<f64>();
        prop_assert!((force + weight).norm() <= 1e-10 * size, "{:?}", force + weight);

        let scale = weight.norm() + limits.min() + if limits.max().is_finite() { limits.max() } else { 0.0 };
        let tolerance = 1e-8 * scale;
        let margin = t.iter().map(|t| (t - limits.min()).min(limits.max() - t)).fold(f64::INFINITY, f64::min);
        prop_assert!((d.margin() - margin).abs() <= 1e-12 * scale);
        let brute = some_vertex_is_feasible(&u, &-weight, &vec![limits; u.len()], tolerance);
        if d.feasible() {
            prop_assert!(margin >= -tolerance, "{t:?}");
            prop_assert!(brute, "feasible by the solver, no feasible vertex: {t:?}");
            // KKT: the free tensions are A_F^T nu; each cable at a limit has a multiplier
            // s_j (t_j - a_j . nu) >= 0 (s = +1 at its minimum, -1 at its maximum).
            let free: Vec<usize> = (0..t.len())
                .filter(|&i| t[i] > limits.min() + tolerance && t[i] < limits.max() - tolerance)
                .collect();
            if free.len() >= 3 {
                let gram: Matrix3<f64> = free.iter().map(|&i| u[i] * u[i].transpose()).sum();
                let rhs: Vector3<f64> = free.iter().map(|&i| u[i] * t[i]).sum();
                let nu = gram.lu().solve(&rhs).unwrap();
                for &i in &free {
                    prop_assert!((u[i].dot(&nu) - t[i]).abs() <= 1e-7 * scale, "cable {}", i + 1);
                }
                for i in (0..t.len()).filter(|i| !free.contains(i)) {
                    let sign = if (t[i] - limits.min()).abs() <= tolerance { 1.0 } else { -1.0 };
                    prop_assert!(sign * (t[i] - u[i].dot(&nu)) >= -1e-7 * scale, "cable {}", i + 1);
                }
            }
        } else {
            prop_assert!(margin < 0.0);
            prop_assert!(d.slack_cables().count() + d.overloaded_cables().count() > 0);
            prop_assert!(!some_vertex_is_feasible(&u, &-weight, &vec![limits; u.len()], -tolerance),
                "infeasible by the solver, but a vertex is inside the limits: {t:?}");
            for c in d.slack_cables() {
                prop_assert!(t[c - 1] < limits.min());
            }
        }
    }

    /// Four cables: the tensions are `t_p + lambda v` (t_p the pseudo-inverse solution, v the
    /// null vector), `|t|^2 = |t_p|^2 + lambda^2` for a unit v orthogonal to t_p. A search
    /// over a fine grid of lambda finds the feasible interval and its least-norm point:
    /// the solver's tensions agree to the grid's resolution, and so does feasibility.
    #[test]
    fn four_cables_agree_with_a_search_over_the_null_space(
        (layout, p) in common::layout_with(4..=4, common::Heights::Any).prop_flat_map(|l| {
            let p = common::position_below(&l, 0.05..1.5);
            (Just(l), p)
        }),
        mass in 0.5f64..50.0,
        limits in limits(),
    ) {
        let robot = with_physics(&layout.robot(), mass, limits);
        let u = directions(&robot, &p);
        let a = nalgebra::Matrix3x4::from_columns(&[u[0], u[1], u[2], u[3]]);
        // The null vector from the 3 x 3 minors (Cramer), normalised.
        let minor = |skip: usize| {
            let cols: Vec<Vector3<f64>> = (0..4).filter(|&c| c != skip).map(|c| u[c]).collect();
            Matrix3::from_columns(&cols).determinant()
        };
        let v = nalgebra::Vector4::new(minor(0), -minor(1), minor(2), -minor(3)).normalize();
        prop_assert!((a * v).norm() < 1e-12);
        let b = Vector3::new(0.0, 0.0, mass * 9.81);
        let t_p = a.transpose() * (a * a.transpose()).try_inverse().unwrap() * b;
        let smallest = v.iter().map(|x| x.abs()).fold(f64::INFINITY, f64::min);
        prop_assume!(smallest > 1e-3);
        let reach = 2.0 * (t_p.amax() + limits.min() + 1.0) / smallest;
        let steps = 200_000;
        let h = 2.0 * reach / steps as f64;
        let mut best: Option<(f64, f64)> = None; // (lambda, |t|)
        for k in 0..=steps {
            let lambda = -reach + k as f64 * h;
            let t = t_p + v * lambda;
            if t.iter().all(|t| *t >= limits.min() && *t <= limits.max()) {
                let norm = t.norm();
                if best.is_none_or(|(_, n)| norm < n) {
                    best = Some((lambda, norm));
                }
            }
        }
        let d = robot.tension_distribution(&p).unwrap();
        let ours = nalgebra::Vector4::from_column_slice(d.tensions());
        match best {
            Some((lambda, _)) => {
                prop_assert!(d.feasible(), "the search found lambda = {lambda}: {:?}", t_p + v * lambda);
                prop_assert!((ours - (t_p + v * lambda)).amax() <= 1.01 * h + 1e-9 * b.norm(),
                    "{ours:?} against {:?}", t_p + v * lambda);
            }
            // An interval narrower than the grid step can hide between its points; then no
            // tension is further inside its limits than |v_i| h.
            None => prop_assert!(!d.feasible() || d.margin() <= h, "{ours:?}"),
        }
    }
}

/// Three cables: the tensions are the unique solution of the 3 x 3 system, here by Cramer's
/// rule; outside the anchors' footprint one of them is negative and the solver names it.
#[test]
fn three_cables_have_the_unique_solution() {
    let robot = with_physics(
        &Robot::from_anchors(
            "tripod",
            &[[0.0, 0.0, 2.0], [2.0, 0.0, 2.0], [1.0, 2.0, 2.5]],
        )
        .unwrap(),
        3.0,
        TensionLimits::new(0.0, f64::INFINITY).unwrap(),
    );
    let b = Vector3::new(0.0, 0.0, 3.0 * 9.81);
    for (p, feasible) in [
        (Vector3::new(1.0, 0.7, 0.0), true),
        (Vector3::new(0.4, 0.3, -3.0), true),
        (Vector3::new(3.0, 0.7, 0.5), false),
    ] {
        let u = directions(&robot, &p);
        let det = |c: [Vector3<f64>; 3]| Matrix3::from_columns(&c).determinant();
        let d = det([u[0], u[1], u[2]]);
        let expected = [
            det([b, u[1], u[2]]) / d,
            det([u[0], b, u[2]]) / d,
            det([u[0], u[1], b]) / d,
        ];
        let result = robot.tension_distribution(&p).unwrap();
        for (t, e) in result.tensions().iter().zip(expected) {
            assert!(
                (t - e).abs() <= 1e-12 * b.norm(),
                "{t} against {e} at {p:?}"
            );
        }
        assert_eq!(result.feasible(), feasible, "{expected:?}");
        let negative: Vec<usize> = (1..=3).filter(|&c| expected[c - 1] < 0.0).collect();
        assert_eq!(result.slack_cables().collect::<Vec<_>>(), negative);
    }
}

/// The tensions along a line through the workspace, sampled at two steps: where a cable
/// reaches its minimum (margin 0) and leaves it again the largest change between samples
/// still shrinks with the step, as it does for a continuous function, rather than staying a
/// jump.
#[test]
fn the_distribution_is_continuous_along_a_line() {
    let robot = with_physics(
        &dscr::robots::aras_cam(),
        2.0,
        TensionLimits::new(3.0, 60.0).unwrap(),
    );
    let (from, to) = (Vector3::new(-1.0, -1.0, -2.0), Vector3::new(2.8, 1.9, -3.2));
    let largest_jump = |samples: usize| {
        let mut previous: Option<Vec<f64>> = None;
        let (mut jump, mut at_limit, mut inside) = (0.0f64, 0, 0);
        for k in 0..=samples {
            let p = from + (to - from) * (k as f64 / samples as f64);
            let d = robot.tension_distribution(&p).unwrap();
            assert!(d.feasible(), "{p:?}: {:?}", d.tensions());
            if d.margin() == 0.0 {
                at_limit += 1;
            } else {
                inside += 1;
            }
            if let Some(before) = &previous {
                let change = before
                    .iter()
                    .zip(d.tensions())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                jump = jump.max(change);
            }
            previous = Some(d.tensions().to_vec());
        }
        (jump, at_limit, inside)
    };
    let (coarse, at_limit, inside) = largest_jump(1_000);
    assert!(
        at_limit > 30 && inside > 30,
        "the line should cross the limits: {at_limit} samples at a limit, {inside} inside"
    );
    let (fine, ..) = largest_jump(10_000);
    assert!(fine < 0.2 * coarse, "{fine} N against {coarse} N");
    // 4.9 mm of path between samples: a few newtons at most.
    assert!(coarse < 2.0, "{coarse} N");
}

#[test]
fn slack_and_overloaded_cables_are_named() {
    let robot = dscr::robots::aras_cam().with_platform(Platform::new(2.0).unwrap());
    // East of the anchors every cable pulls west: the two west cables would have to push.
    let p = Vector3::new(4.5, 0.0, -2.0);
    let d = robot.tension_distribution(&p).unwrap();
    assert!(!d.feasible() && d.margin() < 0.0);
    assert_eq!(d.slack_cables().collect::<Vec<_>>(), [1, 2]);
    assert_eq!(
        d.check().unwrap_err().to_string(),
        "no tensions within the limits hold the platform at position [4.5, 0.0, -2.0]: cables 1, 2 below min_tension"
    );
    // Infeasible, the tensions are the pseudo-inverse ones: symmetric about y = 0.
    let t = d.tensions();
    assert!((t[0] - t[1]).abs() < 1e-12 && (t[2] - t[3]).abs() < 1e-12);

    // High up under the centre the shallow cables need 82 N each: over a 60 N limit.
    let limited = with_physics(&robot, 2.0, TensionLimits::new(1.0, 60.0).unwrap());
    let d = limited
        .tension_distribution(&Vector3::new(0.0, 0.0, -0.3))
        .unwrap();
    // Each cable's vertical share is a quarter of the weight: T = m g / 4 * |P - A| / 0.3.
    let expected = 2.0 * 9.81 / 4.0 * (25.0f64 + 0.09).sqrt() / 0.3;
    assert!(d.tensions().iter().all(|t| (t - expected).abs() < 1e-9));
    assert_eq!(d.overloaded_cables().collect::<Vec<_>>(), [1, 2, 3, 4]);
    assert!((d.margin() - (60.0 - expected)).abs() < 1e-9);
    assert_eq!(
        d.check().unwrap_err().to_string(),
        "no tensions within the limits hold the platform at position [0.0, 0.0, -0.3]: cables 1, 2, 3, 4 above max_tension"
    );
}

#[test]
fn statics_need_a_platform_mass_and_a_regular_structure_matrix() {
    let robot = dscr::robots::aras_cam();
    let error = robot
        .tension_distribution(&Vector3::new(0.0, 0.0, -2.0))
        .unwrap_err();
    assert_eq!(error, Error::NoPlatformMass);
    assert_eq!(
        error.to_string(),
        "the robot has no platform mass, which the statics need: add `[platform]` with `mass = ...` (kg) to the robot file"
    );
    // In the anchors' plane every cable is horizontal: nothing holds the weight.
    let robot = robot.with_platform(Platform::new(1.0).unwrap());
    let error = robot
        .tension_distribution(&Vector3::new(0.0, 0.0, 0.0))
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "at position [0.0, 0.0, 0.0] the cable directions do not span space (the structure matrix has rank below 3): no tensions balance the load"
    );
    // The lower-level function checks its arguments.
    let a = robot
        .structure_matrix(&Vector3::new(0.0, 0.0, -2.0))
        .unwrap();
    assert_eq!(
        tension_distribution(&a, &Vector3::zeros(), &[TensionLimits::DEFAULT; 3]),
        Err(Error::CableCount {
            expected: 4,
            found: 3
        })
    );
    let error = tension_distribution(
        &a,
        &Vector3::new(0.0, f64::NAN, 0.0),
        &[TensionLimits::DEFAULT; 4],
    )
    .unwrap_err();
    assert_eq!(error.to_string(), "load = NaN must be finite (N)");
    assert!(StructureMatrix::new(Vector3::zeros(), &[Vector3::z(); 2]).is_err());
}

/// With pulleys the columns run to the pulleys' exit points, not the anchors.
#[test]
fn pulleys_move_the_columns_to_the_exit_points() {
    let pulley = dscr::winch::Pulley::new(0.3, [0.0, 0.0, 1.0]).unwrap();
    let robot = dscr::robots::aras_cam().with_pulleys(Some(pulley)).unwrap();
    let p = Vector3::new(1.0, 0.5, -2.0);
    let a = robot.structure_matrix(&p).unwrap();
    for (i, u) in a.columns().iter().enumerate() {
        let path = robot.cable_path(i, &p).unwrap();
        assert!((u - (path.exit - p).normalize()).norm() < 1e-12);
        assert!((path.exit - robot.cables()[i].anchor).norm() > 0.1);
    }
    let _ = Cable::new([0.0; 3]);
}

/// ARAS-CAM with a 2 kg platform and the default limits (1 N, no maximum): its whole
/// workspace box is wrench-feasible, on a 0.1 m grid (the figure of docs/findings.md).
#[test]
fn the_built_in_robot_holds_a_2_kg_platform_everywhere_in_its_box() {
    let robot = dscr::robots::aras_cam().with_platform(Platform::new(2.0).unwrap());
    let grid = robot.workspace_or_default().grid(0.1).unwrap();
    let points: Vec<Vector3<f64>> = grid.points().collect();
    let results = dscr::statics::tension_distributions(&robot, &points, &|_| {}).unwrap();
    assert_eq!(results.len(), 119_493);
    let feasible = results
        .iter()
        .filter(|r| r.as_ref().unwrap().feasible())
        .count();
    assert_eq!(feasible, results.len());
}

/// A calibrated robot keeps the nominal one's platform and cable physics: the readings say
/// nothing about them, and the calibrated robot file must still serve the statics.
#[test]
fn calibration_keeps_the_platform_and_the_cable_physics() {
    use dscr::calibration::{CalibrationOptions, calibrate};
    let limits = TensionLimits::new(2.0, 300.0).unwrap();
    let nominal = with_physics(&dscr::robots::aras_cam(), 2.0, limits)
        .with_anchor_radius(0.25)
        .unwrap()
        .with_workspace(*dscr::robots::aras_cam().workspace().unwrap())
        .unwrap();
    let scenario = dscr::testing::CalibrationScenario::new(&nominal, 30, 1).unwrap();
    let result = calibrate(
        &scenario.nominal,
        &scenario.measurements,
        &CalibrationOptions::default(),
    )
    .unwrap();
    assert_eq!(result.robot.platform(), nominal.platform());
    assert!(
        result
            .robot
            .cables()
            .iter()
            .all(|c| c.tension_limits == limits)
    );
    assert!(
        result
            .robot
            .tension_distribution(&Vector3::new(0.0, 0.0, -2.0))
            .unwrap()
            .feasible()
    );
}
