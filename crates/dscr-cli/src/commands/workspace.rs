//! `dscr workspace`: the static (wrench-feasible) workspace on a grid over the workspace box,
//! as CSV and, with `--map`, one picture of the smallest tension margin per height.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use dscr::sensitivity::MapGrid;
use dscr::statics::TensionDistribution;
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::number;
use crate::output::{self, AtomicFile, Output};
use crate::plot;
use crate::robot_io;

/// Grid steps per x extent of the default step.
const DEFAULT_STEPS: f64 = 70.0;

/// Most grid points of one run.
const MAX_POINTS: usize = 20_000_000;

/// The validated arguments of one `workspace` run.
pub struct Settings {
    /// Grid step (m); default 1/70 of the box's x extent.
    pub step: Option<f64>,
    /// Heights (m) in place of the box's z range.
    pub heights: Vec<f64>,
    /// The folder of `--map`.
    pub map: Option<PathBuf>,
    /// The CSV without `--map`; standard output for none.
    pub output: Option<PathBuf>,
}

/// The grid of a run: its x, y and z values (m).
struct Grid {
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
}

impl Grid {
    fn points(&self) -> Vec<Vector3<f64>> {
        let mut points = Vec::with_capacity(self.xs.len() * self.ys.len() * self.zs.len());
        for &z in &self.zs {
            for &y in &self.ys {
                for &x in &self.xs {
                    points.push(Vector3::new(x, y, z));
                }
            }
        }
        points
    }
}

pub fn run(robot: &dscr::Robot, settings: &Settings) -> Result<Outcome> {
    // Before any work: a robot without a mass has no statics.
    let weight = robot.gravity_force()?;
    let grid = grid(robot, settings)?;
    if let Some(dir) = &settings.map {
        output::writable_dir("--out", dir)?;
    }
    let points = grid.points();
    let bar = super::progress_bar(points.len() as u64, "points");
    bar.set_message("statics");
    let results = dscr::statics::tension_distributions(robot, &points, &|k| bar.inc(k as u64))?;
    bar.finish_and_clear();

    let n = robot.cable_count();
    let summary = summary(robot, -weight.z, &points, &results);
    match &settings.map {
        None => {
            let mut out = Output::create(settings.output.as_deref())?;
            write_csv(&mut out, n, &points, &results)?;
            out.finish()?;
            eprintln!("{summary}");
        }
        Some(dir) => {
            let csv_path = dir.join("workspace.csv");
            let mut file = AtomicFile::create(&csv_path)?;
            write_csv(&mut file, n, &points, &results)?;
            file.commit()?;
            let mut written = vec![csv_path];
            written.extend(draw_maps(robot, &grid, &results, dir)?);
            let mut out = std::io::stdout().lock();
            writeln!(out, "{summary}")?;
            for path in written {
                writeln!(out, "wrote {}", path.display())?;
            }
            out.flush()?;
        }
    }
    Ok(Outcome::Success)
}

/// The grid over the workspace box with the step asked (default 1/70 of its x extent), at
/// the heights asked or the box's z values.
fn grid(robot: &dscr::Robot, settings: &Settings) -> Result<Grid> {
    let workspace = robot.workspace_or_default();
    let step = settings
        .step
        .unwrap_or((workspace.max.x - workspace.min.x) / DEFAULT_STEPS);
    args::check("--step", step, Rule::Positive("step"))?;
    let box_grid = workspace.grid(step)?;
    let [nx, ny, _] = box_grid.counts();
    if let Some(points) = [nx, ny].into_iter().find(|&n| n > MapGrid::MAX_AXIS_POINTS) {
        bail!(
            "--step {step} gives {points} grid points along an axis of the workspace; at most {}",
            MapGrid::MAX_AXIS_POINTS
        );
    }
    // Rounded to the nanometre, so that the table reads -3.45 rather than -3.4499999999999997.
    let axis = |k| box_grid.axis(k).map(|v| (v * 1e9).round() / 1e9).collect();
    let zs: Vec<f64> = if settings.heights.is_empty() {
        axis(2)
    } else {
        for &z in &settings.heights {
            args::check("--heights", z, Rule::Finite)?;
        }
        settings.heights.clone()
    };
    if settings.map.is_some() && zs.len() > plot::MAX_PANELS {
        bail!(
            "--map draws one picture per height, at most {}, but the grid has {} heights: use a larger --step or name the heights with --heights",
            plot::MAX_PANELS,
            zs.len()
        );
    }
    let grid = Grid {
        xs: axis(0),
        ys: axis(1),
        zs,
    };
    let total = grid.xs.len() * grid.ys.len() * grid.zs.len();
    if total > MAX_POINTS {
        bail!("--step {step} gives {total} grid points; at most {MAX_POINTS}");
    }
    Ok(grid)
}

