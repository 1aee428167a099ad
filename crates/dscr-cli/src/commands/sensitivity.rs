//! `dscr sensitivity`: the kinematic-sensitivity index at given positions, or as workspace maps
//! with pictures (the paper's Figs. 3-5).

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result, bail};
use dscr::sensitivity::{self, MapGrid, Norm, ParameterSet, SensitivityMap};
use nalgebra::Vector3;

mod figures;

pub(crate) use figures::height_title;

use crate::Outcome;
use crate::args::{self, Io, Rule};
use crate::csv_table;
use crate::number;
use crate::output::{self, AtomicFile};
use crate::plot;

/// Parameter sets of a map when none are named: the paper's figures and the whole set.
const MAP_SETS: [ParameterSet; 5] = [
    ParameterSet::Lengths,
    ParameterSet::AnchorX,
    ParameterSet::AnchorY,
    ParameterSet::AnchorZ,
    ParameterSet::All,
];

/// The bounds of the `error_bound` columns (m), checked.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    anchor: f64,
    length: f64,
    pulley_radius: f64,
}

impl Bounds {
    /// The bounds on each anchor coordinate and each length (none without them: no
    /// `error_bound`), and on each pulley radius (default
    /// [`DEFAULT_PULLEY_RADIUS_BOUND`](sensitivity::DEFAULT_PULLEY_RADIUS_BOUND)), in metres.
    pub fn new(
        anchor_length: Option<(f64, f64)>,
        pulley_radius: Option<f64>,
    ) -> Result<Option<Self>> {
        let pulley_radius = pulley_radius.unwrap_or(sensitivity::DEFAULT_PULLEY_RADIUS_BOUND);
        args::check(
            "--pulley-radius-bound",
            pulley_radius,
            Rule::NonNegative("length"),
        )?;
        let Some((anchor, length)) = anchor_length else {
            return Ok(None);
        };
        args::check("--anchor-bound", anchor, Rule::NonNegative("length"))?;
        args::check("--length-bound", length, Rule::NonNegative("length"))?;
        Ok(Some(Self {
            anchor,
            length,
            pulley_radius,
        }))
    }

    /// One bound per parameter of `robot` (m), in the library's order: x, y, z, l of each
    /// cable, then with pulleys r of each cable.
    fn per_parameter(&self, robot: &dscr::Robot) -> Vec<f64> {
        let n = robot.cable_count();
        let radii = if robot.has_pulleys() { n } else { 0 };
        (0..n)
            .flat_map(|_| [self.anchor, self.anchor, self.anchor, self.length])
            .chain(std::iter::repeat_n(self.pulley_radius, radii))
            .collect()
    }
}

/// The validated settings of one `sensitivity` run.
#[derive(Clone)]
pub struct Settings {
    sets: Vec<ParameterSet>,
    /// Whether `sets` are a map's defaults, to which a robot with pulleys adds its radii.
    map_defaults: bool,
    norm: Norm,
    bounds: Option<Bounds>,
}

impl Settings {
    pub fn new(params: &[String], norm: &str, bounds: Option<Bounds>, map: bool) -> Result<Self> {
        let mut sets = Vec::new();
        for name in params {
            let set: ParameterSet = name.trim().parse().context("--params")?;
            if !sets.contains(&set) {
                sets.push(set);
            }
        }
        let map_defaults = map && sets.is_empty();
        if sets.is_empty() {
            sets = if map {
                MAP_SETS.to_vec()
            } else {
                vec![ParameterSet::All]
            };
        }
        Ok(Self {
            sets,
            map_defaults,
            norm: norm.parse().context("--norm")?,
            bounds,
        })
    }

    /// The settings for `robot`: checked that it has every set's parameters (the pulley
    /// radii need pulleys), and a map's default sets with `pulley-radius` for a robot with
    /// pulleys.
    fn for_robot(&self, robot: &dscr::Robot) -> Result<Self> {
        for set in &self.sets {
            set.check_for(robot).context("--params")?;
        }
        let mut settings = self.clone();
        if self.map_defaults && robot.has_pulleys() {
            settings.sets.push(ParameterSet::PulleyRadius);
        }
        Ok(settings)
    }

    /// The name of `prefix`'s column for `set`: plain with one set, suffixed with several.
    fn column(&self, prefix: &str, set: ParameterSet) -> String {
        if self.sets.len() == 1 {
            prefix.to_owned()
        } else {
            format!("{prefix}_{set}")
        }
    }
}

/// The index at each position of a CSV.
pub fn run_points(robot: &dscr::Robot, settings: &Settings, io: &Io) -> Result<Outcome> {
    let settings = &settings.for_robot(robot)?;
    let needed = ["x", "y", "z"].map(str::to_owned);
    let mut columns: Vec<String> = settings
        .sets
        .iter()
        .map(|&s| settings.column("sigma", s))
        .collect();
    let bounds = settings.bounds.map(|b| b.per_parameter(robot));
    if bounds.is_some() {
        columns.extend(
            settings
                .sets
                .iter()
                .map(|&s| settings.column("error_bound", s)),
        );
    }
    let added: Vec<&str> = columns.iter().map(String::as_str).collect();
    csv_table::process(io, &needed, &added, |xyz| {
        let position = Vector3::from_column_slice(xyz);
        let mut cells = Vec::with_capacity(added.len());
        for &set in &settings.sets {
            let sigma = sensitivity::sensitivity(robot, &position, set, settings.norm)
                .map_err(|e| e.to_string())?;
            cells.push(number::format(sigma));
        }
        if let Some(bounds) = &bounds {
            for &set in &settings.sets {
                let bound =
                    sensitivity::worst_case_error(robot, &position, set, bounds, settings.norm)
                        .map_err(|e| e.to_string())?;
                cells.push(number::format(bound));
            }
        }
        Ok(cells)
    })
}

