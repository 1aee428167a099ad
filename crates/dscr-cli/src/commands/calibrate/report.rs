//! `calibrate`'s report: in words for the terminal, or as the library's serialisation with
//! the rows and lines of the log, which only the CLI knows.

use std::io::Write;

use anyhow::Result;
use dscr::calibration::{Calibration, FramePrior, ModelFit, WeakDirection};

use super::Settings;
use crate::csv_line::Place;
use crate::number;

/// Where a measurement came from in the log: its data row (from 1) and its line in the file,
/// shown as `row N (line M)` as every command numbers rows.
pub type Row = Place;

/// Measurement `k` (from 0) of the log as `row N (line M)`.
pub fn row(rows: &[Row], k: usize) -> String {
    rows.get(k)
        .map_or_else(|| format!("measurement {}", k + 1), ToString::to_string)
}

/// Rows shown by name in a list of outliers before the rest are only counted.
const LISTED_ROWS: usize = 10;

/// Measurements `indices` (from 0) as `row N (line M), ...`, at most [`LISTED_ROWS`] of them.
pub fn row_list(rows: &[Row], indices: &[usize]) -> String {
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

/// The warning of a poor fit, in words.
pub fn poor_fit(fit: &ModelFit) -> String {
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

/// The report as JSON: [`Calibration`]'s serialisation (measurements numbered from 1, which
/// are the log's rows), with the lines of the outlier rows and the frame's description in
/// rows and lines.
pub fn json(result: &Calibration, rows: &[Row]) -> Result<serde_json::Value> {
    let mut json = serde_json::to_value(result)?;
    let lines: Vec<usize> = result
        .outliers
        .iter()
        .filter_map(|&k| rows.get(k).map(|r| r.line))
        .collect();
    json["outlier_lines"] = lines.into();
    json["frame_prior"]["description"] = frame_words(&result.frame_prior, rows).into();
    Ok(json)
}

/// The text report after its first line.
pub fn write(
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
    for (estimated, word, radii, stds) in [
        (
            settings.estimate_pulley_radius,
            "pulley radius",
            &result.pulley_radii,
            &result.pulley_radius_std,
        ),
        (
            settings.estimate_spool_radius,
            "spool radius",
            &result.spool_radii,
            &result.spool_radius_std,
        ),
    ] {
        if !estimated {
            continue;
        }
        for (i, (r, s)) in radii.iter().zip(stds).enumerate() {
            if let Some(r) = r {
                writeln!(
                    out,
                    "{word} {}: {:.4} mm (std {:.4} mm)",
                    i + 1,
                    r * 1e3,
                    s * 1e3
                )?;
            }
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
