//! The one error type of the library.
//!
//! Every variant carries the numbers a user needs to fix the problem: the cable (numbered from 1,
//! as in the robot file, the CSV columns `l1..ln` and the paper), the offending value, the limit
//! it broke. Calibration measurements and poses are numbered from 1 in the messages
//! ("measurement 1" is the first of the slice given) and from 0 in the fields, which index
//! that slice ([`Error::measurement`]).

use thiserror::Error;

use crate::fk::Method;

/// Everything that can go wrong in dscr, as a value.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot needs at least three cables to fix a point in space.
    #[error("a robot needs at least 3 cables, found {count}")]
    TooFewCables {
        /// Number of cables given.
        count: usize,
    },
    /// An anchor coordinate is NaN or infinite.
    #[error("cable {cable}: anchor {anchor:?} is not finite")]
    NonFiniteAnchor {
        /// Cable number, from 1.
        cable: usize,
        /// The anchor as given (m).
        anchor: [f64; 3],
    },
    /// An anchor coordinate is beyond [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE).
    #[error(
        "cable {cable}: anchor {anchor:?} is too large: dscr computes with coordinates and lengths up to 1e9 m"
    )]
    AnchorTooLarge {
        /// Cable number, from 1.
        cable: usize,
        /// The anchor as given (m).
        anchor: [f64; 3],
    },
    /// Two cables share an anchor, so they carry the same information.
    #[error(
        "cables {first} and {second} have the same anchor {anchor:?}; every cable needs its own anchor"
    )]
    DuplicateAnchors {
        /// First cable number, from 1.
        first: usize,
        /// Second cable number, from 1.
        second: usize,
        /// The shared anchor (m).
        anchor: [f64; 3],
    },
    /// All anchors lie on one straight line: the end effector could rotate about it unseen.
    #[error(
        "all {count} anchors lie on one straight line; no position can be found from such a robot"
    )]
    CollinearAnchors {
        /// Number of cables.
        count: usize,
    },
    /// A cable's length offset is NaN or infinite.
    #[error("cable {cable}: length_offset {value} is not finite")]
    NonFiniteLengthOffset {
        /// Cable number, from 1.
        cable: usize,
        /// The offset as given (m).
        value: f64,
    },
    /// A radius, tolerance or other length-like setting is negative or not finite.
    #[error("{key} = {value} must be a finite number >= 0 (metres)")]
    InvalidSetting {
        /// The setting's key, as in the robot file or the option name.
        key: &'static str,
        /// The value given.
        value: f64,
    },
    /// A setting that must be positive is zero, negative or not finite.
    #[error("{key} = {value} must be a finite number > 0")]
    NonPositiveSetting {
        /// The setting's key.
        key: &'static str,
        /// The value given.
        value: f64,
    },
    /// The home pose lists a different number of cable lengths than the robot has cables.
    #[error("home.lengths has {found} values but the robot has {expected} cables")]
    HomeLengthCount {
        /// Number of cables.
        expected: usize,
        /// Number of home lengths given.
        found: usize,
    },
    /// A home length is negative or not finite.
    #[error(
        "home.lengths[{}] (cable {cable}) = {value} must be a finite length >= 0 (metres)",
        .cable.saturating_sub(1)
    )]
    InvalidHomeLength {
        /// Cable number, from 1.
        cable: usize,
        /// The value given (m).
        value: f64,
    },
    /// The home readings do not fit the home position: some cable's reading differs from the
    /// position's distance to its nominal anchor by more than the anchor radius and the
    /// length tolerance allow, so the home mapping would shift every estimate.
    #[error(
        "home: cable {cable}'s reading gives {length} m (offset removed), but home.position {position:?} is {distance} m from its anchor: {gap:.6} m apart, more than the {limit} m that uncertainty.anchor_radius + length_tolerance allow; fix home.position or home.lengths",
        gap = (.distance - .length).abs()
    )]
    InconsistentHome {
        /// Cable number, from 1.
        cable: usize,
        /// The home position (m).
        position: [f64; 3],
        /// Distance from the home position to the cable's nominal anchor (m).
        distance: f64,
        /// The cable's home reading less its length offset (m).
        length: f64,
        /// The largest difference consistent readings can have (m).
        limit: f64,
    },
    /// The workspace box reaches above the highest anchor, where no suspended end effector
    /// can hang (no cable pulls it up there).
    #[error(
        "workspace.max z = {top} m is above the highest anchor (cable {cable}, z = {highest} m): a suspended end effector hangs below the anchors that hold it; lower workspace.max"
    )]
    WorkspaceAboveAnchors {
        /// The workspace's top (m).
        top: f64,
        /// The highest anchor's height (m).
        highest: f64,
        /// The highest anchor's cable, from 1.
        cable: usize,
    },
    /// A position (pose, home, workspace corner) is NaN or infinite.
    #[error("{what} {position:?} is not finite")]
    NonFinitePosition {
        /// Which position: "position", "home.position", "workspace.min", ...
        what: &'static str,
        /// The position as given (m).
        position: [f64; 3],
    },
    /// The workspace box is empty or inverted along some axis.
    #[error(
        "workspace.min {min:?} must be below workspace.max {max:?} in every coordinate (axis {axis})"
    )]
    EmptyWorkspace {
        /// Lower corner (m).
        min: [f64; 3],
        /// Upper corner (m).
        max: [f64; 3],
        /// The first axis where min >= max: "x", "y" or "z".
        axis: &'static str,
    },
    /// A robot file could not be read: a TOML syntax error, an unknown key, a value of the wrong
    /// kind, or a value that fails validation. It says where; what is wrong there is its
    /// [`source`](std::error::Error::source), which an error report (`{:#}` of `anyhow`)
    /// prints after it: `line 1, column 3: key with no value, expected `=``.
    #[error("line {line}, column {column}")]
    RobotFile {
        /// Line of the offending text, from 1 (0 when TOML gave no place).
        line: usize,
        /// Column of the offending text, from 1 (0 when TOML gave no place).
        column: usize,
        /// What is wrong there.
        source: Box<RobotFileError>,
    },
    /// A method name the library does not know.
    #[error("unknown method `{name}`; expected one of: {expected}")]
    UnknownMethod {
        /// The name given.
        name: String,
        /// The known names, comma separated.
        expected: &'static str,
    },
    /// The number of cable lengths given differs from the robot's number of cables.
    #[error("expected {expected} cable lengths, got {found}")]
    CableCount {
        /// Number of cables of the robot.
        expected: usize,
        /// Number of lengths given.
        found: usize,
    },
    /// A cable length (once the cable's length offset is removed) or a coordinate is beyond
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE).
    #[error(
        "{what} = {value:e} m is too large: dscr computes with coordinates and lengths up to 1e9 m"
    )]
    OutOfRange {
        /// What the value is, in words (`cable 2 length`, `position`).
        what: String,
        /// The value (m).
        value: f64,
    },
    /// A pulley or spool value that no winch has (see [`crate::winch`]).
    #[error("{key} = {value} is not {requirement}")]
    InvalidWinch {
        /// The key in the robot file: `pulley.radius`, `spool.gear_ratio`, ...
        key: &'static str,
        /// The value given (for an axis, its length).
        value: f64,
        /// What the value must be, in words.
        requirement: &'static str,
    },
    /// A pulley axis that is no direction: zero, or not finite.
    #[error(
        "pulley.axis = [{}, {}, {}] is not a direction: it must be three finite numbers, not all zero (the direction the cable travels along the swivel axis)",
        crate::Shortest(axis[0]), crate::Shortest(axis[1]), crate::Shortest(axis[2])
    )]
    InvalidPulleyAxis {
        /// The axis given.
        axis: [f64; 3],
    },
    /// What is wrong with one cable, named.
    #[error("cable {cable}: {problem}")]
    Cable {
        /// Cable number, from 1.
        cable: usize,
        /// The problem (not the error's `source`: the message holds it already).
        problem: Box<Error>,
    },
    /// The spool's buildup takes its radius to zero within the lengths the workspace needs.
    #[error(
        "spool.buildup = {buildup} m: winding in to the shortest length the workspace needs ({shortest:.4} m) would take the spool radius to zero or below; lower spool.buildup or spool.reference_length"
    )]
    SpoolRadiusInRange {
        /// Shortest cable length the workspace box needs (m).
        shortest: f64,
        /// The buildup (m).
        buildup: f64,
    },
    /// A motor angle the spool model cannot turn into a length, or a length no motor angle
    /// gives.
    #[error("motor angle {angle} degrees: {reason}")]
    MotorAngleOutOfRange {
        /// The angle (degrees), NaN when a length had no angle.
        angle: f64,
        /// Why, in words.
        reason: &'static str,
    },
    /// A position where a cable's pulley model has no path.
    #[error("cable {cable}: position {position:?} {}", match .trouble {
        crate::winch::PulleyTrouble::OnSwivelAxis => "lies on the pulley's swivel axis, where the pulley's plane is undefined",
        crate::winch::PulleyTrouble::InsidePulley => "lies within the pulley's circle, where no cable reaches",
    })]
    PulleyPosition {
        /// Cable number, from 1.
        cable: usize,
        /// The position (m).
        position: [f64; 3],
        /// What is wrong there.
        trouble: crate::winch::PulleyTrouble,
    },
    /// Motor angles given for a cable that has no spool.
    #[error(
        "cable {cable} has no [cables.spool] table: its motor angle cannot be turned into a length"
    )]
    NoSpool {
        /// Cable number, from 1.
        cable: usize,
    },
    /// A cable length is NaN, infinite, or negative once the cable's length offset is removed.
    #[error("cable {cable}: length {reading} (offset {offset}) is not a finite length >= 0")]
    InvalidCableLength {
        /// Cable number, from 1.
        cable: usize,
        /// The reading as given (m).
        reading: f64,
        /// The cable's length offset subtracted from it (m).
        offset: f64,
    },
    /// A solve ended in a position that is not finite: the computation overflowed (readings
    /// and geometry too far apart in scale), and no number is returned rather than NaN.
    #[error(
        "{method}: the computation overflowed and gave no finite position; the readings are out of scale with this robot"
    )]
    NonFiniteSolution {
        /// The method.
        method: Method,
    },
    /// The closed form's root is imaginary: cable 1 cannot reach the point the other equations
    /// fix in the anchor plane, so no position has these lengths (THEORY.md eqs. 4 and 19).
    #[error(
        "the spheres of cables 1 to {used} do not meet: the squared distance from the anchor plane came out {gap:.6} m^2 short; no position has these lengths"
    )]
    NoRealRoot {
        /// The cables used, counted from cable 1.
        used: usize,
        /// How far below zero the squared distance from the anchor plane came out (m^2).
        gap: f64,
    },
    /// No position fits the lengths within the anchor uncertainty and length tolerance.
    #[error(
        "inconsistent cable lengths: the best position leaves an RMS residual of {residual_rms:.6} m, more than the {limit:.6} m that the anchor radius and length tolerance allow"
    )]
    InconsistentLengths {
        /// RMS of the length residuals at the best position (m).
        residual_rms: f64,
        /// The largest RMS residual that consistent lengths can leave (m).
        limit: f64,
    },
    /// The anchors of the cables a method needs do not fix a position.
    #[error("{method}: {reason}")]
    DegenerateGeometry {
        /// The method that cannot work on this robot.
        method: Method,
        /// Why, in words.
        reason: &'static str,
    },
    /// A position coincides with a cable's anchor, where the cable has no direction.
    #[error(
        "position {position:?} is at the anchor of cable {cable}; the cable has no direction there, so the sensitivity is undefined"
    )]
    PositionAtAnchor {
        /// Cable number, from 1.
        cable: usize,
        /// The position as given (m).
        position: [f64; 3],
    },
    /// A position is on or above the anchors' best-fit plane, where no suspended end effector
    /// hangs.
    #[error(
        "position {position:?} is not below the anchors: it is {height} m above their best-fit plane (0 = in it); a suspended end effector hangs below its anchors"
    )]
    PositionNotBelowAnchors {
        /// The position as given (m).
        position: [f64; 3],
        /// Its signed height above the anchors' best-fit plane (m).
        height: f64,
    },
    /// A parameter-set name the library does not know.
    #[error("unknown parameter set `{name}`; expected one of: {expected}")]
    UnknownParameterSet {
        /// The name given.
        name: String,
        /// The known names, comma separated.
        expected: &'static str,
    },
    /// A norm name the library does not know.
    #[error("unknown norm `{name}`; expected one of: {expected}")]
    UnknownNorm {
        /// The name given.
        name: String,
        /// The known names, comma separated.
        expected: &'static str,
    },
    /// A parameter set the robot does not have: the pulley radii of a robot without pulleys.
    #[error("parameter set {set}: the robot has no pulleys (no cable has a [cables.pulley] table)")]
    NoPulleys {
        /// The set's name.
        set: &'static str,
    },
    /// The number of parameter bounds differs from the robot's 4 parameters per cable (5 with
    /// the pulley radii).
    #[error(
        "expected {expected} parameter bounds (x, y, z, l of each cable in turn{}), got {found}",
        if *.radii { "; then r, the pulley radius, of each cable" } else { "" }
    )]
    BoundCount {
        /// Four per cable, or five with the pulley radii.
        expected: usize,
        /// Number of bounds given.
        found: usize,
        /// Whether the pulley radii's bounds are expected too.
        radii: bool,
    },
    /// A parameter bound is negative or not finite.
    #[error("bound on {component}{cable} = {value} must be a finite number >= 0 (metres)")]
    InvalidBound {
        /// Cable number, from 1.
        cable: usize,
        /// Which parameter of the cable: "x", "y", "z" (its anchor), "l" (its length) or "r"
        /// (its pulley radius).
        component: &'static str,
        /// The value given (m).
        value: f64,
    },
    /// A coordinate of a map's grid is NaN or infinite.
    #[error("sensitivity map: {axis}[{index}] = {value} is not finite")]
    NonFiniteGrid {
        /// Which axis of the grid: "xs", "ys" or "heights".
        axis: &'static str,
        /// Position in that axis, from 0.
        index: usize,
        /// The value given (m).
        value: f64,
    },
    /// The geometric method was asked to work with no anchor uncertainty.
    #[error(
        "the geometric method needs an anchor radius > 0 (m), got {anchor_radius}; set uncertainty.anchor_radius in the robot file or give one in the options"
    )]
    GeometricNeedsAnchorRadius {
        /// The anchor radius given (m).
        anchor_radius: f64,
    },
    /// No point lies in every cable's shell `l_i - R <= |P - A_i| <= l_i + R` below the
    /// anchors: no position has these lengths with the anchors within `R` of their nominal
    /// positions.
    #[error(
        "no point lies in all shells below the anchors (anchor radius {anchor_radius} m): no position has these lengths; check the readings or use a larger anchor radius"
    )]
    EmptyIntersection {
        /// The anchor radius `R` used (m).
        anchor_radius: f64,
    },
    /// The geometric method found no point in every cable's shell below the anchors, and the
    /// best fit of the readings anywhere leaves some cable off by more than `R`: a reading is
    /// wrong or the anchors are off by more than `R`.
    #[error(
        "no point lies in all shells below the anchors (anchor radius R = {anchor_radius} m): the best fit of these readings anywhere leaves cable {cable} off by {residual:.6} m, more than R; a reading is wrong (a slack or slipped cable, a wrong offset) or an anchor is off by more than R: check the readings, or use a larger anchor radius"
    )]
    ShellsDoNotMeet {
        /// The anchor radius `R` used (m).
        anchor_radius: f64,
        /// The cable with the largest residual at the best fit, from 1.
        cable: usize,
        /// Its residual there (m).
        residual: f64,
    },
    /// The geometric method found no point in every cable's shell below the anchors, but the
    /// readings fit a position above some anchor within `R`: the end effector is outside the
    /// half-space the method searches, not the anchors farther off than `R`.
    #[error(
        "no point lies in all shells below the anchors (anchor radius R = {anchor_radius} m), but the readings fit the position {position:?} within R, above anchor {cable} (z = {anchor_z} m): the end effector is outside the region the geometric method searches (below every anchor and the anchors' plane); use nonlinear or least-squares for poses above an anchor"
    )]
    RegionAboveAnchors {
        /// The anchor radius `R` used (m).
        anchor_radius: f64,
        /// The position the readings fit (m).
        position: [f64; 3],
        /// The lowest anchor it lies above, from 1.
        cable: usize,
        /// That anchor's height (m).
        anchor_z: f64,
    },
    /// The geometric method integrates the shells below every anchor, and this robot's
    /// workspace reaches above an anchor (a printer-style layout).
    #[error(
        "the geometric method integrates the cables' shells below every anchor (z <= {lowest} m, anchor {cable}); this robot's workspace reaches z = {top} m, above that anchor (a printer-style layout), where it would miss the end effector: use nonlinear, least-squares or conventional"
    )]
    GeometricAboveAnchors {
        /// The workspace's top (m).
        top: f64,
        /// The lowest anchor's height (m).
        lowest: f64,
        /// The lowest anchor's cable, from 1.
        cable: usize,
    },
    /// The home pose's cable lengths give an empty intersection of the shells, so the home
    /// correction of the geometric method cannot be computed.
    #[error(
        "home pose {position:?}: no point lies in all shells of its cable lengths below the anchors (anchor radius {anchor_radius} m); check home.lengths or use a larger anchor radius"
    )]
    EmptyHomeIntersection {
        /// The home position (m).
        position: [f64; 3],
        /// The anchor radius `R` used (m).
        anchor_radius: f64,
    },
    /// A geometric centroid tolerance below what the method's finest grid can resolve.
    #[error(
        "tolerance = {tolerance:e} m is below the smallest the geometric method supports with anchor radius {anchor_radius} m: {smallest:e} m ({per_radius:e} R; its finest grid has {points} x {points} points)",
        per_radius = crate::fk::Geometric::MIN_TOLERANCE_PER_RADIUS
    )]
    GeometricToleranceTooSmall {
        /// The tolerance given (m).
        tolerance: f64,
        /// The smallest tolerance accepted (m).
        smallest: f64,
        /// The anchor radius `R` (m).
        anchor_radius: f64,
        /// Points per axis of the finest grid.
        points: usize,
    },
    /// No Monte Carlo sample fell in the intersection of the shells (it is empty or too small
    /// for this many samples).
    #[error(
        "none of {samples} Monte Carlo samples fell in all shells below the anchors; the intersection is empty or too small for this many samples"
    )]
    NoSampleInRegion {
        /// Number of samples drawn.
        samples: u64,
    },
    /// A value is finite but so large that a quantity computed from it overflows to infinity,
    /// where the computation cannot go on (a random draw from an interval needs its width).
    #[error("{what} = {value:e} m is too large: {overflows} would overflow to infinity")]
    TooLarge {
        /// What the value is, in words.
        what: &'static str,
        /// The value (m).
        value: f64,
        /// What would overflow, in words.
        overflows: &'static str,
    },
    /// A simulation was given a path with no points.
    #[error("the simulation path has no points; give at least one position")]
    EmptyPath,
    /// A point of a simulation path is NaN or infinite.
    #[error("simulation path point {index} {position:?} is not finite")]
    NonFinitePathPoint {
        /// Position of the point in the path, from 0.
        index: usize,
        /// The point as given (m).
        position: [f64; 3],
    },
    /// A point of a simulation path, or its home pose, lies where no suspended end effector
    /// can hang: the errors of the methods there would mean nothing.
    #[error(
        "{} {position:?} is above the anchors, where no suspended end effector can hang (above the highest anchor or above the anchors' tilted plane): the methods' errors there would mean nothing; give points below the anchors",
        match .index { Some(k) => format!("simulation path point {}", k + 1), None => "simulation home pose".to_owned() }
    )]
    SimulatedPoseAboveAnchors {
        /// The path point, from 0; `None` for the home pose.
        index: Option<usize>,
        /// The pose (m).
        position: [f64; 3],
    },
    /// A simulation's length offsets are neither empty nor one per cable.
    #[error(
        "length_offsets has {found} values but the robot has {expected} cables (give none or one per cable)"
    )]
    LengthOffsetCount {
        /// Number of cables of the robot.
        expected: usize,
        /// Number of offsets given.
        found: usize,
    },
    /// No point of a map's grid at this height is below the anchors.
    #[error("sensitivity map: height {height} m is not below the anchors at any point of the grid")]
    HeightNotBelowAnchors {
        /// The height (m).
        height: f64,
    },
    /// A calibration measurement has a different number of readings than the robot has cables.
    #[error("measurement {}: {found} readings but the robot has {expected} cables", .pose + 1)]
    ReadingCount {
        /// Measurement number, from 0.
        pose: usize,
        /// Number of cables.
        expected: usize,
        /// Number of readings given.
        found: usize,
    },
    /// A calibration reading is NaN or infinite.
    #[error("measurement {}: cable {cable} reading {value} is not finite", .pose + 1)]
    NonFiniteReading {
        /// Measurement number, from 0.
        pose: usize,
        /// Cable number, from 1.
        cable: usize,
        /// The reading as given (m).
        value: f64,
    },
    /// A measurement's known position is NaN or infinite.
    #[error("measurement {}: known position {position:?} is not finite", .pose + 1)]
    NonFiniteKnownPosition {
        /// Measurement number, from 0.
        pose: usize,
        /// The position as given (m).
        position: [f64; 3],
    },
    /// A calibration reading or known-position coordinate beyond
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE).
    #[error(
        "measurement {}: {what} = {value:e} m is too large: dscr computes with coordinates and lengths up to 1e9 m",
        .pose + 1
    )]
    MeasurementOutOfRange {
        /// Measurement number, from 0.
        pose: usize,
        /// What the value is (`cable 3 reading`, `known position`).
        what: String,
        /// The value (m).
        value: f64,
    },
    /// A number of reference marks that the poses cannot provide.
    #[error(
        "cannot make {marks} of {poses} poses reference marks; give at most {poses} marks, or more poses"
    )]
    MarkCount {
        /// Marks asked for.
        marks: usize,
        /// Poses to choose from.
        poses: usize,
    },
    /// A calibration pose coincides with an anchor, where its cable has no direction.
    #[error(
        "pose {} {position:?} is at the anchor of cable {cable}; a pose must hang below the anchors",
        .pose + 1
    )]
    PoseAtAnchor {
        /// Pose number, from 0.
        pose: usize,
        /// Cable number, from 1.
        cable: usize,
        /// The pose (m).
        position: [f64; 3],
    },
    /// A reference mark's index that names no pose.
    #[error("reference mark {index} names no pose: there are {poses} poses, numbered from 0")]
    MarkIndex {
        /// The index given.
        index: usize,
        /// Number of poses.
        poses: usize,
    },
    /// The measurements carry fewer independent equations than the robot has parameters.
    #[error(
        "{poses} poses give {equations} equations for {parameters} robot parameters: at least {more_poses} more poses{} are needed",
        if *.need_known { " with known positions" } else { "" }
    )]
    TooFewPoses {
        /// Number of measurements given.
        poses: usize,
        /// Readings beyond what fixing the unknown poses takes: n per known pose, n - 3 per
        /// other pose.
        equations: usize,
        /// Anchor coordinates (and offsets) to fix, less the rigid motions no reading sees.
        parameters: usize,
        /// How many more poses are needed at least.
        more_poses: usize,
        /// Whether those poses need known positions (a 3-cable robot learns nothing about its
        /// anchors from a pose of unknown position).
        need_known: bool,
    },
    /// The readings do not fix some of the robot's parameters: the poses are degenerate (all
    /// at one point, on one line) or the parameters trade against each other (anchors in one
    /// plane with poses in it; heights against estimated offsets).
    #[error(
        "the poses do not fix {parameters} (smallest scaled singular value {smallest_singular_value:.3e}); {advice}"
    )]
    DegeneratePoses {
        /// Smallest singular value of the scaled Jacobian in the robot's parameters (no unit).
        smallest_singular_value: f64,
        /// The parameters the undetermined directions move, in words ("anchors 1-3 z
        /// together with offsets 1-3").
        parameters: String,
        /// What would fix them, from the layout of the poses.
        advice: String,
    },
    /// The best calibration found leaves residuals far larger than the stated reading noise.
    #[error("{}", calibration_failed(*chi_square_per_dof, outliers.len(), *poses, *robust))]
    CalibrationFailed {
        /// Chi-square per degree of freedom of the readings at the best fit (no unit; the
        /// statistic of [`ModelFit`](crate::calibration::ModelFit)); for a Huber loss that of
        /// the poses that are not outliers (of all poses when too many are), the Huber
        /// objective divided by its Gaussian expectation: finite.
        chi_square_per_dof: f64,
        /// Indices (from 0) of the measurements whose residual RMS exceeds 3 standard
        /// deviations.
        outliers: Vec<usize>,
        /// Number of measurements.
        poses: usize,
        /// Whether the fit used a Huber loss.
        robust: bool,
    },
    /// The calibration's objective became infinite or NaN.
    #[error("calibration diverged after {iterations} iterations")]
    CalibrationDiverged {
        /// Iterations done.
        iterations: u32,
    },
    /// An estimator name the simulation does not know.
    #[error("unknown estimator `{name}`; expected one of: {expected}")]
    UnknownEstimator {
        /// The name given.
        name: String,
        /// The known names, comma separated.
        expected: &'static str,
    },
    /// Text that is not an anchor-error model ([`AnchorError`](crate::sim::AnchorError)'s
    /// `FromStr`).
    #[error("anchor error {text:?}: expected {}", crate::sim::AnchorError::SYNTAX)]
    InvalidAnchorError {
        /// The text given.
        text: String,
    },
    /// A simulated estimator returned a NaN or infinite position.
    #[error("the method returned a non-finite position {position:?}")]
    NonFiniteEstimate {
        /// The position returned (m).
        position: [f64; 3],
    },
    /// The simulation could not plan its calibration run, so `calibrated` has no estimates.
    #[error("no calibration run: {error}")]
    NoCalibrationRun {
        /// Why the plan failed.
        error: Box<Error>,
    },
    /// The simulated calibration run failed, so `calibrated` has no estimates.
    #[error("calibration run failed: {error}")]
    SimulatedCalibrationFailed {
        /// Why the calibration failed.
        error: Box<Error>,
    },
    /// The geometric method failed at the simulation's home pose, so `geometric+home` has no
    /// correction.
    #[error("no home correction: the geometric method failed at the home pose {home:?}: {error}")]
    NoHomeCorrection {
        /// The home pose (m).
        home: [f64; 3],
        /// The geometric method's error there.
        error: Box<Error>,
    },
    /// A sensitivity map's step gives too many grid points along an axis of the workspace.
    #[error(
        "step {step} m gives {points} grid points along an axis of the workspace; at most {limit}"
    )]
    MapGridTooLarge {
        /// The step (m).
        step: f64,
        /// Grid points along the axis.
        points: usize,
        /// The most allowed ([`MapGrid::MAX_AXIS_POINTS`](crate::sensitivity::MapGrid::MAX_AXIS_POINTS)).
        limit: usize,
    },
    /// A plane section of the geometric region was asked for with too few or too many cells.
    #[error("section resolution {resolution} must be from 1 to {max} cells per axis")]
    SectionResolution {
        /// The cells per axis asked for.
        resolution: usize,
        /// The most cells per axis a section has.
        max: usize,
    },
    /// A plane section of the geometric region was asked for over an empty window.
    #[error(
        "the section window from {min:?} to {max:?} (m) is empty: each coordinate needs min < max"
    )]
    EmptySectionWindow {
        /// The window's lower corner, in plane coordinates (m).
        min: [f64; 2],
        /// The window's upper corner, in plane coordinates (m).
        max: [f64; 2],
    },
    /// An iterative forward-kinematics method stopped at its iteration limit
    /// ([`FkSolution::check_converged`](crate::fk::FkSolution::check_converged)).
    #[error(
        "{method} did not converge in {iterations} iterations (RMS residual {} m)",
        Shortest(*.residual_rms)
    )]
    NotConverged {
        /// The method.
        method: Method,
        /// Iterations done.
        iterations: u32,
        /// RMS length residual where it stopped (m).
        residual_rms: f64,
    },
    /// The geometric centroid did not reach its tolerance even on the finest grid
    /// ([`FkSolution::check_converged`](crate::fk::FkSolution::check_converged)).
    #[error(
        "geometric: the centroid is accurate to about {centroid_error:.1e} m, not the {} m asked, even on the finest grid ({points} x {points} points); use a larger --tolerance",
        Shortest(*.tolerance)
    )]
    CentroidNotConverged {
        /// Estimated distance from the computed to the exact centroid (m).
        centroid_error: f64,
        /// The tolerance asked for (m).
        tolerance: f64,
        /// Points per axis of the finest grid.
        points: usize,
    },
    /// A setting of [`FkOptions`](crate::fk::FkOptions) or
    /// [`CalibrationOptions`](crate::calibration::CalibrationOptions) outside its range, as
    /// its builder method found it.
    #[error("{key} must be {requirement} (got {})", Shortest(*.value))]
    OutOfRangeSetting {
        /// The setting, as the builder method names it (`condition_limit`, `length_noise`).
        key: &'static str,
        /// The value given (in the setting's unit).
        value: f64,
        /// What the value must be.
        requirement: Requirement,
    },
    /// A calibration asked to estimate a winch parameter that the nominal robot lacks, or
    /// from readings that cannot show it.
    #[error("cannot estimate the {parameter}: {missing}")]
    NotEstimable {
        /// The parameter: `pulley radii`, `spool radii`.
        parameter: &'static str,
        /// What is missing, in words.
        missing: &'static str,
    },
    /// A physical quantity of the robot (platform mass or gravity, a cable's tension limit,
    /// stiffness or weight) outside its range; `key` is its robot-file key.
    #[error("{key} = {} must be {requirement} ({unit})", Shortest(*.value))]
    InvalidQuantity {
        /// The robot-file key: `platform.mass`, `min_tension`, `ea`, ...
        key: &'static str,
        /// The value given (in `unit`).
        value: f64,
        /// What the value must be.
        requirement: Requirement,
        /// The unit of the value: `kg`, `N`, `m/s^2`, ...
        unit: &'static str,
    },
    /// A cable's smallest tension is above its largest.
    #[error(
        "min_tension = {} N is above max_tension = {} N",
        Shortest(*.min),
        Shortest(*.max)
    )]
    TensionLimitsOrder {
        /// The smallest tension given (N).
        min: f64,
        /// The largest tension given (N).
        max: f64,
    },
    /// Two robot-file keys that say the same thing in different ways, both given.
    #[error("give {first} or {second}, not both")]
    ConflictingKeys {
        /// The first key, with its unit: `weight (N per metre)`.
        first: &'static str,
        /// The second key, with its unit: `mass_per_length (kg per metre)`.
        second: &'static str,
    },
    /// Statics asked of a robot without a platform mass.
    #[error(
        "the robot has no platform mass, which the statics need: add `[platform]` with `mass = ...` (kg) to the robot file"
    )]
    NoPlatformMass,
    /// More cables than the statics' fixed-size solver holds.
    #[error("the statics handle at most {max} cables; this robot has {count}")]
    TooManyCablesForStatics {
        /// The robot's cables.
        count: usize,
        /// The most the statics handle ([`crate::statics::MAX_CABLES`]).
        max: usize,
    },
    /// The cable directions at a position do not span space, so no tensions balance a
    /// general load there (the end effector in the plane of the exit points, or all cables
    /// along one plane).
    #[error(
        "at position {position:?} the cable directions do not span space (the structure matrix has rank below 3): no tensions balance the load"
    )]
    SingularStructureMatrix {
        /// The position (m).
        position: [f64; 3],
    },
    /// No tension distribution within the cables' limits holds the load at a position
    /// ([`TensionDistribution::check`](crate::statics::TensionDistribution::check)).
    #[error("{}", no_distribution(position, slack, over))]
    NoTensionDistribution {
        /// The position (m).
        position: [f64; 3],
        /// The cables (from 1) below their smallest tension in the closest distribution
        /// found.
        slack: Vec<usize>,
        /// The cables (from 1) above their largest tension in it.
        over: Vec<usize>,
    },
    /// The tension distribution's active-set iteration stopped at its limit (it cycles only
    /// on data at the edge of round-off).
    #[error(
        "the tension distribution did not settle in {iterations} iterations at position {position:?}"
    )]
    TensionDistributionStalled {
        /// Iterations done.
        iterations: usize,
        /// The position (m).
        position: [f64; 3],
    },
    /// A motor angle of a calibration's measurements that its cable's spool cannot turn into
    /// a length.
    #[error("measurement {}: cable {cable}: {source}", pose + 1)]
    MotorAngleReading {
        /// Measurement index, from 0.
        pose: usize,
        /// Cable number, from 1.
        cable: usize,
        /// Why the spool has no length for it.
        source: Box<Error>,
    },
    // The elastic catenary and the sag solvers ([`crate::catenary`], [`crate::sag`]).
    /// A catenary or sag-model value outside its domain.
    #[error("{key} = {} must be {requirement}", Shortest(*.value))]
    InvalidCatenary {
        /// The value's name: `weight`, `ea`, `horizontal force`, `unstrained length`, ...
        key: &'static str,
        /// The value given (in the quantity's unit: N, N/m, m).
        value: f64,
        /// What the value must be, in words.
        requirement: &'static str,
    },
    /// An inextensible cable (EA infinite) no longer than the chord to the end effector: no
    /// tension makes it reach.
    #[error(
        "the cable cannot reach: its unstrained length {} m is not longer than the chord {} m, and an inextensible cable (ea = inf) does not stretch",
        Shortest(*.length), Shortest(*.chord)
    )]
    CableCannotReach {
        /// The unstrained length (m).
        length: f64,
        /// The straight distance from the exit point to the end effector (m).
        chord: f64,
    },
    /// A weightless cable at least as long as the chord: it is slack, and no tension holds it.
    #[error(
        "a weightless cable of unstrained length {} m is slack over the chord {} m: no tension holds it straight",
        Shortest(*.length), Shortest(*.chord)
    )]
    SlackCable {
        /// The unstrained length (m).
        length: f64,
        /// The straight distance from the exit point to the end effector (m).
        chord: f64,
    },
    /// The end effector is (nearly) straight below the exit point: the cable's vertical plane
    /// is undefined and the catenary degenerates.
    #[error(
        "the cable is vertical: the end effector is {} m horizontally from its exit point, too close for the catenary's vertical plane",
        Shortest(*.horizontal)
    )]
    VerticalCable {
        /// The horizontal distance (m).
        horizontal: f64,
    },
    /// The Newton iteration of a single cable's catenary did not converge.
    #[error(
        "the catenary over x = {} m, h = {} m did not converge in {iterations} iterations",
        Shortest(*.horizontal), Shortest(*.height)
    )]
    CatenaryNotConverged {
        /// Horizontal distance (m).
        horizontal: f64,
        /// Height of the exit point above the end effector (m).
        height: f64,
        /// Iterations done.
        iterations: u32,
    },
    /// A sag model with more cables than its fixed-size solver holds, or fewer than three.
    #[error("the sag model takes 3 to {max} cables, got {count}")]
    SagCableCount {
        /// Cables given.
        count: usize,
        /// The most the solver holds.
        max: usize,
    },
    /// A cable that neither sags nor stretches (weight 0, ea = inf) in the sag model: its
    /// tension is not fixed by its length.
    #[error(
        "cable {cable} has weight 0 and ea = inf: a straight inextensible cable's tension is not fixed by its length; give it a weight or a finite ea, or use the straight-cable forward kinematics"
    )]
    RigidCable {
        /// Cable number, from 1.
        cable: usize,
    },
    /// A robot with sagging or stretching cables and pulleys: the catenary's exit point on a
    /// pulley moves with the cable's tangent, which the sag model does not follow yet.
    #[error(
        "cable {cable} has a pulley and the robot's cables sag or stretch (ea, weight): the sag model takes no pulleys yet; remove the [cables.pulley] tables or the cable materials"
    )]
    SagWithPulleys {
        /// The first cable with a pulley, from 1.
        cable: usize,
    },
    /// The sag forward kinematics ([`crate::fk::Sag`]) asked of a robot whose file does not
    /// describe sagging cables: `missing` names the keys to add.
    #[error(
        "method sag needs {missing} in the robot file (the sag model is the platform's weight held by cables that sag and stretch)"
    )]
    SagModelMissing {
        /// The robot-file keys that are missing.
        missing: &'static str,
    },
    /// The sag inverse kinematics did not reach the vertical equilibrium.
    #[error(
        "the sag inverse kinematics at ({}, {}, {}) did not reach the vertical equilibrium in {iterations} iterations ({} N left over)",
        Shortest(position[0]), Shortest(position[1]), Shortest(position[2]), Shortest(*imbalance)
    )]
    SagInverseNotConverged {
        /// End-effector position (m).
        position: [f64; 3],
        /// Iterations done.
        iterations: u32,
        /// The vertical force left out of equilibrium (N).
        imbalance: f64,
    },
}

