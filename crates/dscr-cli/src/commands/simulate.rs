//! `dscr simulate`: the paper's experiment (Section V) as the main job, with Monte Carlo trials
//! and a report. The library simulates and judges the paper's claim ([`dscr::sim`]); this
//! command reads the path, formats the report ([`report`]) and writes the files ([`files`]).

mod files;
mod report;

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use dscr::sim::{self, AnchorError, SimConfig, SimSummary};
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::csv_line::{FileRows, Place};
use crate::number;
use crate::output;

/// Most points a `--grid` path may have.
const MAX_GRID_POINTS: usize = 1_000_000;

/// The validated settings of one `simulate` run.
pub struct Settings {
    pub anchor_error: AnchorError,
    pub path: Option<PathBuf>,
    pub grid: Option<f64>,
    pub points: usize,
    pub length_noise: f64,
    pub length_offset: Vec<f64>,
    pub home: Option<Vector3<f64>>,
    pub pulley_radius: Option<f64>,
    pub seed: u64,
    pub trials: Option<usize>,
    pub out: Option<PathBuf>,
    pub json: bool,
}

/// `--anchor-error`: `5%`, `0.05` (fractions) or `0.2m` (metres), read by the library; a
/// plain number above 1 gets a warning, as `5` meant as 5 % would be a 100 times larger error,
/// silently.
pub fn parse_anchor_error(text: &str) -> Result<AnchorError> {
    let error = text
        .parse()
        .map_err(|_| anyhow!("--anchor-error {text:?}: expected {}", AnchorError::SYNTAX))?;
    if let Some(fraction) = AnchorError::suspicious_fraction(text) {
        let t = text.trim();
        eprintln!(
            "dscr: warning: --anchor-error {t} is read as a fraction, {} % of each \
             anchor's horizontal distance from the anchors' centre; values above 1 are \
             fractions too (write {t}% for {t} %, or {t}m for a bound in metres)",
            number::format(fraction * 100.0)
        );
    }
    Ok(error)
}

/// `--home x,y,z` (m).
pub fn parse_home(values: Option<&[f64]>) -> Result<Option<Vector3<f64>>> {
    match values {
        None => Ok(None),
        Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) => {
            Ok(Some(Vector3::new(x, y, z)))
        }
        Some(v) => bail!("--home needs three finite values x,y,z (m), got {v:?}"),
    }
}

/// The library's rejection of `flag`'s `value`, in the command line's words for `rule`.
pub(crate) fn in_flag_words(
    flag: &'static str,
    value: f64,
    rule: Rule,
) -> impl FnOnce(dscr::Error) -> anyhow::Error {
    move |e| {
        args::check(flag, value, rule)
            .err()
            .unwrap_or_else(|| e.into())
    }
}

/// The simulation's configuration from the options, checked by the library as it is built.
fn config(robot: &dscr::Robot, settings: &Settings) -> Result<SimConfig> {
    let noise = settings.length_noise;
    let config = SimConfig::default()
        .with_anchor_error(settings.anchor_error)?
        .with_length_noise(noise)
        .map_err(in_flag_words(
            "--length-noise",
            noise,
            Rule::NonNegative("standard deviation"),
        ))?
        .with_seed(settings.seed);
    if let Some(n) = settings.trials {
        args::check("--trials", n as f64, Rule::AtLeast(1.0))?;
    }
    // One value is given to every cable.
    let offsets = match settings.length_offset.as_slice() {
        [] => Vec::new(),
        [one] => vec![*one; robot.cable_count()],
        many if many.len() == robot.cable_count() => many.to_vec(),
        many => bail!(
            "--length-offset has {} values; give one for every cable or one per cable ({})",
            many.len(),
            robot.cable_count()
        ),
    };
    let config = config.with_length_offsets(offsets).map_err(|e| match e {
        dscr::Error::NonFiniteLengthOffset { value, .. } => {
            in_flag_words("--length-offset", value, Rule::Finite)(e)
        }
        e => e.into(),
    })?;
    let config = match settings.pulley_radius {
        Some(r) => config.with_pulley_radius(r).map_err(in_flag_words(
            "--pulley-radius",
            r,
            Rule::Positive("radius"),
        ))?,
        None => config,
    };
    Ok(match settings.home {
        Some(home) => config.with_home(home)?,
        None => config,
    })
}

