//! What a calibration takes: the measurements and the settings of the fit.

use nalgebra::Vector3;

use crate::error::{Error, Requirement, Result};
use crate::robot::length_setting;

/// Smallest length noise (m) a calibration accepts: the residuals are divided by it.
const MIN_LENGTH_NOISE: f64 = 1e-12;

/// The readings of one pose of the end effector.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Cable-length readings at this pose, one per cable, cable 1 first, as the encoders read
    /// them (m); with [`CalibrationOptions::with_motor_angles`], the motor angles (degrees).
    pub readings: Vec<f64>,
    /// The pose's position when it is known independently, e.g. a reference mark on the floor
    /// (m); such a pose is not estimated and ties the calibration to the site's frame.
    pub known_position: Option<Vector3<f64>>,
}

impl Measurement {
    /// A pose whose position is unknown, with these readings (m).
    pub fn new(readings: Vec<f64>) -> Self {
        Self {
            readings,
            known_position: None,
        }
    }

    /// A pose at the known position `position` (m), with these readings (m).
    pub fn at(position: Vector3<f64>, readings: Vec<f64>) -> Self {
        Self {
            readings,
            known_position: Some(position),
        }
    }
}

/// How the length residuals enter the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loss {
    /// Least squares: optimal for Gaussian reading noise, fragile to outliers.
    Squared,
    /// Huber loss: quadratic up to this threshold (in standard deviations of the readings, no
    /// unit; 1.345 is the classical choice), linear beyond, so a bad pose pulls the anchors
    /// with a bounded force.
    Huber(f64),
}

/// Settings of [`crate::calibration::calibrate`].
///
/// Build them from [`CalibrationOptions::default`] with the validating builder methods, so that
/// a bad value is reported before any work starts; the fields are private, so every
/// configuration outside the crate has passed these checks. Read the settings back with the
/// getters ([`CalibrationOptions::length_noise`] and the others);
/// [`calibrate`](crate::calibration::calibrate) still checks its options
/// ([`CalibrationOptions::check`]).
///
/// # Example
///
/// ```
/// use dscr::calibration::{CalibrationOptions, Loss};
///
/// let options = CalibrationOptions::default()
///     .with_length_noise(1e-3)?
///     .with_loss(Loss::Huber(1.345))?
///     .with_estimate_offsets(true);
/// assert_eq!(options.length_noise(), 1e-3);
/// assert_eq!(options.loss(), Loss::Huber(1.345));
/// assert!(options.estimate_offsets());
/// assert_eq!(options.max_iterations(), 100);
/// assert_eq!(
///     CalibrationOptions::default().with_length_noise(-1.0).unwrap_err().to_string(),
///     "length_noise must be a finite standard deviation > 0 (got -1)"
/// );
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// Standard deviation of the length readings (m, from 1e-12 to 1e9); default 0.5e-3. It weighs the readings
    /// against the prior on the anchors and scales every reported standard deviation and the
    /// chi-square.
    pub(crate) length_noise: f64,
    /// Whether to estimate each cable's constant length offset (m) too; default false (the
    /// nominal robot's offsets are then taken as exact).
    pub(crate) estimate_offsets: bool,
    /// How the residuals enter the fit; default [`Loss::Squared`].
    pub(crate) loss: Loss,
    /// Iteration limit of the joint Levenberg-Marquardt solve; default 100, at least 1.
    pub(crate) max_iterations: u32,
    /// Whether to estimate the radius (m) of every cable's pulley; default false.
    pub(crate) estimate_pulley_radius: bool,
    /// Whether to estimate the radius r0 (m) of every cable's spool; default false.
    pub(crate) estimate_spool_radius: bool,
    /// Whether the measurements' readings are motor angles (degrees) rather than lengths;
    /// default false.
    pub(crate) motor_angles: bool,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            length_noise: 0.5e-3,
            estimate_offsets: false,
            loss: Loss::Squared,
            max_iterations: 100,
            estimate_pulley_radius: false,
            estimate_spool_radius: false,
            motor_angles: false,
        }
    }
}

