//! `dscr calibrate`: the anchors and encoder offsets from the robot's own cable lengths.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result, bail};
use dscr::calibration::{self, CalibrationOptions, Loss, Measurement};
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
    let (measurements, places) = read_log(robot, log)?;
    let options = CalibrationOptions {
        length_noise: settings.length_noise,
        estimate_offsets: settings.estimate_offsets,
        loss,
        ..CalibrationOptions::default()
    };
    let result = calibration::calibrate(robot, &measurements, &options)
        .with_context(|| format!("calibration from {}", log.display()))?;
    if let Some(file) = file {
        output::commit_with(file, result.robot.to_toml_string().as_bytes())?;
    }
    let mut out = std::io::stdout().lock();
    let triple = |v: &Vector3<f64>| [v.x, v.y, v.z];
    if settings.json {
        let value = json!({
            "anchors": result.anchors.iter().map(triple).collect::<Vec<_>>(),
            "length_offsets": result.length_offsets,
            "anchor_std": result.anchor_std.iter().map(triple).collect::<Vec<_>>(),
            "offset_std": result.offset_std,
            "residual_rms": result.residual_rms,
            "iterations": result.iterations,
            "converged": result.converged,
            "chi_square": result.chi_square,
            "degrees_of_freedom": result.degrees_of_freedom,
            "smallest_singular_value": result.smallest_singular_value,
            "condition_number": result.condition_number,
            "outliers": result.outliers.iter().map(|k| k + 1).collect::<Vec<_>>(),
            "frame_from_prior": result.frame_from_prior,
        });
        writeln!(out, "{}", serde_json::to_string(&value)?)?;
    } else {
        writeln!(
            out,
            "calibrated {} from {} of {}",
            robot_io::name(robot).unwrap_or("the robot"),
            number::count(measurements.len(), "pose"),
            log.display()
        )?;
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
            "observability: smallest singular value {:.4e}, condition number {:.4e}",
            result.smallest_singular_value, result.condition_number
        )?;
        if !result.outliers.is_empty() {
            let rows: Vec<String> = result
                .outliers
                .iter()
                .filter_map(|&k| places.get(k))
                .map(Place::to_string)
                .collect();
            writeln!(out, "outlier poses: {}", rows.join(", "))?;
        }
        if result.frame_from_prior {
            writeln!(
                out,
                "no pose has a known position: the frame is fixed by the nominal anchors, so the absolute placement is only as good as they are"
            )?;
        }
        if let Some(path) = output {
            writeln!(out, "wrote {}", path.display())?;
        }
    }
    out.flush()?;
    Ok(Outcome::Success)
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
                    "{name} = {value} is too large (beyond {} m)",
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
