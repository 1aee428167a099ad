//! The robot model: cables with their anchors, the anchors' uncertainty, a home pose and a
//! workspace box.
//!
//! Frame of the paper (THEORY.md, "Robot and frame"): z up, the anchors high, the end effector
//! hanging below them. Every length is in metres.

use nalgebra::Vector3;

use crate::admissible::AdmissibleRegion;
use crate::error::{Error, Result};
use crate::physical::{CableMaterial, Platform, STANDARD_GRAVITY, TensionLimits};
use crate::winch::{Pulley, PulleyTrouble, Spool};

/// Default tolerance on measured cable lengths (m): how far the lengths may disagree with any
/// single position, beyond what the anchor uncertainty explains, before a forward-kinematics
/// method calls them inconsistent.
pub const DEFAULT_LENGTH_TOLERANCE: f64 = 0.01;

/// One cable: the anchor it runs from, its encoder's constant offset, optionally the pulley it
/// runs over and the spool it winds on ([`crate::winch`]), and for the statics its tension
/// limits and material ([`crate::physical`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Cable {
    /// Nominal anchor position `A_i` (m): the winch's exit point as surveyed, or with a
    /// pulley the point on its swivel axis where the cable meets the groove.
    pub anchor: Vector3<f64>,
    /// Constant offset of the length reading (m): what the encoder reads minus the true length.
    pub length_offset: f64,
    /// Optional label ("north-east winch"); no meaning to the kinematics.
    pub name: Option<String>,
    /// The swivelling pulley at the anchor; `None` for a straight cable from the anchor.
    pub pulley: Option<Pulley>,
    /// The spool and transmission that turn motor angles into length; `None` when the
    /// readings are lengths only.
    pub spool: Option<Spool>,
    /// The tensions the cable may carry (N); [`TensionLimits::DEFAULT`] unless given.
    pub tension_limits: TensionLimits,
    /// The cable's axial stiffness and weight; inextensible and weightless by default.
    pub material: CableMaterial,
}

/// A cable's straight part to one end-effector position, from the cable's model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CablePath {
    /// Model length from the anchor to the end effector (m), without the length offset: the
    /// straight distance, or with a pulley the arc plus the straight part.
    pub length: f64,
    /// Where the straight part starts (m): the anchor, or the pulley's exit point.
    pub exit: Vector3<f64>,
    /// Unit vector from the exit point to the end effector (zero at the anchor itself): the
    /// gradient of the length with respect to the position.
    pub direction: Vector3<f64>,
    /// Derivative of the length with respect to the pulley radius (m/m); 0 without a pulley.
    pub d_radius: f64,
}

impl Cable {
    /// A cable from `anchor` (m) with no length offset and no name.
    pub fn new(anchor: [f64; 3]) -> Self {
        Self {
            anchor: Vector3::from(anchor),
            length_offset: 0.0,
            name: None,
            pulley: None,
            spool: None,
            tension_limits: TensionLimits::DEFAULT,
            material: CableMaterial::default(),
        }
    }

    /// The same cable with tension limits (N).
    pub fn with_tension_limits(mut self, limits: TensionLimits) -> Self {
        self.tension_limits = limits;
        self
    }

    /// The same cable made of `material`.
    pub fn with_material(mut self, material: CableMaterial) -> Self {
        self.material = material;
        self
    }

    /// The same cable running over `pulley` at its anchor.
    pub fn with_pulley(mut self, pulley: Pulley) -> Self {
        self.pulley = Some(pulley);
        self
    }

    /// The same cable wound on `spool`.
    pub fn with_spool(mut self, spool: Spool) -> Self {
        self.spool = Some(spool);
        self
    }

    /// The cable's model length (m, without the offset) to the end effector at `position`
    /// (m): the straight distance, or over the pulley; what [`Cable::path_from`] gives as its
    /// length, without the straight cable's direction.
    #[inline(always)]
    pub(crate) fn length_to(
        &self,
        position: &Vector3<f64>,
    ) -> std::result::Result<f64, PulleyTrouble> {
        let relative = position - self.anchor;
        match &self.pulley {
            None => Ok(relative.norm()),
            Some(pulley) => pulley.path(&relative).map(|p| p.length),
        }
    }

