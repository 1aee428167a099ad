//! What a calibration returns.

use nalgebra::Vector3;
use serde::Serialize;
use serde::ser::{SerializeStruct, Serializer};

use crate::calibration::parameters::{Parameter, describe};
use crate::robot::Robot;

/// Measurement indices (from 0) serialised as measurement numbers (from 1), as in messages.
fn numbered_from_1<S: Serializer>(indices: &[usize], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_seq(indices.iter().map(|k| k + 1))
}

/// The outcome of [`crate::calibration::calibrate`]: the calibrated robot and the numbers that
/// say how far to trust it.
///
/// Measurements are numbered as in the slice given to `calibrate`: the index fields
/// ([`Calibration::outliers`], [`FramePrior`]'s) count from 0, the words of every `Display`
/// and the serialisation from 1 ("measurement 1" is the first).
///
/// It serialises (`serde::Serialize`) as the report of `dscr calibrate --json`: every field
/// under its own name, vectors as `[x, y, z]`, the outliers numbered from 1, and
/// [`ModelFit::chi_square_per_dof`] with the model fit, except the calibrated robot (write it
/// with [`Robot::to_toml_string`]), the poses and the poses' residuals.
///
/// # Example
///
/// ```
/// use dscr::calibration::{CalibrationOptions, Measurement, calibrate};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let measurements = (0..12)
///     .map(|k| {
///         let t = k as f64;
///         let p = Vector3::new(2.5 * (0.7 * t).sin(), 1.8 * (1.3 * t).cos(), -1.0 - (0.4 * t).sin().abs());
///         let readings = robot.inverse_kinematics(&p)?;
///         Ok(if k < 3 { Measurement::at(p, readings) } else { Measurement::new(readings) })
///     })
///     .collect::<Result<Vec<_>, dscr::Error>>()?;
/// let calibration = calibrate(&robot, &measurements, &CalibrationOptions::default())?;
/// let json = serde_json::to_value(&calibration).expect("a report serialises");
/// assert_eq!(json["anchors"][0][2], serde_json::json!(calibration.anchors[0].z));
/// assert_eq!(json["model_fit"]["verdict"], "good");
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The calibrated robot: the estimated anchors and length offsets (the nominal offsets when
    /// they were not estimated), the nominal robot's pulleys and spools with the estimated
    /// radii (and, from motor angles, the spools' reference lengths corrected by the
    /// offsets' change, the length offsets left nominal), the nominal robot's name, workspace
    /// and length tolerance, no home pose, and an anchor radius of 3 times the largest anchor
    /// standard deviation (at least 1 micrometre) (m).
    #[serde(skip)]
    pub robot: Robot,
    /// Estimated anchors (m), cable 1 first.
    pub anchors: Vec<Vector3<f64>>,
    /// Estimated length offsets (m), cable 1 first: the nominal ones when not estimated. From
    /// motor angles, the nominal offset less an offset is the correction to the spool's
    /// reference length (m), which [`Calibration::robot`] carries.
    pub length_offsets: Vec<f64>,
    /// Standard deviation of each anchor coordinate (m), from the covariance of the fit, times
    /// [`ModelFit::std_scale`]. When the frame comes partly or wholly from the prior
    /// ([`Calibration::frame_prior`]) it includes that part of the frame's uncertainty.
    pub anchor_std: Vec<Vector3<f64>>,
    /// Standard deviation of each length offset (m), times [`ModelFit::std_scale`]; zero when
    /// offsets were not estimated.
    pub offset_std: Vec<f64>,
    /// Each cable's pulley radius (m), cable 1 first: estimated, or the nominal one; `None`
    /// (null) for a cable without a pulley.
    pub pulley_radii: Vec<Option<f64>>,
    /// Standard deviation of each pulley radius (m), times [`ModelFit::std_scale`]; zero when
    /// not estimated.
    pub pulley_radius_std: Vec<f64>,
    /// Each cable's spool radius r0 at motor angle 0 (m), cable 1 first: estimated, or the
    /// nominal one; `None` (null) for a cable without a spool.
    pub spool_radii: Vec<Option<f64>>,
    /// Standard deviation of each spool radius (m), times [`ModelFit::std_scale`]; zero when
    /// not estimated.
    pub spool_radius_std: Vec<f64>,
    /// Position of the end effector at every measurement (m), in the order given; the known
    /// positions as given.
    #[serde(skip)]
    pub poses: Vec<Vector3<f64>>,
    /// RMS of all length residuals `l_i(P_k) + o_i - reading_ki` at the solution (m), `l_i`
    /// the cable's model length (straight, or over its pulley).
    pub residual_rms: f64,
    /// RMS of each pose's length residuals (m), in the order of the measurements.
    #[serde(skip)]
    pub pose_residuals: Vec<f64>,
    /// Indices (from 0) of the measurements whose residual RMS exceeds 3 standard deviations
    /// of the readings: a bad pose, a slipped cable, a wrong known position.
    #[serde(serialize_with = "numbered_from_1")]
    pub outliers: Vec<usize>,
    /// Twice the fit's objective (no unit): the sum of the squared (or Huber) residuals in
    /// standard deviations, readings and prior on the anchors together. The test of the
    /// noise model, on the readings alone, is [`Calibration::model_fit`].
    pub chi_square: f64,
    /// Residuals minus unknowns, the prior's counted (readings of all poses, less 3 per pose
    /// of unknown position).
    pub degrees_of_freedom: usize,
    /// Whether the noise model explains the residuals, and how far the standard deviations
    /// were widened when it does not.
    pub model_fit: ModelFit,
    /// Smallest singular value of the readings' Jacobian in the robot's parameters, after the
    /// poses are eliminated, with every column scaled to unit norm (by the diagonal of the
    /// information matrix, prior included), leaving out the rigid motions of the frame that
    /// [`Calibration::frame_prior`] names. Of order 0.01 to 1 for poses spread through the
    /// workspace (no unit); below 1e-3 the poses do not fix the anchors and the calibration
    /// fails.
    pub smallest_singular_value: f64,
    /// Ratio of the largest to [`Calibration::smallest_singular_value`] of the same scaled
    /// Jacobian (no unit).
    pub condition_number: f64,
    /// The directions in the robot's parameters that the calibration leaves uncertain,
    /// weakest first: the principal directions of their covariance whose standard deviation
    /// exceeds 10 times the reading noise (along them the calibration alone can make FK up to
    /// about 10 times worse than the noise does), leaving out the frame's motions that
    /// [`Calibration::frame_prior`] names. Empty when the readings determine every direction
    /// about as well as the noise allows.
    pub weak_directions: Vec<WeakDirection>,
    /// Levenberg-Marquardt iterations of the joint solve that was kept.
    pub iterations: u32,
    /// Whether that solve met its tolerance before its iteration limit.
    pub converged: bool,
    /// Which degrees of freedom of the frame (the rigid motion of anchors and poses together,
    /// which no reading sees) the known positions leave to the prior on the nominal anchors:
    /// the absolute placement is only as good as the nominal anchors in those.
    pub frame_prior: FramePrior,
    /// True when any degree of freedom of the frame came from the prior
    /// (`frame_prior != FramePrior::None`).
    pub frame_from_prior: bool,
}

