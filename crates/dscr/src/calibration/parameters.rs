//! The robot's parameters in a calibration (anchor coordinates, length offsets, pulley and
//! spool radii) by name, their order in the fit ([`Layout`]), and a direction in them in words.

/// One parameter of the calibrated robot. Serialises as its name (`anchor 2 z`, `offset 3`,
/// `pulley radius 2`, `spool radius 3`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Parameter {
    /// A coordinate of an anchor (m).
    Anchor {
        /// Cable number, from 1.
        cable: usize,
        /// Coordinate: 0 for x, 1 for y, 2 for z.
        axis: usize,
    },
    /// A cable's length offset (m).
    Offset {
        /// Cable number, from 1.
        cable: usize,
    },
    /// The radius of a cable's pulley (m).
    PulleyRadius {
        /// Cable number, from 1.
        cable: usize,
    },
    /// The radius r0 of a cable's spool at motor angle 0 (m).
    SpoolRadius {
        /// Cable number, from 1.
        cable: usize,
    },
}

/// Where each estimated parameter sits in the fit's parameter vector: the 3n anchor
/// coordinates (x, y, z of cable 1, then cable 2, ...), then the n offsets when estimated,
/// then the pulley radii of the cables that have a pulley when estimated, then the spool
/// radii when estimated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Layout {
    /// Number of cables n.
    pub n: usize,
    /// Column of each cable's offset, when offsets are estimated.
    pub offsets: Vec<Option<usize>>,
    /// Column of each cable's pulley radius, when estimated and the cable has a pulley.
    pub pulley_radii: Vec<Option<usize>>,
    /// Column of each cable's spool radius, when estimated.
    pub spool_radii: Vec<Option<usize>>,
    /// Number of parameters.
    pub count: usize,
}

impl Layout {
    /// The layout for `n` cables: offsets when `offsets`, a pulley radius for each cable
    /// whose entry of `pulleys` is true, a spool radius for each whose entry of `spools` is.
    pub fn new(n: usize, offsets: bool, pulleys: &[bool], spools: &[bool]) -> Self {
        let mut count = 3 * n;
        let mut columns = |estimated: &dyn Fn(usize) -> bool| -> Vec<Option<usize>> {
            (0..n)
                .map(|i| {
                    estimated(i).then(|| {
                        count += 1;
                        count - 1
                    })
                })
                .collect()
        };
        let offsets = columns(&|_| offsets);
        let pulley_radii = columns(&|i| pulleys.get(i).copied().unwrap_or(false));
        let spool_radii = columns(&|i| spools.get(i).copied().unwrap_or(false));
        Self {
            n,
            offsets,
            pulley_radii,
            spool_radii,
            count,
        }
    }

    /// Whether the offsets are estimated.
    pub fn estimates_offsets(&self) -> bool {
        self.offsets.iter().any(Option::is_some)
    }

    /// Whether any parameter beyond the anchors and offsets is estimated.
    pub fn estimates_radii(&self) -> bool {
        self.pulley_radii
            .iter()
            .chain(&self.spool_radii)
            .any(Option::is_some)
    }

    /// The parameter in column `index`.
    pub fn parameter(&self, index: usize) -> Parameter {
        let cable = |columns: &[Option<usize>]| {
            columns
                .iter()
                .position(|c| *c == Some(index))
                .map(|i| i + 1)
        };
        if let Some(cable) = cable(&self.pulley_radii) {
            Parameter::PulleyRadius { cable }
        } else if let Some(cable) = cable(&self.spool_radii) {
            Parameter::SpoolRadius { cable }
        } else {
            Parameter::at(index, self.n)
        }
    }
}

/// Share of the largest component at which a direction's component names its parameter.
pub(crate) const NAMED_SHARE: f64 = 0.3;

const AXES: [&str; 3] = ["x", "y", "z"];

/// A parameter's kind in words: singular, plural, and its coordinate (empty for an offset).
type Kind = (&'static str, &'static str, &'static str);

impl Parameter {
    /// The parameter at `index` in the order anchors (x, y, z of cable 1, then cable 2, ...)
    /// then offsets, for `n` cables.
    pub(crate) fn at(index: usize, n: usize) -> Self {
        if index < 3 * n {
            Parameter::Anchor {
                cable: index / 3 + 1,
                axis: index % 3,
            }
        } else {
            Parameter::Offset {
                cable: index - 3 * n + 1,
            }
        }
    }

    /// The word for its kind, singular and plural, and its coordinate (empty for an offset).
    fn kind(&self) -> Kind {
        match self {
            Parameter::Anchor { axis, .. } => {
                ("anchor", "anchors", AXES.get(*axis).copied().unwrap_or("?"))
            }
            Parameter::Offset { .. } => ("offset", "offsets", ""),
            Parameter::PulleyRadius { .. } => ("pulley radius", "pulley radii", ""),
            Parameter::SpoolRadius { .. } => ("spool radius", "spool radii", ""),
        }
    }

    fn cable(&self) -> usize {
        match self {
            Parameter::Anchor { cable, .. }
            | Parameter::Offset { cable }
            | Parameter::PulleyRadius { cable }
            | Parameter::SpoolRadius { cable } => *cable,
        }
    }
}

impl std::fmt::Display for Parameter {
    /// `anchor 3 z`, `offset 2`, `pulley radius 1`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (word, _, axis) = self.kind();
        if axis.is_empty() {
            write!(f, "{word} {}", self.cable())
        } else {
            write!(f, "{word} {} {axis}", self.cable())
        }
    }
}

