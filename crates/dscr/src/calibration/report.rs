//! What a calibration returns.

use nalgebra::Vector3;

use crate::robot::Robot;

/// The outcome of [`crate::calibration::calibrate`]: the calibrated robot and the numbers that
/// say how far to trust it.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The calibrated robot: the estimated anchors and length offsets (the nominal offsets when
    /// they were not estimated), the nominal robot's name, workspace and length tolerance, no
    /// home pose, and an anchor radius of 3 times the largest anchor standard deviation (at
    /// least 1 micrometre) (m).
    pub robot: Robot,
    /// Estimated anchors (m), cable 1 first.
    pub anchors: Vec<Vector3<f64>>,
    /// Estimated length offsets (m), cable 1 first: the nominal ones when not estimated.
    pub length_offsets: Vec<f64>,
    /// Standard deviation of each anchor coordinate (m), from the covariance of the fit. When
    /// no pose has a known position ([`Calibration::frame_from_prior`]) it includes the
    /// uncertainty of the frame, which only the nominal anchors fix.
    pub anchor_std: Vec<Vector3<f64>>,
    /// Standard deviation of each length offset (m); zero when offsets were not estimated.
    pub offset_std: Vec<f64>,
    /// Position of the end effector at every measurement (m), in the order given; the known
    /// positions as given.
    pub poses: Vec<Vector3<f64>>,
    /// RMS of all length residuals `|P_k - A_i| + o_i - reading_ki` at the solution (m).
    pub residual_rms: f64,
    /// RMS of each pose's length residuals (m), in the order of the measurements.
    pub pose_residuals: Vec<f64>,
    /// The measurements (from 0) whose residual RMS exceeds 3 standard deviations of the
    /// readings: a bad pose, a slipped cable, a wrong known position.
    pub outliers: Vec<usize>,
    /// Twice the fit's objective (no unit): the sum of the squared (or Huber) residuals in
    /// standard deviations, readings and prior on the anchors together.
    pub chi_square: f64,
    /// Residuals minus unknowns (readings of all poses, less 3 per pose of unknown position).
    pub degrees_of_freedom: usize,
    /// Smallest singular value of the readings' Jacobian in the robot's parameters, after the
    /// poses are eliminated, with every column scaled to unit norm, ignoring the directions the
    /// known positions leave free (a rigid motion of the whole frame without them). Of order
    /// 0.01 to 1 for poses spread through the workspace (no unit); below 1e-3 the poses do
    /// not fix the anchors and the calibration fails.
    pub smallest_singular_value: f64,
    /// Ratio of the largest to [`Calibration::smallest_singular_value`] of the same scaled
    /// Jacobian (no unit).
    pub condition_number: f64,
    /// Levenberg-Marquardt iterations of the joint solve that was kept.
    pub iterations: u32,
    /// Whether that solve met its tolerance before its iteration limit.
    pub converged: bool,
    /// True when no measurement has a known position: the readings then fix the anchors only
    /// up to a rigid motion of the whole, and their absolute placement is only as good as the
    /// nominal anchors.
    pub frame_from_prior: bool,
}