/// The test of the fit against the noise model: is the chi-square of the readings'
/// residuals what the stated reading noise explains?
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelFit {
    /// The statistic tested (no unit): the sum of the squared residuals of the readings in
    /// standard deviations, the prior's terms left out (they measure the nominal robot, not
    /// the noise). For a Huber loss the Huber objective of the poses that are not outliers,
    /// divided by its expectation per reading under Gaussian noise (0.93 for the threshold
    /// 1.345), which makes it comparable to a chi-square.
    pub chi_square: f64,
    /// Degrees of freedom of that statistic: the readings, less 3 per pose of unknown
    /// position, less the robot's parameters that the readings fix (3n, or 4n with offsets,
    /// less the frame's degrees of freedom that only the prior fixes), less the outlier
    /// poses' readings under a Huber loss.
    pub degrees_of_freedom: usize,
    /// Probability that the stated reading noise alone gives a chi-square this large (the
    /// upper tail of the chi-square distribution, no unit); NaN when there is no degree of
    /// freedom to test ([`FitVerdict::Untestable`]).
    pub p_value: f64,
    /// The verdict: below a p-value of 0.001 the fit is poor.
    pub verdict: FitVerdict,
    /// Factor by which every reported standard deviation was multiplied (no unit): 1 unless
    /// the fit is poor, then `sqrt(chi_square / degrees_of_freedom)`, as if the unmodelled
    /// error were extra reading noise.
    pub std_scale: f64,
}

impl ModelFit {
    /// Chi-square per degree of freedom (no unit): about 1 when the noise model holds.
    pub fn chi_square_per_dof(&self) -> f64 {
        self.chi_square / self.degrees_of_freedom.max(1) as f64
    }
}

impl Serialize for ModelFit {
    /// Its fields and [`ModelFit::chi_square_per_dof`]; the verdict by its name.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("ModelFit", 6)?;
        s.serialize_field("chi_square", &self.chi_square)?;
        s.serialize_field("degrees_of_freedom", &self.degrees_of_freedom)?;
        s.serialize_field("chi_square_per_dof", &self.chi_square_per_dof())?;
        s.serialize_field("p_value", &self.p_value)?;
        s.serialize_field("verdict", &self.verdict)?;
        s.serialize_field("std_scale", &self.std_scale)?;
        s.end()
    }
}

