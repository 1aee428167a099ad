//! `dscr calibrate`: the anchors and encoder offsets from the robot's own cable lengths.

use std::io::Write;
use std::path::Path;

use anyhow::{Result, bail};
use dscr::calibration::{
    self, Calibration, CalibrationOptions, FitVerdict, FrameMotion, FramePrior, Loss, Measurement,
    ModelFit, WeakDirection,
};
use nalgebra::Vector3;
use serde_json::json;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::csv_line::{FileRows, Place};
use crate::number;
use crate::output::{self, AtomicFile};
use crate::robot_io;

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
    args::check(
        "--length-noise",
        settings.length_noise,
        Rule::Positive("standard deviation"),
    )?;
    let loss = match settings.huber {
        None => Loss::Squared,
        Some(k) => Loss::Huber(args::check("--huber", k, Rule::Positive("threshold"))?),
    };
    output::check_not_input(("--input", Some(log)), ("--output", output))?;
    // Created before the work, so that an output that cannot be written stops it at once.
    let file = output.map(AtomicFile::create).transpose()?;
    let source = log.display().to_string();
    let (measurements, rows) = read_log(robot, log)?;
    let options = CalibrationOptions {
        length_noise: settings.length_noise,
        estimate_offsets: settings.estimate_offsets,
        loss,
        ..CalibrationOptions::default()
    };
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
        let value = report_json(&result, &rows);
        writeln!(out, "{}", serde_json::to_string(&value)?)?;
    } else {
        writeln!(
            out,
            "calibrated {} from {} of {}",
            robot_io::name(robot).unwrap_or("the robot"),
            number::count(measurements.len(), "pose"),
            log.display()
        )?;
        write_report(&mut out, robot, &result, &rows, settings)?;
        if let Some(path) = output {
            writeln!(out, "wrote {}", path.display())?;
        }
    }
    out.flush()?;
    Ok(Outcome::Success)
}

/// Where a measurement came from in the log: its data row (from 1) and its line in the file,
/// shown as `row N (line M)` as every command numbers rows.
type Row = Place;

/// Measurement `k` (from 0) of the log as `row N (line M)`.
fn row(rows: &[Row], k: usize) -> String {
    rows.get(k)
        .map_or_else(|| format!("measurement {}", k + 1), ToString::to_string)
}

/// Rows shown by name in a list of outliers before the rest are only counted.
const LISTED_ROWS: usize = 10;

