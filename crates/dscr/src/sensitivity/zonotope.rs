//! The largest 2-norm over a zonotope, `max over s in {-1, 1}^m of |sum_k s_k g_k|_2`: the
//! sensitivity index of THEORY.md eq. 10 with `C = infinity`, `f = 2`, exactly.
//!
//! The image of the box `[-1, 1]^m` under the 3 x m matrix `G = [g_1 ... g_m]` is a zonotope
//! `Z`. A convex function (the norm) reaches its maximum over `Z` at a vertex, and the vertex
//! that maximises `u . z` for a direction `u` is `sum_k sign(g_k . u) g_k`, so the vertices
//! belong to the cells of the arrangement of great circles `{u : g_k . u = 0}` on the unit
//! sphere. Every cell touches an arrangement vertex `u0 = g_a x g_b` of a non-parallel pair
//! (a, b). Around `u0` the generators off its circles keep `s_k = sign(g_k . u0)`; those
//! through it (a, b and any coplanar with them) lie in the plane perpendicular to `u0`, and
//! the sign patterns of the cells around `u0` are those of their 2-D zonogon: one per arc
//! between consecutive critical angles `angle(g_k) +- 90 degrees`. Evaluating every pattern
//! of every pair (for `+u0` only: `-u0` gives the negated vectors) visits every vertex of `Z`:
//! O(m^2) patterns of O(m) work each, instead of the 2^m corners of the box.
//!
//! Numerics: zero generators are dropped and parallel ones (to 1e-13 in the sine of their
//! angle) merged first, since a Minkowski sum of parallel segments is one segment; for a
//! Jacobian `J`, whose four columns per cable are parallel (see [`crate::sensitivity::jacobians`]),
//! that leaves one generator per cable. A generator counts as through `u0` when
//! `|g_k . u0| <= 1e-12 |g_k| |g_a| |g_b|`, far above the round-off of `u0`; a generator
//! classified so while slightly off the plane only adds patterns, and every pattern evaluated
//! is a true corner, so the result stays exact to round-off.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::Vector3;

use crate::sensitivity::numerics::binary_scale;

/// Most generators [`brute_force_max_norm`] accepts: 2^23 corners.
#[cfg(any(test, feature = "testing"))]
pub const BRUTE_FORCE_MAX_GENERATORS: usize = 24;

/// Sine of the angle below which two generators count as parallel and are merged.
const PARALLEL_TOLERANCE: f64 = 1e-13;

/// `|g_k . (g_a x g_b)|`, relative to `|g_k| |g_a| |g_b|`, below which `g_k` counts as in the
/// plane of `g_a` and `g_b`.
const PLANE_TOLERANCE: f64 = 1e-12;

/// `max over s in {-1, 1}^m of |sum_k s_k g_k|_2`, exactly (to round-off), in O(m^3) time:
/// the largest length (in the generators' unit, e.g. m) of a vertex of the zonotope
/// `{sum_k s_k g_k : s in [-1, 1]^m}`.
///
/// 0 for no generators; `sum_k |g_k|` when all are parallel; not finite when a generator is
/// not finite. See the module documentation for the algorithm.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::zonotope_max_norm;
/// use nalgebra::Vector3;
///
/// let generators = [
///     Vector3::new(1.0, 0.0, 0.0),
///     Vector3::new(0.0, 2.0, 0.0),
///     Vector3::new(0.5, 0.5, 1.0),
///     Vector3::new(-1.0, 0.0, 0.0), // parallel to the first
/// ];
/// let exact = zonotope_max_norm(&generators);
/// assert!((exact - Vector3::new(2.5f64, 2.5, 1.0).norm()).abs() < 1e-12);
/// ```
pub fn zonotope_max_norm(generators: &[Vector3<f64>]) -> f64 {
    if let Some(not_finite) = not_finite_result(generators) {
        return not_finite;
    }
    let largest = generators.iter().map(|g| g.amax()).fold(0.0, f64::max);
    if largest == 0.0 {
        return 0.0;
    }
    let scale = binary_scale(largest);
    let reduced = merge_parallel(generators.iter().map(|g| g / scale));
    let best_sq = match reduced.as_slice() {
        [] => 0.0,
        [g] => g.norm_squared(),
        _ => max_over_vertices_sq(&reduced),
    };
    best_sq.sqrt() * scale
}