/// The cable numbers of `cables` joined by `;` (`1;2`), empty for none.
fn cable_list(cables: impl Iterator<Item = usize>) -> String {
    cables.map(|c| c.to_string()).collect::<Vec<_>>().join(";")
}

/// Writes the table: x,y,z,feasible,margin,t1..tn,slack,over,error.
fn write_csv(
    out: &mut impl Write,
    n: usize,
    points: &[Vector3<f64>],
    results: &[dscr::Result<TensionDistribution>],
) -> Result<()> {
    let mut writer = csv::Writer::from_writer(out);
    let mut header: Vec<String> = ["x", "y", "z", "feasible", "margin"]
        .map(str::to_owned)
        .to_vec();
    header.extend(super::ik::tension_columns(n));
    header.extend(["slack", "over", "error"].map(str::to_owned));
    writer.write_record(&header)?;
    let mut row = Vec::with_capacity(header.len());
    for (p, result) in points.iter().zip(results) {
        row.clear();
        row.extend(p.iter().map(|&v| number::format(v)));
        match result {
            Ok(d) => {
                row.push(d.feasible().to_string());
                row.push(number::format(d.margin()));
                row.extend(d.tensions().iter().map(|&t| number::format(t)));
                row.push(cable_list(d.slack_cables()));
                row.push(cable_list(d.overloaded_cables()));
                row.push(String::new());
            }
            Err(e) => {
                row.push("false".to_owned());
                row.extend(std::iter::repeat_n(String::new(), n + 3));
                row.push(e.to_string());
            }
        }
        writer.write_record(&row)?;
    }
    writer.flush()?;
    Ok(())
}

/// The summary line: how much of the grid holds the platform, and the smallest margin there.
fn summary(
    robot: &dscr::Robot,
    weight: f64,
    points: &[Vector3<f64>],
    results: &[dscr::Result<TensionDistribution>],
) -> String {
    let feasible: Vec<&TensionDistribution> = results
        .iter()
        .filter_map(|r| r.as_ref().ok())
        .filter(|d| d.feasible())
        .collect();
    let fraction = feasible.len() as f64 / points.len().max(1) as f64;
    let smallest = feasible
        .iter()
        .map(|d| d.margin())
        .fold(f64::INFINITY, f64::min);
    let margin = if feasible.is_empty() {
        String::new()
    } else {
        format!("; smallest margin there {} N", number::format(smallest))
    };
    let mass = robot.platform().map_or(0.0, |p| p.mass());
    format!(
        "wrench-feasible: {} of {} ({:.1} %) hold the {} kg platform ({} N) within the tension limits{margin}",
        feasible.len(),
        number::count(points.len(), "grid point"),
        100.0 * fraction,
        number::format(mass),
        number::format((weight * 1e6).round() / 1e6),
    )
}

/// One PNG per height: the margin (N) where feasible, grey where not. Returns the files.
fn draw_maps(
    robot: &dscr::Robot,
    grid: &Grid,
    results: &[dscr::Result<TensionDistribution>],
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let cells = grid.xs.len() * grid.ys.len();
    let anchors: Vec<(f64, f64)> = robot.anchors().map(|a| (a.x, a.y)).collect();
    let mass = robot.platform().map_or(0.0, |p| p.mass());
    let bar = super::progress_bar(grid.zs.len() as u64, "pictures");
    let mut written = Vec::with_capacity(grid.zs.len());
    for (h, z) in grid.zs.iter().enumerate() {
        let margins: Vec<f64> = results
            .get(h * cells..(h + 1) * cells)
            .unwrap_or(&[])
            .iter()
            .map(|r| match r {
                Ok(d) if d.feasible() => d.margin(),
                _ => f64::NAN,
            })
            .collect();
        let height = super::sensitivity::height_title(*z);
        let figure = plot::HeatmapFigure {
            title: robot_io::titled(
                &format!(
                    "Smallest tension margin, {} kg platform",
                    number::format(mass)
                ),
                robot,
            ),
            colour_bar_label: "smallest tension margin (N)".to_owned(),
            x_label: "x (m)".to_owned(),
            y_label: "y (m)".to_owned(),
            panels: vec![plot::HeatmapPanel {
                title: format!("z = {height} m"),
                xs: &grid.xs,
                ys: &grid.ys,
                values: &margins,
            }],
            markers: anchors.clone(),
            scale: plot::ColourScale::Linear,
            shared_scale: true,
            not_finite_label: "infeasible: a cable slack (below min_tension) or over max_tension"
                .to_owned(),
        };
        let path = dir.join(format!("margin-z{height}.png"));
        plot::heatmap(&path, &figure).with_context(|| format!("cannot draw {}", path.display()))?;
        written.push(path);
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(written)
}
