//! `dscr fk`: cable-length readings to positions, with the diagnostics that say how far to
//! trust them.

use anyhow::{Context, Result};
use dscr::fk::{FkOptions, ForwardKinematics, Geometric, Method};

use crate::Outcome;
use crate::args::Io;
use crate::csv_table;
use crate::number;

/// The validated settings of one `fk` run.
pub struct Settings {
    pub method: Method,
    pub anchor_radius: Option<f64>,
    pub length_tolerance: Option<f64>,
    pub condition_limit: f64,
    /// geometric: add the home correction when the robot has a home pose.
    pub home_correction: bool,
    /// geometric: centroid accuracy (m).
    pub tolerance: Option<f64>,
}

/// Columns `fk --method geometric` adds after [`COLUMNS`].
const REGION_COLUMNS: [&str; 8] = [
    "volume",
    "xmin",
    "xmax",
    "ymin",
    "ymax",
    "zmin",
    "zmax",
    "max_error",
];

/// Columns `fk` adds, in order.
const COLUMNS: [&str; 9] = [
    "x",
    "y",
    "z",
    "residual_rms",
    "residual_max",
    "condition",
    "iterations",
    "converged",
    "warning",
];

/// The options of `settings` on top of the robot's own.
pub fn options(robot: &dscr::Robot, settings: &Settings) -> Result<FkOptions> {
    let mut options = FkOptions::for_robot(robot).with_condition_limit(settings.condition_limit)?;
    if let Some(r) = settings.anchor_radius {
        options = options.with_anchor_radius(r).context("--anchor-radius")?;
    }
    if let Some(t) = settings.length_tolerance {
        options = options
            .with_length_tolerance(t)
            .context("--length-tolerance")?;
    }
    Ok(options)
}

/// The solver `settings` ask for.
pub fn solver(robot: &dscr::Robot, settings: &Settings) -> Result<Box<dyn ForwardKinematics>> {
    let options = options(robot, settings)?;
    let solver: Box<dyn ForwardKinematics> = match settings.method {
        Method::Geometric => {
            let mut g = Geometric::with_options(robot, options)?
                .with_home_correction(settings.home_correction);
            if let Some(t) = settings.tolerance {
                g = g.with_tolerance(t).context("--tolerance")?;
            }
            Box::new(g)
        }
        method => method.solver(robot, options)?,
    };
    Ok(solver)
}

pub fn run(robot: &dscr::Robot, settings: &Settings, io: &Io) -> Result<Outcome> {
    let solver = solver(robot, settings)
        .with_context(|| format!("method {} cannot be used on this robot", settings.method))?;
    let needed = super::length_columns(robot.cable_count());
    let geometric = settings.method == Method::Geometric;
    let mut columns = COLUMNS.to_vec();
    if geometric {
        columns.extend(REGION_COLUMNS);
    }
    csv_table::process(io, &needed, &columns, |readings| {
        let s = solver.solve(readings).map_err(|e| e.to_string())?;
        if !s.converged {
            return Err(format!(
                "{} did not converge in {} iterations (RMS residual {} m)",
                settings.method,
                s.iterations,
                number::format(s.residual_rms)
            ));
        }
        let mut cells: Vec<String> = s.position.iter().map(|&c| number::format(c)).collect();
        cells.extend([
            number::format(s.residual_rms),
            number::format(s.residual_max),
            number::format(s.condition),
            s.iterations.to_string(),
            s.converged.to_string(),
            s.warnings.to_string(),
        ]);
        if let Some(region) = &s.region {
            cells.push(number::format(region.volume));
            for k in 0..3 {
                cells.push(number::format(region.min[k]));
                cells.push(number::format(region.max[k]));
            }
            cells.push(number::format(region.max_distance));
        }
        Ok(cells)
    })
}
