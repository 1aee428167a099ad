//! The robot file: TOML text to [`Robot`] and back. The library reads and writes strings; the
//! binary reads and writes the files.
//!
//! ```toml
//! name = "ARAS-CAM"
//!
//! [[cables]]                  # cable i uses the i-th [[cables]] table
//! anchor = [-4.0, -3.0, 0.0]  # metres
//! length_offset = 0.0         # optional: encoder reading minus true length (m)
//! name = "south-west"         # optional label
//!
//! [uncertainty]               # optional
//! anchor_radius = 0.25        # each true anchor lies within this distance of its nominal one (m)
//! length_tolerance = 0.01     # how far readings may disagree beyond that (m)
//!
//! [home]                      # optional
//! position = [0.0, 0.0, -2.0]
//! lengths = [5.385, 5.385, 5.385, 5.385]   # readings at home, one per cable (m)
//!
//! [workspace]                 # optional box (m)
//! min = [-3.5, -2.5, -3.5]
//! max = [3.5, 2.5, -0.3]
//! ```

use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::error::{Error, Result, RobotFileError};
use crate::robot::{Cable, Robot, Workspace};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileIn {
    name: Option<String>,
    #[serde(default)]
    cables: Vec<Spanned<CableIn>>,
    uncertainty: Option<Spanned<UncertaintyIn>>,
    home: Option<Spanned<HomeIn>>,
    workspace: Option<Spanned<WorkspaceIn>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CableIn {
    anchor: Spanned<Vec<f64>>,
    length_offset: Option<Spanned<f64>>,
    name: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct UncertaintyIn {
    anchor_radius: Option<Spanned<f64>>,
    length_tolerance: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HomeIn {
    position: Spanned<Vec<f64>>,
    lengths: Spanned<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WorkspaceIn {
    min: Spanned<Vec<f64>>,
    max: Spanned<Vec<f64>>,
}

#[derive(Serialize)]
struct FileOut<'a> {
    name: &'a str,
    cables: Vec<CableOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    uncertainty: Option<UncertaintyOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    home: Option<HomeOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    workspace: Option<WorkspaceOut>,
}

#[derive(Serialize)]
struct CableOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<&'a str>,
    anchor: [f64; 3],
    length_offset: f64,
}

#[derive(Serialize)]
struct UncertaintyOut {
    #[serde(skip_serializing_if = "Option::is_none")]
    anchor_radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    length_tolerance: Option<f64>,
}

#[derive(Serialize)]
struct HomeOut<'a> {
    position: [f64; 3],
    lengths: &'a [f64],
}

#[derive(Serialize)]
struct WorkspaceOut {
    min: [f64; 3],
    max: [f64; 3],
}

/// Line and column (from 1) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// What is wrong at `span` of `text`, with its line and column.
fn at(text: &str, span: std::ops::Range<usize>, problem: RobotFileError) -> Error {
    let (line, column) = line_column(text, span.start);
    Error::RobotFile {
        line,
        column,
        source: Box::new(problem),
    }
}

/// Attaches the location of `span` in `text` to a validation error.
fn located(text: &str, span: std::ops::Range<usize>, error: Error) -> Error {
    at(text, span, RobotFileError::Invalid(Box::new(error)))
}

/// A coordinate triple `[x, y, z]` from a TOML array, or an error naming `key`.
fn triple(text: &str, key: &str, value: &Spanned<Vec<f64>>) -> Result<[f64; 3]> {
    match value.get_ref().as_slice() {
        &[x, y, z] => Ok([x, y, z]),
        other => Err(at(
            text,
            value.span(),
            RobotFileError::CoordinateCount {
                key: key.to_owned(),
                found: other.len(),
            },
        )),
    }
}

impl Robot {
    /// Reads a robot from the text of a robot file (format in the module docs of
    /// [`robot_file`](crate::robot_file) and `docs/robot-file.md`).
    ///
    /// Every error ([`Error::RobotFile`], with the fault as its source, except the faults of
    /// the cables as a whole) names its line and column and the key, cable or value at fault: TOML
    /// syntax, unknown keys (a typo is never ignored), values of the wrong kind, and every
    /// check of [`Robot::new`] and its setters.
    ///
    /// # Example
    ///
    /// ```
    /// let text = r#"
    /// name = "tripod"
    /// [[cables]]
    /// anchor = [0.0, 0.0, 2.0]
    /// [[cables]]
    /// anchor = [2.0, 0.0, 2.0]
    /// [[cables]]
    /// anchor = [1.0, 2.0, 2.0]
    /// "#;
    /// let robot = dscr::Robot::from_toml_str(text)?;
    /// assert_eq!(robot.cable_count(), 3);
    ///
    /// let typo = text.replace("anchor = [1.0", "anchr = [1.0");
    /// let error = dscr::Robot::from_toml_str(&typo).unwrap_err();
    /// // Where (the error), then what is wrong there (its source).
    /// let problem = std::error::Error::source(&error).expect("what is wrong there");
    /// assert!(format!("{error}: {problem}").contains("unknown field `anchr`"));
    /// # Ok::<(), dscr::Error>(())
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Robot> {
        let file: FileIn = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map_or((0, 0), |s| line_column(text, s.start));
            Error::RobotFile {
                line,
                column,
                source: Box::new(RobotFileError::Toml(e)),
            }
        })?;
        let whole = 0..0;
        let mut cables = Vec::with_capacity(file.cables.len());
        for (i, entry) in file.cables.iter().enumerate() {
            let c = entry.get_ref();
            let key = format!("cables[{}].anchor (cable {})", i, i + 1);
            let mut cable = Cable::new(triple(text, &key, &c.anchor)?);
            if let Some(offset) = &c.length_offset {
                cable = cable.with_length_offset(*offset.get_ref());
            }
            if let Some(name) = &c.name {
                cable = cable.with_name(name.clone());
            }
            cables.push(cable);
        }
        let cable_span = |cable: usize| {
            file.cables
                .get(cable.saturating_sub(1))
                .map_or(whole.clone(), |c| c.span())
        };
        let mut robot = Robot::new(file.name.clone().unwrap_or_default(), cables).map_err(|e| {
            let span = match &e {
                Error::NonFiniteAnchor { cable, .. }
                | Error::AnchorTooLarge { cable, .. }
                | Error::NonFiniteLengthOffset { cable, .. } => cable_span(*cable),
                Error::DuplicateAnchors { second, .. } => cable_span(*second),
                _ => whole.clone(),
            };
            // A fault of the cables as a whole (too few, all on one line) has no one place.
            if span == whole {
                e
            } else {
                located(text, span, e)
            }
        })?;
        if let Some(u) = &file.uncertainty {
            if let Some(r) = &u.get_ref().anchor_radius {
                robot = robot
                    .with_anchor_radius(*r.get_ref())
                    .map_err(|e| located(text, r.span(), e))?;
            }
            if let Some(t) = &u.get_ref().length_tolerance {
                robot = robot
                    .with_length_tolerance(*t.get_ref())
                    .map_err(|e| located(text, t.span(), e))?;
            }
        }
        if let Some(home) = &file.home {
            let h = home.get_ref();
            let position = triple(text, "home.position", &h.position)?;
            robot = robot
                .with_home(position, h.lengths.get_ref().clone())
                .map_err(|e| {
                    let span = match e {
                        Error::NonFinitePosition { .. } | Error::OutOfRange { .. } => {
                            h.position.span()
                        }
                        _ => h.lengths.span(),
                    };
                    located(text, span, e)
                })?;
        }
        if let Some(ws) = &file.workspace {
            let w = ws.get_ref();
            let min = triple(text, "workspace.min", &w.min)?;
            let max = triple(text, "workspace.max", &w.max)?;
            let workspace = Workspace::new(min, max).map_err(|e| located(text, ws.span(), e))?;
            robot = robot
                .with_workspace(workspace)
                .map_err(|e| located(text, w.max.span(), e))?;
        }
        Ok(robot)
    }

    /// The robot as robot-file text; [`Robot::from_toml_str`] reads it back to an equal robot
    /// (every float is written with round-trip precision).
    pub fn to_toml_string(&self) -> String {
        let file = FileOut {
            name: self.name(),
            cables: self
                .cables()
                .iter()
                .map(|c| CableOut {
                    name: c.name.as_deref(),
                    anchor: c.anchor.into(),
                    length_offset: c.length_offset,
                })
                .collect(),
            uncertainty: (self.anchor_radius().is_some() || self.length_tolerance().is_some())
                .then(|| UncertaintyOut {
                    anchor_radius: self.anchor_radius(),
                    length_tolerance: self.length_tolerance(),
                }),
            home: self.home().map(|h| HomeOut {
                position: h.position.into(),
                lengths: &h.cable_lengths,
            }),
            workspace: self.workspace().map(|w| WorkspaceOut {
                min: w.min.into(),
                max: w.max.into(),
            }),
        };
        let body = toml::to_string(&file).unwrap_or_default();
        format!("# dscr robot file: lengths in metres, z up, cable i runs from anchor i\n{body}")
    }
}
