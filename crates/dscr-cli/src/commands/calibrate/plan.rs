//! `calibrate --plan K`: the poses to drive to, and the reference marks among them.

use std::io::Write;
use std::path::Path;

use anyhow::{Result, bail};
use dscr::calibration;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::number;
use crate::output::{self, AtomicFile};

/// `--plan K`: the poses to drive to, as CSV x,y,z,reference (1 for the reference marks);
/// the plan's predicted accuracy on stderr.
pub fn plan(
    robot: &dscr::Robot,
    count: usize,
    marks: usize,
    settings: &super::Settings,
    output: Option<&Path>,
) -> Result<Outcome> {
    args::check("--plan", count as f64, Rule::AtLeast(1.0))?;
    if marks > count {
        bail!(
            "--marks must be at most --plan {count}: the marks are some of the poses (got {marks})"
        );
    }
    let file = output.map(AtomicFile::create).transpose()?;
    // A plan for the spool radii is one for a log of motor angles: only they show them.
    let options = settings.estimates(settings.estimate_spool_radius);
    let plan = calibration::plan_calibration_for(robot, count, marks, &options)?;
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
