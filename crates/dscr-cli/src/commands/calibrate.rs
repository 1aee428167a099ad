//! `dscr calibrate`: the anchors and encoder offsets from the robot's own cable lengths.

use std::io::Write;
use std::path::Path;

use anyhow::{Result, bail};
use dscr::calibration::{self, CalibrationOptions, FitVerdict, Loss, Measurement};
use nalgebra::Vector3;

use crate::Outcome;
use crate::args;
use crate::csv_line::{FileRows, Place};
use crate::number;
use crate::output::{self, AtomicFile};
use crate::readings::Kind;
use crate::robot_io;

mod plan;
mod report;

pub use plan::plan;
use report::{Row, poor_fit, row, row_list};

/// The validated settings of one calibration.
pub struct Settings {
    pub estimate_offsets: bool,
    pub estimate_pulley_radius: bool,
    pub estimate_spool_radius: bool,
    pub length_noise: f64,
    pub huber: Option<f64>,
    pub json: bool,
}

impl Settings {
    /// The settings of `--estimate-offsets`, `--estimate LIST` and the rest.
    pub fn new(
        estimate_offsets: bool,
        estimate: &[args::Estimate],
        length_noise: f64,
        huber: Option<f64>,
        json: bool,
    ) -> Self {
        Self {
            estimate_offsets: estimate_offsets || estimate.contains(&args::Estimate::Offsets),
            estimate_pulley_radius: estimate.contains(&args::Estimate::PulleyRadius),
            estimate_spool_radius: estimate.contains(&args::Estimate::SpoolRadius),
            length_noise,
            huber,
            json,
        }
    }

    /// The library's estimation settings, for readings that are motor angles when
    /// `motor_angles`.
    pub(super) fn estimates(&self, motor_angles: bool) -> CalibrationOptions {
        CalibrationOptions::default()
            .with_estimate_offsets(self.estimate_offsets)
            .with_estimate_pulley_radius(self.estimate_pulley_radius)
            .with_estimate_spool_radius(self.estimate_spool_radius)
            .with_motor_angles(motor_angles)
    }
}

pub fn run(
    robot: &dscr::Robot,
    log: &Path,
    settings: &Settings,
    output: Option<&Path>,
) -> Result<Outcome> {
    let source = log.display().to_string();
    let kind = readings_kind(robot, log)?;
    let options = options(settings, kind, &source)?;
    output::check_not_input(("--input", Some(log)), ("--output", output))?;
    // Created before the work, so that an output that cannot be written stops it at once.
    let file = output.map(AtomicFile::create).transpose()?;
    let (measurements, rows) = read_log(robot, log, kind)?;
    let result = calibration::calibrate(robot, &measurements, &options)
        .map_err(|e| calibration_error(e, &rows, &source))?;
    if let Some(file) = file {
        output::commit_with(file, result.robot.to_toml_string().as_bytes())?;
    }
    if result.model_fit.verdict == FitVerdict::Poor {
        eprintln!("dscr: warning: {source}: {}", poor_fit(&result.model_fit));
    }
    let mut out = std::io::stdout().lock();
    if settings.json {
        writeln!(out, "{}", report::json(&result, &rows)?)?;
    } else {
        writeln!(
            out,
            "calibrated {} from {} of {}",
            robot_io::name(robot).unwrap_or("the robot"),
            number::count(measurements.len(), "pose"),
            log.display()
        )?;
        report::write(&mut out, robot, &result, &rows, settings)?;
        if let Some(path) = output {
            writeln!(out, "wrote {}", path.display())?;
        }
    }
    out.flush()?;
    Ok(Outcome::Success)
}

/// The library's options from `settings`, checked as they are built: a value out of its
/// range is said with its flag, any other refusal as a calibration error.
fn options(settings: &Settings, kind: Kind, source: &str) -> Result<CalibrationOptions> {
    let flagged = |flag, built: dscr::Result<CalibrationOptions>| match built {
        Err(error @ dscr::Error::OutOfRangeSetting { .. }) => args::option(flag, Err(error)),
        built => built.map_err(|error| calibration_error(error, &[], source)),
    };
    let options = settings.estimates(kind == Kind::MotorAngles);
    let options = flagged(
        "--length-noise",
        options.with_length_noise(settings.length_noise),
    )?;
    flagged(
        "--huber",
        options.with_loss(settings.huber.map_or(Loss::Squared, Loss::Huber)),
    )
}

