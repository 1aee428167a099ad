//! Monte Carlo rejection sampling of the shells' intersection: the slow, simple reference for
//! the geometric method's centroid and volume.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::fk::geometry::CableGeometry;
use crate::fk::options::FkOptions;
use crate::robot::{Robot, length_setting};

/// Centroid (m), volume (m^3) and the standard error of the centroid (m) of the region of the
/// geometric method (the paper's Section IV-B), the intersection of the lower half-shells
/// `l_i - R <= |P - A_i| <= l_i + R`, `z <= z_i` (below a tilted anchor plane raised by `R`
/// too, as [`Geometric::contains`](crate::fk::Geometric::contains)), by rejection sampling: `samples` points
/// uniform in a box that holds the intersection (the horizontal box of the discs
/// `rho_i <= l_i + R`, from `max_i(z_i - l_i - R)` up to the lowest anchor), drawn from a
/// [`ChaCha8Rng`] seeded with `rng_seed`, so a run is reproducible.
///
/// The standard error is `sqrt(trace(C) / k)`, `C` the covariance of the `k` accepted points:
/// the root-mean-square distance of such an estimate from the true centroid. It falls as
/// `1 / sqrt(samples)`; the geometric method reaches 0.1 mm hundreds of times faster.
///
/// Fails on invalid readings (as the solvers do), a negative or non-finite `anchor_radius`,
/// zero samples, a box that is empty ([`Error::EmptyIntersection`]) or so large that its
/// extent overflows ([`Error::TooLarge`], for lengths near `f64::MAX`), and when no sample
/// falls in the region ([`Error::NoSampleInRegion`]).
///
/// # Example
///
/// ```
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let lengths = robot.inverse_kinematics(&Vector3::new(0.0, 0.0, -2.0))?;
/// let (centroid, volume, error) = dscr::fk::monte_carlo_centroid(&robot, &lengths, 0.25, 100_000, 1)?;
/// assert!(centroid.x.abs() < 5.0 * error && centroid.y.abs() < 5.0 * error);
/// assert!(volume > 0.0 && error < 0.05);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn monte_carlo_centroid(
    robot: &Robot,
    readings: &[f64],
    anchor_radius: f64,
    samples: u64,
    rng_seed: u64,
) -> Result<(Vector3<f64>, f64, f64)> {
    let geometry = CableGeometry::new(robot, FkOptions::for_robot(robot));
    geometry.check(readings)?;
    let r = length_setting("anchor_radius", anchor_radius)?;
    if samples == 0 {
        return Err(Error::NonPositiveSetting {
            key: "samples",
            value: 0.0,
        });
    }
    let mut lo = Vector3::repeat(f64::NEG_INFINITY);
    let mut hi = Vector3::repeat(f64::INFINITY);
    for (a, l) in geometry.anchors.iter().zip(geometry.lengths(readings)) {
        let reach = l + r;
        lo = lo.sup(&Vector3::new(a.x - reach, a.y - reach, a.z - reach));
        hi = hi.inf(&Vector3::new(a.x + reach, a.y + reach, a.z));
    }
    if !lo.iter().zip(hi.iter()).all(|(lo, hi)| lo < hi) {
        return Err(Error::EmptyIntersection { anchor_radius: r });
    }
    // Uniform draws need the box's extent, which lengths near `f64::MAX` overflow.
    if !(hi - lo).iter().all(|e| e.is_finite()) {
        return Err(Error::TooLarge {
            what: "the longest cable length plus the anchor radius",
            value: geometry.lengths(readings).fold(0.0, f64::max) + r,
            overflows: "the extent of the box the samples are drawn from",
        });
    }
    let centre = (lo + hi) / 2.0;
    let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
    let mut accepted = 0u64;
    let mut sum = Vector3::zeros();
    let mut sum_sq = Vector3::zeros();
    for _ in 0..samples {
        let p = Vector3::new(
            rng.random_range(lo.x..hi.x),
            rng.random_range(lo.y..hi.y),
            rng.random_range(lo.z..hi.z),
        );
        if geometry.in_lower_shells(&p, readings, r) {
            let d = p - centre;
            accepted += 1;
            sum += d;
            sum_sq += d.component_mul(&d);
        }
    }
    if accepted == 0 {
        return Err(Error::NoSampleInRegion { samples });
    }
    let k = accepted as f64;
    let mean = sum / k;
    let variance = (sum_sq / k - mean.component_mul(&mean)).map(|v| v.max(0.0));
    let box_volume = (hi - lo).product();
    Ok((
        mean + centre + geometry.origin,
        box_volume * k / samples as f64,
        (variance.sum() / k).sqrt(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: lengths near `f64::MAX` were finite and passed the checks, but the sampling
    /// box's extent overflowed and the uniform draw panicked. Such lengths and radii are now
    /// out of range.
    #[test]
    fn lengths_whose_box_overflows_are_an_error_not_a_panic() {
        let robot = crate::robots::aras_cam();
        let error = monte_carlo_centroid(&robot, &[1e308; 4], 0.25, 10, 1);
        assert_eq!(
            error.map_err(|e| e.to_string()),
            Err(
                "cable 1 length = 1e308 m is too large: dscr computes with coordinates and \
                 lengths up to 1e9 m"
                    .to_owned()
            )
        );
        let error = monte_carlo_centroid(&robot, &[5.0; 4], 1e308, 10, 1);
        assert_eq!(
            error.map_err(|e| e.to_string()),
            Err(
                "anchor_radius = 1e308 m is too large: dscr computes with coordinates and \
                 lengths up to 1e9 m"
                    .to_owned()
            )
        );
    }
}