    /// The cable's path to the end effector at `position` (m) with the anchor at `anchor`
    /// (m): the straight segment, or over the pulley. Fails where the pulley model has none
    /// (on its swivel axis, within its circle).
    #[inline]
    pub(crate) fn path_from(
        &self,
        anchor: &Vector3<f64>,
        position: &Vector3<f64>,
    ) -> std::result::Result<CablePath, PulleyTrouble> {
        let relative = position - anchor;
        match &self.pulley {
            None => {
                let length = relative.norm();
                Ok(CablePath {
                    length,
                    exit: *anchor,
                    direction: if length > 0.0 {
                        relative / length
                    } else {
                        Vector3::zeros()
                    },
                    d_radius: 0.0,
                })
            }
            Some(pulley) => pulley.path(&relative).map(|p| CablePath {
                length: p.length,
                exit: anchor + p.exit,
                direction: p.direction,
                d_radius: p.d_radius,
            }),
        }
    }

    /// The same cable with its length offset (m) set.
    pub fn with_length_offset(mut self, length_offset: f64) -> Self {
        self.length_offset = length_offset;
        self
    }

    /// The same cable with a label.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }
}

/// A home pose: a position the end effector was driven to, with the cable lengths read there.
#[derive(Debug, Clone, PartialEq)]
pub struct Home {
    /// Home position of the end effector (m).
    pub position: Vector3<f64>,
    /// Cable-length readings at the home position, one per cable (m).
    pub cable_lengths: Vec<f64>,
}

/// An axis-aligned box the end effector is meant to stay in (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Lower corner (m).
    pub min: Vector3<f64>,
    /// Upper corner (m).
    pub max: Vector3<f64>,
}

impl Workspace {
    /// The box between `min` and `max` (m); every coordinate of `min` must be below `max`.
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Result<Self> {
        for (what, p) in [("workspace.min", min), ("workspace.max", max)] {
            check_position(what, &Vector3::from(p))?;
        }
        if let Some((axis, _)) = ["x", "y", "z"]
            .into_iter()
            .zip(min.iter().zip(&max))
            .find(|(_, (lo, hi))| lo >= hi)
        {
            return Err(Error::EmptyWorkspace { min, max, axis });
        }
        Ok(Self {
            min: Vector3::from(min),
            max: Vector3::from(max),
        })
    }

    /// Whether `position` (m) lies in the box, faces included.
    pub fn contains(&self, position: &Vector3<f64>) -> bool {
        self.contains_within(position, 0.0)
    }

    /// Whether `position` (m) lies in the box grown by `slack` (m) on every side.
    pub(crate) fn contains_within(&self, position: &Vector3<f64>, slack: f64) -> bool {
        position
            .iter()
            .zip(self.min.iter().zip(self.max.iter()))
            .all(|(p, (lo, hi))| *p >= lo - slack && *p <= hi + slack)
    }

    /// Centre of the box (m).
    pub fn centre(&self) -> Vector3<f64> {
        (self.min + self.max) / 2.0
    }

    /// The regular grid over the box with `step` (m) between neighbouring points, from
    /// [`Workspace::min`]: see [`WorkspaceGrid`](crate::WorkspaceGrid). Fails on a step that
    /// is zero, negative or not finite.
    pub fn grid(&self, step: f64) -> Result<crate::WorkspaceGrid> {
        if !(step.is_finite() && step > 0.0) {
            return Err(Error::NonPositiveSetting {
                key: "grid step",
                value: step,
            });
        }
        Ok(crate::WorkspaceGrid::new(
            self.min,
            self.max - self.min,
            step,
        ))
    }
}

