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
//! min_tension = 1.0           # optional, N: the least tension that keeps it taut; default 1
//! max_tension = 500.0         # optional, N: what the winch is rated for; default no limit
//! ea = 2e5                    # optional, N: axial stiffness; default inextensible
//! mass_per_length = 0.015     # optional, kg/m (or `weight`, N/m); default weightless
//!
//! [cables.pulley]             # optional: a swivelling pulley at the anchor (dscr::winch)
//! radius = 0.03               # m
//! axis = [0.0, 0.0, 1.0]      # the cable's direction along the swivel axis as it arrives
//!
//! [cables.spool]              # optional: motor angles to length (dscr::winch)
//! radius = 0.03               # m, at motor angle 0
//! reference_length = 5.385    # m: the cable's length at motor angle 0
//! buildup = 1.6e-5            # optional, m (line area / (pi spool width)); default 0
//! gear_ratio = 1.0            # optional: motor turns per spool turn; default 1
//! mechanical_advantage = 1.0  # optional: line wound per metre of length change; default 1
//!
//! [platform]                  # optional: the end effector as a point mass, for the statics
//! mass = 2.0                  # kg
//! gravity = 9.81              # optional, m/s^2 along -z; default 9.81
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
use crate::physical::{CableMaterial, LineWeight, Platform, STANDARD_GRAVITY, TensionLimits};
use crate::robot::{Cable, Robot, Workspace};
use crate::winch::{Pulley, Spool};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileIn {
    name: Option<String>,
    #[serde(default)]
    cables: Vec<Spanned<CableIn>>,
    platform: Option<Spanned<PlatformIn>>,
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
    min_tension: Option<Spanned<f64>>,
    max_tension: Option<Spanned<f64>>,
    ea: Option<Spanned<f64>>,
    weight: Option<Spanned<f64>>,
    mass_per_length: Option<Spanned<f64>>,
    pulley: Option<Spanned<PulleyIn>>,
    spool: Option<Spanned<SpoolIn>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlatformIn {
    mass: Spanned<f64>,
    gravity: Option<Spanned<f64>>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct PulleyIn {
    radius: f64,
    axis: Vec<f64>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct SpoolIn {
    radius: f64,
    reference_length: f64,
    #[serde(default)]
    buildup: f64,
    #[serde(default = "one")]
    gear_ratio: f64,
    #[serde(default = "one")]
    mechanical_advantage: f64,
}

fn one() -> f64 {
    1.0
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
    platform: Option<PlatformOut>,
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
    #[serde(skip_serializing_if = "Option::is_none")]
    min_tension: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_tension: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ea: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    weight: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mass_per_length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pulley: Option<PulleyIn>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spool: Option<SpoolIn>,
}

#[derive(Serialize)]
struct PlatformOut {
    mass: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    gravity: Option<f64>,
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

/// A fault of a cable's value, at the span of its key's value.
type AtValue = (std::ops::Range<usize>, Error);

/// The tension limits of a `[[cables]]` table (N), the defaults where it gives none.
fn tension_limits(c: &CableIn) -> std::result::Result<TensionLimits, AtValue> {
    let value =
        |v: &Option<Spanned<f64>>, default: f64| v.as_ref().map_or(default, |v| *v.get_ref());
    let min = value(&c.min_tension, TensionLimits::DEFAULT.min());
    let max = value(&c.max_tension, TensionLimits::DEFAULT.max());
    TensionLimits::new(min, max).map_err(|e| {
        // A bad maximum, or a minimum above it, is at max_tension when the file gives it.
        let at_max = matches!(
            e,
            Error::InvalidQuantity {
                key: "max_tension",
                ..
            }
        ) || (matches!(e, Error::TensionLimitsOrder { .. })
            && c.min_tension.is_none());
        let key = if at_max {
            &c.max_tension
        } else {
            &c.min_tension
        };
        (key.as_ref().map_or(0..0, Spanned::span), e)
    })
}

/// The material of a `[[cables]]` table: its `ea` and its `weight` or `mass_per_length`.
fn material(c: &CableIn) -> std::result::Result<CableMaterial, AtValue> {
    let mut material = CableMaterial::default();
    if let Some(ea) = &c.ea {
        material = material
            .with_ea(*ea.get_ref())
            .map_err(|e| (ea.span(), e))?;
    }
    match (&c.weight, &c.mass_per_length) {
        (Some(_), Some(mass)) => Err((
            mass.span(),
            Error::ConflictingKeys {
                first: "weight (N per metre)",
                second: "mass_per_length (kg per metre)",
            },
        )),
        (Some(w), None) => material
            .with_weight(*w.get_ref())
            .map_err(|e| (w.span(), e)),
        (None, Some(m)) => material
            .with_mass_per_length(*m.get_ref())
            .map_err(|e| (m.span(), e)),
        (None, None) => Ok(material),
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
            let of_cable = |span: std::ops::Range<usize>, e: Error| {
                located(text, span, Error::of_cable(i + 1)(e))
            };
            cable = cable
                .with_tension_limits(tension_limits(c).map_err(|(span, e)| of_cable(span, e))?)
                .with_material(material(c).map_err(|(span, e)| of_cable(span, e))?);
            if let Some(pulley) = &c.pulley {
                let p = pulley.get_ref();
                let key = format!("cables[{}].pulley.axis (cable {})", i, i + 1);
                let axis = match p.axis.as_slice() {
                    &[x, y, z] => [x, y, z],
                    other => {
                        return Err(at(
                            text,
                            pulley.span(),
                            RobotFileError::CoordinateCount {
                                key,
                                found: other.len(),
                            },
                        ));
                    }
                };
                let pulley_model =
                    Pulley::new(p.radius, axis).map_err(|e| of_cable(pulley.span(), e))?;
                cable = cable.with_pulley(pulley_model);
            }
            if let Some(spool) = &c.spool {
                let sp = spool.get_ref();
                let model = Spool::new(sp.radius, sp.reference_length)
                    .and_then(|m| m.with_buildup(sp.buildup))
                    .and_then(|m| m.with_gear_ratio(sp.gear_ratio))
                    .and_then(|m| m.with_mechanical_advantage(sp.mechanical_advantage))
                    .map_err(|e| of_cable(spool.span(), e))?;
                cable = cable.with_spool(model);
            }
            cables.push(cable);
        }
        let cable_span = |cable: usize| {
            file.cables
                .get(cable.saturating_sub(1))
                .map_or(whole.clone(), |c| c.span())
        };
        let mut robot = Robot::without_spool_check(file.name.clone().unwrap_or_default(), cables)
            .map_err(|e| {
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
        // A spool's range fault is at its [cables.spool] table; any other at `otherwise`.
        let spool_located = |e: Error, otherwise: std::ops::Range<usize>| {
            let span = match &e {
                Error::Cable { cable, .. } => file
                    .cables
                    .get(cable.saturating_sub(1))
                    .and_then(|c| c.get_ref().spool.as_ref())
                    .map_or(otherwise, |s| s.span()),
                _ => otherwise,
            };
            located(text, span, e)
        };
        if let Some(p) = &file.platform {
            let p = p.get_ref();
            let mut platform =
                Platform::new(*p.mass.get_ref()).map_err(|e| located(text, p.mass.span(), e))?;
            if let Some(g) = &p.gravity {
                platform = platform
                    .with_gravity(*g.get_ref())
                    .map_err(|e| located(text, g.span(), e))?;
            }
            robot = robot.with_platform(platform);
        }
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
                .map_err(|e| spool_located(e, w.max.span()))?;
        }
        robot
            .check_spools()
            .map_err(|e| spool_located(e, whole.clone()))?;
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
                    min_tension: (c.tension_limits.min().to_bits()
                        != TensionLimits::DEFAULT.min().to_bits())
                    .then(|| c.tension_limits.min()),
                    max_tension: (c.tension_limits.max() != f64::INFINITY)
                        .then(|| c.tension_limits.max()),
                    ea: c.material.ea(),
                    weight: match c.material.line_weight() {
                        Some(LineWeight::PerMetre(w)) => Some(w),
                        _ => None,
                    },
                    mass_per_length: match c.material.line_weight() {
                        Some(LineWeight::MassPerMetre(m)) => Some(m),
                        _ => None,
                    },
                    pulley: c.pulley.map(|p| PulleyIn {
                        radius: p.radius(),
                        axis: p.given_axis().to_vec(),
                    }),
                    spool: c.spool.map(|s| SpoolIn {
                        radius: s.radius(),
                        reference_length: s.reference_length(),
                        buildup: s.buildup(),
                        gear_ratio: s.gear_ratio(),
                        mechanical_advantage: s.mechanical_advantage(),
                    }),
                })
                .collect(),
            platform: self.platform().map(|p| PlatformOut {
                mass: p.mass(),
                gravity: (p.gravity().to_bits() != STANDARD_GRAVITY.to_bits()).then(|| p.gravity()),
            }),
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
