//! What a simulation draws and adds to the readings, checked as it is set.

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::robot::{Robot, check_position, length_setting};
use crate::sim::anchor_error::AnchorError;
use crate::sim::experiment::SIMULATION_CENTROID_TOLERANCE;

/// What a simulation draws and adds to the readings.
///
/// Every setter checks its value, so a `SimConfig` is always valid and a bad value is reported
/// before any work starts; what depends on the robot (one offset per cable, the home pose below
/// the anchors) is checked by [`crate::sim::simulate`] before it draws anything.
///
/// # Example
///
/// ```
/// use dscr::sim::{AnchorError, SimConfig};
///
/// let config = SimConfig::default()
///     .with_anchor_error(AnchorError::Bound(0.1))? // m
///     .with_length_noise(0.001)? // m
///     .with_seed(7);
/// assert_eq!(config.length_noise(), 0.001);
/// assert!(SimConfig::default().with_length_noise(-1.0).is_err());
/// assert!(SimConfig::default().with_length_offsets(vec![0.0, f64::NAN]).is_err());
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    anchor_error: AnchorError,
    length_noise: f64,
    length_offsets: Vec<f64>,
    seed: u64,
    home: Option<Vector3<f64>>,
    centroid_tolerance: f64,
    pulley_radius: Option<f64>,
}

impl SimConfig {
    /// With the true anchors drawn from `anchor_error`; fails on a negative or non-finite
    /// fraction or bound.
    pub fn with_anchor_error(self, anchor_error: AnchorError) -> Result<Self> {
        anchor_error.validate()?;
        Ok(Self {
            anchor_error,
            ..self
        })
    }

    /// With zero-mean Gaussian noise of standard deviation `sigma` (m) added to every reading;
    /// fails on a negative, non-finite or huge (beyond [`crate::MAX_MAGNITUDE`]) `sigma`.
    pub fn with_length_noise(self, sigma: f64) -> Result<Self> {
        Ok(Self {
            length_noise: length_setting("length_noise", sigma)?,
            ..self
        })
    }

    /// With constant offsets (m) added to the readings of each cable, cable 1 first, that the
    /// estimators do not know about (an encoder zeroed wrongly): empty for none, else one per
    /// cable of the robot simulated. Fails on a NaN or infinite offset, naming its cable.
    pub fn with_length_offsets(self, offsets: Vec<f64>) -> Result<Self> {
        if let Some((i, &value)) = offsets.iter().enumerate().find(|(_, o)| !o.is_finite()) {
            return Err(Error::NonFiniteLengthOffset {
                cable: i + 1,
                value,
            });
        }
        Ok(Self {
            length_offsets: offsets,
            ..self
        })
    }

    /// With the random numbers drawn from a [`rand_chacha::ChaCha8Rng`] seeded with `seed`.
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    /// With the home pose of `geometric+home` at `home` (m); fails on a non-finite or huge
    /// coordinate.
    pub fn with_home(self, home: Vector3<f64>) -> Result<Self> {
        check_position("home", &home)?;
        Ok(Self {
            home: Some(home),
            ..self
        })
    }

    /// With the `geometric` estimators' centroids computed to `tolerance` (m; default
    /// [`SIMULATION_CENTROID_TOLERANCE`], 1 mm, where the method's own default is 0.1 mm);
    /// fails unless it is finite and > 0 (a tolerance below what the geometric method can
    /// reach for the robot's anchor radius fails when the simulation starts).
    pub fn with_centroid_tolerance(self, tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(Error::NonPositiveSetting {
                key: "centroid_tolerance",
                value: tolerance,
            });
        }
        Ok(Self {
            centroid_tolerance: tolerance,
            ..self
        })
    }

    /// With the true robot's cables running over swivelling pulleys of radius `radius` (m),
    /// axis up (the winch at the mast's foot, [`crate::winch`]), on every cable: every
    /// estimator of [`crate::sim::Estimator::ALL`] but [`Estimator::CalibratedPulley`]
    /// ignores them (the nominal robot's cables are straight), and that one calibrates and
    /// solves with pulleys of this radius. Fails unless `radius` is finite and > 0.
    ///
    /// [`Estimator::CalibratedPulley`]: crate::sim::Estimator::CalibratedPulley
    pub fn with_pulley_radius(self, radius: f64) -> Result<Self> {
        crate::winch::Pulley::new(radius, [0.0, 0.0, 1.0])?;
        Ok(Self {
            pulley_radius: Some(radius),
            ..self
        })
    }

    /// The true robot's pulley radius (m), if any ([`SimConfig::with_pulley_radius`]).
    pub fn pulley_radius(&self) -> Option<f64> {
        self.pulley_radius
    }

    /// The `geometric` estimators' centroid tolerance (m).
    pub fn centroid_tolerance(&self) -> f64 {
        self.centroid_tolerance
    }

    /// How far the true anchors lie from the nominal ones; default the paper's 5 %.
    pub fn anchor_error(&self) -> AnchorError {
        self.anchor_error
    }

    /// Standard deviation (m, >= 0) of the zero-mean Gaussian noise added to every reading
    /// independently; default 0 (the paper's exact lengths).
    pub fn length_noise(&self) -> f64 {
        self.length_noise
    }

    /// The unknown offsets (m) added to each cable's readings: empty (the default) for none,
    /// else one per cable.
    pub fn length_offsets(&self) -> &[f64] {
        &self.length_offsets
    }

    /// Largest magnitude of the unknown offsets (m); 0 for none.
    pub(crate) fn largest_offset(&self) -> f64 {
        self.length_offsets
            .iter()
            .map(|o| o.abs())
            .fold(0.0, f64::max)
    }

    /// Seed of the [`rand_chacha::ChaCha8Rng`] that draws the anchors and the noise;
    /// default 1.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The home pose of `geometric+home` (m) as given: where the robot is parked and its
    /// position is known (the paper's Fig. 6, "optionally selected in the workspace"). `None`
    /// (default): the robot's own `[home]` position if it has one, else the centre of its
    /// workspace box ([`Robot::workspace_or_default`]); see [`SimConfig::home_for`].
    pub fn home(&self) -> Option<Vector3<f64>> {
        self.home
    }

    /// The home position (m) a simulation of `robot` uses: [`SimConfig::home`], or the
    /// robot's `[home]` position, or the centre of its workspace box.
    ///
    /// ```
    /// use dscr::sim::SimConfig;
    /// use nalgebra::Vector3;
    ///
    /// let robot = dscr::robots::aras_cam(); // workspace z from -3.5 m to -0.3 m
    /// assert_eq!(SimConfig::default().home_for(&robot), Vector3::new(0.0, 0.0, -1.9));
    /// ```
    pub fn home_for(&self, robot: &Robot) -> Vector3<f64> {
        self.home
            .or_else(|| robot.home().map(|h| h.position))
            .unwrap_or_else(|| robot.workspace_or_default().centre())
    }

    /// Where [`SimConfig::home_for`] takes the home from, in words: "given", "the robot's
    /// \[home\]" or "the centre of the workspace".
    pub fn home_origin(&self, robot: &Robot) -> &'static str {
        match (self.home, robot.home()) {
            (Some(_), _) => "given",
            (None, Some(_)) => "the robot's [home]",
            (None, None) => "the centre of the workspace",
        }
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            anchor_error: AnchorError::default(),
            length_noise: 0.0,
            length_offsets: Vec::new(),
            seed: 1,
            home: None,
            centroid_tolerance: SIMULATION_CENTROID_TOLERANCE,
            pulley_radius: None,
        }
    }
}