/// Whether the stated reading noise explains a fit's residuals. A fit whose chi-square per
/// degree of freedom exceeds 3 is no verdict but an error
/// ([`crate::Error::CalibrationFailed`]). Serialises as its [`FitVerdict::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FitVerdict {
    /// The p-value is at least 0.001: the residuals are what the noise explains.
    Good,
    /// No degree of freedom is left (as many readings as unknowns they fix): the readings
    /// cannot show a misfit, so nothing says the noise model holds.
    Untestable,
    /// The p-value is below 0.001: the model does not fit the readings (the noise is larger
    /// than stated, or the readings carry an error the model lacks: stretch, sag, a wrong
    /// known position). The covariance would be too optimistic, so the standard deviations
    /// are widened ([`ModelFit::std_scale`]); a systematic error can still bias the anchors
    /// beyond them.
    Poor,
}

impl FitVerdict {
    /// `good`, `untestable` or `poor`.
    pub fn name(self) -> &'static str {
        match self {
            FitVerdict::Good => "good",
            FitVerdict::Untestable => "untestable",
            FitVerdict::Poor => "poor",
        }
    }
}

/// Which rigid motions of the whole (anchors and poses together) the known positions leave
/// free, so that the prior on the nominal anchors fixed them. Known positions within 1e-3 of
/// the workspace's size (its diagonal) of one point or one line count as at it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FramePrior {
    /// Three or more known positions off one line: the readings fix the whole frame.
    None,
    /// The known positions lie on one line: the rotation about it (1 degree of freedom) came
    /// from the prior.
    RotationAboutLine {
        /// Indices (from 0) of the two known measurements farthest apart, which span the line.
        through: [usize; 2],
        /// Unit vector along the line.
        axis: Vector3<f64>,
    },
    /// One known position (or all at one point): the three rotations about it came from the
    /// prior.
    RotationsAboutPoint {
        /// Index (from 0) of the known measurement.
        at: usize,
    },
    /// No known position: the three translations and the three rotations came from the prior.
    RigidMotion,
}

impl FramePrior {
    /// Translations of the frame that came from the prior: 0 or 3.
    pub fn translations(&self) -> usize {
        match self {
            FramePrior::RigidMotion => 3,
            _ => 0,
        }
    }

    /// Rotations of the frame that came from the prior: 0, 1 or 3.
    pub fn rotations(&self) -> usize {
        match self {
            FramePrior::None => 0,
            FramePrior::RotationAboutLine { .. } => 1,
            FramePrior::RotationsAboutPoint { .. } | FramePrior::RigidMotion => 3,
        }
    }

    /// Degrees of freedom of the frame that came from the prior: 0, 1, 3 or 6.
    pub fn degrees_of_freedom(&self) -> usize {
        self.translations() + self.rotations()
    }

    /// Indices (from 0) of the known measurements that span the line or the point.
    pub fn known(&self) -> &[usize] {
        match self {
            FramePrior::RotationAboutLine { through, .. } => through,
            FramePrior::RotationsAboutPoint { at } => std::slice::from_ref(at),
            FramePrior::None | FramePrior::RigidMotion => &[],
        }
    }
}

impl Serialize for FramePrior {
    /// Its degrees of freedom, translations and rotations, the known measurements that span
    /// the line or point (`known_rows`, numbered from 1), the line's `axis` (null for the
    /// others) and its `description` in words.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        struct Numbered<'a>(&'a [usize]);
        impl Serialize for Numbered<'_> {
            fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                numbered_from_1(self.0, serializer)
            }
        }
        let axis = match self {
            FramePrior::RotationAboutLine { axis, .. } => Some(axis),
            _ => None,
        };
        let mut s = serializer.serialize_struct("FramePrior", 6)?;
        s.serialize_field("degrees_of_freedom", &self.degrees_of_freedom())?;
        s.serialize_field("translations", &self.translations())?;
        s.serialize_field("rotations", &self.rotations())?;
        s.serialize_field("known_rows", &Numbered(self.known()))?;
        s.serialize_field("axis", &axis)?;
        s.serialize_field("description", &self.to_string())?;
        s.end()
    }
}

