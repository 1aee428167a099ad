//! The installation-error model: how far the true anchors lie from the surveyed ones.

use std::str::FromStr;

use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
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
///
/// // As the command line writes it: `5%` or `0.05` of the distance, `0.2m` in metres.
/// assert_eq!("5%".parse::<AnchorError>()?, error);
/// assert_eq!("0.2m".parse::<AnchorError>()?, AnchorError::Bound(0.2));
/// # Ok::<(), dscr::Error>(())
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
    /// What [`AnchorError`]'s `FromStr` reads, in words.
    pub const SYNTAX: &'static str =
        "a fraction such as 5% or 0.05, or a bound in metres such as 0.2m, >= 0";

    /// The fraction that `text` gives when it is a plain number above 1 (no `%`, no `m`): such
    /// as `5`, read as 500 % though most likely meant as 5 %; `None` for any other text.
    ///
    /// ```
    /// use dscr::sim::AnchorError;
    ///
    /// assert_eq!(AnchorError::suspicious_fraction(" 5 "), Some(5.0));
    /// assert_eq!(AnchorError::suspicious_fraction("5%"), None);
    /// assert_eq!(AnchorError::suspicious_fraction("0.05"), None);
    /// ```
    pub fn suspicious_fraction(text: &str) -> Option<f64> {
        let t = text.trim();
        match t.parse() {
            Ok(AnchorError::Fraction(f)) if f > 1.0 && !t.ends_with('%') => Some(f),
            _ => None,
        }
    }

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

/// `5%` or `0.05` (a fraction: [`AnchorError::Fraction`]), or `0.2m` (metres:
/// [`AnchorError::Bound`]), finite and >= 0, with spaces allowed around the number; anything
/// else is [`Error::InvalidAnchorError`].
impl FromStr for AnchorError {
    type Err = Error;

    fn from_str(text: &str) -> Result<Self> {
        let t = text.trim();
        let (value, model): (_, fn(f64) -> AnchorError) = if let Some(p) = t.strip_suffix('%') {
            (
                p.trim().parse::<f64>().map(|v| v / 100.0),
                AnchorError::Fraction,
            )
        } else if let Some(m) = t.strip_suffix('m') {
            (m.trim().parse::<f64>(), AnchorError::Bound)
        } else {
            (t.parse::<f64>(), AnchorError::Fraction)
        };
        match value {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(model(v)),
            _ => Err(Error::InvalidAnchorError {
                text: text.to_owned(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use rand::SeedableRng;

    #[test]
    fn anchor_errors_read_from_text() {
        assert_eq!("5%".parse(), Ok(AnchorError::Fraction(0.05)));
        assert_eq!(" 5 % ".parse(), Ok(AnchorError::Fraction(0.05)));
        assert_eq!("0.05".parse(), Ok(AnchorError::Fraction(0.05)));
        assert_eq!("0.2m".parse(), Ok(AnchorError::Bound(0.2)));
        for bad in ["", "-1%", "x", "inf", "0.2 mm", "NaNm"] {
            assert_eq!(
                bad.parse::<AnchorError>(),
                Err(Error::InvalidAnchorError { text: bad.into() }),
                "{bad}"
            );
        }
        assert_eq!(
            Error::InvalidAnchorError { text: "-1".into() }.to_string(),
            "anchor error \"-1\": expected a fraction such as 5% or 0.05, or a bound in metres such as 0.2m, >= 0"
        );
    }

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
