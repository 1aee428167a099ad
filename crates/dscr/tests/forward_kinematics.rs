//! Forward kinematics against independent references: inverse kinematics round trips on random
//! geometries, the paper's closed forms computed here by hand, an independent Newton minimiser,
//! and the errors and warnings a caller relies on.

mod common;

use dscr::fk::{
    Conventional, FkOptions, FkSolution, ForwardKinematics, LeastSquares, Method, Nonlinear,
    Warning,
};
use dscr::{Cable, Error, Robot, robots};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4x2, Vector2, Vector3, Vector4};
use proptest::prelude::*;

/// The methods that recover the pose from exact lengths to round-off; `geometric` gives the
/// centroid of a region of size R instead (tests/geometric.rs).
const EXACT: [Method; 3] = [
    Method::Conventional,
    Method::LeastSquares,
    Method::Nonlinear,
];

fn solver(method: Method, robot: &Robot) -> Box<dyn ForwardKinematics> {
    method
        .solver(robot, FkOptions::for_robot(robot))
        .unwrap_or_else(|e| panic!("{method} solver for {robot:?}: {e}"))
}

/// Condition number of the matrix of unit cable directions of the first `used` cables at `p`,
/// from nalgebra's SVD (the library bounds it from the Gram matrix without an SVD).
fn direction_condition(robot: &Robot, p: &Vector3<f64>, used: usize) -> f64 {
    let rows: Vec<Vector3<f64>> = robot
        .anchors()
        .take(used)
        .map(|a| (p - a).normalize())
        .collect();
    let j = DMatrix::from_fn(used, 3, |r, c| rows[r][c]);
    let s = j.singular_values();
    s.max() / s.min()
}