/// A suspended cable robot: n >= 3 cables, each running from a fixed anchor to the end
/// effector, modelled as a point.
///
/// A `Robot` is always valid: its constructors and setters check every value, so the
/// kinematics never meet a NaN anchor or a degenerate layout.
///
/// # Example
///
/// ```
/// use dscr::{Cable, Robot};
///
/// let robot = Robot::new(
///     "lab",
///     vec![
///         Cable::new([-4.0, -3.0, 0.0]),
///         Cable::new([-4.0, 3.0, 0.0]),
///         Cable::new([4.0, 3.0, 0.0]),
///         Cable::new([4.0, -3.0, 0.0]).with_length_offset(0.002),
///     ],
/// )?
/// .with_anchor_radius(0.25)?;
/// assert_eq!(robot.cable_count(), 4);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    name: String,
    cables: Vec<Cable>,
    anchor_radius: Option<f64>,
    length_tolerance: Option<f64>,
    home: Option<Home>,
    workspace: Option<Workspace>,
    platform: Option<Platform>,
}

impl Robot {
    /// A robot from its cables, cable i using anchor i.
    ///
    /// Fails with the offending cable named when there are fewer than 3 cables, an anchor or a
    /// length offset is not finite, two anchors coincide, or all anchors lie on one line.
    pub fn new(name: impl Into<String>, cables: Vec<Cable>) -> Result<Self> {
        let robot = Self::without_spool_check(name, cables)?;
        robot.check_spools()?;
        Ok(robot)
    }

    /// [`Robot::new`] without the spools' range check, for a robot file whose workspace
    /// comes later (the check then runs with it).
    pub(crate) fn without_spool_check(name: impl Into<String>, cables: Vec<Cable>) -> Result<Self> {
        validate_cables(&cables)?;
        Ok(Self {
            name: name.into(),
            cables,
            anchor_radius: None,
            length_tolerance: None,
            home: None,
            workspace: None,
            platform: None,
        })
    }

    /// Checks that every spool's radius stays positive down to the shortest length the
    /// workspace box (or the default box) needs: the distance from the anchor to the box,
    /// which no cable path (straight or over a pulley) undercuts.
    pub(crate) fn check_spools(&self) -> Result<()> {
        let workspace = self.workspace_or_default();
        for (i, cable) in self.cables.iter().enumerate() {
            if let Some(spool) = &cable.spool {
                let nearest = cable.anchor.sup(&workspace.min).inf(&workspace.max);
                let shortest = (nearest - cable.anchor).norm();
                spool
                    .check_range(shortest)
                    .map_err(Error::of_cable(i + 1))?;
            }
        }
        Ok(())
    }

    /// The path of cable `cable` (from 0) to the end effector at `position` (m): its model
    /// length (without the offset), exit point and direction. Fails naming the cable where
    /// its pulley model has no path, or for a cable the robot does not have.
    pub fn cable_path(&self, cable: usize, position: &Vector3<f64>) -> Result<CablePath> {
        let c = self.cables.get(cable).ok_or(Error::CableCount {
            expected: self.cables.len(),
            found: cable + 1,
        })?;
        c.path_from(&c.anchor, position)
            .map_err(no_path(cable, position))
    }

    /// Whether any cable runs over a pulley.
    pub fn has_pulleys(&self) -> bool {
        self.cables.iter().any(|c| c.pulley.is_some())
    }

    /// Whether every cable has a spool, so that readings can be motor angles.
    pub fn has_spools(&self) -> bool {
        self.cables.iter().all(|c| c.spool.is_some())
    }

    /// Motor angles (degrees) that give `readings` (m), one per cable, through each cable's
    /// spool: the inverse of [`Robot::readings_from_motor_angles_into`], for readings that
    /// come from another model than [`Robot::inverse_kinematics`] (the unstrained lengths of
    /// [`crate::sag`]). Fails naming a cable without a spool, or one whose spool cannot reach
    /// the reading.
    pub fn motor_angles_from_readings_into(
        &self,
        readings: &[f64],
        angles: &mut [f64],
    ) -> Result<()> {
        self.through_spools(readings, angles, |spool, cable, reading| {
            spool.motor_angle(reading - cable.length_offset)
        })
    }