/// What is wrong at a place of a robot file ([`Error::RobotFile`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RobotFileError {
    /// TOML syntax, an unknown key (a typo is never ignored), or a value of the wrong kind.
    #[error("{}", .0.message().trim())]
    Toml(toml::de::Error),
    /// A coordinate triple that does not have three coordinates.
    #[error("{key} has {found} coordinates; expected three, [x, y, z] in metres")]
    CoordinateCount {
        /// The key, with the cable where there is one: `cables[0].anchor (cable 1)`.
        key: String,
        /// Number of coordinates given.
        found: usize,
    },
    /// A value that fails a check of the robot model ([`Robot::new`](crate::Robot::new) and
    /// its setters).
    #[error(transparent)]
    Invalid(Box<Error>),
}

/// What a numeric setting must be: the condition of [`Error::OutOfRangeSetting`], worded for a
/// message (`a finite tolerance > 0`, `at least 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Requirement {
    /// Finite and above 0; the word names the quantity (`tolerance`, `standard deviation`).
    Positive(&'static str),
    /// Finite and at least 0; the word names the quantity (`radius`, `length`).
    NonNegative(&'static str),
    /// At least this value (infinity allowed; NaN is not).
    AtLeast(f64),
    /// Finite.
    Finite,
}

impl Error {
    /// A map from a problem of cable `cable` (numbered from 1) to [`Error::Cable`], for
    /// `map_err`.
    pub(crate) fn of_cable(cable: usize) -> impl FnOnce(Error) -> Error {
        move |problem| Error::Cable {
            cable,
            problem: Box::new(problem),
        }
    }
}

impl Requirement {
    /// Whether `value` meets the requirement.
    ///
    /// ```
    /// use dscr::Requirement;
    ///
    /// assert!(Requirement::AtLeast(1.0).holds(f64::INFINITY));
    /// assert!(!Requirement::AtLeast(1.0).holds(f64::NAN));
    /// assert!(!Requirement::Positive("tolerance").holds(0.0));
    /// assert_eq!(Requirement::Positive("tolerance").to_string(), "a finite tolerance > 0");
    /// ```
    pub fn holds(self, value: f64) -> bool {
        match self {
            Requirement::Positive(_) => value.is_finite() && value > 0.0,
            Requirement::NonNegative(_) => value.is_finite() && value >= 0.0,
            Requirement::AtLeast(min) => value >= min,
            Requirement::Finite => value.is_finite(),
        }
    }

    /// `value` when it meets the requirement, else [`Error::OutOfRangeSetting`] naming `key`.
    pub fn check(self, key: &'static str, value: f64) -> Result<f64> {
        if self.holds(value) {
            Ok(value)
        } else {
            Err(Error::OutOfRangeSetting {
                key,
                value,
                requirement: self,
            })
        }
    }
}

impl std::fmt::Display for Requirement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Requirement::Positive(what) => write!(f, "a finite {what} > 0"),
            Requirement::NonNegative(what) => write!(f, "a finite {what} >= 0"),
            Requirement::AtLeast(min) => write!(f, "at least {}", Shortest(*min)),
            Requirement::Finite => f.write_str("finite"),
        }
    }
}