/// What a solve of exact lengths must satisfy: the pose to round-off, no residual, and the
/// closed forms' fixed iteration count.
fn assert_recovers(
    method: Method,
    robot: &Robot,
    truth: &Vector3<f64>,
    solution: &FkSolution,
) -> Result<(), TestCaseError> {
    let span = robot.span();
    let used = if method == Method::Conventional {
        3
    } else {
        robot.cable_count()
    };
    let condition = direction_condition(robot, truth, used);
    let tolerance = 1e-9 * span * condition.max(1.0);
    let error = (solution.position - truth).norm();
    prop_assert!(
        error <= tolerance,
        "{method}: error {error:e} m > {tolerance:e} m (condition {condition})"
    );
    prop_assert!(
        solution.residual_rms <= 1e-9 * span,
        "{method}: {solution:?}"
    );
    prop_assert!(
        solution.residual_max <= 1e-9 * span,
        "{method}: {solution:?}"
    );
    prop_assert!(solution.converged, "{method}: {solution:?}");
    if method != Method::Nonlinear {
        prop_assert_eq!(solution.iterations, 0, "{}", method);
    }
    // The reported condition bounds the 2-norm one within sqrt(3), as documented.
    let slack = 1e-9 + 1e-12 * condition * condition;
    prop_assert!(
        solution.condition >= condition * (1.0 - slack)
            && solution.condition <= 3f64.sqrt() * condition * (1.0 + slack),
        "{method}: condition {} vs SVD {condition}",
        solution.condition
    );
    for warning in [
        Warning::InconsistentLengths,
        Warning::NotConverged,
        Warning::OutsideWorkspace,
        Warning::AmbiguousMirror,
    ] {
        prop_assert!(
            !solution.warnings.contains(warning),
            "{method}: {solution:?}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Least squares and nonlinear use every cable, so any pose below the anchors works.
    #[test]
    fn all_cable_methods_invert_inverse_kinematics((robot, truth) in common::robot_and_position()) {
        let readings = robot.inverse_kinematics(&truth)?;
        for (reading, length) in readings.iter().zip(common::distances(&robot, &truth)) {
            prop_assert!((reading - length).abs() <= 1e-14 * length);
        }
        for method in [Method::LeastSquares, Method::Nonlinear] {
            let s = solver(method, &robot);
            prop_assert_eq!(s.method(), method);
            let solution = s.solve(&readings)?;
            assert_recovers(method, &robot, &truth, &solution)?;
            prop_assert_eq!(s.solve_position(&readings)?, solution.position);
        }
    }

    /// Conventional keeps the root below the plane of anchors 1-3, so poses must be there.
    #[test]
    fn conventional_inverts_inverse_kinematics((robot, truth) in common::robot_and_position()) {
        prop_assume!(common::depth_below_first_three(&robot, &truth) > 0.02 * robot.span());
        let readings = robot.inverse_kinematics(&truth)?;
        let s = solver(Method::Conventional, &robot);
        prop_assert_eq!(s.method(), Method::Conventional);
        let solution = s.solve(&readings)?;
        assert_recovers(Method::Conventional, &robot, &truth, &solution)?;
        prop_assert_eq!(s.solve_position(&readings)?, solution.position);
    }

    /// Readings are the true lengths plus each cable's offset, and every method removes it.
    #[test]
    fn length_offsets_are_added_by_ik_and_removed_by_fk(
        (layout, truth, offsets) in common::layout_and_position().prop_flat_map(|(l, p)| {
            let n = l.anchors.len();
            (Just(l), Just(p), proptest::collection::vec(-2.0f64..2.0, n))
        })
    ) {
        let robot = common::with_offsets(&layout, &offsets);
        let readings = robot.inverse_kinematics(&truth)?;
        for ((reading, length), offset) in readings.iter().zip(common::distances(&robot, &truth)).zip(&offsets) {
            prop_assert!((reading - (length + offset)).abs() <= 1e-12 * (length + offset.abs()));
        }
        let conventional_applies = common::depth_below_first_three(&robot, &truth) > 0.02 * robot.span();
        for method in EXACT {
            if method == Method::Conventional && !conventional_applies {
                continue;
            }
            let solution = solver(method, &robot).solve(&readings)?;
            assert_recovers(method, &robot, &truth, &solution)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Anchors in one tilted plane (coplanar only to round-off): every method must see the
    /// plane, as a full-rank solve of a rank-2 system would be all round-off.
    #[test]
    fn tilted_coplanar_anchors_invert_inverse_kinematics(
        (layout, truth, slope) in common::layout_with(3..=8, common::Heights::Flat).prop_flat_map(|l| {
            let p = common::position_below(&l, 0.05..1.5);
            (Just(l), p, proptest::array::uniform2(-0.4f64..0.4))
        })
    ) {
        let c = layout.centre;
        let height = |x: f64, y: f64| c.z + slope[0] * (x - c.x) + slope[1] * (y - c.y);
        let anchors: Vec<[f64; 3]> = layout.anchors.iter().map(|a| [a[0], a[1], height(a[0], a[1])]).collect();
        let robot = Robot::from_anchors("tilted", &anchors)?;
        // The pose keeps its depth below the plane.
        let truth = Vector3::new(truth.x, truth.y, height(truth.x, truth.y) - (c.z - truth.z));
        let readings = robot.inverse_kinematics(&truth)?;
        for method in EXACT {
            let solution = solver(method, &robot).solve(&readings)?;
            assert_recovers(method, &robot, &truth, &solution)?;
        }
    }
}

/// A pose in the paper's rectangle layout with sides `a`, `b` at height `h`, and independent
/// length perturbations (a fraction of the span each) that make the lengths inconsistent.
fn rectangle_case() -> impl Strategy<Value = (f64, f64, f64, Vector3<f64>, [f64; 4])> {
    (
        2.0f64..20.0,
        2.0f64..20.0,
        -50.0f64..50.0,
        (-0.4f64..0.4, -0.4f64..0.4, 0.3f64..1.5),
        proptest::array::uniform4(-0.02f64..0.02),
    )
        .prop_map(|(a, b, h, (fx, fy, fz), noise)| {
            let span = a.hypot(b);
            let truth = Vector3::new(fx * a, fy * b, h - fz * span);
            (a, b, h, truth, noise.map(|e| e * span))
        })
}

fn rectangle_anchors(a: f64, b: f64, h: f64) -> [Vector3<f64>; 4] {
    [
        Vector3::new(-a / 2.0, -b / 2.0, h),
        Vector3::new(-a / 2.0, b / 2.0, h),
        Vector3::new(a / 2.0, b / 2.0, h),
        Vector3::new(a / 2.0, -b / 2.0, h),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// THEORY.md eq. 4 by hand, on lengths that fit no pose; the fourth is far off.
    #[test]
    fn conventional_is_the_papers_closed_form(
        (a, b, h, truth, noise) in rectangle_case(),
        l4_error in -0.9f64..1.0,
    ) {
        let robot = robots::rectangle("rect", a, b, h)?;
        let span = a.hypot(b);
        let mut l: Vec<f64> = common::distances(&robot, &truth).iter().zip(noise).map(|(l, e)| l + e).collect();
        l[3] *= 1.0 + l4_error;
        let x = (l[1].powi(2) - l[2].powi(2)) / (2.0 * a);
        let y = (l[0].powi(2) - l[1].powi(2)) / (2.0 * b);
        let root = l[0].powi(2) - (x + a / 2.0).powi(2) - (y + b / 2.0).powi(2);
        prop_assume!(root > (0.05 * span).powi(2));
        let expected = Vector3::new(x, y, h - root.sqrt());
        let solution = Conventional::new(&robot)?.solve(&l)?;
        let error = (solution.position - expected).norm();
        prop_assert!(error <= 1e-9 * (span + h.abs()), "{:?} vs {expected:?}", solution.position);
        prop_assert_eq!(solution.iterations, 0);
        // The pose lies on the spheres of cables 1-3, so the largest residual is cable 4's.
        let r4 = (expected - rectangle_anchors(a, b, h)[3]).norm() - l[3];
        prop_assert!((solution.residual_max - r4.abs()).abs() <= 1e-9 * span, "{} vs {r4}", solution.residual_max);
    }

    /// THEORY.md eqs. 13-19 by hand: the 2-unknown least squares X = (U^T U)^-1 U^T theta of
    /// the cyclic pairs, then z from cable 1.
    #[test]
    fn least_squares_is_the_papers_estimator((a, b, h, truth, noise) in rectangle_case()) {
        let robot = robots::rectangle("rect", a, b, h)?;
        let anchors = rectangle_anchors(a, b, h);
        let span = a.hypot(b);
        let l: Vec<f64> = common::distances(&robot, &truth).iter().zip(noise).map(|(l, e)| l + e).collect();
        let mut u = Matrix4x2::zeros();
        let mut theta = Vector4::zeros();
        for (row, (i, j)) in [(0, 1), (1, 2), (2, 3), (3, 0)].into_iter().enumerate() {
            let d = 2.0 * (anchors[j] - anchors[i]);
            u[(row, 0)] = d.x;
            u[(row, 1)] = d.y;
            theta[row] = l[i].powi(2) - l[j].powi(2) - anchors[i].norm_squared() + anchors[j].norm_squared();
        }
        let xy: Vector2<f64> = (u.transpose() * u).try_inverse().expect("U has rank 2") * u.transpose() * theta;
        let root = l[0].powi(2) - (xy.x - anchors[0].x).powi(2) - (xy.y - anchors[0].y).powi(2);
        prop_assume!(root > (0.05 * span).powi(2));
        let expected = Vector3::new(xy.x, xy.y, anchors[0].z - root.sqrt());
        let solution = LeastSquares::new(&robot)?.solve(&l)?;
        let error = (solution.position - expected).norm();
        prop_assert!(error <= 1e-9 * (span + h.abs()), "{:?} vs {expected:?}", solution.position);
        prop_assert_eq!(solution.iterations, 0);
        let squares: f64 = anchors.iter().zip(&l).map(|(a, l)| ((expected - a).norm() - l).powi(2)).sum();
        prop_assert!((solution.residual_rms - (squares / 4.0).sqrt()).abs() <= 1e-9 * span);
    }

    /// The same estimator for any number of cables at one height, with the anchors anywhere.
    #[test]
    fn least_squares_is_the_papers_estimator_on_flat_layouts(
        (layout, truth, noise) in common::layout_with(3..=8, common::Heights::Flat).prop_flat_map(|l| {
            let n = l.anchors.len();
            let p = common::position_below(&l, 0.3..1.5);
            (Just(l), p, proptest::collection::vec(-0.01f64..0.01, n))
        })
    ) {
        let robot = layout.robot();
        let span = robot.span();
        let n = robot.cable_count();
        let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
        let l: Vec<f64> = common::distances(&robot, &truth).iter().zip(&noise).map(|(l, e)| l + e * span).collect();
        let u = DMatrix::from_fn(n, 2, |row, c| 2.0 * (anchors[(row + 1) % n][c] - anchors[row][c]));
        let theta = DVector::from_fn(n, |i, _| {
            let j = (i + 1) % n;
            l[i].powi(2) - l[j].powi(2) - anchors[i].norm_squared() + anchors[j].norm_squared()
        });
        let xy = (u.transpose() * &u).try_inverse().expect("U has rank 2") * u.transpose() * theta;
        let root = l[0].powi(2) - (xy[0] - anchors[0].x).powi(2) - (xy[1] - anchors[0].y).powi(2);
        prop_assume!(root > (0.05 * span).powi(2));
        let expected = Vector3::new(xy[0], xy[1], anchors[0].z - root.sqrt());
        let solution = LeastSquares::new(&robot)?.solve(&l)?;
        let scale = span + anchors.iter().map(|a| a.norm()).fold(0.0, f64::max);
        let tolerance = 1e-9 * scale * (1.0 + span / root.sqrt());
        let error = (solution.position - expected).norm();
        prop_assert!(error <= tolerance, "{:?} vs {expected:?}: {error:e}", solution.position);
    }
}

/// The local minimum of `sum (|p - a_i| - l_i)^2` in whose basin `start` lies: Newton's
/// method with the exact Hessian, shifted by a multiple of the identity until it is positive
/// definite and the step descends, in coordinates relative to anchor 1.
fn newton_minimum(anchors: &[Vector3<f64>], lengths: &[f64], start: Vector3<f64>) -> Vector3<f64> {
    let origin = anchors[0];
    let rel: Vec<Vector3<f64>> = anchors.iter().map(|a| a - origin).collect();
    let scale = rel.iter().map(|a| a.norm()).fold(0.0, f64::max);
    let mut p = start - origin;
    for _ in 0..500 {
        let mut gradient = Vector3::zeros();
        let mut hessian = Matrix3::zeros();
        for (a, l) in rel.iter().zip(lengths) {
            let d = p - a;
            let distance = d.norm();
            let u = d / distance;
            let r = distance - l;
            gradient += u * r;
            hessian +=
                u * u.transpose() + (Matrix3::identity() - u * u.transpose()) * (r / distance);
        }
        let mut shift = 0.0;
        let step = loop {
            if let Some(c) = (hessian + Matrix3::identity() * shift).cholesky() {
                let step = c.solve(&-gradient);
                let tiny = step.norm() <= 1e-9 * scale;
                if tiny || cost(&rel, lengths, &(p + step)) <= cost(&rel, lengths, &p) {
                    break step;
                }
            }
            shift = if shift == 0.0 {
                1e-9 * hessian.trace()
            } else {
                shift * 10.0
            };
        };
        p += step;
        if step.norm() <= 1e-15 * scale {
            break;
        }
    }
    p + origin
}

fn gradient(anchors: &[Vector3<f64>], lengths: &[f64], p: &Vector3<f64>) -> Vector3<f64> {
    anchors
        .iter()
        .zip(lengths)
        .map(|(a, l)| {
            let d = p - a;
            d / d.norm() * (d.norm() - l)
        })
        .sum()
}

fn cost(anchors: &[Vector3<f64>], lengths: &[f64], p: &Vector3<f64>) -> f64 {
    anchors
        .iter()
        .zip(lengths)
        .map(|(a, l)| ((p - a).norm() - l).powi(2))
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// On noisy lengths the nonlinear solution is the least-squares minimum of the length
    /// residuals: where an exact-Hessian Newton iteration from the truth converges, with a
    /// vanishing gradient, and no nearby point does better.
    #[test]
    fn nonlinear_minimises_the_length_residuals(
        (layout, truth, noise) in common::layout().prop_flat_map(|l| {
            let n = l.anchors.len();
            let p = common::position_below(&l, 0.2..1.5);
            (Just(l), p, proptest::collection::vec(-0.002f64..0.002, n))
        })
    ) {
        let robot = layout.robot();
        let span = robot.span();
        let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
        let lengths: Vec<f64> = common::distances(&robot, &truth).iter().zip(&noise).map(|(l, e)| l + e * span).collect();
        let options = FkOptions::for_robot(&robot).with_length_tolerance(span)?;
        let solution = Nonlinear::with_options(&robot, options)?.solve(&lengths)?;
        prop_assert!(solution.converged && !solution.warnings.contains(Warning::NotConverged));
        // No iteration at all when the start fits to round-off (three cables: the closed form
        // is exact on any lengths whose spheres meet).
        prop_assert!(solution.iterations <= dscr::fk::DEFAULT_MAX_ITERATIONS);
        prop_assert!(solution.iterations >= 1 || solution.residual_rms <= 1e-13 * span);

        let reference = newton_minimum(&anchors, &lengths, truth);
        let condition = direction_condition(&robot, &reference, anchors.len());
        let error = (solution.position - reference).norm();
        prop_assert!(error <= 1e-8 * span * condition.max(1.0), "{error:e} m from the Newton minimum (condition {condition})");

        let rel: Vec<Vector3<f64>> = anchors.iter().map(|a| a - anchors[0]).collect();
        let p = solution.position - anchors[0];
        prop_assert!(gradient(&rel, &lengths, &p).norm() <= 1e-9 * span, "gradient {:?}", gradient(&rel, &lengths, &p));
        let best = cost(&rel, &lengths, &p);
        prop_assert!((solution.residual_rms - (best / anchors.len() as f64).sqrt()).abs() <= 1e-12 * span);
        for k in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut q = p;
                q[k] += sign * 1e-4 * span;
                prop_assert!(cost(&rel, &lengths, &q) >= best, "axis {k}, sign {sign}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Regression: with anchors at nearly one height (1 % of the span) and noisy lengths, the
    /// least-squares start can land far above the anchors (its z column is nearly zero), and
    /// the iteration used to settle in the near-mirror minimum above them. The solution is the
    /// minimum below, where an independent Newton iteration from the truth ends.
    #[test]
    fn nonlinear_keeps_below_nearly_coplanar_anchors(
        (layout, truth, noise) in common::layout_with(4..=8, common::Heights::Spread(0.01)).prop_flat_map(|l| {
            let n = l.anchors.len();
            let p = common::position_below(&l, 0.03..0.3);
            (Just(l), p, proptest::collection::vec(-0.003f64..0.003, n))
        })
    ) {
        let robot = layout.robot();
        let span = robot.span();
        let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
        let highest = anchors.iter().map(|a| a.z).fold(f64::NEG_INFINITY, f64::max);
        let lengths: Vec<f64> = common::distances(&robot, &truth).iter().zip(&noise).map(|(l, e)| l + e * span).collect();
        let options = FkOptions::for_robot(&robot).with_length_tolerance(span)?;
        let solver = Nonlinear::with_options(&robot, options)?;
        let reference = newton_minimum(&anchors, &lengths, truth);
        prop_assume!(reference.z < highest);
        let condition = direction_condition(&robot, &reference, anchors.len());
        for solution in [solver.solve(&lengths)?, solver.solve_near(&lengths, &(truth + Vector3::z() * span))?] {
            prop_assert!(solution.position.z < highest, "{solution:?} is above the anchors (truth {truth:?})");
            // Near a singularity the minimum is so flat that the iteration limit can stop
            // the iteration short of it (the solution says so with `NotConverged`);
            // elsewhere it is found to round-off.
            if condition <= dscr::fk::DEFAULT_CONDITION_LIMIT {
                prop_assert!(solution.converged, "{solution:?}");
                let error = (solution.position - reference).norm();
                prop_assert!(error <= 1e-8 * span * condition.max(1.0), "{error:e} m from the Newton minimum {reference:?}: {solution:?}");
            } else {
                prop_assert_eq!(solution.converged, !solution.warnings.contains(Warning::NotConverged));
            }
        }
    }
}

/// Regression: the closed forms took the plane of three tilted anchors from nalgebra's SVD,
/// which loses digits when a singular value is near zero (dimforge/nalgebra#1172), as it always
/// is for three anchors: this pose came back 2.9e-9 m off on a 2 m robot.
#[test]
fn three_tilted_anchors_give_the_pose_to_round_off() {
    let anchors = [
        [-108.1848725153658, 779.9171987486475, -551.1554827443749],
        [-106.4794217958395, 781.0389395304404, -551.369234535315],
        [-108.30679717552472, 781.9285134755152, -551.106301790278],
    ];
    let truth = Vector3::new(-107.66195009246843, 780.951472103058, -553.1286008382039);
    let robot = Robot::from_anchors("tilted", &anchors).unwrap();
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    for method in EXACT {
        let solution = solver(method, &robot).solve(&lengths).unwrap();
        let error = (solution.position - truth).norm();
        assert!(error <= 1e-12 * robot.span(), "{method}: {error:e} m");
    }
}

/// The full linear least-squares solve of the cyclic differences, by nalgebra's SVD: the
/// estimator THEORY.md gives for anchors that are not coplanar.
fn full_difference_solve(anchors: &[Vector3<f64>], lengths: &[f64]) -> Vector3<f64> {
    let n = anchors.len();
    let d = DMatrix::from_fn(n, 3, |r, c| 2.0 * (anchors[(r + 1) % n] - anchors[r])[c]);
    let rhs = DVector::from_fn(n, |r, _| {
        let j = (r + 1) % n;
        lengths[r].powi(2) - lengths[j].powi(2) - anchors[r].norm_squared()
            + anchors[j].norm_squared()
    });
    let p = d.svd(true, true).solve(&rhs, 1e-15).unwrap();
    Vector3::new(p[0], p[1], p[2])
}

/// Regression: anchors coplanar only to a millimetre (a flat ceiling, surveyed) made the full
/// least-squares solve lose four digits on exact lengths (1.1e-8 m on a 5 m robot), and with a
/// millimetre of length noise it is metres off along the normal. Least squares takes the
/// normal part from cable 1's sphere there: exact on exact lengths, and with noise as good as
/// on the truly flat robot.
#[test]
fn nearly_coplanar_anchors_keep_least_squares_exact_and_stable() {
    let flat = robots::aras_cam();
    let heights = [0.0, 0.001, -0.0005, 0.0008];
    let anchors: Vec<[f64; 3]> = flat
        .anchors()
        .zip(heights)
        .map(|(a, z)| [a.x, a.y, z])
        .collect();
    let robot = Robot::from_anchors("surveyed", &anchors).unwrap();
    let points: Vec<Vector3<f64>> = robot.anchors().collect();
    let noise = [0.001, -0.001, 0.001, -0.001];
    for truth in [
        Vector3::new(0.0, 0.0, -2.0),
        Vector3::new(2.5, -1.5, -1.0),
        Vector3::new(-3.0, 2.0, -3.0),
    ] {
        let exact = robot.inverse_kinematics(&truth).unwrap();
        let s = solver(Method::LeastSquares, &robot).solve(&exact).unwrap();
        let error = (s.position - truth).norm();
        assert!(
            error <= 1e-12 * robot.span(),
            "exact at {truth:?}: {error:e} m"
        );

        let noisy: Vec<f64> = exact.iter().zip(noise).map(|(l, e)| l + e).collect();
        let near = solver(Method::LeastSquares, &robot).solve(&noisy).unwrap();
        let flat_noisy: Vec<f64> = flat
            .inverse_kinematics(&truth)
            .unwrap()
            .iter()
            .zip(noise)
            .map(|(l, e)| l + e)
            .collect();
        let on_flat = solver(Method::LeastSquares, &flat)
            .solve(&flat_noisy)
            .unwrap();
        let near_error = (near.position - truth).norm();
        let flat_error = (on_flat.position - truth).norm();
        assert!(
            near_error <= 2.0 * flat_error + 0.002,
            "at {truth:?}: {near_error} m vs {flat_error} m on the flat robot"
        );
        // What the full solve would have given: the test can tell the two apart.
        let full_error = (full_difference_solve(&points, &noisy) - truth).norm();
        assert!(
            full_error > 10.0 * near_error.max(0.01),
            "at {truth:?}: full solve {full_error} m"
        );
    }
}

#[test]
fn wrong_length_count_is_a_cable_count_error() {
    let robot = robots::aras_cam();
    for method in Method::STRAIGHT_CABLE {
        let s = solver(method, &robot);
        for lengths in [&[5.0; 3][..], &[5.0; 5][..], &[][..]] {
            assert_eq!(
                s.solve(lengths).unwrap_err(),
                Error::CableCount {
                    expected: 4,
                    found: lengths.len()
                },
                "{method}"
            );
        }
    }
}

#[test]
fn invalid_length_names_the_cable() {
    let robot = robots::aras_cam();
    let good = robot
        .inverse_kinematics(&Vector3::new(0.5, -1.0, -2.0))
        .unwrap();
    for method in Method::STRAIGHT_CABLE {
        let s = solver(method, &robot);
        for cable in 0..4 {
            for bad in [f64::NAN, -0.5, f64::INFINITY, f64::NEG_INFINITY] {
                let mut lengths = good.clone();
                lengths[cable] = bad;
                match s.solve(&lengths) {
                    Err(Error::InvalidCableLength {
                        cable: c,
                        reading,
                        offset,
                    }) => {
                        assert_eq!(c, cable + 1, "{method}");
                        assert!(reading.total_cmp(&bad).is_eq(), "{method}: {reading}");
                        assert_eq!(offset, 0.0);
                    }
                    other => panic!("{method}, cable {cable}, {bad}: {other:?}"),
                }
                let message = s.solve(&lengths).unwrap_err().to_string();
                assert!(
                    message.starts_with(&format!("cable {}: length", cable + 1)),
                    "{message}"
                );
            }
        }
    }
}

#[test]
fn a_reading_below_its_offset_is_invalid() {
    let anchors = [
        [-4.0, -3.0, 0.0],
        [-4.0, 3.0, 0.0],
        [4.0, 3.0, 0.0],
        [4.0, -3.0, 0.0],
    ];
    let cables = anchors
        .iter()
        .zip([0.0, 0.5, -0.5, 0.0])
        .map(|(&a, o)| Cable::new(a).with_length_offset(o))
        .collect();
    let robot = Robot::new("offsets", cables).unwrap();
    for method in EXACT {
        let s = solver(method, &robot);
        // A reading of 0.3 m is a length of -0.2 m on cable 2 ...
        assert_eq!(
            s.solve(&[5.0, 0.3, 5.0, 5.0]).unwrap_err(),
            Error::InvalidCableLength {
                cable: 2,
                reading: 0.3,
                offset: 0.5
            },
            "{method}"
        );
        // ... but 0.8 m on cable 3, which is not the error.
        assert!(
            !matches!(
                s.solve(&[5.0, 5.5, 0.3, 5.0]),
                Err(Error::InvalidCableLength { .. })
            ),
            "{method}"
        );
    }
}

#[test]
fn lengths_no_position_has_are_errors_not_nan() {
    let robot = robots::aras_cam();
    let lengths = [1.0; 4];
    // Equal lengths put the in-plane point at the centre, 5 m from every anchor, so the root
    // of eqs. 4 and 19 is sqrt(1 - 25).
    for (method, used) in [(Method::Conventional, 3), (Method::LeastSquares, 4)] {
        match solver(method, &robot).solve(&lengths) {
            Err(Error::NoRealRoot { used: u, gap }) => {
                assert_eq!(u, used, "{method}");
                assert!((gap - 24.0).abs() <= 1e-12, "{method}: gap {gap}");
            }
            other => panic!("{method}: {other:?}"),
        }
        // The position alone fails the same way.
        assert!(matches!(
            solver(method, &robot).solve_position(&lengths),
            Err(Error::NoRealRoot { .. })
        ));
        assert!(matches!(
            solver(method, &robot).solve_position(&[1.0, f64::NAN, 1.0, 1.0]),
            Err(Error::InvalidCableLength { cable: 2, .. })
        ));
    }
    // |P - A1| + |P - A3| >= 10 m and likewise for A2, A4, so the residuals sum to at least
    // 16 m and their RMS is at least 4 m wherever P is.
    match solver(Method::Nonlinear, &robot).solve(&lengths) {
        Err(Error::InconsistentLengths {
            residual_rms,
            limit,
        }) => {
            assert!(residual_rms >= 4.0 - 1e-9, "{residual_rms}");
            assert!(residual_rms.is_finite());
            assert_eq!(limit, 0.25 + dscr::DEFAULT_LENGTH_TOLERANCE);
        }
        other => panic!("nonlinear: {other:?}"),
    }
    // Zero lengths are valid readings that no pose has either.
    for method in Method::STRAIGHT_CABLE {
        assert!(solver(method, &robot).solve(&[0.0; 4]).is_err(), "{method}");
    }
}

#[test]
fn conventional_needs_anchors_one_to_three_off_a_line() {
    let c = Vector3::new(123.4, -56.7, 8.9);
    let d = Vector3::new(0.37, 0.71, 0.13) * 7.0;
    let tilted = [c, c + d, c + 3.0 * d, c + Vector3::new(-3.0, 2.0, -1.0)].map(Into::into);
    let axis_aligned = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [3.0, 0.0, 0.0],
        [1.0, 2.0, 0.0],
    ];
    for anchors in [axis_aligned, tilted] {
        let robot =
            Robot::from_anchors("line", &anchors).expect("the fourth anchor is off the line");
        match Conventional::new(&robot) {
            Err(Error::DegenerateGeometry { method, .. }) => {
                assert_eq!(method, Method::Conventional)
            }
            other => panic!("{anchors:?}: {other:?}"),
        }
        assert!(matches!(
            Method::Conventional.solver(&robot, FkOptions::for_robot(&robot)),
            Err(Error::DegenerateGeometry { .. })
        ));
        // The other methods use all four anchors, which fix a pose.
        let normal = (robot.cables()[1].anchor - robot.cables()[0].anchor)
            .cross(&(robot.cables()[3].anchor - robot.cables()[0].anchor))
            .normalize();
        let normal = if normal.z < 0.0 { -normal } else { normal };
        let truth = robot.anchor_centroid() - 5.0 * normal;
        let lengths = robot.inverse_kinematics(&truth).unwrap();
        for method in [Method::LeastSquares, Method::Nonlinear] {
            let solution = solver(method, &robot).solve(&lengths).unwrap();
            assert!(
                (solution.position - truth).norm() < 1e-9 * robot.span(),
                "{method}: {solution:?} vs {truth:?}"
            );
        }
    }
}

#[test]
fn poses_near_the_anchor_plane_are_near_singular() {
    let robot = robots::aras_cam();
    let near = Vector3::new(0.5, 0.3, -1e-3);
    let deep = Vector3::new(0.5, 0.3, -2.0);
    for method in EXACT {
        let s = solver(method, &robot);
        let solution = s.solve(&robot.inverse_kinematics(&near).unwrap()).unwrap();
        assert!(
            solution.warnings.contains(Warning::NearSingular),
            "{method}: {solution:?}"
        );
        assert!(solution.condition > 100.0, "{method}: {solution:?}");
        assert!(
            (solution.position - near).norm() < 1e-4,
            "{method}: {solution:?}"
        );
        let solution = s.solve(&robot.inverse_kinematics(&deep).unwrap()).unwrap();
        assert!(
            !solution.warnings.contains(Warning::NearSingular),
            "{method}: {solution:?}"
        );
        assert!(solution.warnings.is_empty(), "{method}: {solution:?}");
    }
}

#[test]
fn poses_outside_the_workspace_are_flagged() {
    let robot = robots::aras_cam();
    // The workspace is x in [-3.5, 3.5], y in [-2.5, 2.5], z in [-3.5, -0.3].
    for (pose, outside) in [
        ([0.0, 0.0, -5.0], true),
        ([3.8, 0.0, -2.0], true),
        ([0.0, -2.7, -2.0], true),
        ([0.0, 0.0, -0.2], true),
        ([3.4, 2.4, -3.4], false),
        ([-1.0, 1.0, -2.0], false),
    ] {
        let truth = Vector3::from(pose);
        let lengths = robot.inverse_kinematics(&truth).unwrap();
        for method in EXACT {
            let solution = solver(method, &robot).solve(&lengths).unwrap();
            assert!(
                (solution.position - truth).norm() < 1e-9,
                "{method}: {solution:?}"
            );
            assert_eq!(
                solution.warnings.contains(Warning::OutsideWorkspace),
                outside,
                "{method} at {pose:?}: {solution:?}"
            );
        }
    }
}

#[test]
fn conventional_flags_lengths_that_disagree_with_its_pose() {
    let robot = robots::aras_cam();
    let truth = Vector3::new(1.0, -0.5, -2.0);
    let s = Conventional::new(&robot).unwrap();
    let limit = FkOptions::for_robot(&robot).consistency_limit();
    for (error, flagged) in [
        (1.0, true),
        (-0.5, true),
        (0.001, false),
        (limit * 0.99, false),
    ] {
        let mut lengths = robot.inverse_kinematics(&truth).unwrap();
        lengths[3] += error;
        let solution = s.solve(&lengths).unwrap();
        // Cable 4 does not move the pose, but its residual is the error added.
        assert!((solution.position - truth).norm() < 1e-12);
        assert!(
            (solution.residual_max - error.abs()).abs() < 1e-12,
            "{solution:?}"
        );
        assert!(
            (solution.residual_rms - error.abs() / 2.0).abs() < 1e-12,
            "{solution:?}"
        );
        assert_eq!(
            solution.warnings.contains(Warning::InconsistentLengths),
            flagged,
            "{error}: {solution:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A warm start from near the pose gives the cold answer; from a useless one (the mirror
    /// above the anchors, an anchor, far away, NaN) it still gives the right answer.
    #[test]
    fn solve_near_agrees_with_solve(
        ((robot, truth), nudge) in (common::robot_and_position(), proptest::array::uniform3(-0.02f64..0.02))
    ) {
        let span = robot.span();
        let readings = robot.inverse_kinematics(&truth)?;
        let highest = robot.anchors().map(|a| a.z).fold(f64::NEG_INFINITY, f64::max);
        let mirror = Vector3::new(truth.x, truth.y, 2.0 * highest - truth.z);
        let in_anchor_plane = Vector3::new(truth.x, truth.y, robot.cables()[0].anchor.z);
        let previous = [
            truth + Vector3::from(nudge) * span,
            mirror,
            in_anchor_plane,
            robot.cables()[0].anchor,
            truth + Vector3::new(1e6, -1e6, 1e6),
            Vector3::new(f64::NAN, 0.0, 0.0),
            Vector3::new(0.0, f64::INFINITY, 0.0),
        ];
        let conventional_applies = common::depth_below_first_three(&robot, &truth) > 0.02 * span;
        for method in EXACT {
            if method == Method::Conventional && !conventional_applies {
                continue;
            }
            let s = solver(method, &robot);
            let cold = s.solve(&readings)?;
            for start in &previous {
                let warm = s.solve_near(&readings, start)?;
                assert_recovers(method, &robot, &truth, &warm)?;
                let gap = (warm.position - cold.position).norm();
                prop_assert!(gap <= 1e-9 * span * cold.condition.max(1.0), "{method} from {start:?}: {gap:e}");
            }
        }
    }
}

/// Regression: a warm start in the plane of coplanar anchors, where the residuals' gradient
/// has no out-of-plane part, used to end in that plane and be accepted because its residual
/// (about t^2 / 2l) was within the anchor radius.
#[test]
fn solve_near_from_the_anchor_plane_leaves_it() {
    let robot = robots::aras_cam();
    let truth = Vector3::new(1.0, 0.5, -0.4);
    let readings = robot.inverse_kinematics(&truth).unwrap();
    for method in EXACT {
        let s = solver(method, &robot);
        for previous in [Vector3::new(1.0, 0.5, 0.0), Vector3::new(0.0, 0.0, 0.0)] {
            let warm = s.solve_near(&readings, &previous).unwrap();
            assert!(
                (warm.position - truth).norm() < 1e-9,
                "{method} from {previous:?}: {warm:?}"
            );
        }
    }
}

/// Regression: from a previous pose above the anchors of a robot whose anchors are not
/// coplanar, the iteration used to settle in a local minimum above them (RMS residual 0.32 m,
/// within the 0.5 m anchor radius) and return it.
#[test]
fn solve_near_from_above_finds_the_lower_pose_on_a_stadium() {
    let robot = robots::stadium();
    for truth in [
        Vector3::new(40.0, 30.0, 12.0),
        Vector3::new(85.0, 12.0, 3.0),
    ] {
        let readings = robot.inverse_kinematics(&truth).unwrap();
        let s = Nonlinear::new(&robot).unwrap();
        for previous in [
            Vector3::new(truth.x, truth.y, 60.0),
            Vector3::new(50.0, 35.0, 34.0),
            Vector3::new(50.0, 35.0, 300.0),
        ] {
            let warm = s.solve_near(&readings, &previous).unwrap();
            assert!(
                (warm.position - truth).norm() < 1e-9 * robot.span(),
                "from {previous:?}: {warm:?}"
            );
        }
    }
}

#[test]
fn solve_batch_keeps_order_and_fails_bad_poses_alone() {
    let robot = robots::aras_cam();
    let poses: Vec<Vector3<f64>> = (0..40)
        .map(|k| {
            let t = k as f64 / 40.0;
            Vector3::new(3.0 * (7.0 * t).cos(), 2.0 * (5.0 * t).sin(), -0.5 - 2.5 * t)
        })
        .collect();
    let bad = 17;
    let mut readings: Vec<f64> = poses
        .iter()
        .flat_map(|p| robot.inverse_kinematics(p).unwrap())
        .collect();
    readings[4 * bad + 1] = f64::NAN;
    readings.extend([5.0, 5.0]); // a trailing partial pose
    for method in EXACT {
        let s = solver(method, &robot);
        let results = s.solve_batch(&readings, 4);
        assert_eq!(results.len(), poses.len() + 1, "{method}");
        for (k, (result, truth)) in results.iter().zip(&poses).enumerate() {
            if k == bad {
                assert!(
                    matches!(result, Err(Error::InvalidCableLength { cable: 2, .. })),
                    "{method}: {result:?}"
                );
            } else {
                let solution = result.as_ref().unwrap();
                assert!(
                    (solution.position - truth).norm() < 1e-9,
                    "{method}, pose {k}"
                );
                assert_eq!(Ok(*solution), s.solve(&readings[4 * k..4 * k + 4]));
            }
        }
        assert_eq!(
            results[poses.len()],
            Err(Error::CableCount {
                expected: 4,
                found: 2
            })
        );
    }
}

#[test]
fn methods_by_name() {
    let robot = robots::aras_cam();
    for (name, method) in [
        ("conventional", Method::Conventional),
        ("least-squares", Method::LeastSquares),
        ("nonlinear", Method::Nonlinear),
        ("geometric", Method::Geometric),
        ("sag", Method::Sag),
    ] {
        assert_eq!(name.parse::<Method>(), Ok(method));
        assert_eq!(method.to_string(), name);
        if method != Method::Sag {
            assert_eq!(solver(method, &robot).method(), method);
        }
    }
    assert_eq!(Method::ALL.len(), 5);
    assert_eq!(&Method::ALL[..4], &Method::STRAIGHT_CABLE[..]);
    match "newton".parse::<Method>() {
        Err(e @ Error::UnknownMethod { .. }) => assert_eq!(
            e.to_string(),
            "unknown method `newton`; expected one of: conventional, least-squares, nonlinear, geometric, sag"
        ),
        other => panic!("{other:?}"),
    }
}

/// Every setting of `FkOptions` is checked when it is set, and a value out of range is said
/// with the setting, the rule and the value.
#[test]
fn invalid_fk_options_are_refused_when_set() {
    let options = FkOptions::for_robot(&robots::aras_cam());
    let refused = [
        (
            options.with_anchor_radius(-0.1),
            "anchor_radius must be a finite radius >= 0 (got -0.1)",
        ),
        (
            options.with_length_tolerance(f64::NAN),
            "length_tolerance must be a finite tolerance >= 0 (got NaN)",
        ),
        (
            options.with_condition_limit(0.5),
            "condition_limit must be at least 1 (got 0.5)",
        ),
        (
            options.with_max_iterations(0),
            "max_iterations must be at least 1 (got 0)",
        ),
        (
            options.with_tolerance(f64::INFINITY),
            "tolerance must be a finite tolerance > 0 (got inf)",
        ),
        (
            options.with_anchor_radius(2e9),
            "anchor_radius = 2e9 m is too large: dscr computes with coordinates and lengths up to 1e9 m",
        ),
    ];
    for (built, message) in refused {
        assert_eq!(built.unwrap_err().to_string(), message);
    }
    assert!(options.with_condition_limit(f64::INFINITY).is_ok());
    assert_eq!(options.tolerance(), None);
    assert!(options.home_correction());
    assert!(!options.with_home_correction(false).home_correction());
}
