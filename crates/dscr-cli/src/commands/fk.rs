//! `dscr fk`: cable-length readings to positions, with the diagnostics that say how far to
//! trust them.

use anyhow::{Context, Result, bail};
use dscr::fk::{FkOptions, FkSolution, ForwardKinematics, Geometric, Method};

use crate::Outcome;
use crate::args::{self, Io, Rule};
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

impl Settings {
    /// The settings `args` give, each option checked in its own terms.
    pub fn new(args: &crate::args::FkArgs) -> Result<Self> {
        let optional =
            |flag, value: Option<f64>, rule| value.map(|v| args::check(flag, v, rule)).transpose();
        Ok(Self {
            method: args.method.parse()?,
            anchor_radius: optional(
                "--anchor-radius",
                args.anchor_radius,
                Rule::NonNegative("radius"),
            )?,
            length_tolerance: optional(
                "--length-tolerance",
                args.length_tolerance,
                Rule::NonNegative("tolerance"),
            )?,
            condition_limit: args::check(
                "--condition-limit",
                args.condition_limit,
                Rule::AtLeast(1.0),
            )?,
            home_correction: !args.geometric.no_home_correction,
            tolerance: optional(
                "--tolerance",
                args.geometric.tolerance,
                Rule::Positive("tolerance"),
            )?,
        })
    }
}