impl CalibrationOptions {
    /// The same options with the standard deviation of the length readings `noise` (m,
    /// finite, from 1e-12 to [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE)).
    pub fn with_length_noise(mut self, noise: f64) -> Result<Self> {
        self.length_noise =
            Requirement::Positive("standard deviation").check("length_noise", noise)?;
        self.check()?;
        Ok(self)
    }

    /// The same options with the loss `loss`; a Huber threshold (no unit) must be finite and
    /// above 0.
    pub fn with_loss(mut self, loss: Loss) -> Result<Self> {
        if let Loss::Huber(threshold) = loss {
            Requirement::Positive("threshold").check("huber", threshold)?;
        }
        self.loss = loss;
        self.check()?;
        Ok(self)
    }

    /// The same options, estimating each cable's length offset (m) too, or not.
    pub fn with_estimate_offsets(mut self, estimate: bool) -> Self {
        self.estimate_offsets = estimate;
        self
    }

    /// The same options, estimating the radius (m) of every cable's pulley too, or not (the
    /// nominal radii are then taken as exact). The prior on each radius is weak: 0.1 m
    /// around the nominal radius. [`calibrate`](crate::calibration::calibrate) fails with
    /// [`Error::NotEstimable`] when no cable has a pulley.
    pub fn with_estimate_pulley_radius(mut self, estimate: bool) -> Self {
        self.estimate_pulley_radius = estimate;
        self
    }

    /// The same options, estimating the radius r0 (m, at motor angle 0) of every cable's spool
    /// too, or not. Only motor angles can show it ([`CalibrationOptions::with_motor_angles`]):
    /// the length a spool pays out is `reference_length + (r0 phi + k phi^2 / 4) / M`, so the
    /// readings change by `phi / M` per metre of r0 (phi the spool angle, rad). The prior on
    /// each radius is weak: 0.1 m around the nominal radius. With the offsets estimated too, a
    /// radius and its cable's offset are separable only by poses whose motor angles span a
    /// wide range (the report says when they do not). `calibrate` fails with
    /// [`Error::NotEstimable`] when a cable has no spool or the readings are lengths.
    pub fn with_estimate_spool_radius(mut self, estimate: bool) -> Self {
        self.estimate_spool_radius = estimate;
        self
    }

    /// The same options, reading every measurement's readings as motor angles (degrees, one
    /// per cable, through each cable's spool: every cable needs one), or as lengths (m).
    ///
    /// The spool turns an angle into a length relative to its reference (the length at angle
    /// 0): the angles are those of a relative encoder, and the offset that
    /// [`CalibrationOptions::with_estimate_offsets`] estimates is the reference length's
    /// correction: the calibrated robot's spool has reference length `reference_length +
    /// o_nominal - o` (m), its length offset unchanged (a reading from a motor angle is the
    /// spool's length plus the length offset, which then cancels). The length noise
    /// ([`CalibrationOptions::with_length_noise`]) is still in metres: an angle noise of
    /// `d` degrees is a length noise of `r d pi / 180 / (G M)` (r the spool radius, G the gear
    /// ratio, M the mechanical advantage).
    pub fn with_motor_angles(mut self, motor_angles: bool) -> Self {
        self.motor_angles = motor_angles;
        self
    }

    /// Whether every cable's pulley radius (m) is estimated too; default false.
    pub fn estimate_pulley_radius(&self) -> bool {
        self.estimate_pulley_radius
    }

    /// Whether every cable's spool radius (m) is estimated too; default false.
    pub fn estimate_spool_radius(&self) -> bool {
        self.estimate_spool_radius
    }

    /// Whether the readings are motor angles (degrees) rather than lengths (m); default false.
    pub fn motor_angles(&self) -> bool {
        self.motor_angles
    }

