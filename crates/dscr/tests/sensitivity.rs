//! Sensitivity analysis against independent references: finite differences of the inverse
//! kinematics and forward kinematics of perturbed robots for the Jacobians, corner enumeration
//! for the exact zonotope index, nalgebra's SVD for the 2-norm index, closed forms on the
//! built-in ARAS-CAM, the paper's findings, and the errors a caller relies on.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use dscr::fk::{ForwardKinematics, Nonlinear};
use dscr::sensitivity::{
    Norm, ParameterSet, jacobians, sensitivity, sensitivity_map, worst_case_error,
    zonotope_max_norm,
};
use dscr::testing::{BRUTE_FORCE_MAX_GENERATORS, brute_force_max_norm};
use dscr::{Cable, Error, Robot, robots};
use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;

/// The columns of a 3 x k matrix as vectors.
fn columns_of(matrix: &DMatrix<f64>, indices: &[usize]) -> Vec<Vector3<f64>> {
    indices
        .iter()
        .map(|&c| Vector3::new(matrix[(0, c)], matrix[(1, c)], matrix[(2, c)]))
        .collect()
}

fn relative_error(value: f64, reference: f64) -> f64 {
    (value - reference).abs() / reference.abs().max(f64::MIN_POSITIVE)
}

fn index(robot: &Robot, p: [f64; 3], set: ParameterSet, norm: Norm) -> f64 {
    sensitivity(robot, &Vector3::from(p), set, norm)
        .unwrap_or_else(|e| panic!("{set} {norm} at {p:?}: {e}"))
}

/// A random robot (3 to 8 cables), a pose below it, and a direction of parameter error for
/// each of the 4n parameters, in [-1, 1].
fn robot_position_direction() -> impl Strategy<Value = (Robot, Vector3<f64>, Vec<f64>)> {
    common::layout()
        .prop_flat_map(|l| {
            let n = l.anchors.len();
            (
                Just(l.clone()),
                common::position_below(&l, 0.1..1.5),
                proptest::collection::vec(-1.0f64..1.0, 4 * n),
            )
        })
        .prop_map(|(l, p, dp)| (l.robot(), p, dp))
}

/// The robot with every anchor moved by its part of `dp` (m).
fn perturbed(robot: &Robot, dp: &[f64]) -> Robot {
    let anchors: Vec<[f64; 3]> = robot
        .anchors()
        .enumerate()
        .map(|(i, a)| [a.x + dp[4 * i], a.y + dp[4 * i + 1], a.z + dp[4 * i + 2]])
        .collect();
    Robot::from_anchors("perturbed", &anchors).expect("a small perturbation keeps it valid")
}

// ---------------------------------------------------------------------------------------
// The Jacobians.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `Jx dP = Jp dp` is the differentiated inverse kinematics: for small dP and anchor
    /// errors, with dl what the perturbed inverse kinematics gives, the two sides agree to
    /// second order (their difference is exactly `(dl_i^2 - |dP - dA_i|^2) / 2`).
    #[test]
    fn jx_and_jp_are_the_differentiated_inverse_kinematics(
        (robot, p, direction) in robot_position_direction(),
        dp_direction in proptest::array::uniform3(-1.0f64..1.0),
    ) {
        let n = robot.cable_count();
        let span = robot.span();
        let h = 1e-6 * span;
        let jac = jacobians(&robot, &p)?;
        prop_assert_eq!(jac.jx.shape(), (n, 3));
        prop_assert_eq!(jac.jp.shape(), (n, 4 * n));
        prop_assert_eq!(jac.j.shape(), (3, 4 * n));
        prop_assert!(!jac.singular);
        let dpos = Vector3::from(dp_direction) * h;
        let mut dp = vec![0.0; 4 * n];
        for (i, a) in robot.anchors().enumerate() {
            let da = Vector3::new(direction[4 * i], direction[4 * i + 1], direction[4 * i + 2]) * h;
            // Relative to the anchor first, so that round-off scales with the cable, not with
            // the coordinates (up to 1000 m from the origin).
            let l = (p - a).norm();
            let dl = ((p - a) + dpos - da).norm() - l;
            dp[4 * i..4 * i + 3].copy_from_slice(da.as_slice());
            dp[4 * i + 3] = dl;
            // The rows by their definition.
            for c in 0..3 {
                prop_assert_eq!(jac.jx[(i, c)], (p - a)[c]);
                prop_assert_eq!(jac.jp[(i, 4 * i + c)], (p - a)[c]);
            }
            prop_assert_eq!(jac.jp[(i, 4 * i + 3)], l);
            let off_block = (0..4 * n).filter(|c| c / 4 != i).all(|c| jac.jp[(i, c)] == 0.0);
            prop_assert!(off_block, "row {} of Jp is not block-diagonal", i);
        }
        let left = &jac.jx * DMatrix::from_column_slice(3, 1, dpos.as_slice());
        let right = &jac.jp * DMatrix::from_column_slice(4 * n, 1, &dp);
        for (i, a) in robot.anchors().enumerate() {
            let da = Vector3::new(dp[4 * i], dp[4 * i + 1], dp[4 * i + 2]);
            let second_order = (dp[4 * i + 3].powi(2) - (dpos - da).norm_squared()) / 2.0;
            let round_off = 1e-14 * (p - a).norm_squared();
            let difference = left[i] - right[i];
            prop_assert!(
                (difference - second_order).abs() <= round_off,
                "cable {}: Jx dP - Jp dp = {:e}, second-order term {:e}", i + 1, difference, second_order
            );
            // And it is small beside the first-order terms, of size |P - A_i| h.
            prop_assert!(difference.abs() <= 1e-4 * (p - a).norm() * h + round_off);
        }
    }

    /// `J = Jx^+ Jp` is the first-order position error: with 3 cables every small parameter
    /// error is consistent, and the forward kinematics of the perturbed robot moves by `J dp`
    /// to second order.
    #[test]
    fn j_is_the_first_order_forward_kinematics_of_three_cable_robots(
        (layout, p, direction) in common::layout_with(3..=3, common::Heights::Any).prop_flat_map(|l| {
            (Just(l.clone()), common::position_below(&l, 0.1..1.5), proptest::collection::vec(-1.0f64..1.0, 12))
        })
    ) {
        let robot = layout.robot();
        let h = 1e-7 * robot.span();
        let dp: Vec<f64> = direction.iter().map(|d| d * h).collect();
        let jac = jacobians(&robot, &p)?;
        let first_order = columns_of(&jac.j, &(0..12).collect::<Vec<_>>())
            .iter()
            .zip(&dp)
            .map(|(column, d)| column * *d)
            .sum::<Vector3<f64>>();
        let bound: f64 = (0..12).map(|c| jac.j.column(c).norm() * dp[c].abs()).sum();
        let mut readings = robot.inverse_kinematics(&p)?;
        for (i, r) in readings.iter_mut().enumerate() {
            *r += dp[4 * i + 3];
        }
        let moved = Nonlinear::new(&perturbed(&robot, &dp))?.solve(&readings)?.position - p;
        prop_assert!(
            (moved - first_order).norm() <= 1e-3 * bound + 1e-12 * robot.span(),
            "FK moved {:?}, J dp = {:?}", moved, first_order
        );
    }

    /// With more cables a parameter error is in general inconsistent; for a consistent one
    /// (the lengths the perturbed robot has at a moved pose) `J dp` is the move, since
    /// `Jx^+ Jx = I`. Translating every anchor by e_k moves the pose by exactly e_k:
    /// `sum_i J[:, 4i + k] = e_k`.
    #[test]
    fn j_recovers_consistent_errors_and_translations(
        (robot, p, direction) in robot_position_direction(),
        dp_direction in proptest::array::uniform3(-1.0f64..1.0),
    ) {
        let n = robot.cable_count();
        let h = 1e-6 * robot.span();
        let jac = jacobians(&robot, &p)?;
        let dpos = Vector3::from(dp_direction) * h;
        let mut dp: Vec<f64> = direction.iter().map(|d| d * h).collect();
        for (i, a) in robot.anchors().enumerate() {
            let da = Vector3::new(dp[4 * i], dp[4 * i + 1], dp[4 * i + 2]);
            dp[4 * i + 3] = ((p - a) + dpos - da).norm() - (p - a).norm();
        }
        let predicted = &jac.j * DMatrix::from_column_slice(4 * n, 1, &dp);
        let predicted = Vector3::new(predicted[0], predicted[1], predicted[2]);
        let bound: f64 = (0..4 * n).map(|c| jac.j.column(c).norm() * dp[c].abs()).sum();
        prop_assert!((predicted - dpos).norm() <= 1e-4 * bound, "{:?} vs {:?}", predicted, dpos);
        for k in 0..3 {
            let translation: Vector3<f64> = (0..n).map(|i| jac.j.fixed_view::<3, 1>(0, 4 * i + k).into_owned()).sum();
            prop_assert!((translation - Vector3::ith(k, 1.0)).norm() <= 1e-9, "axis {}: {:?}", k, translation);
        }
    }
}

