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
use crate::robot_io;

mod plan;
mod report;

pub use plan::plan;
use report::{Row, poor_fit, row, row_list};

/// The validated settings of one calibration.
pub struct Settings {
    pub estimate_offsets: bool,
    pub length_noise: f64,
    pub huber: Option<f64>,
    pub json: bool,
}

pub fn run(
    robot: &dscr::Robot,
    log: &Path,
    settings: &Settings,
    output: Option<&Path>,
) -> Result<Outcome> {
    let source = log.display().to_string();
    let options = options(settings, &source)?;
    output::check_not_input(("--input", Some(log)), ("--output", output))?;
    // Created before the work, so that an output that cannot be written stops it at once.
    let file = output.map(AtomicFile::create).transpose()?;
    let (measurements, rows) = read_log(robot, log)?;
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
fn options(settings: &Settings, source: &str) -> Result<CalibrationOptions> {
    let flagged = |flag, built: dscr::Result<CalibrationOptions>| match built {
        Err(error @ dscr::Error::OutOfRangeSetting { .. }) => args::option(flag, Err(error)),
        built => built.map_err(|error| calibration_error(error, &[], source)),
    };
    let options = CalibrationOptions::default().with_estimate_offsets(settings.estimate_offsets);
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

/// The log: readings l1..ln per row, and x,y,z where known; with each pose's row and line.
fn read_log(robot: &dscr::Robot, log: &Path) -> Result<(Vec<Measurement>, Vec<Place>)> {
    let needed = super::length_columns(robot.cable_count());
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
        let checked = |k: usize, name: &str| {
            let value = row.value(k, name)?;
            if !value.is_finite() {
                return Err(row.error(format!("{name} = {value} is not finite")));
            }
            if value.abs() > dscr::MAX_MAGNITUDE {
                return Err(row.error(format!(
                    "{name} = {value:e} m is too large: dscr computes with coordinates and lengths up to {:e} m",
                    dscr::MAX_MAGNITUDE
                )));
            }
            Ok(value)
        };
        let mut readings = Vec::with_capacity(lengths.len());
        for (&k, name) in lengths.iter().zip(&needed) {
            readings.push(checked(k, name)?);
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
                    p[axis] = checked(k, name)?;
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