/// `max over s in {-1, 1}^m of |sum_k s_k g_k|_2` by enumerating the 2^(m-1) corners that
/// differ other than by a global sign: the reference for [`zonotope_max_norm`]. `None` when
/// `m` exceeds [`BRUTE_FORCE_MAX_GENERATORS`].
///
/// Each corner's sum is one addition of two half sums, each computed directly, so rounding
/// does not accumulate along the enumeration.
///
/// Only with the `testing` feature ([`crate::testing`]): a reference for tests and benches.
///
/// ```
/// use dscr::testing::brute_force_max_norm;
/// use nalgebra::Vector3;
///
/// let generators = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0)];
/// assert_eq!(brute_force_max_norm(&generators), Some(5f64.sqrt()));
/// ```
#[cfg(any(test, feature = "testing"))]
pub fn brute_force_max_norm(generators: &[Vector3<f64>]) -> Option<f64> {
    if generators.len() > BRUTE_FORCE_MAX_GENERATORS {
        return None;
    }
    if let Some(not_finite) = not_finite_result(generators) {
        return Some(not_finite);
    }
    let Some((first, rest)) = generators.split_first() else {
        return Some(0.0);
    };
    let (low, high) = rest.split_at(rest.len() / 2);
    let lows = signed_sums(low, Vector3::zeros());
    let highs = signed_sums(high, *first);
    let mut best_sq: f64 = 0.0;
    for h in &highs {
        for l in &lows {
            best_sq = best_sq.max((h + l).norm_squared());
        }
    }
    Some(best_sq.sqrt())
}

/// NaN or infinity when a generator is not finite, `None` otherwise.
fn not_finite_result(generators: &[Vector3<f64>]) -> Option<f64> {
    let finite = generators.iter().all(|g| g.iter().all(|c| c.is_finite()));
    (!finite).then(|| generators.iter().map(|g| g.norm()).sum())
}

/// `start + sum_k (+-g_k)` for every sign pattern, pattern `mask` taking `+g_k` where bit k
/// is set.
#[cfg(any(test, feature = "testing"))]
fn signed_sums(generators: &[Vector3<f64>], start: Vector3<f64>) -> Vec<Vector3<f64>> {
    (0..1usize << generators.len())
        .map(|mask| {
            generators.iter().enumerate().fold(start, |sum, (k, g)| {
                if mask >> k & 1 == 1 { sum + g } else { sum - g }
            })
        })
        .collect()
}

/// The generators without zeros, parallel ones summed with aligned signs: the same zonotope.
fn merge_parallel(generators: impl Iterator<Item = Vector3<f64>>) -> Vec<Vector3<f64>> {
    let mut reduced: Vec<Vector3<f64>> = Vec::new();
    for g in generators {
        let g_sq = g.norm_squared();
        if g_sq == 0.0 {
            continue;
        }
        let limit = PARALLEL_TOLERANCE * PARALLEL_TOLERANCE * g_sq;
        match reduced
            .iter_mut()
            .find(|r| r.cross(&g).norm_squared() <= limit * r.norm_squared())
        {
            Some(r) if r.dot(&g) >= 0.0 => *r += g,
            Some(r) => *r -= g,
            None => reduced.push(g),
        }
    }
    reduced
}

