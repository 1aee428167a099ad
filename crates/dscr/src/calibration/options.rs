//! What a calibration takes: the measurements and the settings of the fit.

use nalgebra::Vector3;

/// The readings of one pose of the end effector.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Cable-length readings at this pose, one per cable, cable 1 first, as the encoders read
    /// them (m).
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// Standard deviation of the length readings (m, from 1e-12 to 1e9); default 0.5e-3. It weighs the readings
    /// against the prior on the anchors and scales every reported standard deviation and the
    /// chi-square.
    pub length_noise: f64,
    /// Whether to estimate each cable's constant length offset (m) too; default false (the
    /// nominal robot's offsets are then taken as exact).
    pub estimate_offsets: bool,
    /// How the residuals enter the fit; default [`Loss::Squared`].
    pub loss: Loss,
    /// Iteration limit of the joint Levenberg-Marquardt solve; default 100, at least 1.
    pub max_iterations: u32,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            length_noise: 0.5e-3,
            estimate_offsets: false,
            loss: Loss::Squared,
            max_iterations: 100,
        }
    }
}
