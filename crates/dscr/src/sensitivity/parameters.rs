//! Which parameters a sensitivity index covers, and the norm that bounds their errors.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::robot::Robot;

/// Parameters per cable, in the order of THEORY.md eq. 9: anchor `x_i`, `y_i`, `z_i`, then the
/// length `l_i`.
pub(crate) const PER_CABLE: usize = 4;

/// Names of a cable's parameters, in the order of [`PER_CABLE`].
pub(crate) const COMPONENTS: [&str; PER_CABLE] = ["x", "y", "z", "l"];

/// A subset of the 4n geometric parameters `x1, y1, z1, l1, ..., xn, yn, zn, ln` (eq. 9), all
/// in metres: the nominal anchor coordinates and the cable lengths; for a robot with pulleys
/// also of the n pulley radii `r1, ..., rn` (m), parameters `4n .. 5n` after them.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::ParameterSet;
///
/// let set: ParameterSet = "anchor-z".parse()?;
/// assert_eq!(set.columns(3), vec![2, 6, 10]);
/// assert_eq!(set.to_string(), "anchor-z");
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ParameterSet {
    /// The cable lengths `l_i` (m): encoder and cable errors.
    Lengths,
    /// The anchors' x coordinates `x_i` (m).
    AnchorX,
    /// The anchors' y coordinates `y_i` (m).
    AnchorY,
    /// The anchors' z coordinates (heights) `z_i` (m).
    AnchorZ,
    /// Every anchor coordinate `x_i, y_i, z_i` (m): the installation error.
    Anchors,
    /// All 4n anchor and length parameters (not the pulley radii, a set of their own).
    All,
    /// The pulley radii `r_i` (m), parameters `4n + i`: how far the end effector moves per
    /// metre of error in the radius the model takes for each pulley (the groove's radius plus
    /// half the cable's diameter). Only for a robot with pulleys; a cable without one has a
    /// zero column. The CLI's default bound on each is
    /// [`DEFAULT_PULLEY_RADIUS_BOUND`].
    PulleyRadius,
}

/// A default bound on a pulley radius's error (m): 0.5 mm, about half the diameter of a cable
/// of 1 mm, for the uncertainty of where the cable rides in the groove, which a drawing's
/// groove radius does not say.
pub const DEFAULT_PULLEY_RADIUS_BOUND: f64 = 0.0005;

impl ParameterSet {
    /// Every set every robot has, in the order of the CLI's help
    /// ([`ParameterSet::PulleyRadius`], only for robots with pulleys, is not among them).
    pub const ALL: [ParameterSet; 6] = [
        ParameterSet::Lengths,
        ParameterSet::AnchorX,
        ParameterSet::AnchorY,
        ParameterSet::AnchorZ,
        ParameterSet::Anchors,
        ParameterSet::All,
    ];

    /// [`ParameterSet::ALL`] and [`ParameterSet::PulleyRadius`].
    pub const EVERY: [ParameterSet; 7] = [
        ParameterSet::Lengths,
        ParameterSet::AnchorX,
        ParameterSet::AnchorY,
        ParameterSet::AnchorZ,
        ParameterSet::Anchors,
        ParameterSet::All,
        ParameterSet::PulleyRadius,
    ];

    const NAMES: &'static str =
        "lengths, anchor-x, anchor-y, anchor-z, anchors, all, pulley-radius";