/// Workspace maps: map.csv, one PNG per set, and the height profile. A progress bar on
/// stderr (when it is a terminal) follows each stage: the points, the CSV rows, the pictures.
pub fn run_map(
    robot: &dscr::Robot,
    settings: &Settings,
    heights: &[f64],
    step: Option<f64>,
    dir: &Path,
) -> Result<Outcome> {
    let settings = &settings.for_robot(robot)?;
    let workspace = robot.workspace_or_default();
    let grid = map_grid(robot, heights, step)?;
    output::writable_dir("--out", dir)?;

    let total = settings.sets.len() * grid.len();
    let bar = super::progress_bar(total as u64, "points");
    let mut maps = Vec::with_capacity(settings.sets.len());
    for &set in &settings.sets {
        bar.set_message(set.name());
        let map = sensitivity::sensitivity_map(
            robot,
            set,
            settings.norm,
            &grid.xs,
            &grid.ys,
            &grid.heights,
            &|done| bar.inc(done as u64),
        )
        .with_context(|| format!("map of {set}"))?;
        maps.push(map);
    }
    bar.finish_and_clear();

    let csv_path = dir.join("map.csv");
    let bar = super::progress_bar(total as u64, "rows");
    bar.set_message("map.csv");
    write_map_csv(&csv_path, &maps, &|rows| bar.inc(rows as u64))?;
    bar.finish_and_clear();
    let mut written = vec![csv_path];

    let bar = super::progress_bar(maps.len() as u64 + 1, "pictures");
    let anchors: Vec<(f64, f64)> = robot.anchors().map(|a| (a.x, a.y)).collect();
    for map in &maps {
        bar.set_message(map.set.name());
        let path = dir.join(format!("sensitivity-{}.png", map.set));
        plot::heatmap(&path, &figures::heatmap_figure(robot, map, &anchors))
            .with_context(|| format!("cannot draw {}", path.display()))?;
        written.push(path);
        bar.inc(1);
    }
    bar.set_message("profile");
    let profile = dir.join("height-profile.png");
    plot::line_plot(
        &profile,
        &figures::height_profile(robot, settings, &workspace)?,
    )
    .with_context(|| format!("cannot draw {}", profile.display()))?;
    written.push(profile);
    bar.finish_and_clear();
    print_summary(&maps, &written)?;
    Ok(Outcome::Success)
}

/// The grid of a map ([`MapGrid`]): x and y over the workspace with `step` (default 1/140 of
/// its x extent), and `heights` (default four, evenly spread over its z range; at most
/// [`plot::MAX_PANELS`], one panel each).
pub fn map_grid(robot: &dscr::Robot, heights: &[f64], step: Option<f64>) -> Result<MapGrid> {
    let workspace = robot.workspace_or_default();
    let heights = if heights.is_empty() {
        MapGrid::default_heights(&workspace)
    } else {
        heights.to_vec()
    };
    for &z in &heights {
        args::check("--heights", z, Rule::Finite)?;
    }
    if heights.len() > plot::MAX_PANELS {
        bail!(
            "--heights: {} heights; a map draws at most {} (one panel each)",
            heights.len(),
            plot::MAX_PANELS
        );
    }
    let step = step.unwrap_or_else(|| MapGrid::default_step(&workspace));
    MapGrid::new(&workspace, heights, step).map_err(|e| match e {
        dscr::Error::MapGridTooLarge { points, limit, .. } => anyhow::anyhow!(
            "--step {step} gives {points} grid points along an axis of the workspace; at most {limit}"
        ),
        e => super::simulate::in_flag_words("--step", step, Rule::Positive("step"))(e),
    })
}

/// Writes every map to `path` as CSV, calling `progress(k)` after each `k` more rows.
fn write_map_csv(path: &Path, maps: &[SensitivityMap], progress: &dyn Fn(usize)) -> Result<()> {
    let mut out = AtomicFile::create(path)?;
    writeln!(out, "set,norm,x,y,z,sigma")?;
    for map in maps {
        for (h, z) in map.heights.iter().enumerate() {
            for (iy, y) in map.ys.iter().enumerate() {
                for (ix, x) in map.xs.iter().enumerate() {
                    let sigma = map.get(h, iy, ix).unwrap_or(f64::NAN);
                    writeln!(
                        out,
                        "{},{},{},{},{},{}",
                        map.set,
                        map.norm,
                        number::format(*x),
                        number::format(*y),
                        number::format(*z),
                        number::format(sigma)
                    )?;
                }
                progress(map.xs.len());
            }
        }
    }
    out.commit()
}

fn print_summary(maps: &[SensitivityMap], written: &[std::path::PathBuf]) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{:<10} {:>10} {:>12} {:>12} {:>12}",
        "set", "z (m)", "min", "median", "max"
    )?;
    for map in maps {
        for (h, z) in map.heights.iter().enumerate() {
            let [min, median, max] = map.height_stats(h);
            writeln!(
                out,
                "{:<10} {:>10.3} {:>12.4e} {:>12.4e} {:>12.4e}",
                map.set.name(),
                z,
                min,
                median,
                max
            )?;
        }
    }
    for path in written {
        writeln!(out, "wrote {}", path.display())?;
    }
    out.flush()?;
    Ok(())
}