/// The largest squared norm over the sign patterns at every arrangement vertex, for at least
/// two nonzero generators, no two parallel.
fn max_over_vertices_sq(generators: &[Vector3<f64>]) -> f64 {
    // Coordinates in separate arrays for a branch-free pass per vertex: the signs are
    // unpredictable, so a branch per generator would cost more than the arithmetic.
    let xs: Vec<f64> = generators.iter().map(|g| g.x).collect();
    let ys: Vec<f64> = generators.iter().map(|g| g.y).collect();
    let zs: Vec<f64> = generators.iter().map(|g| g.z).collect();
    let norms: Vec<f64> = generators.iter().map(|g| g.norm()).collect();
    let mut in_plane: Vec<Vector3<f64>> = Vec::new();
    let mut best_sq: f64 = 0.0;
    for (a, (g_a, norm_a)) in generators.iter().zip(&norms).enumerate() {
        for (b, (g_b, norm_b)) in generators.iter().zip(&norms).enumerate().skip(a + 1) {
            let vertex = g_a.cross(g_b);
            let tolerance = PLANE_TOLERANCE * norm_a * norm_b;
            // base = sum of s_k g_k over k other than a and b, s_k = sign(g_k . vertex), and
            // how many of those lie in the vertex's plane as well.
            let mut base = [0.0; 3];
            let mut coplanar = 0usize;
            let coordinates = xs.iter().zip(&ys).zip(&zs).zip(&norms);
            for (k, (((x, y), z), norm)) in coordinates.enumerate() {
                let d = x * vertex.x + y * vertex.y + z * vertex.z;
                let other = k != a && k != b;
                let s = match (other, d > 0.0) {
                    (false, _) => 0.0,
                    (true, true) => 1.0,
                    (true, false) => -1.0,
                };
                base[0] += s * x;
                base[1] += s * y;
                base[2] += s * z;
                coplanar += usize::from(other && d.abs() <= tolerance * norm);
            }
            let candidate = if coplanar == 0 {
                // Only the circles of a and b pass through the vertex: four cells meet there.
                let plus = Vector3::from(base) + g_a;
                let minus = Vector3::from(base) - g_a;
                (plus + g_b)
                    .norm_squared()
                    .max((plus - g_b).norm_squared())
                    .max((minus + g_b).norm_squared())
                    .max((minus - g_b).norm_squared())
            } else {
                in_plane.clear();
                let mut base = Vector3::zeros();
                for (k, (g, norm)) in generators.iter().zip(&norms).enumerate() {
                    let d = g.dot(&vertex);
                    if k == a || k == b || d.abs() <= tolerance * norm {
                        in_plane.push(*g);
                    } else if d > 0.0 {
                        base += g;
                    } else {
                        base -= g;
                    }
                }
                zonogon_max_sq(&in_plane, base, &vertex, g_a)
            };
            best_sq = best_sq.max(candidate);
        }
    }
    best_sq
}

/// The largest `|base + sum_{k in plane} s_k g_k|^2` over the sign patterns of the cells
/// around the arrangement vertex `vertex`: `s_k = sign(g_k . w)` for one direction `w` in each
/// arc between consecutive critical angles in the plane perpendicular to `vertex`, in which
/// the generators `in_plane` lie (to tolerance).
fn zonogon_max_sq(
    in_plane: &[Vector3<f64>],
    base: Vector3<f64>,
    vertex: &Vector3<f64>,
    along: &Vector3<f64>,
) -> f64 {
    let e1 = along.normalize();
    let e2 = vertex.cross(&e1).normalize();
    let mut critical: Vec<f64> = in_plane
        .iter()
        .flat_map(|g| {
            let angle = g.dot(&e2).atan2(g.dot(&e1));
            [
                (angle + FRAC_PI_2).rem_euclid(TAU),
                (angle - FRAC_PI_2).rem_euclid(TAU),
            ]
        })
        .collect();
    critical.sort_by(f64::total_cmp);
    let Some(&first) = critical.first() else {
        return 0.0;
    };
    // Each critical angle with the next one, the last with the first a turn later.
    let next = critical.iter().skip(1).copied().chain([first + TAU]);
    let mut best_sq: f64 = 0.0;
    for (&low, high) in critical.iter().zip(next) {
        let middle = (low + high) / 2.0;
        let w = e1 * middle.cos() + e2 * middle.sin();
        let sum = in_plane.iter().fold(base, |sum, g| {
            let along = g.dot(&w) >= 0.0;
            if along { sum + g } else { sum - g }
        });
        best_sq = best_sq.max(sum.norm_squared());
    }
    best_sq
}