    /// `outputs[i] = f(spool_i, cable_i, inputs[i])` for every cable, naming the cable without
    /// a spool or whose `f` fails; fails on a wrong count.
    fn through_spools(
        &self,
        inputs: &[f64],
        outputs: &mut [f64],
        f: impl Fn(&Spool, &Cable, f64) -> Result<f64>,
    ) -> Result<()> {
        if inputs.len() != self.cables.len() || outputs.len() != self.cables.len() {
            return Err(Error::CableCount {
                expected: self.cables.len(),
                found: inputs.len(),
            });
        }
        for (i, ((out, input), cable)) in
            outputs.iter_mut().zip(inputs).zip(&self.cables).enumerate()
        {
            let spool = cable
                .spool
                .as_ref()
                .ok_or(Error::NoSpool { cable: i + 1 })?;
            *out = f(spool, cable, *input).map_err(Error::of_cable(i + 1))?;
        }
        Ok(())
    }

    /// Length readings (m, as the encoders would show them: model length plus the length
    /// offset) from motor angles (degrees, one per cable) through each cable's spool.
    /// Fails naming the cable that has no spool or whose angle the spool cannot turn into a
    /// length, or on a wrong count.
    pub fn readings_from_motor_angles_into(
        &self,
        angles: &[f64],
        readings: &mut [f64],
    ) -> Result<()> {
        self.through_spools(angles, readings, |spool, cable, angle| {
            Ok(spool.length(angle)? + cable.length_offset)
        })
    }

    /// [`Robot::readings_from_motor_angles_into`] into a new vector.
    pub fn readings_from_motor_angles(&self, angles: &[f64]) -> Result<Vec<f64>> {
        let mut readings = vec![0.0; self.cables.len()];
        self.readings_from_motor_angles_into(angles, &mut readings)?;
        Ok(readings)
    }

    /// A robot from constants known to be valid (the canonical robots); their validity is
    /// checked by the tests of `robots`.
    pub(crate) fn from_valid_constants(
        name: &str,
        anchors: &[[f64; 3]],
        anchor_radius: f64,
        workspace: Option<Workspace>,
    ) -> Self {
        Self {
            name: name.to_owned(),
            cables: anchors.iter().map(|&a| Cable::new(a)).collect(),
            anchor_radius: Some(anchor_radius),
            length_tolerance: None,
            home: None,
            workspace,
            platform: None,
        }
    }

    /// A robot whose cables have these anchors (m), no offsets and no names.
    pub fn from_anchors(name: impl Into<String>, anchors: &[[f64; 3]]) -> Result<Self> {
        Self::new(name, anchors.iter().map(|&a| Cable::new(a)).collect())
    }

    /// The same robot with anchor-uncertainty radius `R` (m): each true anchor lies within `R`
    /// of its nominal position.
    pub fn with_anchor_radius(mut self, radius: f64) -> Result<Self> {
        self.anchor_radius = Some(length_setting("uncertainty.anchor_radius", radius)?);
        self.check_home()?;
        Ok(self)
    }

    /// The same robot with a tolerance on its cable-length readings (m), beyond the anchor
    /// uncertainty, before lengths count as inconsistent.
    pub fn with_length_tolerance(mut self, tolerance: f64) -> Result<Self> {
        self.length_tolerance = Some(length_setting("uncertainty.length_tolerance", tolerance)?);
        self.check_home()?;
        Ok(self)
    }

    /// The same robot with a home pose: a position (m) and the readings (m) taken there.
    ///
    /// The readings must fit the position: with every true anchor within the anchor radius
    /// `R` of its nominal one, each cable's offset-corrected reading differs from the
    /// position's distance to its nominal anchor by at most `R` plus the length tolerance
    /// (default [`DEFAULT_LENGTH_TOLERANCE`]); otherwise this fails with
    /// [`Error::InconsistentHome`], naming the cable. Set the uncertainty first: setting it
    /// afterwards checks the home pose again.
    pub fn with_home(mut self, position: [f64; 3], cable_lengths: Vec<f64>) -> Result<Self> {
        check_position("home.position", &Vector3::from(position))?;
        if cable_lengths.len() != self.cables.len() {
            return Err(Error::HomeLengthCount {
                expected: self.cables.len(),
                found: cable_lengths.len(),
            });
        }
        if let Some((i, &value)) = cable_lengths
            .iter()
            .enumerate()
            .find(|(_, l)| !(l.is_finite() && **l >= 0.0))
        {
            return Err(Error::InvalidHomeLength {
                cable: i + 1,
                value,
            });
        }
        self.home = Some(Home {
            position: Vector3::from(position),
            cable_lengths,
        });
        self.check_home()?;
        Ok(self)
    }

