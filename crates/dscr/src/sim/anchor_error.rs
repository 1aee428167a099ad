//! The installation-error model: how far the true anchors lie from the surveyed ones.

use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::error::Result;
use crate::robot::{Robot, length_setting, non_negative};

/// The installation-error model: each coordinate of each true anchor is its nominal coordinate
/// plus a value drawn uniformly from `[-b_i, b_i]` (m), independently.
///
/// Every true anchor then lies in a cube of half-side `b_i` around its nominal position, hence
/// in the ball of radius `sqrt(3) * max_i b_i` ([`AnchorError::radius`]) that the geometric
/// method needs.
///
/// # Example
///
/// ```
/// use dscr::sim::AnchorError;
///
/// let robot = dscr::robots::aras_cam(); // corners 5 m from the centre
/// let error = AnchorError::Fraction(0.05); // the paper's "5 percent"
/// assert!(error.bounds(&robot).iter().all(|b| (b - 0.25).abs() < 1e-12));
/// assert!((error.radius(&robot) - 0.25 * 3f64.sqrt()).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnchorError {
    /// `b_i` is this fraction (>= 0, no unit) of the horizontal distance (m) of anchor i from
    /// the anchors' centroid: the paper's "5 percent" is `Fraction(0.05)`, the default.
    Fraction(f64),
    /// `b_i` is this many metres (>= 0) for every anchor.
    Bound(f64),
}

impl Default for AnchorError {
    fn default() -> Self {
        AnchorError::Fraction(0.05)
    }
}

impl AnchorError {
    /// The bound `b_i` (m) on each coordinate's error, per anchor, cable 1 first. Not
    /// validated: [`AnchorError::draw`] rejects a negative or non-finite value.
    pub fn bounds(&self, robot: &Robot) -> Vec<f64> {
        match *self {
            AnchorError::Fraction(f) => {
                let centroid = robot.anchor_centroid();
                robot
                    .anchors()
                    .map(|a| f * (a - centroid).xy().norm())
                    .collect()
            }
            AnchorError::Bound(b) => vec![b; robot.cable_count()],
        }
    }

    /// `sqrt(3) * max_i b_i` (m): the radius `R` of a ball around each nominal anchor that
    /// surely holds its true anchor; the geometric method's `R`.
    pub fn radius(&self, robot: &Robot) -> f64 {
        3f64.sqrt() * self.bounds(robot).into_iter().fold(0.0, f64::max)
    }

    /// A true robot drawn from `rng`: the same name, offsets, radius, tolerance and workspace
    /// as `robot`, no home pose, and every anchor coordinate moved by a uniform draw from
    /// `[-b_i, b_i]` (m), cable 1's x first.
    ///
    /// Fails when the fraction or bound is negative or not finite, or when a bound comes out
    /// infinite or beyond [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE) ([`Error::OutOfRange`](crate::Error::OutOfRange)).
    pub fn draw(&self, robot: &Robot, rng: &mut ChaCha8Rng) -> Result<Robot> {
        self.validate()?;
        let bounds = self.bounds(robot);
        // A fraction can make a bound infinite or huge; the uniform draw from [-b, b] needs
        // its width 2 b finite, which the magnitude limit keeps it.
        for &b in &bounds {
            length_setting("anchor error bound", b)?;
        }
        let anchors: Vec<Vector3<f64>> = robot
            .anchors()
            .zip(&bounds)
            .map(|(a, &b)| a + Vector3::from_fn(|_, _| rng.random_range(-b..=b)))
            .collect();
        robot.without_home().with_moved_anchors(&anchors)
    }

    /// Checks the fraction or bound: finite and >= 0.
    pub(crate) fn validate(&self) -> Result<()> {
        match *self {
            AnchorError::Fraction(f) => non_negative("anchor_error.fraction", f),
            AnchorError::Bound(b) => length_setting("anchor_error.bound", b),
        }
        .map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use rand::SeedableRng;

    /// Regression: a finite bound above `f64::MAX / 2` passed the checks, but the width of
    /// `[-b, b]` overflowed and the uniform draw panicked. Bounds, given or from a fraction,
    /// are now limited to `MAX_MAGNITUDE`.
    #[test]
    fn bounds_whose_interval_overflows_are_an_error_not_a_panic() {
        let robot = crate::robots::aras_cam();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let error = AnchorError::Bound(1e308).draw(&robot, &mut rng);
        assert!(
            matches!(&error, Err(Error::OutOfRange { what, value }) if what == "anchor_error.bound" && *value == 1e308),
            "{error:?}"
        );
        // 1e308 of the 5 m horizontal distance: infinite.
        let error = AnchorError::Fraction(1e308).draw(&robot, &mut rng);
        assert!(
            matches!(&error, Err(Error::InvalidSetting { key: "anchor error bound", value }) if value.is_infinite()),
            "{error:?}"
        );
        let error = AnchorError::Fraction(1e300).draw(&robot, &mut rng);
        assert!(
            matches!(&error, Err(Error::OutOfRange { what, .. }) if what == "anchor error bound"),
            "{error:?}"
        );
    }
}