/// Measurements `indices` (from 0) as `row N (line M), ...`, at most [`LISTED_ROWS`] of them.
fn row_list(rows: &[Row], indices: &[usize]) -> String {
    let mut listed: Vec<String> = indices
        .iter()
        .take(LISTED_ROWS)
        .map(|&k| row(rows, k))
        .collect();
    if indices.len() > LISTED_ROWS {
        listed.push(format!("and {} more", indices.len() - LISTED_ROWS));
    }
    listed.join(", ")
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

/// The warning of a poor fit, in words.
fn poor_fit(fit: &ModelFit) -> String {
    format!(
        "the model does not fit the readings: chi-square {:.1} for {} degrees of freedom ({:.2} per degree of freedom, p = {:.1e} < 0.001); the standard deviations are widened by {:.2} (the square root of chi-square per degree of freedom), but an error the model lacks (cable stretch or sag, a wrong known position, a noise larger than --length-noise) can bias the anchors beyond them",
        fit.chi_square,
        fit.degrees_of_freedom,
        fit.chi_square_per_dof(),
        fit.p_value,
        fit.std_scale
    )
}

/// What the prior fixed of the frame, in words, known positions as rows of the log.
fn frame_words(frame: &FramePrior, rows: &[Row]) -> String {
    match frame {
        FramePrior::None => "the known positions fix the frame".to_owned(),
        FramePrior::RotationAboutLine { through, .. } => format!(
            "the known positions lie on one line (through {} and {}): the rotation about it (1 degree of freedom) comes from the nominal anchors, so the absolute placement is only as good as they are in that rotation",
            row(rows, through[0]),
            row(rows, through[1])
        ),
        FramePrior::RotationsAboutPoint { at } => format!(
            "one known position ({}): the 3 rotations about it come from the nominal anchors, so the absolute placement is only as good as they are in those rotations",
            row(rows, *at)
        ),
        FramePrior::RigidMotion => "no pose has a known position: the whole frame (3 translations and 3 rotations) comes from the nominal anchors, so the absolute placement is only as good as they are".to_owned(),
    }
}

/// A weak direction's line of the report.
fn weak_words(w: &WeakDirection) -> String {
    format!(
        "{} (std {:.3} mm; the prior's {:.3} mm)",
        w,
        w.std * 1e3,
        w.prior_std * 1e3
    )
}

/// The report as JSON: every field of the text report.
fn report_json(result: &Calibration, rows: &[Row]) -> serde_json::Value {
    let triple = |v: &Vector3<f64>| [v.x, v.y, v.z];
    let fit = &result.model_fit;
    let frame = &result.frame_prior;
    let (frame_rows, axis) = match frame {
        FramePrior::None | FramePrior::RigidMotion => (Vec::new(), None),
        FramePrior::RotationAboutLine { through, axis } => (through.to_vec(), Some(triple(axis))),
        FramePrior::RotationsAboutPoint { at } => (vec![*at], None),
    };
    let weak: Vec<serde_json::Value> = result
        .weak_directions
        .iter()
        .map(|w| {
            let motion = match &w.frame_motion {
                Some(FrameMotion::Rotation { axis, point }) => {
                    json!({"rotation_axis": triple(axis), "through": triple(point)})
                }
                Some(FrameMotion::Translation { along }) => json!({"translation": triple(along)}),
                None => serde_json::Value::Null,
            };
            json!({
                "std": w.std,
                "prior_std": w.prior_std,
                "parameters": w.parameters.iter().map(ToString::to_string).collect::<Vec<_>>(),
                "description": w.to_string(),
                "direction": w.direction,
                "frame_motion": motion,
            })
        })
        .collect();
    json!({
        "anchors": result.anchors.iter().map(triple).collect::<Vec<_>>(),
        "length_offsets": result.length_offsets,
        "anchor_std": result.anchor_std.iter().map(triple).collect::<Vec<_>>(),
        "offset_std": result.offset_std,
        "residual_rms": result.residual_rms,
        "iterations": result.iterations,
        "converged": result.converged,
        "chi_square": result.chi_square,
        "degrees_of_freedom": result.degrees_of_freedom,
        "model_fit": {
            "chi_square": fit.chi_square,
            "degrees_of_freedom": fit.degrees_of_freedom,
            "chi_square_per_dof": fit.chi_square_per_dof(),
            "p_value": fit.p_value,
            "verdict": fit.verdict.name(),
            "std_scale": fit.std_scale,
        },
        "smallest_singular_value": result.smallest_singular_value,
        "condition_number": result.condition_number,
        "weak_directions": weak,
        "outliers": result.outliers.iter().map(|&k| rows.get(k).map_or(k + 1, |r| r.row)).collect::<Vec<_>>(),
        "outlier_lines": result.outliers.iter().filter_map(|&k| rows.get(k).map(|r| r.line)).collect::<Vec<_>>(),
        "frame_from_prior": result.frame_from_prior,
        "frame_prior": {
            "degrees_of_freedom": frame.degrees_of_freedom(),
            "translations": frame.translations(),
            "rotations": frame.rotations(),
            "known_rows": frame_rows.iter().map(|&k| rows.get(k).map_or(k + 1, |r| r.row)).collect::<Vec<_>>(),
            "axis": axis,
            "description": frame_words(frame, rows),
        },
    })
}

/// The text report after its first line.
fn write_report(
    out: &mut impl Write,
    robot: &dscr::Robot,
    result: &Calibration,
    rows: &[Row],
    settings: &Settings,
) -> Result<()> {
    let fit = &result.model_fit;
    writeln!(
        out,
        "{:<6} {:>34} {:>30} {:>12}",
        "cable", "anchor (m)", "std (mm)", "moved (mm)"
    )?;
    for (i, ((a, s), nominal)) in result
        .anchors
        .iter()
        .zip(&result.anchor_std)
        .zip(robot.anchors())
        .enumerate()
    {
        writeln!(
            out,
            "{:<6} ({:>10.4}, {:>10.4}, {:>10.4}) ({:>8.3}, {:>8.3}, {:>8.3}) {:>12.3}",
            i + 1,
            a.x,
            a.y,
            a.z,
            s.x * 1e3,
            s.y * 1e3,
            s.z * 1e3,
            (a - nominal).norm() * 1e3
        )?;
    }
    if settings.estimate_offsets {
        for (i, (o, s)) in result
            .length_offsets
            .iter()
            .zip(&result.offset_std)
            .enumerate()
        {
            writeln!(
                out,
                "offset {}: {} m (std {:.3} mm)",
                i + 1,
                number::format(*o),
                s * 1e3
            )?;
        }
    }
    if fit.std_scale > 1.0 {
        writeln!(
            out,
            "the standard deviations are widened by {:.2}: the model does not fit the readings (see the warning)",
            fit.std_scale
        )?;
    }
    writeln!(
        out,
        "residual RMS {:.4} mm; chi-square {:.1} for {} degrees of freedom; {} iterations, {}",
        result.residual_rms * 1e3,
        result.chi_square,
        result.degrees_of_freedom,
        result.iterations,
        if result.converged {
            "converged"
        } else {
            "NOT converged"
        }
    )?;
    writeln!(
        out,
        "model fit: {} (readings' chi-square {:.1} for {} degrees of freedom{}, {:.2} per degree of freedom, p = {})",
        fit.verdict.name(),
        fit.chi_square,
        fit.degrees_of_freedom,
        if settings.huber.is_some() {
            ", Huber, outlier poses left out"
        } else {
            ""
        },
        fit.chi_square_per_dof(),
        if fit.p_value.is_finite() {
            format!("{:.2e}", fit.p_value)
        } else {
            "not testable".to_owned()
        }
    )?;
    writeln!(
        out,
        "observability: smallest singular value {:.4e}, condition number {:.4e}; {}",
        result.smallest_singular_value,
        result.condition_number,
        match result.weak_directions.len() {
            0 => "no direction uncertain beyond 10 times the reading noise".to_owned(),
            1 => "1 direction uncertain beyond 10 times the reading noise:".to_owned(),
            count => format!("{count} directions uncertain beyond 10 times the reading noise:"),
        }
    )?;
    for w in &result.weak_directions {
        writeln!(out, "  weakly determined: {}", weak_words(w))?;
    }
    if !result.outliers.is_empty() {
        writeln!(out, "outlier poses: {}", row_list(rows, &result.outliers))?;
    }
    writeln!(out, "frame: {}", frame_words(&result.frame_prior, rows))?;
    Ok(())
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

/// `--plan K`: the poses to drive to, as CSV x,y,z,reference (1 for the reference marks);
/// the plan's predicted accuracy on stderr.
pub fn plan(
    robot: &dscr::Robot,
    count: usize,
    marks: usize,
    estimate_offsets: bool,
    output: Option<&Path>,
) -> Result<Outcome> {
    args::check("--plan", count as f64, Rule::AtLeast(1.0))?;
    if marks > count {
        bail!(
            "--marks must be at most --plan {count}: the marks are some of the poses (got {marks})"
        );
    }
    let file = output.map(AtomicFile::create).transpose()?;
    let plan = calibration::plan_calibration(robot, count, marks, estimate_offsets)?;
    let mut text = String::from("x,y,z,reference\n");
    for (k, p) in plan.poses.iter().enumerate() {
        text += &format!(
            "{},{},{},{}\n",
            number::format(p.x),
            number::format(p.y),
            number::format(p.z),
            u8::from(plan.marks.contains(&k))
        );
    }
    eprintln!(
        "planned {}, {} of them reference marks (reference = 1: measure their position and fill x,y,z in the log)",
        number::count(plan.poses.len(), "pose"),
        plan.marks.len()
    );
    eprintln!(
        "predicted FK error from the calibration's uncertainty: {:.2} times the error the length noise alone causes (RMS over the workspace, first order{})",
        plan.predicted_fk_ratio,
        if plan.marks.len() < 3 {
            "; with fewer than 3 marks the frame comes from the nominal anchors"
        } else {
            ""
        }
    );
    match file {
        Some(file) => output::commit_with(file, text.as_bytes())?,
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())?;
            out.flush()?;
        }
    }
    Ok(Outcome::Success)
}