    /// Checks that the home readings fit the home position within `R` plus the length
    /// tolerance on every cable (see [`Robot::with_home`]).
    fn check_home(&self) -> Result<()> {
        let Some(home) = &self.home else {
            return Ok(());
        };
        let radius = self.anchor_radius.unwrap_or(0.0);
        let tolerance = self.length_tolerance.unwrap_or(DEFAULT_LENGTH_TOLERANCE);
        let limit = radius + tolerance;
        for (i, (cable, reading)) in self.cables.iter().zip(&home.cable_lengths).enumerate() {
            let distance = cable
                .length_to(&home.position)
                .map_err(no_path(i, &home.position))?;
            let length = reading - cable.length_offset;
            let residual = distance - length;
            if !(residual.abs() <= limit) {
                return Err(Error::InconsistentHome {
                    cable: i + 1,
                    position: home.position.into(),
                    distance,
                    length,
                    limit,
                });
            }
        }
        Ok(())
    }

    /// The same robot with a workspace box (m).
    ///
    /// Fails with [`Error::WorkspaceAboveAnchors`] when the box reaches above the highest
    /// anchor, where no suspended end effector can hang. A box that reaches above the lowest
    /// anchor makes the robot printer-style: the box then says where the end effector may be
    /// ([`AdmissibleRegion`]).
    pub fn with_workspace(self, workspace: Workspace) -> Result<Self> {
        let (cable, highest) = self.anchors().enumerate().map(|(i, a)| (i + 1, a.z)).fold(
            (1, f64::NEG_INFINITY),
            |best, c| if c.1 > best.1 { c } else { best },
        );
        if workspace.max.z > highest + 1e-10 * self.span() {
            return Err(Error::WorkspaceAboveAnchors {
                top: workspace.max.z,
                highest,
                cable,
            });
        }
        let robot = self.with_workspace_unchecked(workspace);
        robot.check_spools()?;
        Ok(robot)
    }

    /// The same robot with a workspace box (m) taken from a robot already checked: a
    /// calibrated robot keeps its nominal one's box though its anchors moved a little.
    pub(crate) fn with_workspace_unchecked(mut self, workspace: Workspace) -> Self {
        self.workspace = Some(workspace);
        self
    }

    /// Where the end effector can be: below the anchors that hold it (see
    /// [`AdmissibleRegion`]).
    pub fn admissible_region(&self) -> AdmissibleRegion {
        let anchors: Vec<Vector3<f64>> = self.anchors().collect();
        AdmissibleRegion::new(&anchors, self.workspace.as_ref(), self.span())
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The cables, in order (cable 1 first).
    pub fn cables(&self) -> &[Cable] {
        &self.cables
    }

    /// Number of cables n.
    pub fn cable_count(&self) -> usize {
        self.cables.len()
    }

    /// Nominal anchor positions (m), cable 1 first.
    pub fn anchors(&self) -> impl ExactSizeIterator<Item = Vector3<f64>> + '_ {
        self.cables.iter().map(|c| c.anchor)
    }

    /// Anchor-uncertainty radius `R` (m), if the robot has one.
    pub fn anchor_radius(&self) -> Option<f64> {
        self.anchor_radius
    }

    /// Tolerance on the length readings (m), if set.
    pub fn length_tolerance(&self) -> Option<f64> {
        self.length_tolerance
    }

    /// The home pose (position and readings, m), if any.
    pub fn home(&self) -> Option<&Home> {
        self.home.as_ref()
    }

    /// The workspace box (m), if any.
    pub fn workspace(&self) -> Option<&Workspace> {
        self.workspace.as_ref()
    }

    /// The same robot with its end effector a point mass ([`Platform`]), for the statics
    /// ([`crate::statics`]).
    pub fn with_platform(mut self, platform: Platform) -> Self {
        self.platform = Some(platform);
        self
    }