    /// The same options with the iteration limit `iterations` (at least 1).
    pub fn with_max_iterations(mut self, iterations: u32) -> Result<Self> {
        Requirement::AtLeast(1.0).check("max_iterations", f64::from(iterations))?;
        self.max_iterations = iterations;
        Ok(self)
    }

    /// Standard deviation of the length readings (m); default 0.5e-3.
    pub fn length_noise(&self) -> f64 {
        self.length_noise
    }

    /// Whether each cable's constant length offset (m) is estimated too; default false.
    pub fn estimate_offsets(&self) -> bool {
        self.estimate_offsets
    }

    /// How the residuals enter the fit; default [`Loss::Squared`].
    pub fn loss(&self) -> Loss {
        self.loss
    }

    /// Iteration limit of the joint Levenberg-Marquardt solve; default 100, at least 1.
    pub fn max_iterations(&self) -> u32 {
        self.max_iterations
    }

    /// Checks every setting: the length noise finite, at least 1e-12 m (the residuals are
    /// divided by it) and at most [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE); a Huber threshold
    /// finite and above 0; the iteration limit at least 1.
    pub fn check(&self) -> Result<()> {
        let noise = self.length_noise;
        if !(noise > 0.0) || !noise.is_finite() {
            return Err(Error::NonPositiveSetting {
                key: "length_noise",
                value: noise,
            });
        }
        if noise < MIN_LENGTH_NOISE {
            return Err(Error::InvalidSetting {
                key: "length_noise (at least 1e-12 m)",
                value: noise,
            });
        }
        length_setting("length_noise", noise)?;
        if let Loss::Huber(c) = self.loss
            && !(c > 0.0 && c.is_finite())
        {
            return Err(Error::NonPositiveSetting {
                key: "huber threshold",
                value: c,
            });
        }
        if self.max_iterations == 0 {
            return Err(Error::NonPositiveSetting {
                key: "max_iterations",
                value: 0.0,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every builder checks its value when it is set; the messages name the setting, the rule
    /// and the value, or say what limit beyond the rule the value broke.
    #[test]
    fn invalid_options_are_refused_when_set() {
        let options = CalibrationOptions::default();
        let refused = [
            (
                options.with_length_noise(0.0),
                "length_noise must be a finite standard deviation > 0 (got 0)",
            ),
            (
                options.with_length_noise(1e-13),
                "length_noise (at least 1e-12 m) = 0.0000000000001 must be a finite number >= 0 (metres)",
            ),
            (
                options.with_length_noise(1e10),
                "length_noise = 1e10 m is too large: dscr computes with coordinates and lengths up to 1e9 m",
            ),
            (
                options.with_loss(Loss::Huber(f64::NAN)),
                "huber must be a finite threshold > 0 (got NaN)",
            ),
            (
                options.with_max_iterations(0),
                "max_iterations must be at least 1 (got 0)",
            ),
        ];
        for (built, message) in refused {
            assert_eq!(built.unwrap_err().to_string(), message);
        }
        let built = options
            .with_length_noise(1e-3)
            .and_then(|o| o.with_loss(Loss::Huber(1.345)))
            .and_then(|o| o.with_max_iterations(20))
            .unwrap()
            .with_estimate_offsets(true);
        assert_eq!(
            built,
            CalibrationOptions {
                length_noise: 1e-3,
                estimate_offsets: true,
                loss: Loss::Huber(1.345),
                max_iterations: 20,
                ..CalibrationOptions::default()
            }
        );
        assert_eq!(built.check(), Ok(()));
    }

    /// Options written as a struct literal are checked by `check`, as `calibrate` does.
    #[test]
    fn literal_options_are_checked_as_calibrate_checks_them() {
        let bad = CalibrationOptions {
            length_noise: 0.0,
            ..CalibrationOptions::default()
        };
        assert_eq!(
            bad.check().unwrap_err().to_string(),
            "length_noise = 0 must be a finite number > 0"
        );
    }
}
