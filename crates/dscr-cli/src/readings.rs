//! What the readings of an `fk` or `track` input are: cable lengths `l1..ln` (m), or motor
//! angles `m1..mn` (degrees) turned into length readings through the robot's spools
//! ([`dscr::Robot::readings_from_motor_angles_into`]).

use crate::csv_line::Header;

/// The kind of readings an input holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Cable-length readings `l1..ln` (m).
    Lengths,
    /// Motor angles `m1..mn` (degrees).
    MotorAngles,
}

impl Kind {
    /// The kind an input whose columns (or members) `present` says it has: motor angles when
    /// it names any of `m1..mn`, else lengths. Fails naming the columns when it names some of
    /// both, and naming the cable when motor angles meet a cable without a spool.
    pub fn of(robot: &dscr::Robot, present: impl Fn(&str) -> bool) -> Result<Self, String> {
        let n = robot.cable_count();
        let named = |kind: Kind| -> Vec<String> {
            kind.names(n)
                .into_iter()
                .filter(|name| present(name))
                .collect()
        };
        let angles = named(Kind::MotorAngles);
        if angles.is_empty() {
            return Ok(Kind::Lengths);
        }
        let lengths = named(Kind::Lengths);
        if !lengths.is_empty() {
            return Err(format!(
                "the input has both length columns ({}) and motor-angle columns ({}): give the \
                 readings once, as l1..l{n} (m) or as m1..m{n} (degrees)",
                lengths.join(", "),
                angles.join(", ")
            ));
        }
        if let Some(cable) = robot.cables().iter().position(|c| c.spool.is_none()) {
            return Err(format!(
                "the input has motor-angle columns ({}), but {}",
                angles.join(", "),
                dscr::Error::NoSpool { cable: cable + 1 }
            ));
        }
        Ok(Kind::MotorAngles)
    }

    /// The kind of a CSV input with `header` ([`Kind::of`] on its column names).
    pub fn of_header(robot: &dscr::Robot, header: &Header) -> anyhow::Result<Self> {
        Self::of(robot, |name| header.find(name).is_some()).map_err(anyhow::Error::msg)
    }

    /// The letter its column names start with: `l` or `m`.
    pub fn prefix(self) -> char {
        match self {
            Kind::Lengths => 'l',
            Kind::MotorAngles => 'm',
        }
    }

    /// The column names of this kind for `cables` cables: `l1..ln` or `m1..mn`.
    pub fn names(self, cables: usize) -> Vec<String> {
        (1..=cables)
            .map(|i| format!("{}{i}", self.prefix()))
            .collect()
    }
}

/// Turns the readings of an input into length readings (m), into one buffer reused row
/// after row.
pub struct Converter<'a> {
    robot: &'a dscr::Robot,
    lengths: Vec<f64>,
}

impl<'a> Converter<'a> {
    /// A converter for `robot`'s readings.
    pub fn new(robot: &'a dscr::Robot) -> Self {
        Self {
            robot,
            lengths: vec![0.0; robot.cable_count()],
        }
    }

    /// The length readings (m) of `values` of `kind`: lengths as they are, motor angles
    /// (degrees) through each cable's spool; or the message naming the cable whose angle has
    /// no length.
    pub fn lengths<'b>(&'b mut self, kind: Kind, values: &'b [f64]) -> Result<&'b [f64], String> {
        match kind {
            Kind::Lengths => Ok(values),
            Kind::MotorAngles => {
                self.robot
                    .readings_from_motor_angles_into(values, &mut self.lengths)
                    .map_err(|e| e.to_string())?;
                Ok(&self.lengths)
            }
        }
    }
}