pub fn run(robot: &dscr::Robot, settings: &Settings) -> Result<Outcome> {
    let config = config(robot, settings)?;
    if let Some(dir) = &settings.out {
        // Before the work: a run whose pictures cannot be written must not print a report
        // first and fail after it.
        output::writable_dir("--out", dir)?;
        if let Some(file) = &settings.path {
            for name in files::OUTPUT_FILES {
                output::check_not_input(
                    ("--path", Some(file.as_path())),
                    ("--out", Some(dir.join(name).as_path())),
                )?;
            }
        }
    }
    let (path, places) = load_path(robot, settings)?;
    let run = sim::simulate(robot, &path, &config, 0).map_err(|e| match (&e, &settings.path) {
        // A point of the path file is named by its row and line, as every command does.
        (dscr::Error::SimulatedPoseAboveAnchors { index: Some(k), .. }, Some(file)) => {
            let message = e.to_string();
            let prefix = format!("simulation path point {} ", k + 1);
            let place = places
                .get(*k)
                .map_or_else(|| format!("point {}", k + 1), Place::to_string);
            anyhow!(
                "{}: {place}: the path point {}",
                file.display(),
                message.strip_prefix(&prefix).unwrap_or(&message)
            )
        }
        _ => e.into(),
    })?;
    let trials = match settings.trials {
        None => None,
        Some(n) => {
            let bar = super::progress_bar(n as u64, "trials");
            let summary = sim::simulate_trials(robot, &path, &config, n, &|k| bar.inc(k as u64))?;
            bar.finish_and_clear();
            Some(summary)
        }
    };
    let text = report::text(robot, settings, &config, &run, trials.as_ref());
    let mut out = std::io::stdout().lock();
    if settings.json {
        let summary = SimSummary::new(&run, &config, trials.as_ref());
        writeln!(out, "{}", serde_json::to_string(&summary)?)?;
    } else {
        out.write_all(text.as_bytes())?;
    }
    out.flush()?;
    drop(out);
    if let Some(dir) = &settings.out {
        files::write(dir, robot, &run, trials.as_ref(), &text)?;
        if !settings.json {
            eprintln!(
                "dscr: wrote the report to {}",
                dir.join("report.md").display()
            );
        }
    }
    Ok(Outcome::Success)
}

/// The path: a CSV (with each point's row and line), a grid, or the spiral.
fn load_path(robot: &dscr::Robot, settings: &Settings) -> Result<(Vec<Vector3<f64>>, Vec<Place>)> {
    let workspace = robot.workspace_or_default();
    if let Some(file) = &settings.path {
        let points = read_path(file)?;
        warn_outside(&points, &workspace, file);
        return Ok(points.into_iter().unzip());
    }
    Ok((generated_path(&workspace, settings)?, Vec::new()))
}

/// A grid over `workspace` or the spiral.
fn generated_path(workspace: &dscr::Workspace, settings: &Settings) -> Result<Vec<Vector3<f64>>> {
    if let Some(step) = settings.grid {
        let grid =
            workspace
                .grid(step)
                .map_err(in_flag_words("--grid", step, Rule::Positive("step")))?;
        if grid.len() > MAX_GRID_POINTS {
            bail!(
                "--grid {step} gives {} points; at most 1,000,000",
                grid.len()
            );
        }
        return Ok(grid.points().collect());
    }
    args::check("--points", settings.points as f64, Rule::AtLeast(2.0))?;
    Ok(sim::spiral_path(workspace, settings.points))
}

/// A warning on stderr when points of the path file lie outside the robot's workspace: they
/// are simulated all the same (a path may leave it on purpose), but a wrong unit or sign is
/// the likelier cause.
fn warn_outside(points: &[(Vector3<f64>, Place)], workspace: &dscr::Workspace, file: &Path) {
    let mut outside = points.iter().filter(|(p, _)| !workspace.contains(p));
    if let Some((_, place)) = outside.next() {
        eprintln!(
            "dscr: warning: {} of the {} points of {} lie outside the robot's workspace {:?} .. {:?} (m), the first on {}; they are simulated all the same",
            outside.count() + 1,
            points.len(),
            file.display(),
            <[f64; 3]>::from(workspace.min),
            <[f64; 3]>::from(workspace.max),
            place
        );
    }
}

/// The points of a path file, with the row and line of each.
fn read_path(file: &Path) -> Result<Vec<(Vector3<f64>, Place)>> {
    let needed = ["x", "y", "z"].map(str::to_owned);
    let mut rows = FileRows::open(file, "path file", &needed)?;
    let columns = rows.header.columns(&file.display().to_string(), &needed)?;
    let mut points = Vec::new();
    while let Some(row) = rows.next_row()? {
        let mut p = Vector3::zeros();
        for (axis, (&k, name)) in columns.iter().zip(&needed).enumerate() {
            p[axis] = row.value(k, name)?;
        }
        points.push((p, row.place()));
    }
    if points.is_empty() {
        bail!("{} has no path points", file.display());
    }
    Ok(points)
}
