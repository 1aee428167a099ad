//! `dscr fk`: cable-length readings (or motor angles) to positions, with the diagnostics that
//! say how far to trust them.

use std::cell::Cell;

use anyhow::{Result, anyhow, bail};
use dscr::Error;
use dscr::fk::{FkOptions, FkSolution, ForwardKinematics, Method};

use crate::Outcome;
use crate::args::{self, Io};
use crate::csv_line::Header;
use crate::csv_table;
use crate::number;
use crate::readings::{Converter, Kind};

/// The validated settings of one `fk` run.
pub struct Settings {
    pub method: Method,
    /// The robot's options with the command line's on top.
    pub options: FkOptions,
    /// `--anchor-radius`, when given (m).
    pub anchor_radius: Option<f64>,
}

impl Settings {
    /// The settings `args` give for `robot`, each option checked by the library as it is set.
    pub fn new(robot: &dscr::Robot, args: &crate::args::FkArgs) -> Result<Self> {
        let mut options = FkOptions::for_robot(robot);
        if let Some(r) = args.anchor_radius {
            options = args::option("--anchor-radius", options.with_anchor_radius(r))?;
        }
        if let Some(t) = args.length_tolerance {
            options = args::option("--length-tolerance", options.with_length_tolerance(t))?;
        }
        options = args::option(
            "--condition-limit",
            options.with_condition_limit(args.condition_limit),
        )?;
        if let Some(t) = args.geometric.tolerance {
            options = args::option("--tolerance", options.with_tolerance(t))?;
        }
        Ok(Self {
            method: args.method.parse()?,
            options: options
                .with_home_correction(!args.geometric.no_home_correction)
                .with_equilibrium_check(args.check_equilibria),
            anchor_radius: args.anchor_radius,
        })
    }
}

/// Columns `fk --method geometric` adds after the others: the region's bounds, each
/// coordinate of the box in its own column.
pub const REGION_COLUMNS: [&str; 9] = [
    "volume",
    "xmin",
    "xmax",
    "ymin",
    "ymax",
    "zmin",
    "zmax",
    "max_error",
    "model_error",
];

/// The solver `settings` ask for ([`Method::solver`]). A bad option's message names the
/// option; what the robot does not allow is said as such.
pub fn solver(robot: &dscr::Robot, settings: &Settings) -> Result<Box<dyn ForwardKinematics>> {
    let on_robot = || format!("method {} cannot be used on this robot", settings.method);
    settings
        .method
        .solver(robot, settings.options)
        .map_err(|error| match error {
            Error::GeometricNeedsAnchorRadius { anchor_radius } => {
                geometric_radius(anchor_radius, settings.anchor_radius)
                    .err()
                    .unwrap_or_else(|| anyhow!(error))
            }
            Error::GeometricToleranceTooSmall {
                tolerance,
                smallest,
                anchor_radius,
                points,
            } => anyhow!(
                "--tolerance must be at least {} m with anchor radius {} m ({} R, the smallest \
                 the geometric method supports: its finest grid has {points} x {points} \
                 points) (got {})",
                number::format(smallest),
                number::format(anchor_radius),
                number::format(dscr::fk::Geometric::MIN_TOLERANCE_PER_RADIUS),
                number::format(tolerance),
            ),
            // A [home] that cannot be mapped stops the command here, not at every row.
            Error::EmptyHomeIntersection { .. } => anyhow!(error)
                .context("the home correction (--no-home-correction turns it off)")
                .context(on_robot()),
            other => anyhow!(other).context(on_robot()),
        })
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

/// Solves each row of readings: lengths `l1..ln` or motor angles `m1..mn` ([`Kind::of`]).
pub fn run(robot: &dscr::Robot, settings: &Settings, io: &Io) -> Result<Outcome> {
    let solver = solver(robot, settings)?;
    let kind = Cell::new(Kind::Lengths);
    let choose = |header: &Header| {
        kind.set(Kind::of_header(robot, header)?);
        Ok(kind.get().names(robot.cable_count()))
    };
    let expected = Kind::Lengths.names(robot.cable_count());
    let mut converter = Converter::new(robot);
    csv_table::process_chosen(io, &expected, choose, &columns(settings.method), |values| {
        let readings = converter.lengths(kind.get(), values)?;
        cells(&solver.solve(readings).map_err(|e| e.to_string())?)
    })
}

/// The columns `fk` and `track` add for `method`: the members of [`FkSolution`]'s
/// serialisation up to `converged`, then `warning` (the codes joined by `;`), then
/// [`REGION_COLUMNS`] for the geometric method.
pub fn columns(method: Method) -> Vec<&'static str> {
    let scalars = FkSolution::FIELDS
        .into_iter()
        .take_while(|&f| f != "warnings");
    let mut columns: Vec<&str> = scalars.chain(["warning"]).collect();
    if method == Method::Geometric {
        columns.extend(REGION_COLUMNS);
    }
    columns
}

/// The output cells of a solution, in the order of [`columns`], or the error a solution that
/// did not converge is reported as.
pub fn cells(s: &FkSolution) -> Result<Vec<String>, String> {
    s.check_converged().map_err(|e| e.to_string())?;
    Ok((0..columns(s.method).len())
        .map(|j| {
            let mut cell = String::new();
            write_cell(&mut cell, s, j);
            cell
        })
        .collect())
}

/// Cell `j` of `s` (column `j` of [`columns`]) appended to `out`.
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
        17 => region.map_or(f64::NAN, |r| r.model_error),
        _ => return,
    };
    number::write(out, value);
}