/// What `J` is not: with more than 3 cables, `nonlinear` minimises the length residuals, whose
/// first-order response to inconsistent errors weights cable i by `1 / l_i^2`:
/// `(Jx^T W Jx)^-1 Jx^T W Jp dp`, `W = diag(1 / l_i^2)`. `J` (the paper's unweighted
/// pseudo-inverse) agrees with it only where every cable has the same length.
#[test]
fn nonlinear_fk_weights_inconsistent_errors_unlike_j() {
    let robot = robots::aras_cam();
    let h = 1e-4;
    // Only cable 1's length is off.
    let mut dp = vec![0.0; 16];
    dp[3] = h;
    for (p, same_lengths) in [([0.0, 0.0, -2.0], true), ([2.0, 1.0, -1.5], false)] {
        let p = Vector3::from(p);
        let jac = jacobians(&robot, &p).expect("below the anchors");
        let dp_matrix = DMatrix::from_column_slice(16, 1, &dp);
        let unweighted = &jac.j * &dp_matrix;
        let w = DMatrix::from_diagonal(&DVector::from_vec(
            jac.jx.row_iter().map(|r| 1.0 / r.norm_squared()).collect(),
        ));
        let weighted = (jac.jx.transpose() * &w * &jac.jx)
            .try_inverse()
            .expect("full rank")
            * jac.jx.transpose()
            * &w
            * &jac.jp
            * &dp_matrix;
        let mut readings = robot.inverse_kinematics(&p).expect("finite");
        readings[0] += h;
        let solution = Nonlinear::new(&robot)
            .expect("valid")
            .solve(&readings)
            .expect("consistent within R");
        let moved = solution.position - p;
        let distance = |v: &DMatrix<f64>| (Vector3::new(v[0], v[1], v[2]) - moved).norm();
        assert!(
            distance(&weighted) <= 1e-3 * h,
            "{p:?}: {moved:?} vs weighted {weighted:?}"
        );
        if same_lengths {
            assert!(distance(&unweighted) <= 1e-3 * h);
        } else {
            assert!(
                distance(&unweighted) > 0.01 * h,
                "{p:?}: J happens to agree"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// The exact zonotope index against corner enumeration.

fn assert_zonotope_exact(generators: &[Vector3<f64>]) -> Result<(), TestCaseError> {
    let exact = zonotope_max_norm(generators);
    let reference = brute_force_max_norm(generators).expect("few enough generators");
    prop_assert!(
        relative_error(exact, reference) <= 1e-12 || (exact == 0.0 && reference == 0.0),
        "zonotope {exact} vs brute force {reference} for {generators:?}"
    );
    Ok(())
}

fn vector(range: f64) -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(-range..range).prop_map(Vector3::from)
}

/// Small-integer vectors: many exactly coplanar triples, parallel and repeated generators.
fn lattice_vector() -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(-2i32..=2)
        .prop_map(|v| Vector3::new(v[0].into(), v[1].into(), v[2].into()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn zonotope_equals_brute_force_on_random_generators(
        generators in proptest::collection::vec(vector(1.0), 0..=12)
    ) {
        assert_zonotope_exact(&generators)?;
    }

    /// Generators of very different lengths, over many orders of magnitude.
    #[test]
    fn zonotope_equals_brute_force_across_scales(
        generators in proptest::collection::vec((vector(1.0), -6i32..6), 1..=10)
    ) {
        let g: Vec<Vector3<f64>> = generators.iter().map(|(v, e)| v * 10f64.powi(*e)).collect();
        assert_zonotope_exact(&g)?;
    }

    #[test]
    fn zonotope_equals_brute_force_on_lattice_generators(
        generators in proptest::collection::vec(lattice_vector(), 0..=12)
    ) {
        assert_zonotope_exact(&generators)?;
    }

    /// Zero columns, duplicated, parallel and antiparallel columns mixed into random ones.
    #[test]
    fn zonotope_equals_brute_force_with_zero_and_parallel_columns(
        base in proptest::collection::vec(vector(1.0), 1..=6),
        copies in proptest::collection::vec((0usize..6, -3.0f64..3.0), 0..=6),
        zeros in 0usize..3,
    ) {
        let mut g = base.clone();
        for (k, factor) in copies {
            g.push(base[k % base.len()] * factor);
        }
        g.extend(std::iter::repeat_n(Vector3::zeros(), zeros));
        assert_zonotope_exact(&g)?;
    }

    /// Every column in one plane: a zonogon, whose vertices are all at the same arrangement
    /// vertex (the plane's normal).
    #[test]
    fn zonotope_equals_brute_force_in_a_plane(
        coefficients in proptest::collection::vec(proptest::array::uniform2(-1.0f64..1.0), 1..=12),
        (e1, e2) in (vector(1.0), vector(1.0)),
    ) {
        let g: Vec<Vector3<f64>> = coefficients.iter().map(|[a, b]| e1 * *a + e2 * *b).collect();
        assert_zonotope_exact(&g)?;
    }

    /// Nearly coplanar columns (off the plane by 1e-14 to 1e-6 of their size) and nearly
    /// parallel ones: where the tolerances of the algorithm decide.
    #[test]
    fn zonotope_equals_brute_force_near_degeneracy(
        coefficients in proptest::collection::vec((proptest::array::uniform2(-1.0f64..1.0), -1.0f64..1.0), 1..=10),
        (e1, e2) in (vector(1.0), vector(1.0)),
        exponent in -14i32..-6,
        copies in proptest::collection::vec((0usize..10, -3.0f64..3.0, vector(1.0)), 0..=4),
    ) {
        let normal = e1.cross(&e2);
        let off = 10f64.powi(exponent);
        let mut g: Vec<Vector3<f64>> = coefficients.iter().map(|([a, b], c)| e1 * *a + e2 * *b + normal * (c * off)).collect();
        for (k, factor, noise) in copies {
            let copy = g[k % g.len()] * factor + noise * off;
            g.push(copy);
        }
        assert_zonotope_exact(&g)?;
    }

    /// All columns parallel (or antiparallel): the answer is the sum of their lengths.
    #[test]
    fn parallel_columns_add_up(direction in vector(1.0), factors in proptest::collection::vec(-2.0f64..2.0, 1..=8)) {
        let g: Vec<Vector3<f64>> = factors.iter().map(|f| direction * *f).collect();
        let sum: f64 = g.iter().map(|v| v.norm()).sum();
        prop_assert!(relative_error(zonotope_max_norm(&g), sum) <= 1e-12);
        assert_zonotope_exact(&g)?;
    }
}

#[test]
fn zonotope_degenerate_sizes() {
    assert_eq!(zonotope_max_norm(&[]), 0.0);
    assert_eq!(brute_force_max_norm(&[]), Some(0.0));
    assert_eq!(zonotope_max_norm(&[Vector3::zeros(); 3]), 0.0);
    let g = Vector3::new(3.0, -4.0, 12.0);
    assert_eq!(zonotope_max_norm(&[g]), 13.0);
    assert_eq!(brute_force_max_norm(&[g]), Some(13.0));
    // Two orthogonal generators: the diagonal.
    let pair = [Vector3::new(3.0, 0.0, 0.0), Vector3::new(0.0, 4.0, 0.0)];
    assert_eq!(zonotope_max_norm(&pair), 5.0);
    // The cube [-1, 1]^3: its half-diagonal, sqrt(3).
    let cube = [Vector3::x(), Vector3::y(), Vector3::z()];
    assert!((zonotope_max_norm(&cube) - 3f64.sqrt()).abs() < 1e-15);
    // Not finite in, not finite out.
    assert!(zonotope_max_norm(&[g, Vector3::new(f64::NAN, 0.0, 0.0)]).is_nan());
    assert_eq!(
        zonotope_max_norm(&[g, Vector3::new(f64::INFINITY, 0.0, 0.0)]),
        f64::INFINITY
    );
    // Too many for the reference.
    let many = vec![g; BRUTE_FORCE_MAX_GENERATORS + 1];
    assert_eq!(brute_force_max_norm(&many), None);
    assert!(relative_error(zonotope_max_norm(&many), 13.0 * many.len() as f64) <= 1e-12);
}

/// 16 to 20 generators, the sizes of real parameter sets, and the brute force's own limit.
#[test]
fn zonotope_equals_brute_force_on_many_generators() {
    let mut seed = 0x5eed_u64;
    let mut next = || {
        // xorshift64*: a fixed, dependency-free sequence.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for m in [16, 18, 20] {
        let g: Vec<Vector3<f64>> = (0..m)
            .map(|_| Vector3::new(next(), next(), next()))
            .collect();
        assert_zonotope_exact(&g).unwrap_or_else(|e| panic!("m = {m}: {e}"));
        // The same with a duplicated, an antiparallel and a zero column, and a coplanar
        // triple.
        let mut degenerate = g[..m - 4].to_vec();
        degenerate.extend([g[3], g[0] * -0.5, Vector3::zeros(), g[1] + g[2] * 2.0]);
        assert_zonotope_exact(&degenerate).unwrap_or_else(|e| panic!("m = {m}, degenerate: {e}"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// On real Jacobians (four parallel columns per cable), every set, random robots.
    #[test]
    fn sensitivity_is_the_brute_force_index_of_j((robot, p, _) in robot_position_direction()) {
        let jac = jacobians(&robot, &p)?;
        for set in ParameterSet::ALL {
            let columns = set.columns(robot.cable_count());
            if columns.len() > 16 {
                continue;
            }
            let reference = brute_force_max_norm(&columns_of(&jac.j, &columns)).unwrap_or(f64::NAN);
            let ours = sensitivity(&robot, &p, set, Norm::Infinity)?;
            prop_assert!(relative_error(ours, reference) <= 1e-12, "{}: {} vs {}", set, ours, reference);
        }
    }

    /// The 2-norm index is the largest singular value, by nalgebra's own SVD of `J_S`.
    #[test]
    fn two_norm_index_is_the_largest_singular_value((robot, p, _) in robot_position_direction()) {
        let jac = jacobians(&robot, &p)?;
        for set in ParameterSet::ALL {
            let columns = set.columns(robot.cable_count());
            let j_s = DMatrix::from_fn(3, columns.len(), |r, c| jac.j[(r, columns[c])]);
            let reference = j_s.singular_values().max();
            let ours = sensitivity(&robot, &p, set, Norm::Two)?;
            prop_assert!(relative_error(ours, reference) <= 1e-12, "{}: {} vs {}", set, ours, reference);
        }
    }

    /// Bounds of 1 give the index itself; bounds scale the result; bounds outside the set
    /// do not matter; more parameters never lower the index.
    #[test]
    fn worst_case_error_scales_with_the_bounds(
        (robot, p, direction) in robot_position_direction(),
        c in 1e-4f64..1e3,
    ) {
        let n = robot.cable_count();
        for norm in Norm::ALL {
            let all = sensitivity(&robot, &p, ParameterSet::All, norm)?;
            for set in ParameterSet::ALL {
                let sigma = sensitivity(&robot, &p, set, norm)?;
                prop_assert_eq!(worst_case_error(&robot, &p, set, &vec![1.0; 4 * n], norm)?, sigma);
                let scaled = worst_case_error(&robot, &p, set, &vec![c; 4 * n], norm)?;
                prop_assert!(relative_error(scaled, c * sigma) <= 1e-12, "{} {}: {} vs {}", set, norm, scaled, c * sigma);
                // Uneven bounds scale the same way.
                let uneven: Vec<f64> = direction.iter().map(|d| d.abs()).collect();
                let base = worst_case_error(&robot, &p, set, &uneven, norm)?;
                let times_c: Vec<f64> = uneven.iter().map(|b| b * c).collect();
                prop_assert!(relative_error(worst_case_error(&robot, &p, set, &times_c, norm)?, c * base) <= 1e-12);
                // Bounds of parameters outside the set are not used.
                let columns = set.columns(n);
                let masked: Vec<f64> = (0..4 * n).map(|k| if columns.contains(&k) { uneven[k] } else { 7.0 }).collect();
                prop_assert_eq!(worst_case_error(&robot, &p, set, &masked, norm)?, base);
                prop_assert!(sigma <= all * (1.0 + 1e-12), "{} {} above all", set, norm);
            }
            prop_assert_eq!(worst_case_error(&robot, &p, ParameterSet::All, &vec![0.0; 4 * n], norm)?, 0.0);
        }
        // Moving every anchor along an axis by one moves the pose by one: each anchor
        // component's index is at least 1 (inf-norm).
        for set in [ParameterSet::AnchorX, ParameterSet::AnchorY, ParameterSet::AnchorZ] {
            prop_assert!(sensitivity(&robot, &p, set, Norm::Infinity)? >= 1.0 - 1e-9);
        }
    }
}

// ---------------------------------------------------------------------------------------
// The built-in ARAS-CAM: closed forms and the paper's findings.

/// On the centre vertical of ARAS-CAM, `Jx^T Jx = diag(64, 36, 4 z^2)`, the columns of
/// `Jx^+` are `(+-1/16, +-1/12, 1/(4z))`, and every cable has the same weight `w` in every
/// set (anchor x: 4, y: 3, z: |z|, length: sqrt(25 + z^2)). Sign patterns project onto the
/// three axes' Hadamard patterns, so down to |z| = 4.16:
/// inf-norm index = `w_1 max(1/|z|, 1/3)` (`w_1` the sum of a cable's weights), and
/// 2-norm index = `w_2 max(1/(2|z|), 1/6)` (`w_2` the 2-norm of a cable's weights).
#[test]
fn centre_vertical_matches_the_closed_forms() {
    let robot = robots::aras_cam();
    for z in depths().into_iter().chain([-1e-3]) {
        let d = -z;
        let l = (25.0 + z * z).sqrt();
        let weights: [(ParameterSet, &[f64]); 6] = [
            (ParameterSet::Lengths, &[l]),
            (ParameterSet::AnchorX, &[4.0]),
            (ParameterSet::AnchorY, &[3.0]),
            (ParameterSet::AnchorZ, &[d]),
            (ParameterSet::Anchors, &[4.0, 3.0, d]),
            (ParameterSet::All, &[4.0, 3.0, d, l]),
        ];
        for (set, w) in weights {
            let w1: f64 = w.iter().sum();
            let w2 = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            let inf = index(&robot, [0.0, 0.0, z], set, Norm::Infinity);
            let two = index(&robot, [0.0, 0.0, z], set, Norm::Two);
            let expected_inf = w1 * (1.0 / d).max(1.0 / 3.0);
            let expected_two = w2 * (0.5 / d).max(1.0 / 6.0);
            assert!(
                relative_error(inf, expected_inf) <= 1e-12,
                "{set} inf at z = {z}: {inf} vs {expected_inf}"
            );
            assert!(
                relative_error(two, expected_two) <= 1e-12,
                "{set} 2 at z = {z}: {two} vs {expected_two}"
            );
        }
    }
}

/// Heights from -0.01 m to -3.5 m in 1 cm steps, top down.
fn depths() -> Vec<f64> {
    (1..=350).map(|k| -0.01 * f64::from(k)).collect()
}

/// A 0.1 m grid over ARAS-CAM's workspace, [-3.5, 3.5] x [-2.5, 2.5] (m).
fn workspace_grid() -> (Vec<f64>, Vec<f64>) {
    (
        (-35..=35).map(|k| f64::from(k) / 10.0).collect(),
        (-25..=25).map(|k| f64::from(k) / 10.0).collect(),
    )
}

/// The quarter x, y >= 0 of [`workspace_grid`]. ARAS-CAM's anchors (+-4, +-3, 0) and its
/// workspace are symmetric about the planes x = 0 and y = 0, and so is every index
/// ([`every_index_is_symmetric_about_the_centre_lines`]): the quarter stands for the grid.
fn quarter_grid() -> (Vec<f64>, Vec<f64>) {
    (
        (0..=35).map(|k| f64::from(k) / 10.0).collect(),
        (0..=25).map(|k| f64::from(k) / 10.0).collect(),
    )
}

/// A relative change of the index this small is round-off: the index is level.
const ROUND_OFF: f64 = 1e-12;

/// How the index changes from one depth to the next, 1 cm lower.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Change {
    Falls,
    Level,
    Rises,
}

use Change::{Falls, Level, Rises};

/// The index of one set down one vertical of the grid, at each of [`depths`].
struct Vertical {
    x: f64,
    y: f64,
    values: Vec<f64>,
}

impl Vertical {
    /// The changes down the vertical with repeats merged: `[Falls, Rises]` falls, then rises.
    fn shape(&self) -> Vec<Change> {
        let mut shape: Vec<Change> = Vec::new();
        for pair in self.values.windows(2) {
            let change = if pair[1] < pair[0] * (1.0 - ROUND_OFF) {
                Falls
            } else if pair[1] > pair[0] * (1.0 + ROUND_OFF) {
                Rises
            } else {
                Level
            };
            if shape.last() != Some(&change) {
                shape.push(change);
            }
        }
        shape
    }

    /// The depth (m) where the index stops falling: the lowest point of a fall, or where it
    /// levels off; the floor, -3.5 m, when it falls all the way.
    fn end_of_fall(&self) -> f64 {
        let zs = depths();
        let falling = self
            .values
            .windows(2)
            .take_while(|pair| pair[1] < pair[0] * (1.0 - ROUND_OFF))
            .count();
        zs[falling]
    }

    /// The index at the floor, -3.5 m.
    fn at_floor(&self) -> f64 {
        self.values[self.values.len() - 1]
    }
}

/// The verticals of `set` (inf-norm) through every point of `xs x ys`, sampled at [`depths`].
fn verticals(set: ParameterSet, (xs, ys): (Vec<f64>, Vec<f64>)) -> Vec<Vertical> {
    let zs = depths();
    let map = sensitivity_map(
        &robots::aras_cam(),
        set,
        Norm::Infinity,
        &xs,
        &ys,
        &zs,
        &|_| {},
    )
    .expect("the depths are below the anchors");
    let mut verticals = Vec::with_capacity(xs.len() * ys.len());
    for (iy, &y) in ys.iter().enumerate() {
        for (ix, &x) in xs.iter().enumerate() {
            let values = (0..zs.len())
                .map(|h| map.get(h, iy, ix).expect("in the grid"))
                .collect();
            verticals.push(Vertical { x, y, values });
        }
    }
    verticals
}

/// The smallest and largest of `values`.
fn extremes(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), v| {
            (low.min(v), high.max(v))
        })
}

/// Asserts that the depths `found` (m) span exactly `expected` (m), to the 1 cm sampling.
fn assert_depths(set: ParameterSet, found: (f64, f64), expected: (f64, f64)) {
    assert!(
        (found.0 - expected.0).abs() < 5e-3 && (found.1 - expected.1).abs() < 5e-3,
        "{set}: stops falling between {found:?}, not {expected:?}"
    );
}

#[test]
fn every_index_is_symmetric_about_the_centre_lines() {
    let robot = robots::aras_cam();
    let (xs, ys) = workspace_grid();
    let (nx, ny) = (xs.len(), ys.len());
    let heights = [-0.01, -1.37, -3.5];
    for set in ParameterSet::ALL {
        let map = sensitivity_map(&robot, set, Norm::Infinity, &xs, &ys, &heights, &|_| {})
            .expect("below the anchors");
        for (h, z) in heights.iter().enumerate() {
            for (iy, y) in ys.iter().enumerate() {
                for (ix, x) in xs.iter().enumerate() {
                    let value = map.get(h, iy, ix).expect("in the grid");
                    for mirror in [map.get(h, iy, nx - 1 - ix), map.get(h, ny - 1 - iy, ix)] {
                        let mirror = mirror.expect("in the grid");
                        assert!(
                            relative_error(mirror, value) <= 1e-12,
                            "{set} at ({x}, {y}, {z}): {value} vs {mirror}"
                        );
                    }
                }
            }
        }
    }
}

/// The paper: sensitivity is high near the anchor plane. On every vertical of the grid, at
/// z = -1 mm every set but anchor-z is at least 699 times its value at z = -3 m (the least:
/// anchor-x at (+-3.5, +-0.3)); anchor-z is at most its value at -3 m there.
#[test]
fn sensitivity_grows_without_bound_towards_the_anchor_plane() {
    let robot = robots::aras_cam();
    let (xs, ys) = quarter_grid();
    let cells = xs.len() * ys.len();
    let mut least = f64::INFINITY;
    for set in ParameterSet::ALL {
        let map = sensitivity_map(
            &robot,
            set,
            Norm::Infinity,
            &xs,
            &ys,
            &[-1e-3, -3.0],
            &|_| {},
        )
        .expect("below the anchors");
        let (near, low) = map.values.split_at(cells);
        for (near, low) in near.iter().zip(low) {
            if set == ParameterSet::AnchorZ {
                assert!(
                    *near >= 1.0 - 1e-12 && *near <= *low * (1.0 + 1e-12),
                    "anchor-z: {near} vs {low}"
                );
            } else {
                least = least.min(near / low);
            }
        }
    }
    assert!((699.0..700.0).contains(&least), "{least}");
}

/// The paper: sensitivity falls as the end effector goes lower. For lengths, anchors and all
/// that holds down to a lowest point, and below it the index rises again: on every vertical
/// of the grid (1 cm steps), it falls strictly from z = -0.01 m to a lowest point and rises
/// strictly below it. The lowest point lies (m) between
///
/// - lengths: -2.41 and -3.49, or it still falls at the floor (-3.5), which it does on the
///   end walls by the corners (x = +-3.5, |y| >= 2.1);
/// - anchors: -2.21 and -3.48;
/// - all: -2.30 and -3.49;
///
/// and at the centre it is -3 for all three (see the closed forms).
#[test]
fn lengths_anchors_and_all_fall_to_a_lowest_point_then_rise() {
    let expected = [
        (ParameterSet::Lengths, (-3.5, -2.41)),
        (ParameterSet::Anchors, (-3.48, -2.21)),
        (ParameterSet::All, (-3.49, -2.30)),
    ];
    for (set, depths) in expected {
        let verticals = verticals(set, quarter_grid());
        for v in &verticals {
            let shape = v.shape();
            let to_the_floor = set == ParameterSet::Lengths && v.x == 3.5 && v.y >= 2.1 - 1e-9;
            let expected: &[Change] = if to_the_floor {
                &[Falls]
            } else {
                &[Falls, Rises]
            };
            assert_eq!(shape, expected, "{set} at ({}, {})", v.x, v.y);
            if v.x == 0.0 && v.y == 0.0 {
                assert!((v.end_of_fall() + 3.0).abs() < 1e-9, "{set} at the centre");
            }
        }
        assert_depths(
            set,
            extremes(verticals.iter().map(Vertical::end_of_fall)),
            depths,
        );
        if set == ParameterSet::Lengths {
            let lowest_points = verticals.iter().filter(|v| v.end_of_fall() > -3.495);
            assert_depths(
                set,
                extremes(lowest_points.map(Vertical::end_of_fall)),
                (-3.49, -2.41),
            );
        }
    }
}

/// For anchor-x and anchor-y the fall ends in a plateau instead (on every vertical of the
/// grid, 1 cm steps; level = to 1e-12 relative):
///
/// - anchor-x falls strictly all the way to the floor (-3.5 m), except on the centre line
///   y = 0, where it reaches 4/3 at a depth between -1.02 m (by the end walls, x = +-3.5)
///   and -3 m (the centre) and stays 4/3 below; at (3.5, 0, -1) it is still 1.3365.
/// - anchor-y falls strictly until it reaches 1, at a depth between -1.66 m (by the long
///   walls) and -3.49 m, and stays 1 below, wherever |x| <= 2.8 m; wherever |x| >= 3.1 m
///   (nearer the end walls) it still falls at the floor, to between 1 and 1.08.
#[test]
fn anchor_x_and_anchor_y_fall_until_they_level_off() {
    let anchor_x = verticals(ParameterSet::AnchorX, quarter_grid());
    let mut levels = Vec::new();
    for v in &anchor_x {
        if v.y == 0.0 {
            assert_eq!(v.shape(), [Falls, Level], "anchor-x at ({}, 0)", v.x);
            let level = v.at_floor();
            assert!(relative_error(level, 4.0 / 3.0) <= 1e-12, "{level}");
            levels.push(v.end_of_fall());
        } else {
            assert_eq!(v.shape(), [Falls], "anchor-x at ({}, {})", v.x, v.y);
        }
    }
    assert_depths(ParameterSet::AnchorX, extremes(levels), (-3.0, -1.02));
    let end_wall = |z| {
        index(
            &robots::aras_cam(),
            [3.5, 0.0, z],
            ParameterSet::AnchorX,
            Norm::Infinity,
        )
    };
    assert!((end_wall(-1.0) - 1.3365).abs() < 5e-5, "{}", end_wall(-1.0));

    let anchor_y = verticals(ParameterSet::AnchorY, quarter_grid());
    let mut levels = Vec::new();
    let mut floor = Vec::new();
    for v in &anchor_y {
        let shape = v.shape();
        let at = format!("anchor-y at ({}, {})", v.x, v.y);
        if v.x <= 2.8 + 1e-9 {
            assert_eq!(shape, [Falls, Level], "{at}");
        } else if v.x >= 3.1 - 1e-9 {
            assert_eq!(shape, [Falls], "{at}");
        }
        if shape == [Falls, Level] {
            assert!(
                relative_error(v.at_floor(), 1.0) <= 1e-12,
                "{at}: {}",
                v.at_floor()
            );
            levels.push(v.end_of_fall());
        } else {
            assert_eq!(shape, [Falls], "{at}");
            floor.push(v.at_floor());
        }
    }
    assert_depths(ParameterSet::AnchorY, extremes(levels), (-3.49, -1.66));
    let (low, high) = extremes(floor);
    assert!(
        low >= 1.0 - 1e-12 && (1.075..1.08).contains(&high),
        "{low} {high}"
    );
}

/// anchor-z does not grow near the anchor plane: raising every anchor by 1 m raises the end
/// effector by 1 m, and lower down other patterns do a little more. On every vertical of
/// the grid (1 cm steps from -0.01 m) it never falls with depth (to 1e-12 relative), and it
/// lies between 1 and 1.5381; at every depth it is largest in the corners
/// (x = +-3.5, y = +-2.5), where it grows from 1.354 at z = -0.01 m to 1.538 at -3.5 m.
#[test]
fn anchor_z_never_falls_with_depth_and_stays_between_1_and_1_54() {
    let (xs, ys) = quarter_grid();
    let anchor_z = verticals(ParameterSet::AnchorZ, (xs.clone(), ys.clone()));
    for v in &anchor_z {
        assert!(
            !v.shape().contains(&Falls),
            "anchor-z falls with depth at ({}, {})",
            v.x,
            v.y
        );
    }
    let (low, high) = extremes(anchor_z.iter().flat_map(|v| v.values.iter().copied()));
    assert!(low >= 1.0 - 1e-12 && high <= 1.5381, "{low} {high}");
    let corner = anchor_z
        .iter()
        .find(|v| v.x == 3.5 && v.y == 2.5)
        .expect("the corner is in the grid");
    for h in 0..depths().len() {
        let highest = anchor_z.iter().map(|v| v.values[h]).fold(0.0, f64::max);
        assert_eq!(corner.values[h], highest, "at z = {}", depths()[h]);
    }
    assert!(
        (1.354..1.355).contains(&corner.values[0]),
        "{}",
        corner.values[0]
    );
    assert!(
        (1.538..1.5381).contains(&corner.at_floor()),
        "{}",
        corner.at_floor()
    );
}

/// The workspace grid at the paper's heights, 0.1 m steps; the three anchor-component maps.
fn anchor_component_maps() -> (Vec<f64>, Vec<f64>, [Vec<f64>; 3]) {
    let robot = robots::aras_cam();
    let xs: Vec<f64> = (-35..=35).map(|k| f64::from(k) / 10.0).collect();
    let ys: Vec<f64> = (-25..=25).map(|k| f64::from(k) / 10.0).collect();
    let map = |set| {
        sensitivity_map(
            &robot,
            set,
            Norm::Infinity,
            &xs,
            &ys,
            &PAPER_HEIGHTS,
            &|_| {},
        )
        .expect("the paper's heights are below the anchors")
        .values
    };
    let maps = [
        map(ParameterSet::AnchorX),
        map(ParameterSet::AnchorY),
        map(ParameterSet::AnchorZ),
    ];
    (xs, ys, maps)
}

const PAPER_HEIGHTS: [f64; 4] = [-0.5, -1.0, -2.0, -3.0];

/// The paper: the anchors' x and y components matter more than their z components. On
/// ARAS-CAM's workspace grid (0.1 m steps over [-3.5, 3.5] x [-2.5, 2.5]) that holds for x at
/// every point of every height (anchor-x / anchor-z >= 1.106), but for y, the short side of the
/// 8 m x 6 m room, only higher up:
///
/// - z = -0.5 and z = -1: anchor-y > anchor-z everywhere (by a factor of at least 1.19);
/// - z = -2: anchor-y <= anchor-z in two bands along the long walls, at |y| >= 1.95 and
///   |x| <= 2.55 (11 % of the grid); above it everywhere else;
/// - z = -3: anchor-y <= anchor-z everywhere, equal (to round-off) on the centre line y = 0
///   (at the centre both are 1: the anchors' y offset, 3 m, equals the depth).
#[test]
fn anchor_x_and_y_against_anchor_z() {
    let (xs, ys, [x_map, y_map, z_map]) = anchor_component_maps();
    let per_height = xs.len() * ys.len();
    let (mut x_over_z, mut y_over_z) = (f64::INFINITY, f64::INFINITY);
    for (h, &z) in PAPER_HEIGHTS.iter().enumerate() {
        let mut exceptions = 0;
        for (iy, &y) in ys.iter().enumerate() {
            for (ix, &x) in xs.iter().enumerate() {
                let k = h * per_height + iy * xs.len() + ix;
                let (ax, ay, az) = (x_map[k], y_map[k], z_map[k]);
                x_over_z = x_over_z.min(ax / az);
                if z > -1.5 {
                    y_over_z = y_over_z.min(ay / az);
                } else if z > -2.5 {
                    if ay <= az {
                        exceptions += 1;
                        assert!(
                            y.abs() >= 1.95 && x.abs() <= 2.55,
                            "anchor-y <= anchor-z at ({x}, {y}, {z})"
                        );
                    }
                } else {
                    assert!(
                        ay <= az * (1.0 + 1e-12),
                        "anchor-y {ay} above anchor-z {az} at ({x}, {y}, {z})"
                    );
                    if y == 0.0 {
                        assert!(
                            relative_error(ay, az) <= 1e-12,
                            "({x}, 0, {z}): {ay} vs {az}"
                        );
                    }
                }
            }
        }
        if z == -2.0 {
            // 11 % of the grid, to the per cent.
            let share = f64::from(exceptions) / per_height as f64;
            assert!(
                (0.105..0.115).contains(&share),
                "{exceptions} exceptions at z = -2"
            );
        }
    }
    // The least factors, to the digits `docs/findings.md` gives.
    assert!(
        (1.106..1.107).contains(&x_over_z),
        "anchor-x / anchor-z >= {x_over_z}"
    );
    assert!(
        (1.19..1.20).contains(&y_over_z),
        "anchor-y / anchor-z >= {y_over_z}"
    );
}

// ---------------------------------------------------------------------------------------
// Errors and singular positions.

#[test]
fn positions_where_the_sensitivity_is_undefined_are_errors() {
    let robot = robots::aras_cam();
    let message = |p: [f64; 3]| {
        sensitivity(&robot, &Vector3::from(p), ParameterSet::All, Norm::Infinity)
            .expect_err("an error")
            .to_string()
    };
    assert_eq!(
        message([f64::NAN, 0.0, -1.0]),
        "position [NaN, 0.0, -1.0] is not finite"
    );
    assert_eq!(
        message([0.0, 0.0, 0.5]),
        "position [0.0, 0.0, 0.5] is not below the anchors: it is 0.5 m above their best-fit plane (0 = in it); a suspended end effector hangs below its anchors"
    );
    assert_eq!(
        message([1.0, 2.0, 0.0]),
        "position [1.0, 2.0, 0.0] is not below the anchors: it is 0 m above their best-fit plane (0 = in it); a suspended end effector hangs below its anchors"
    );
    // At an anchor, named even where the position is also in the plane, and within 1e-9 of
    // the span below it.
    assert_eq!(
        message([-4.0, -3.0, 0.0]),
        "position [-4.0, -3.0, 0.0] is at the anchor of cable 1; the cable has no direction there, so the sensitivity is undefined"
    );
    let below_anchor_3 = Vector3::new(4.0, 3.0, -1e-9);
    assert_eq!(
        jacobians(&robot, &below_anchor_3),
        Err(Error::PositionAtAnchor {
            cable: 3,
            position: below_anchor_3.into()
        })
    );
    // The same errors from every entry point.
    let bounds = vec![0.01; 16];
    let p = Vector3::new(0.0, 0.0, 0.0);
    assert!(matches!(
        worst_case_error(&robot, &p, ParameterSet::All, &bounds, Norm::Two),
        Err(Error::PositionNotBelowAnchors { .. })
    ));
    assert!(matches!(
        jacobians(&robot, &p),
        Err(Error::PositionNotBelowAnchors { .. })
    ));
}

/// "Below" is relative to the anchors' best-fit plane, whatever its tilt; a vertical plane
/// has no side below, and only positions in it are rejected.
#[test]
fn below_means_below_the_best_fit_plane() {
    // The stadium's anchors are 30 m to 38 m high, not coplanar; the best-fit plane through
    // their centroid (50, 35, 33.5) rises 0.03 m per m in x and 1/14 m per m in y.
    let stadium = robots::stadium();
    let at = |z| {
        sensitivity(
            &stadium,
            &Vector3::new(50.0, 35.0, z),
            ParameterSet::Lengths,
            Norm::Infinity,
        )
    };
    assert!(at(33.499).is_ok());
    assert!(matches!(
        at(33.5),
        Err(Error::PositionNotBelowAnchors { .. })
    ));
    // Below the lowest anchor (30 m) but above the plane, which is at about 29.6 m there.
    assert!(matches!(
        sensitivity(
            &stadium,
            &Vector3::new(1.0, 1.0, 29.9),
            ParameterSet::Lengths,
            Norm::Infinity
        ),
        Err(Error::PositionNotBelowAnchors { .. })
    ));
    // Anchors on one wall, x = 0: either side works, the wall itself does not.
    let wall = Robot::from_anchors(
        "wall",
        &[
            [0.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [0.0, 4.0, 3.0],
            [0.0, 0.0, 3.0],
        ],
    )
    .expect("a valid layout");
    for x in [-1.0, 1.0] {
        assert!(
            sensitivity(
                &wall,
                &Vector3::new(x, 2.0, 1.0),
                ParameterSet::All,
                Norm::Two
            )
            .is_ok()
        );
    }
    assert!(matches!(
        sensitivity(
            &wall,
            &Vector3::new(0.0, 2.0, 1.0),
            ParameterSet::All,
            Norm::Two
        ),
        Err(Error::PositionNotBelowAnchors { .. })
    ));
}

#[test]
fn names_bounds_and_their_errors() {
    for set in ParameterSet::ALL {
        assert_eq!(set.name().parse::<ParameterSet>(), Ok(set));
        assert_eq!(set.to_string(), set.name());
    }
    for norm in Norm::ALL {
        assert_eq!(norm.name().parse::<Norm>(), Ok(norm));
        assert_eq!(norm.to_string(), norm.name());
    }
    assert_eq!(Norm::Infinity.name(), "inf");
    assert_eq!(Norm::Two.name(), "2");
    assert_eq!(
        "anchor_x".parse::<ParameterSet>().map_err(|e| e.to_string()),
        Err("unknown parameter set `anchor_x`; expected one of: lengths, anchor-x, anchor-y, anchor-z, anchors, all, pulley-radius".to_owned())
    );
    assert_eq!(
        "1".parse::<Norm>().map_err(|e| e.to_string()),
        Err("unknown norm `1`; expected one of: inf, 2".to_owned())
    );
    assert_eq!(ParameterSet::Lengths.columns(4), vec![3, 7, 11, 15]);
    assert_eq!(ParameterSet::AnchorX.columns(4), vec![0, 4, 8, 12]);
    assert_eq!(ParameterSet::AnchorY.columns(3), vec![1, 5, 9]);
    assert_eq!(ParameterSet::Anchors.columns(2), vec![0, 1, 2, 4, 5, 6]);
    assert_eq!(ParameterSet::All.columns(3), (0..12).collect::<Vec<_>>());

    let robot = robots::aras_cam();
    let p = Vector3::new(0.0, 0.0, -2.0);
    let error = |bounds: &[f64]| {
        worst_case_error(&robot, &p, ParameterSet::All, bounds, Norm::Infinity)
            .expect_err("an error")
            .to_string()
    };
    assert_eq!(
        error(&[0.01; 12]),
        "expected 16 parameter bounds (x, y, z, l of each cable in turn), got 12"
    );
    let mut bounds = vec![0.01; 16];
    bounds[5] = -0.1;
    assert_eq!(
        error(&bounds),
        "bound on y2 = -0.1 must be a finite number >= 0 (metres)"
    );
    bounds[5] = 0.01;
    bounds[15] = f64::NAN;
    assert_eq!(
        error(&bounds),
        "bound on l4 = NaN must be a finite number >= 0 (metres)"
    );
    bounds[15] = f64::INFINITY;
    assert_eq!(
        error(&bounds),
        "bound on l4 = inf must be a finite number >= 0 (metres)"
    );
}

/// Exactly, `Jx` is singular only when a plane through the end effector holds every anchor;
/// that plane is then the anchors' best-fit plane, so the position is in it and rejected (for
/// a vertical plane too). Below the anchors `Jx` is singular only to round-off: within about
/// 1e-12 of the span of the plane. There every index is infinite and `J` is zeros.
#[test]
fn singular_positions_have_infinite_indices() {
    let robot = robots::aras_cam();
    let assert_singular = |robot: &Robot, p: Vector3<f64>| {
        let jac = jacobians(robot, &p).expect("below the anchors");
        assert!(jac.singular, "{p:?}");
        assert!(jac.j.iter().all(|&v| v == 0.0));
        for set in ParameterSet::ALL {
            for norm in Norm::ALL {
                assert_eq!(sensitivity(robot, &p, set, norm), Ok(f64::INFINITY));
                let bounds = vec![0.01; 4 * robot.cable_count()];
                assert_eq!(
                    worst_case_error(robot, &p, set, &bounds, norm),
                    Ok(f64::INFINITY)
                );
            }
        }
    };
    // ARAS-CAM 1e-13 m below its anchor plane: singular values 8, 6 and 2e-13.
    assert_singular(&robot, Vector3::new(0.0, 0.0, -1e-13));
    // 1 nm below it is not singular, and the index is what the closed form says: l / |z|.
    let lengths = index(
        &robot,
        [0.0, 0.0, -1e-9],
        ParameterSet::Lengths,
        Norm::Infinity,
    );
    assert!(relative_error(lengths, 5e9) <= 1e-9, "{lengths}");

    // Anchors in the tilted plane z = x/2 + y/4 (exactly representable), and a point of it
    // lowered by ulps until it is below the computed best-fit plane.
    let tilted = Robot::from_anchors(
        "tilted",
        &[
            [-4.0, -3.0, -2.75],
            [-4.0, 3.0, -1.25],
            [4.0, 3.0, 2.75],
            [4.0, -3.0, 1.25],
            [0.0, 4.0, 1.0],
        ],
    )
    .expect("a valid layout");
    let mut p = Vector3::new(1.0, 1.0, 0.75);
    let mut steps = 0;
    while jacobians(&tilted, &p).is_err() {
        p.z = p.z.next_down();
        steps += 1;
        assert!(
            steps < 100,
            "no point below the computed plane within 100 ulps"
        );
    }
    assert_singular(&tilted, p);
    // A micrometre lower it is regular again.
    p.z -= 1e-6;
    let jac = jacobians(&tilted, &p).expect("below");
    assert!(!jac.singular);
    assert!(sensitivity(&tilted, &p, ParameterSet::All, Norm::Infinity).is_ok_and(f64::is_finite));
}

/// Far-away and tiny positions neither panic nor hang nor give NaN: the index is a number or
/// infinite, and `J` is finite; beyond `MAX_MAGNITUDE` a position is an error that says so.
#[test]
fn extreme_positions_give_numbers_or_infinity() {
    let robot = robots::aras_cam();
    for p in [
        [0.0, 0.0, -1e200],
        [3e307, -2e307, -1e308],
        [1e308, 1e308, -1e308],
    ] {
        let p = Vector3::from(p);
        for result in [
            jacobians(&robot, &p).map(|_| 0.0),
            sensitivity(&robot, &p, ParameterSet::All, Norm::Infinity),
        ] {
            assert!(
                matches!(result, Err(dscr::Error::OutOfRange { .. })),
                "{p:?}: {result:?}"
            );
        }
    }
    for p in [
        [0.0, 0.0, -dscr::MAX_MAGNITUDE],
        [dscr::MAX_MAGNITUDE, -dscr::MAX_MAGNITUDE, -1.0],
        [0.0, 0.0, -1e-300],
        [-4.0, -3.0, -2e-8],
    ] {
        let p = Vector3::from(p);
        let jac = jacobians(&robot, &p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        assert!(jac.j.iter().all(|v| v.is_finite()), "{p:?}: {}", jac.j);
        for set in ParameterSet::ALL {
            for norm in Norm::ALL {
                let value = sensitivity(&robot, &p, set, norm).unwrap_or(f64::NAN);
                assert!(
                    !value.is_nan() && value >= 0.0,
                    "{p:?} {set} {norm}: {value}"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Maps.

#[test]
fn map_values_are_the_pointwise_index() {
    let robot = robots::aras_cam();
    let xs = [-3.5, -1.0, 0.0, 2.25, 3.5];
    let ys = [-2.5, 0.0, 1.5];
    let heights = [-0.3, -1.0, -3.5];
    let done = AtomicUsize::new(0);
    let calls = AtomicUsize::new(0);
    for set in ParameterSet::ALL {
        for norm in Norm::ALL {
            let map = sensitivity_map(&robot, set, norm, &xs, &ys, &heights, &|k| {
                done.fetch_add(k, Ordering::Relaxed);
                calls.fetch_add(1, Ordering::Relaxed);
            })
            .expect("valid heights");
            assert_eq!((map.set, map.norm), (set, norm));
            assert_eq!(
                (map.xs.as_slice(), map.ys.as_slice(), map.heights.as_slice()),
                (&xs[..], &ys[..], &heights[..])
            );
            assert_eq!(map.values.len(), 45);
            for (h, &z) in heights.iter().enumerate() {
                for (iy, &y) in ys.iter().enumerate() {
                    for (ix, &x) in xs.iter().enumerate() {
                        assert_eq!(
                            map.get(h, iy, ix),
                            Some(index(&robot, [x, y, z], set, norm))
                        );
                    }
                }
            }
            assert_eq!(map.get(3, 0, 0), None);
            assert_eq!(map.get(0, 3, 0), None);
            assert_eq!(map.get(0, 0, 5), None);
        }
    }
    // Every point reported once per map, one call per row of xs.
    assert_eq!(done.load(Ordering::Relaxed), 12 * 45);
    assert_eq!(calls.load(Ordering::Relaxed), 12 * 9);
}

/// A grid through the stadium's first anchor (0, 0, 30), which is above the best-fit plane,
/// as is (1, 0, 30): both get infinity, the other points their index.
#[test]
fn map_points_without_an_index_are_infinite() {
    let stadium = robots::stadium();
    let xs = [0.0, 1.0, 50.0];
    let ys = [0.0, 35.0];
    let map = sensitivity_map(
        &stadium,
        ParameterSet::All,
        Norm::Infinity,
        &xs,
        &ys,
        &[30.0, 20.0],
        &|_| {},
    )
    .expect("some points of each height are below");
    assert_eq!(map.get(0, 0, 0), Some(f64::INFINITY));
    assert_eq!(map.get(0, 0, 1), Some(f64::INFINITY));
    for (h, &z) in [30.0, 20.0].iter().enumerate() {
        for (iy, &y) in ys.iter().enumerate() {
            for (ix, &x) in xs.iter().enumerate() {
                let expected = sensitivity(
                    &stadium,
                    &Vector3::new(x, y, z),
                    ParameterSet::All,
                    Norm::Infinity,
                )
                .unwrap_or(f64::INFINITY);
                assert_eq!(map.get(h, iy, ix), Some(expected));
            }
        }
    }
    assert!(map.values[2..].iter().all(|v| v.is_finite()));
}

#[test]
fn map_errors() {
    let robot = robots::aras_cam();
    let map = |xs: &[f64], heights: &[f64]| {
        sensitivity_map(
            &robot,
            ParameterSet::Lengths,
            Norm::Infinity,
            xs,
            &[0.0, 1.0],
            heights,
            &|_| {},
        )
        .map_err(|e| e.to_string())
    };
    assert_eq!(
        map(&[0.0, f64::NAN], &[-1.0]),
        Err("sensitivity map: xs[1] = NaN is not finite".to_owned())
    );
    assert_eq!(
        map(&[0.0], &[-1.0, f64::NEG_INFINITY]),
        Err("sensitivity map: heights[1] = -inf is not finite".to_owned())
    );
    assert_eq!(
        map(&[0.0], &[-1.0, 0.0]),
        Err(
            "sensitivity map: height 0 m is not below the anchors at any point of the grid"
                .to_owned()
        )
    );
    // An empty grid is an empty map.
    assert_eq!(map(&[], &[-1.0, 0.0]).map(|m| m.values.len()), Ok(0));
}

/// `robot` without its spools, every anchor moved by `s` times its part of `direction` (entries
/// `4 i .. 4 i + 3`) and every pulley's radius by `s` times entry `4 n + i` (m).
fn moved_winch_robot(robot: &Robot, direction: &[f64], s: f64) -> Robot {
    let n = robot.cable_count();
    let cables = robot
        .cables()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let da = Vector3::new(direction[4 * i], direction[4 * i + 1], direction[4 * i + 2]);
            let cable = Cable::new((c.anchor + da * s).into());
            match &c.pulley {
                Some(pulley) => cable.with_pulley(
                    pulley
                        .with_radius(pulley.radius() + s * direction[4 * n + i])
                        .expect("a small change keeps the radius positive"),
                ),
                None => cable,
            }
        })
        .collect();
    Robot::new("moved", cables).expect("a small perturbation keeps it valid")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// With pulleys `J` (3 x 5n: the pulley radii after the 4n) is still the first-order
    /// move for consistent errors: moving every anchor, every pulley radius and the pose, the
    /// lengths change by what central differences of the perturbed robot's inverse kinematics
    /// say, and `J` of those parameter changes is the pose's move. `Jx`'s rows are the unit
    /// vectors from the exit points (not the anchors) times the straight part's length.
    #[test]
    fn with_pulleys_j_is_the_differentiated_pulley_model(
        (robot, p) in common::winch_robot(),
        direction in proptest::collection::vec(-1.0f64..1.0, 5 * 8),
        dpos in proptest::array::uniform3(-1.0f64..1.0),
    ) {
        let Ok(jac) = jacobians(&robot, &p) else {
            // On a swivel axis, within a pulley, or above a tilted triangle of anchors.
            return Ok(());
        };
        prop_assume!(!jac.singular);
        let n = robot.cable_count();
        prop_assert_eq!(jac.j.shape(), (3, 5 * n));
        for i in 0..n {
            let path = robot.cable_path(i, &p)?;
            let row = Vector3::new(jac.jx[(i, 0)], jac.jx[(i, 1)], jac.jx[(i, 2)]);
            prop_assert!((row - (p - path.exit)).norm() <= 1e-12 * robot.span());
            prop_assert!((row.normalize() - path.direction).norm() <= 1e-9);
        }
        let s = 1e-6 * robot.span();
        let dpos = Vector3::from(dpos);
        let (Ok(plus), Ok(minus)) = (
            moved_winch_robot(&robot, &direction, s).inverse_kinematics(&(p + dpos * s)),
            moved_winch_robot(&robot, &direction, -s).inverse_kinematics(&(p - dpos * s)),
        ) else {
            return Ok(());
        };
        let mut dp: Vec<f64> = direction.iter().take(5 * n).map(|d| d * s).collect();
        for i in 0..n {
            dp[4 * i + 3] = (plus[i] - minus[i]) / 2.0;
        }
        let predicted = &jac.j * DMatrix::from_column_slice(5 * n, 1, &dp);
        let predicted = Vector3::new(predicted[0], predicted[1], predicted[2]);
        let bound: f64 = (0..5 * n).map(|c| jac.j.column(c).norm() * dp[c].abs()).sum();
        prop_assert!(
            (predicted - dpos * s).norm() <= 1e-5 * bound,
            "J dp = {:?}, the move {:?}", predicted, dpos * s
        );
    }

    /// The pulley-radius index is that of `J`'s last n columns: the brute-force zonotope
    /// (inf-norm) and nalgebra's SVD (2-norm); its bounds scale it.
    #[test]
    fn the_pulley_radius_index_is_that_of_its_columns((robot, p) in common::winch_robot()) {
        let Ok(jac) = jacobians(&robot, &p) else {
            return Ok(());
        };
        prop_assume!(!jac.singular);
        let n = robot.cable_count();
        let set = ParameterSet::PulleyRadius;
        let columns = set.columns(n);
        prop_assert_eq!(&columns, &(4 * n..5 * n).collect::<Vec<_>>());
        let reference = brute_force_max_norm(&columns_of(&jac.j, &columns)).unwrap_or(f64::NAN);
        let ours = sensitivity(&robot, &p, set, Norm::Infinity)?;
        prop_assert!(relative_error(ours, reference) <= 1e-12, "{} vs {}", ours, reference);
        let j_s = DMatrix::from_fn(3, n, |r, c| jac.j[(r, columns[c])]);
        let two = sensitivity(&robot, &p, set, Norm::Two)?;
        prop_assert!(relative_error(two, j_s.singular_values().max()) <= 1e-12);
        let bounds = vec![0.001; 5 * n];
        let error = worst_case_error(&robot, &p, set, &bounds, Norm::Infinity)?;
        prop_assert!(relative_error(error, 0.001 * ours) <= 1e-12);
        // The other sets take 4n bounds or 5n alike.
        prop_assert_eq!(
            worst_case_error(&robot, &p, ParameterSet::All, &bounds, Norm::Two)?,
            worst_case_error(&robot, &p, ParameterSet::All, &bounds[..4 * n], Norm::Two)?
        );
    }
}

#[test]
fn pulley_radius_needs_pulleys_and_their_bounds() {
    let robot = robots::aras_cam();
    let p = Vector3::new(0.0, 0.0, -2.0);
    let no_pulleys = "parameter set pulley-radius: the robot has no pulleys (no cable has a [cables.pulley] table)";
    let set = ParameterSet::PulleyRadius;
    assert_eq!("pulley-radius".parse::<ParameterSet>(), Ok(set));
    let message = |r: dscr::Result<f64>| r.expect_err("an error").to_string();
    assert_eq!(
        message(sensitivity(&robot, &p, set, Norm::Infinity)),
        no_pulleys
    );
    assert_eq!(
        message(worst_case_error(
            &robot,
            &p,
            set,
            &[0.001; 20],
            Norm::Infinity
        )),
        no_pulleys
    );
    let map = sensitivity_map(
        &robot,
        set,
        Norm::Infinity,
        &[0.0],
        &[0.0],
        &[-2.0],
        &|_| {},
    );
    assert_eq!(map.expect_err("an error").to_string(), no_pulleys);

    let pulley = dscr::winch::Pulley::new(0.03, [0.0, 0.0, 1.0]).expect("a pulley");
    let cables = robot
        .cables()
        .iter()
        .map(|c| c.clone().with_pulley(pulley))
        .collect();
    let robot = Robot::new("pulleys", cables).expect("a robot");
    assert_eq!(
        message(worst_case_error(
            &robot,
            &p,
            set,
            &[0.001; 16],
            Norm::Infinity
        )),
        "expected 20 parameter bounds (x, y, z, l of each cable in turn; then r, the pulley radius, of each cable), got 16"
    );
    let mut bounds = [0.001; 20];
    bounds[18] = -1.0;
    assert_eq!(
        message(worst_case_error(&robot, &p, set, &bounds, Norm::Infinity)),
        "bound on r3 = -1 must be a finite number >= 0 (metres)"
    );
    // Every radius 1 um larger: forward kinematics of the same readings moves the end effector
    // by `J` times that move, which the inf-norm index (the largest over all sign patterns,
    // all +1 among them) bounds.
    let h = 1e-6;
    let readings = robot.inverse_kinematics(&p).expect("readings");
    let larger = pulley.with_radius(0.03 + h).expect("a pulley");
    let cables = robot
        .cables()
        .iter()
        .map(|c| c.clone().with_pulley(larger))
        .collect();
    let larger = Robot::new("larger pulleys", cables).expect("a robot");
    let moved = Nonlinear::new(&larger)
        .and_then(|s| s.solve(&readings))
        .expect("a solution")
        .position;
    let all_plus = (moved - p).norm() / h;
    let sigma = sensitivity(&robot, &p, set, Norm::Infinity).expect("an index");
    assert!(
        all_plus > 0.1 && sigma >= all_plus * (1.0 - 1e-4),
        "{sigma} vs {all_plus}"
    );
    // On a swivel axis (below cable 1's anchor) there is no index.
    let below_anchor = Vector3::new(-4.0, -3.0, -2.0);
    assert!(matches!(
        sensitivity(&robot, &below_anchor, ParameterSet::Lengths, Norm::Infinity),
        Err(Error::PulleyPosition { cable: 1, .. })
    ));
}