    /// The platform (mass, gravity), if the robot has one; without it the statics fail with
    /// [`Error::NoPlatformMass`].
    pub fn platform(&self) -> Option<&Platform> {
        self.platform.as_ref()
    }

    /// The acceleration of gravity (m/s^2, along -z): the platform's, or
    /// [`STANDARD_GRAVITY`] without one. It weighs the cables whose weight is given as a
    /// mass per length.
    pub fn gravity(&self) -> f64 {
        self.platform.map_or(STANDARD_GRAVITY, |p| p.gravity())
    }

    /// The same robot (name, offsets, radius, tolerance, workspace) with its anchors moved to
    /// `anchors` (m, cable 1 first) and no home pose, whose readings belonged to the old
    /// anchors. Fails as [`Robot::new`] does on a bad layout.
    pub(crate) fn with_moved_anchors(&self, anchors: &[Vector3<f64>]) -> Result<Self> {
        if anchors.len() != self.cables.len() {
            return Err(Error::CableCount {
                expected: self.cables.len(),
                found: anchors.len(),
            });
        }
        let cables: Vec<Cable> = self
            .cables
            .iter()
            .zip(anchors)
            .map(|(c, a)| Cable {
                anchor: *a,
                ..c.clone()
            })
            .collect();
        self.with_cables(cables)
    }

    /// The same robot (name, uncertainty, workspace) with these cables and no home pose
    /// (its readings belonged to the old cables); checked as [`Robot::new`] checks.
    pub(crate) fn with_cables(&self, cables: Vec<Cable>) -> Result<Self> {
        validate_cables(&cables)?;
        let robot = Self {
            cables,
            home: None,
            ..self.clone()
        };
        robot.check_spools()?;
        Ok(robot)
    }

    /// The same robot with `pulley` at every cable's anchor, or with straight cables for
    /// `None`, and no home pose (its readings belonged to the old cables).
    ///
    /// ```
    /// use dscr::winch::Pulley;
    /// use nalgebra::Vector3;
    ///
    /// let straight = dscr::robots::aras_cam();
    /// let robot = straight.with_pulleys(Some(Pulley::new(0.03, [0.0, 0.0, 1.0])?))?;
    /// let p = Vector3::new(1.0, 0.5, -2.0);
    /// let (over, direct) = (robot.inverse_kinematics(&p)?, straight.inverse_kinematics(&p)?);
    /// // Over a 30 mm pulley each cable is a few centimetres longer than the straight line.
    /// assert!(over.iter().zip(&direct).all(|(a, b)| a > b && a - b < 0.1));
    /// # Ok::<(), dscr::Error>(())
    /// ```
    pub fn with_pulleys(&self, pulley: Option<Pulley>) -> Result<Self> {
        let cables = self
            .cables
            .iter()
            .map(|c| Cable {
                pulley,
                ..c.clone()
            })
            .collect();
        self.with_cables(cables)
    }

    /// The same robot without its home pose.
    pub(crate) fn without_home(&self) -> Self {
        Self {
            home: None,
            ..self.clone()
        }
    }

    /// The workspace box, or without one a default box below the anchors: the middle 60 % of
    /// the anchors' horizontal extent, from 5 % to 50 % of the span below the lowest anchor.
    pub fn workspace_or_default(&self) -> Workspace {
        if let Some(w) = self.workspace {
            return w;
        }
        let lo = self
            .anchors()
            .fold(Vector3::repeat(f64::INFINITY), |a, b| a.inf(&b));
        let hi = self
            .anchors()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |a, b| a.sup(&b));
        let centre = (lo + hi) / 2.0;
        let span = self.span();
        // Anchors aligned along x or y still give the box some width.
        let half = ((hi - lo) * 0.3).sup(&Vector3::repeat(0.05 * span));
        Workspace {
            min: Vector3::new(centre.x - half.x, centre.y - half.y, lo.z - 0.5 * span),
            max: Vector3::new(centre.x + half.x, centre.y + half.y, lo.z - 0.05 * span),
        }
    }

    /// Largest distance between two anchors (m): the robot's span.
    pub fn span(&self) -> f64 {
        let mut span: f64 = 0.0;
        for (i, a) in self.cables.iter().enumerate() {
            for b in self.cables.iter().skip(i + 1) {
                span = span.max((a.anchor - b.anchor).norm());
            }
        }
        span
    }

    /// Mean of the anchors (m).
    pub fn anchor_centroid(&self) -> Vector3<f64> {
        self.anchors().sum::<Vector3<f64>>() / self.cables.len() as f64
    }
}