/// Columns `fk --method geometric` adds after [`COLUMNS`].
pub const REGION_COLUMNS: [&str; 8] = [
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
pub const COLUMNS: [&str; 9] = [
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

/// The options of `settings` on top of the robot's own (the settings are checked already).
pub fn options(robot: &dscr::Robot, settings: &Settings) -> Result<FkOptions> {
    let mut options = FkOptions::for_robot(robot).with_condition_limit(settings.condition_limit)?;
    if let Some(r) = settings.anchor_radius {
        options = options.with_anchor_radius(r)?;
    }
    if let Some(t) = settings.length_tolerance {
        options = options.with_length_tolerance(t)?;
    }
    Ok(options)
}

/// The solver `settings` ask for. A bad option's message names the option; what the robot
/// does not allow is said as such.
pub fn solver(robot: &dscr::Robot, settings: &Settings) -> Result<Box<dyn ForwardKinematics>> {
    let options = options(robot, settings)?;
    let on_robot = || format!("method {} cannot be used on this robot", settings.method);
    let solver: Box<dyn ForwardKinematics> = match settings.method {
        Method::Geometric => {
            let radius = geometric_radius(options.anchor_radius(), settings.anchor_radius)?;
            let mut g = Geometric::with_options(robot, options)
                .with_context(on_robot)?
                .with_home_correction(settings.home_correction);
            if let Some(t) = settings.tolerance {
                let smallest = g.min_tolerance();
                if !(t >= smallest) {
                    bail!(
                        "--tolerance must be at least {} m with anchor radius {} m ({} R, the \
                         smallest the geometric method supports: its finest grid has {points} x \
                         {points} points) (got {})",
                        number::format(smallest),
                        number::format(radius),
                        number::format(Geometric::MIN_TOLERANCE_PER_RADIUS),
                        number::format(t),
                        points = Geometric::FINEST_GRID,
                    );
                }
                g = g.with_tolerance(t)?;
            }
            // A [home] that cannot be mapped stops the command here, not at every row.
            g.home_offset()
                .context("the home correction (--no-home-correction turns it off)")
                .with_context(on_robot)?;
            Box::new(g)
        }
        method => method.solver(robot, options).with_context(on_robot)?,
    };
    Ok(solver)
}

/// The anchor radius R the geometric method works with: `radius`, from `--anchor-radius`
/// when `given`, else from the robot file; it must be above 0.
pub fn geometric_radius(radius: f64, given: Option<f64>) -> Result<f64> {
    if radius > 0.0 {
        return Ok(radius);
    }
    match given {
        Some(r) => bail!(
            "--anchor-radius must be above 0 for the geometric method, which draws shells of \
             that thickness (got {})",
            number::format(r)
        ),
        None => bail!(
            "the geometric method needs an anchor radius R > 0 (m), and the robot's \
             uncertainty.anchor_radius is 0 or missing: give --anchor-radius R, or set it in the \
             robot file"
        ),
    }
}

pub fn run(robot: &dscr::Robot, settings: &Settings, io: &Io) -> Result<Outcome> {
    let solver = solver(robot, settings)?;
    let needed = super::length_columns(robot.cable_count());
    let geometric = settings.method == Method::Geometric;
    let mut columns = COLUMNS.to_vec();
    if geometric {
        columns.extend(REGION_COLUMNS);
    }
    csv_table::process(io, &needed, &columns, |readings| {
        cells(
            settings.method,
            &solver.solve(readings).map_err(|e| e.to_string())?,
        )
    })
}

/// The output cells of a solution, in the order of [`COLUMNS`] (and [`REGION_COLUMNS`] when it
/// describes a region), or the error a solution that did not converge is reported as.
pub fn cells(method: Method, s: &FkSolution) -> Result<Vec<String>, String> {
    converged(method, s)?;
    Ok((0..cell_count(s))
        .map(|j| {
            let mut cell = String::new();
            write_cell(&mut cell, s, j);
            cell
        })
        .collect())
}

/// How many cells [`write_cell`] has for `s`.
pub fn cell_count(s: &FkSolution) -> usize {
    COLUMNS.len()
        + if s.region.is_some() {
            REGION_COLUMNS.len()
        } else {
            0
        }
}

/// Cell `j` of `s` (the column `j` of [`COLUMNS`] then [`REGION_COLUMNS`]) appended to `out`.
pub fn write_cell(out: &mut impl std::fmt::Write, s: &FkSolution, j: usize) {
    let region = s.region.as_ref();
    let value = match j {
        0..=2 => s.position[j],
        3 => s.residual_rms,
        4 => s.residual_max,
        5 => s.condition,
        6 => {
            let _ = write!(out, "{}", s.iterations);
            return;
        }
        7 => {
            let _ = write!(out, "{}", s.converged);
            return;
        }
        8 => {
            let _ = write!(out, "{}", s.warnings);
            return;
        }
        9 => region.map_or(f64::NAN, |r| r.volume),
        10..=15 => region.map_or(f64::NAN, |r| {
            let axis = (j - 10) / 2;
            if (j - 10).is_multiple_of(2) {
                r.min[axis]
            } else {
                r.max[axis]
            }
        }),
        16 => region.map_or(f64::NAN, |r| r.max_distance),
        _ => return,
    };
    number::write(out, value);
}

/// A solution that did not converge is an error for the CLI: for an iterative method with its
/// iterations and residual, for the geometric centroid with the accuracy it reached.
pub fn converged(method: Method, s: &FkSolution) -> Result<(), String> {
    if s.converged {
        return Ok(());
    }
    if let Some(region) = &s.region {
        return Err(format!(
            "{method}: the centroid is accurate to about {} m, not the {} m asked, even on the \
             finest grid ({points} x {points} points); use a larger --tolerance",
            format_args!("{:.1e}", region.centroid_error),
            number::format(region.tolerance),
            points = Geometric::FINEST_GRID,
        ));
    }
    Err(format!(
        "{method} did not converge in {} iterations (RMS residual {} m)",
        s.iterations,
        number::format(s.residual_rms)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A geometric centroid short of its tolerance is reported with the accuracy reached and
    /// the one asked, not as an iterative method's residual.
    #[test]
    fn a_centroid_short_of_its_tolerance_says_how_short() {
        let robot = dscr::robots::aras_cam();
        let mut s = Geometric::new(&robot)
            .and_then(|g| g.solve(&[5.0, 5.1, 5.2, 5.3]))
            .expect("a solvable pose");
        assert_eq!(converged(Method::Geometric, &s), Ok(()));
        s.converged = false;
        let region = s.region.as_mut().expect("geometric describes its region");
        region.centroid_error = 3.14e-7;
        region.tolerance = 2.5e-7;
        assert_eq!(
            converged(Method::Geometric, &s),
            Err(format!(
                "geometric: the centroid is accurate to about 3.1e-7 m, not the 2.5e-7 m asked, \
                 even on the finest grid ({0} x {0} points); use a larger --tolerance",
                Geometric::FINEST_GRID
            ))
        );
    }
}