/// A calibration error with its measurement as `row N (line M)` of the log; a failed fit
/// lists its outlier rows.
fn calibration_error(error: dscr::Error, rows: &[Row], source: &str) -> anyhow::Error {
    let message = error.to_string();
    if let dscr::Error::CalibrationFailed { outliers, .. } = &error
        && !outliers.is_empty()
    {
        return anyhow::anyhow!(
            "calibration from {source}: {message}; outlier poses: {}",
            row_list(rows, outliers)
        );
    }
    match error.measurement() {
        Some(k) => {
            let prefix = format!("measurement {}: ", k + 1);
            let detail = message.strip_prefix(&prefix).unwrap_or(&message);
            anyhow::anyhow!("calibration from {source}: {}: {detail}", row(rows, k))
        }
        None => anyhow::anyhow!("calibration from {source}: {message}"),
    }
}

/// What the readings of `log` are, from its header ([`Kind::of`]: motor angles when it has
/// any of the columns m1..mn, lengths otherwise; a header without either is left to the
/// reading of the log, which names the columns it needs). A header with both kinds, or motor
/// angles on a robot with a cable without a spool, is an error naming them.
fn readings_kind(robot: &dscr::Robot, log: &Path) -> Result<Kind> {
    let Ok(rows) = FileRows::open(log, "log", &[]) else {
        return Ok(Kind::Lengths);
    };
    Kind::of(robot, |name| rows.header.find(name).is_some())
        .map_err(|problem| anyhow::anyhow!("{}: {problem}", log.display()))
}

/// The log: readings l1..ln (or motor angles m1..mn, as `kind` says) per row, and x,y,z
/// where known; with each pose's row and line.
fn read_log(robot: &dscr::Robot, log: &Path, kind: Kind) -> Result<(Vec<Measurement>, Vec<Place>)> {
    let needed = kind.names(robot.cable_count());
    let unit = match kind {
        Kind::Lengths => "m",
        Kind::MotorAngles => "degrees",
    };
    let mut rows = FileRows::open(log, "log", &needed)?;
    let header = &rows.header;
    let lengths = header.columns(&log.display().to_string(), &needed)?;
    let position = match (header.find("x"), header.find("y"), header.find("z")) {
        (Some(x), Some(y), Some(z)) => Some([x, y, z]),
        (None, None, None) => None,
        _ => bail!(
            "{} has some but not all of the columns x, y, z",
            log.display()
        ),
    };
    let mut measurements = Vec::new();
    let mut places = Vec::new();
    while let Some(row) = rows.next_row()? {
        // Checked here, so that the message names the row and line of the file, not the
        // library's pose index.
        let checked = |k: usize, name: &str, unit: &str| {
            let value = row.value(k, name)?;
            if !value.is_finite() {
                return Err(row.error(format!("{name} = {value} is not finite")));
            }
            if value.abs() > dscr::MAX_MAGNITUDE {
                return Err(row.error(format!(
                    "{name} = {value:e} {unit} is too large: dscr computes with coordinates and lengths up to {:e} m",
                    dscr::MAX_MAGNITUDE
                )));
            }
            Ok(value)
        };
        let mut readings = Vec::with_capacity(lengths.len());
        for (&k, name) in lengths.iter().zip(&needed) {
            readings.push(checked(k, name, unit)?);
        }
        let known_position = match position {
            Some(cols)
                if cols
                    .iter()
                    .zip(["x", "y", "z"])
                    .any(|(&k, name)| row.text(k, name).is_ok_and(|t| !t.trim().is_empty())) =>
            {
                let mut p = Vector3::zeros();
                for (axis, (&k, name)) in cols.iter().zip(["x", "y", "z"]).enumerate() {
                    p[axis] = checked(k, name, "m")?;
                }
                Some(p)
            }
            _ => None,
        };
        measurements.push(Measurement {
            readings,
            known_position,
        });
        places.push(row.place());
    }
    if measurements.is_empty() {
        bail!("{} has no poses", log.display());
    }
    Ok((measurements, places))
}