/// The error of cable `cable` (from 0) whose pulley model has no path to `position` (m).
#[inline(always)]
pub(crate) fn no_path(
    cable: usize,
    position: &Vector3<f64>,
) -> impl FnOnce(PulleyTrouble) -> Error {
    let position = (*position).into();
    move |trouble| Error::PulleyPosition {
        cable: cable + 1,
        position,
        trouble,
    }
}

pub(crate) fn non_negative(key: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidSetting { key, value })
    }
}

/// `value` (m) when it is a length setting dscr can compute with: finite, >= 0 and within
/// [`MAX_MAGNITUDE`]; `key` names it in the error.
pub(crate) fn length_setting(key: &'static str, value: f64) -> Result<f64> {
    let value = non_negative(key, value)?;
    if value > MAX_MAGNITUDE {
        return Err(Error::OutOfRange {
            what: key.to_owned(),
            value,
        });
    }
    Ok(value)
}

/// Largest magnitude (m) of any coordinate or length dscr computes with: 1e9 m, a million
/// kilometres. Beyond it the squares the kinematics needs lose every digit that a robot's
/// size would show, or overflow; no cable robot is that large, so such a value is an error
/// rather than a silently meaningless result.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Checks that `position` (m) is finite and within [`MAX_MAGNITUDE`]; `what` names it.
pub(crate) fn check_position(what: &'static str, position: &Vector3<f64>) -> Result<()> {
    if !position.iter().all(|c| c.is_finite()) {
        return Err(Error::NonFinitePosition {
            what,
            position: (*position).into(),
        });
    }
    match position.iter().find(|c| c.abs() > MAX_MAGNITUDE) {
        Some(&value) => Err(Error::OutOfRange {
            what: what.to_owned(),
            value,
        }),
        None => Ok(()),
    }
}

fn validate_cables(cables: &[Cable]) -> Result<()> {
    let [first, _, _, ..] = cables else {
        return Err(Error::TooFewCables {
            count: cables.len(),
        });
    };
    let first = first.anchor;
    for (i, c) in cables.iter().enumerate() {
        if c.anchor.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFiniteAnchor {
                cable: i + 1,
                anchor: c.anchor.into(),
            });
        }
        if c.anchor.iter().any(|v| v.abs() > MAX_MAGNITUDE) {
            return Err(Error::AnchorTooLarge {
                cable: i + 1,
                anchor: c.anchor.into(),
            });
        }
        if !c.length_offset.is_finite() {
            return Err(Error::NonFiniteLengthOffset {
                cable: i + 1,
                value: c.length_offset,
            });
        }
    }
    let far = cables
        .iter()
        .map(|c| c.anchor)
        .max_by(|a, b| (a - first).norm().total_cmp(&(b - first).norm()))
        .unwrap_or(first);
    let span = (far - first).norm();
    // Relative tolerances: a layout is degenerate when it is so to round-off at its own scale.
    let tiny = 1e-9 * span.max(f64::MIN_POSITIVE);
    for (i, a) in cables.iter().enumerate() {
        for (j, b) in cables.iter().enumerate().skip(i + 1) {
            if (a.anchor - b.anchor).norm() <= tiny {
                return Err(Error::DuplicateAnchors {
                    first: i + 1,
                    second: j + 1,
                    anchor: a.anchor.into(),
                });
            }
        }
    }
    let axis = far - first;
    let off_line = cables
        .iter()
        .map(|c| (c.anchor - first).cross(&axis).norm() / span)
        .fold(0.0, f64::max);
    if !(off_line > tiny) {
        return Err(Error::CollinearAnchors {
            count: cables.len(),
        });
    }
    Ok(())
}