    /// The set's name in the CLI and in reports.
    pub fn name(self) -> &'static str {
        match self {
            ParameterSet::Lengths => "lengths",
            ParameterSet::AnchorX => "anchor-x",
            ParameterSet::AnchorY => "anchor-y",
            ParameterSet::AnchorZ => "anchor-z",
            ParameterSet::Anchors => "anchors",
            ParameterSet::All => "all",
            ParameterSet::PulleyRadius => "pulley-radius",
        }
    }

    /// What the set is, in words for a title: "cable lengths", "anchor x coordinates" ...
    pub fn description(self) -> &'static str {
        match self {
            ParameterSet::Lengths => "cable lengths",
            ParameterSet::AnchorX => "anchor x coordinates",
            ParameterSet::AnchorY => "anchor y coordinates",
            ParameterSet::AnchorZ => "anchor z coordinates",
            ParameterSet::Anchors => "all anchor coordinates",
            ParameterSet::All => "all parameters (anchors and lengths)",
            ParameterSet::PulleyRadius => "pulley radii",
        }
    }

    /// Which of each cable's parameters (0 = x, 1 = y, 2 = z, 3 = l) the set covers.
    fn components(self) -> &'static [usize] {
        match self {
            ParameterSet::PulleyRadius => &[],
            ParameterSet::Lengths => &[3],
            ParameterSet::AnchorX => &[0],
            ParameterSet::AnchorY => &[1],
            ParameterSet::AnchorZ => &[2],
            ParameterSet::Anchors => &[0, 1, 2],
            ParameterSet::All => &[0, 1, 2, 3],
        }
    }

    /// Whether the set covers parameter `parameter` of a robot of `cable_count` cables (eq. 9:
    /// parameter `4 i + k` is component k of cable i + 1; parameter `4n + i` is the pulley
    /// radius of cable i + 1).
    pub(crate) fn covers(self, parameter: usize, cable_count: usize) -> bool {
        if parameter >= PER_CABLE * cable_count {
            self == ParameterSet::PulleyRadius
        } else {
            self.components().contains(&(parameter % PER_CABLE))
        }
    }

    /// Indices into the parameters (eq. 9: parameter `4 i + k` is component k of cable i + 1;
    /// parameter `4n + i` is the pulley radius of cable i + 1) of the parameters in the set,
    /// in increasing order, for a robot of `cable_count` cables.
    pub fn columns(self, cable_count: usize) -> Vec<usize> {
        if self == ParameterSet::PulleyRadius {
            return (PER_CABLE * cable_count..(PER_CABLE + 1) * cable_count).collect();
        }
        let components = self.components();
        (0..cable_count)
            .flat_map(|cable| components.iter().map(move |k| PER_CABLE * cable + k))
            .collect()
    }

    /// Checks that `robot` has the parameters of the set: [`ParameterSet::PulleyRadius`] needs
    /// a robot with a pulley on at least one cable ([`Error::NoPulleys`] otherwise).
    pub fn check_for(self, robot: &Robot) -> Result<()> {
        if self == ParameterSet::PulleyRadius && !robot.has_pulleys() {
            return Err(Error::NoPulleys { set: self.name() });
        }
        Ok(())
    }
}

impl fmt::Display for ParameterSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ParameterSet {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        ParameterSet::EVERY
            .into_iter()
            .find(|set| set.name() == s)
            .ok_or_else(|| Error::UnknownParameterSet {
                name: s.to_owned(),
                expected: ParameterSet::NAMES,
            })
    }
}

/// The norm that bounds the parameter errors in the sensitivity index (eq. 10,
/// `sigma = max_{|dp|_C <= 1} |dP|_2`); the position error is always measured by its 2-norm,
/// in metres.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::Norm;
///
/// assert_eq!("inf".parse::<Norm>()?, Norm::Infinity);
/// assert_eq!(Norm::Two.name(), "2");
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Norm {
    /// `C = infinity`, the paper's choice: every parameter is off by at most its bound,
    /// independently of the others (a box of errors).
    Infinity,
    /// `C = 2`: the errors' 2-norm is at most one (a ball of errors); the index is the largest
    /// singular value of the Jacobian.
    Two,
}

impl Norm {
    /// Both norms, the paper's first.
    pub const ALL: [Norm; 2] = [Norm::Infinity, Norm::Two];

    const NAMES: &'static str = "inf, 2";

    /// The norm's name in the CLI and in reports: "inf" or "2".
    pub fn name(self) -> &'static str {
        match self {
            Norm::Infinity => "inf",
            Norm::Two => "2",
        }
    }

    /// The norm in words for a title: "inf-norm" or "2-norm".
    pub fn description(self) -> &'static str {
        match self {
            Norm::Infinity => "inf-norm",
            Norm::Two => "2-norm",
        }
    }
}

/// Serialised as its [`ParameterSet::name`].
impl serde::Serialize for ParameterSet {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// Serialised as its [`Norm::name`].
impl serde::Serialize for Norm {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl fmt::Display for Norm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Norm {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Norm::ALL
            .into_iter()
            .find(|norm| norm.name() == s)
            .ok_or_else(|| Error::UnknownNorm {
                name: s.to_owned(),
                expected: Norm::NAMES,
            })
    }
}