/// A number (in any unit) written with the shortest digits that read back to the same `f64`:
/// exponent notation below 1e-5 and from 1e16 in magnitude, `inf`, `-inf` and `NaN` as Rust
/// reads them back. Messages write their numbers so.
///
/// ```
/// use dscr::Shortest;
///
/// assert_eq!(Shortest(2.5).to_string(), "2.5");
/// assert_eq!(Shortest(-1e-9).to_string(), "-1e-9");
/// assert_eq!(Shortest(f64::INFINITY).to_string(), "inf");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shortest(pub f64);

impl std::fmt::Display for Shortest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let value = self.0;
        if value == 0.0 || !value.is_finite() || (1e-5..1e16).contains(&value.abs()) {
            write!(f, "{value}")
        } else {
            write!(f, "{value:e}")
        }
    }
}

impl Error {
    /// The index (from 0) of the calibration measurement an error is about, for the errors
    /// whose message starts with `measurement N: ` (N = index + 1).
    pub fn measurement(&self) -> Option<usize> {
        match self {
            Error::ReadingCount { pose, .. }
            | Error::NonFiniteReading { pose, .. }
            | Error::NonFiniteKnownPosition { pose, .. }
            | Error::MeasurementOutOfRange { pose, .. }
            | Error::MotorAngleReading { pose, .. } => Some(*pose),
            _ => None,
        }
    }
}