/// The parameters that `direction` (over the parameters of `layout`) moves most: components
/// of at least [`NAMED_SHARE`] times the largest.
pub(crate) fn named_parameters(direction: &[f64], layout: &Layout) -> Vec<Parameter> {
    let largest = direction.iter().map(|v| v.abs()).fold(0.0, f64::max);
    direction
        .iter()
        .enumerate()
        .filter(|(_, v)| largest > 0.0 && v.abs() >= NAMED_SHARE * largest)
        .map(|(j, _)| layout.parameter(j))
        .collect()
}

/// `parameters` in words, grouped by coordinate: "anchor 3 z", "anchors 1-3 z together with
/// offsets 1-3", "anchors 1, 2, 4 x".
pub fn describe(parameters: &[Parameter]) -> String {
    let mut groups: Vec<(Kind, Vec<usize>)> = Vec::new();
    for p in parameters {
        let kind = p.kind();
        match groups.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, cables)) => cables.push(p.cable()),
            None => groups.push((kind, vec![p.cable()])),
        }
    }
    // Anchors by coordinate, then offsets, pulley radii, spool radii.
    let rank = |word: &str| {
        ["anchor", "offset", "pulley radius", "spool radius"]
            .iter()
            .position(|w| *w == word)
    };
    groups.sort_by_key(|((word, _, axis), _)| (rank(word), *axis));
    let words: Vec<String> = groups
        .into_iter()
        .map(|((singular, plural, axis), mut cables)| {
            cables.sort_unstable();
            cables.dedup();
            let word = if cables.len() == 1 { singular } else { plural };
            let numbers = number_list(&cables);
            if axis.is_empty() {
                format!("{word} {numbers}")
            } else {
                format!("{word} {numbers} {axis}")
            }
        })
        .collect();
    if words.is_empty() {
        "no parameter".to_owned()
    } else {
        words.join(" together with ")
    }
}

/// Sorted numbers as "1-3" when consecutive (three or more), else "1, 2, 4".
fn number_list(numbers: &[usize]) -> String {
    let consecutive = numbers
        .windows(2)
        .all(|w| matches!(w, [a, b] if *b == a + 1));
    match (numbers.first(), numbers.last()) {
        (Some(first), Some(last)) if consecutive && numbers.len() >= 3 => {
            format!("{first}-{last}")
        }
        _ => numbers
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

impl serde::Serialize for Parameter {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_and_groups_read_as_words() {
        let n = 4;
        assert_eq!(Parameter::at(8, n).to_string(), "anchor 3 z");
        assert_eq!(Parameter::at(13, n).to_string(), "offset 2");
        let heights_and_offsets: Vec<Parameter> = [2, 5, 8, 12, 13, 14]
            .iter()
            .map(|&j| Parameter::at(j, n))
            .collect();
        assert_eq!(
            describe(&heights_and_offsets),
            "anchors 1-3 z together with offsets 1-3"
        );
        let scattered: Vec<Parameter> =
            [0, 3, 9, 11].iter().map(|&j| Parameter::at(j, n)).collect();
        assert_eq!(
            describe(&scattered),
            "anchors 1, 2, 4 x together with anchor 4 z"
        );
        let pair: Vec<Parameter> = [15, 2].iter().map(|&j| Parameter::at(j, n)).collect();
        assert_eq!(describe(&pair), "anchor 1 z together with offset 4");
        assert_eq!(describe(&[]), "no parameter");
    }

    #[test]
    fn radii_follow_the_offsets_in_the_layout_and_in_words() {
        // Pulleys on cables 1 and 3 of 3, spools on all three, offsets estimated.
        let layout = Layout::new(3, true, &[true, false, true], &[true; 3]);
        assert_eq!(layout.count, 9 + 3 + 2 + 3);
        assert_eq!(layout.pulley_radii, [Some(12), None, Some(13)]);
        assert_eq!(layout.parameter(13).to_string(), "pulley radius 3");
        assert_eq!(layout.parameter(15).to_string(), "spool radius 2");
        assert_eq!(layout.parameter(10).to_string(), "offset 2");
        let pair = [layout.parameter(15), layout.parameter(10)];
        assert_eq!(describe(&pair), "offset 2 together with spool radius 2");
        let radii = [
            layout.parameter(12),
            layout.parameter(13),
            layout.parameter(2),
        ];
        assert_eq!(
            describe(&radii),
            "anchor 1 z together with pulley radii 1, 3"
        );
    }

    #[test]
    fn a_direction_names_its_large_components() {
        // Components 0.5, -0.5, 0.1 and 0.2 of 0.5: the 0.1 (0.2 of the largest) is left out.
        let direction = [0.5, 0.0, 0.0, -0.5, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0];
        assert_eq!(
            named_parameters(&direction, &Layout::new(3, true, &[], &[])),
            [
                Parameter::at(0, 3),
                Parameter::at(3, 3),
                Parameter::Offset { cable: 2 }
            ]
        );
        assert!(named_parameters(&[0.0; 9], &Layout::new(3, false, &[], &[])).is_empty());
    }
}