impl std::fmt::Display for FramePrior {
    /// In words, measurements numbered from 1.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FramePrior::None => write!(f, "nothing (the known positions fix the frame)"),
            FramePrior::RotationAboutLine { through, .. } => write!(
                f,
                "the rotation about the line through the known positions of measurements {} and {} (1 degree of freedom)",
                through[0] + 1,
                through[1] + 1
            ),
            FramePrior::RotationsAboutPoint { at } => write!(
                f,
                "the rotations about the known position of measurement {} (3 degrees of freedom)",
                at + 1
            ),
            FramePrior::RigidMotion => write!(
                f,
                "the whole frame, no position being known (3 translations and 3 rotations)"
            ),
        }
    }
}

/// A direction in the robot's parameters that the readings determine poorly.
#[derive(Debug, Clone, PartialEq)]
pub struct WeakDirection {
    /// Standard deviation of the parameters along it (m): of their displacement's component
    /// along the unit [`WeakDirection::direction`], times [`ModelFit::std_scale`].
    pub std: f64,
    /// The prior's standard deviation along it (m), from the nominal robot's anchor radius
    /// for anchor coordinates, 1 m for offsets and 0.1 m for pulley and spool radii: a
    /// [`WeakDirection::std`] near it means the readings barely fix the direction and the
    /// nominal robot did.
    pub prior_std: f64,
    /// The direction, a unit vector over the parameters (no unit): anchor 1 x, y, z, anchor
    /// 2 x, ..., then the length offsets, the pulley radii (of the cables that have a pulley)
    /// and the spool radii, those that are estimated.
    pub direction: Vec<f64>,
    /// The parameters it moves most (components of at least 0.3 times the largest), in the
    /// order of [`WeakDirection::direction`].
    pub parameters: Vec<Parameter>,
    /// When the direction is nearly (to 10 % of its norm) a rigid motion of all the anchors
    /// together, that motion: its rotation axis (unit) and a point on that axis (m), or its
    /// translation (unit) with no point.
    pub frame_motion: Option<FrameMotion>,
    /// For a spool radius that trades against its cable's offset: the span of that cable's
    /// motor angles over the poses (degrees), and the span that would determine the radius
    /// to 0.1 % with poses spread alike (degrees; the radius's standard deviation falls as
    /// the span grows).
    pub angle_span: Option<AngleSpan>,
}

/// The motor angles a spool radius needs to be told from its cable's offset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AngleSpan {
    /// Cable number, from 1.
    pub cable: usize,
    /// Span of the cable's motor angles over the poses (degrees).
    pub span: f64,
    /// Span that would give the spool radius a standard deviation of 0.1 % (degrees).
    pub needed: f64,
}

/// A rigid motion of all the anchors together. Serialises as `{"rotation_axis": [x, y, z],
/// "through": [x, y, z]}` or `{"translation": [x, y, z]}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum FrameMotion {
    /// A rotation about the axis through `point` (m) along the unit `axis`.
    Rotation {
        /// Unit vector along the axis.
        #[serde(rename = "rotation_axis")]
        axis: Vector3<f64>,
        /// A point on the axis (m): the one nearest the anchors' centroid.
        #[serde(rename = "through")]
        point: Vector3<f64>,
    },
    /// A translation along the unit `along`.
    Translation {
        /// Unit vector of the translation.
        #[serde(rename = "translation")]
        along: Vector3<f64>,
    },
}

impl Serialize for WeakDirection {
    /// Its fields (the parameters by name, the frame motion null when there is none) and its
    /// `description` in words.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("WeakDirection", 7)?;
        s.serialize_field("std", &self.std)?;
        s.serialize_field("prior_std", &self.prior_std)?;
        s.serialize_field("parameters", &self.parameters)?;
        s.serialize_field("description", &self.to_string())?;
        s.serialize_field("direction", &self.direction)?;
        s.serialize_field("frame_motion", &self.frame_motion)?;
        s.serialize_field("angle_span", &self.angle_span)?;
        s.end()
    }
}

impl std::fmt::Display for WeakDirection {
    /// The parameters in words ("anchors 1-3 z together with offsets 1-3"), and the frame
    /// motion it amounts to.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", describe(&self.parameters))?;
        let v = |v: &Vector3<f64>| format!("({:.2}, {:.2}, {:.2})", v.x, v.y, v.z);
        match &self.frame_motion {
            Some(FrameMotion::Rotation { axis, point }) => write!(
                f,
                " (a rotation of the whole frame about the axis {} through {} m)",
                v(axis),
                v(point)
            ),
            Some(FrameMotion::Translation { along }) => {
                write!(f, " (a translation of the whole frame along {})", v(along))
            }
            None => Ok(()),
        }?;
        match &self.angle_span {
            Some(AngleSpan {
                cable,
                span,
                needed,
            }) => write!(
                f,
                " (the motor angles of cable {cable} span {span:.0} degrees; about {needed:.0} degrees would fix the spool radius to 0.1 %)"
            ),
            None => Ok(()),
        }
    }
}