/// The message of [`Error::CalibrationFailed`]: a Huber loss is advised only where it can
/// help, after a least-squares fit with a few outlier poses.
fn calibration_failed(
    chi_square_per_dof: f64,
    outliers: usize,
    poses: usize,
    robust: bool,
) -> String {
    let check = "check length_noise, the readings and the known positions";
    if robust && 2 * outliers >= poses {
        format!(
            "calibration failed: {outliers} of {poses} poses are outliers (residual RMS above 3 standard deviations), too many for the Huber loss to set aside; chi-square per degree of freedom over all poses is {chi_square_per_dof:.3} (Huber, expected about 1); {check}"
        )
    } else if robust {
        format!(
            "calibration failed: chi-square per degree of freedom of the {} poses that are not outliers is {chi_square_per_dof:.3} (Huber, expected about 1, at most 3), with {outliers} outlier poses; {check}",
            poses - outliers
        )
    } else if outliers > 0 && 2 * outliers < poses {
        format!(
            "calibration failed: chi-square per degree of freedom is {chi_square_per_dof:.3} (expected about 1, at most 3) with {outliers} outlier poses; {check}, or use a Huber loss"
        )
    } else {
        format!(
            "calibration failed: chi-square per degree of freedom is {chi_square_per_dof:.3} (expected about 1, at most 3) with {outliers} outlier poses; {check}"
        )
    }
}

/// The message of [`Error::NoTensionDistribution`].
fn no_distribution(position: &[f64; 3], slack: &[usize], over: &[usize]) -> String {
    let list = |cables: &[usize]| {
        let names: Vec<String> = cables.iter().map(usize::to_string).collect();
        let word = if cables.len() == 1 { "cable" } else { "cables" };
        format!("{word} {}", names.join(", "))
    };
    let mut parts = Vec::new();
    if !slack.is_empty() {
        parts.push(format!("{} below min_tension", list(slack)));
    }
    if !over.is_empty() {
        parts.push(format!("{} above max_tension", list(over)));
    }
    format!(
        "no tensions within the limits hold the platform at position {position:?}: {}",
        if parts.is_empty() {
            "a limit is missed by round-off".to_owned()
        } else {
            parts.join(", ")
        }
    )
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
