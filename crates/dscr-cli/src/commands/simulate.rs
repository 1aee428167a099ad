//! `dscr simulate`: the paper's experiment (Section V) as the main job, with Monte Carlo trials
//! and a report.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use dscr::sim::{self, AnchorError, SimConfig, SimRun, TrialsSummary};
use nalgebra::Vector3;
use serde_json::json;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::csv_line::{FileRows, Place};
use crate::number;
use crate::output::{self, AtomicFile};
use crate::plot;
use crate::robot_io;

/// Representative points of the paper's Table I.
const TABLE_POINTS: usize = 6;

/// The methods the paper proposes, whose claim is checked against `conventional`.
const PROPOSED: [&str; 2] = ["least-squares", "geometric"];

/// The files `--out` writes (trials.csv and histogram.png only with `--trials`).
const OUTPUT_FILES: [&str; 7] = [
    "path.csv",
    "summary.csv",
    "path.png",
    "errors.png",
    "report.md",
    "trials.csv",
    "histogram.png",
];

/// The validated settings of one `simulate` run.
pub struct Settings {
    pub anchor_error: AnchorError,
    pub path: Option<PathBuf>,
    pub grid: Option<f64>,
    pub points: usize,
    pub length_noise: f64,
    pub length_offset: Vec<f64>,
    pub home: Option<Vector3<f64>>,
    pub seed: u64,
    pub trials: Option<usize>,
    pub out: Option<PathBuf>,
    pub json: bool,
}

/// `5%`, `0.05` (fractions) or `0.2m` (metres).
pub fn parse_anchor_error(text: &str) -> Result<AnchorError> {
    let t = text.trim();
    let (value, error) = if let Some(p) = t.strip_suffix('%') {
        (
            p.trim().parse::<f64>().map(|v| v / 100.0),
            AnchorError::Fraction as fn(f64) -> _,
        )
    } else if let Some(m) = t.strip_suffix('m') {
        (m.trim().parse::<f64>(), AnchorError::Bound as fn(f64) -> _)
    } else {
        (t.parse::<f64>(), AnchorError::Fraction as fn(f64) -> _)
    };
    match value {
        Ok(v) if v.is_finite() && v >= 0.0 => {
            let plain = !t.ends_with('%') && !t.ends_with('m');
            if plain && v > 1.0 {
                // `5` meant as 5 % would be a 100 times larger error, silently.
                eprintln!(
                    "dscr: warning: --anchor-error {t} is read as a fraction, {} % of each \
                     anchor's horizontal distance from the anchors' centre; values above 1 are \
                     fractions too (write {t}% for {t} %, or {t}m for a bound in metres)",
                    number::format(v * 100.0)
                );
            }
            Ok(error(v))
        }
        _ => bail!(
            "--anchor-error {text:?}: expected a fraction such as 5% or 0.05, or a bound in metres such as 0.2m, >= 0"
        ),
    }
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

fn describe_error(error: &AnchorError) -> String {
    match error {
        AnchorError::Fraction(f) => format!(
            "each anchor coordinate off by up to {} % of the anchor's horizontal distance from the anchors' centre",
            number::format(f * 100.0)
        ),
        AnchorError::Bound(b) => format!(
            "each anchor coordinate off by up to {} m",
            number::format(*b)
        ),
    }
}

pub fn run(robot: &dscr::Robot, settings: &Settings) -> Result<Outcome> {
    args::check(
        "--length-noise",
        settings.length_noise,
        Rule::NonNegative("standard deviation"),
    )?;
    if let Some(n) = settings.trials {
        args::check("--trials", n as f64, Rule::AtLeast(1.0))?;
    }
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
    for &o in &offsets {
        args::check("--length-offset", o, Rule::Finite)?;
    }
    if let Some(dir) = &settings.out {
        // Before the work: a run whose pictures cannot be written must not print a report
        // first and fail after it.
        output::writable_dir("--out", dir)?;
        if let Some(file) = &settings.path {
            for name in OUTPUT_FILES {
                output::check_not_input(
                    ("--path", Some(file.as_path())),
                    ("--out", Some(dir.join(name).as_path())),
                )?;
            }
        }
    }
    let (path, places) = load_path(robot, settings)?;
    let config = SimConfig {
        anchor_error: settings.anchor_error,
        length_noise: settings.length_noise,
        length_offsets: offsets,
        seed: settings.seed,
        home: settings.home,
    };
    let run = sim::simulate(robot, &path, &config, 0).map_err(|e| match (&e, &settings.path) {
        // A point of the path file is named by its row and line, as every command does.
        (dscr::Error::SimulatedPoseAboveAnchors { index: Some(k), .. }, Some(file)) => {
            let message = e.to_string();
            let prefix = format!("simulation path point {} ", k + 1);
            let place = places
                .get(*k)
                .map_or_else(|| format!("point {}", k + 1), Place::to_string);
            anyhow::anyhow!(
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
    let text = report_text(
        robot,
        settings,
        &run,
        trials.as_ref(),
        config.home_origin(robot),
    );
    if settings.json {
        let mut out = std::io::stdout().lock();
        writeln!(
            out,
            "{}",
            serde_json::to_string(&summary_json(robot, settings, &run, trials.as_ref()))?
        )?;
        out.flush()?;
    } else {
        let mut out = std::io::stdout().lock();
        out.write_all(text.as_bytes())?;
        out.flush()?;
    }
    if let Some(dir) = &settings.out {
        write_outputs(dir, robot, &run, trials.as_ref(), &text)?;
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
        args::check("--grid", step, Rule::Positive("step"))?;
        let count =
            |k: usize| ((workspace.max[k] - workspace.min[k]) / step + 1e-9).floor() as usize + 1;
        let total = count(0) * count(1) * count(2);
        if total > 1_000_000 {
            bail!("--grid {step} gives {total} points; at most 1,000,000");
        }
        let mut points = Vec::with_capacity(total);
        for iz in 0..count(2) {
            for iy in 0..count(1) {
                for ix in 0..count(0) {
                    points
                        .push(workspace.min + Vector3::new(ix as f64, iy as f64, iz as f64) * step);
                }
            }
        }
        return Ok(points);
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

fn mm(metres: f64) -> String {
    if metres.is_finite() {
        format!("{:.3}", metres * 1000.0)
    } else {
        "-".to_owned()
    }
}

fn xyz(p: &Vector3<f64>) -> String {
    format!("({:.4}, {:.4}, {:.4})", p.x, p.y, p.z)
}

/// How many times smaller than `conventional` the error `m` is (both in m); an error below
/// what the tables print (half a micrometre, shown as 0.000 mm: round-off and solver
/// tolerances) is said so rather than given as a ratio of them.
fn ratio(conventional: f64, m: f64) -> String {
    if !(conventional.is_finite() && m.is_finite()) {
        "-".to_owned()
    } else if m < 0.5e-6 {
        "exact: below 1 µm".to_owned()
    } else {
        format!("{:.2}x", conventional / m)
    }
}

/// Whether the paper's claim holds for `means` (method name, mean error in m), in words.
fn claim(means: &[(&str, f64)], what: &str) -> String {
    let of = |name: &str| means.iter().find(|(n, _)| *n == name).map(|(_, m)| *m);
    let Some(conventional) = of("conventional").filter(|m| m.is_finite()) else {
        return "the paper's claim cannot be checked: conventional failed everywhere".to_owned();
    };
    let mut parts = Vec::new();
    let mut holds = true;
    for name in PROPOSED {
        match of(name) {
            Some(m) if m.is_finite() => {
                holds &= m < conventional;
                parts.push(format!("{name} {} mm ({})", mm(m), ratio(conventional, m)));
            }
            _ => {
                holds = false;
                parts.push(format!("{name} failed"));
            }
        }
    }
    let home: String = ["geometric+home", "calibrated"]
        .iter()
        .filter_map(|name| {
            of(name).map(|m| format!("; {name} {} mm ({})", mm(m), ratio(conventional, m)))
        })
        .collect();
    format!(
        "paper's claim (both proposed methods beat conventional on average) {} {what}: conventional {} mm, {}{home}",
        if holds { "HOLDS" } else { "DOES NOT HOLD" },
        mm(conventional),
        parts.join(", ")
    )
}

fn report_text(
    robot: &dscr::Robot,
    settings: &Settings,
    run: &SimRun,
    trials: Option<&TrialsSummary>,
    home_origin: &str,
) -> String {
    let mut t = String::new();
    let n = run.path.len();
    let _ = writeln!(
        t,
        "{}: {}, {}; geometric R = {} m; length noise {} m; seed {}",
        robot_io::titled("dscr simulate", robot),
        number::count(n, "path point"),
        describe_error(&settings.anchor_error),
        number::format(run.anchor_radius),
        number::format(settings.length_noise),
        settings.seed
    );
    let _ = writeln!(
        t,
        "geometric+home: home pose {} m ({})",
        xyz(&run.home),
        home_origin
    );
    let _ = writeln!(t);
    let _ = writeln!(
        t,
        "Table I: representative points (positions in m, errors in mm)"
    );
    let picks: Vec<usize> = (0..TABLE_POINTS.min(n))
        .map(|k| (k * (n - 1)) / (TABLE_POINTS.min(n) - 1).max(1))
        .collect();
    for &i in &picks {
        let truth = run.path[i];
        let _ = writeln!(t, "point {:>4}  truth          {}", i + 1, xyz(&truth));
        for m in &run.methods {
            match m.estimates.get(i).copied().flatten() {
                Some(e) => {
                    let _ = writeln!(
                        t,
                        "            {:<14} {}  error {:>9}",
                        m.name,
                        xyz(&e),
                        mm(m.errors[i])
                    );
                }
                None => {
                    let why = m
                        .failures
                        .iter()
                        .find(|(k, _)| *k == i)
                        .map_or("", |(_, w)| w.as_str());
                    let _ = writeln!(t, "            {:<14} failed: {why}", m.name);
                }
            }
        }
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "Errors over the path (mm)");
    let _ = writeln!(
        t,
        "{:<16} {:>10} {:>10} {:>10} {:>9}",
        "method", "mean", "rms", "max", "failures"
    );
    let mut means = Vec::new();
    for m in &run.methods {
        let s = m.stats();
        let _ = writeln!(
            t,
            "{:<16} {:>10} {:>10} {:>10} {:>9}",
            m.name,
            mm(s.mean),
            mm(s.rms),
            mm(s.max),
            s.failures
        );
        means.push((m.name, s.mean));
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "{}", claim(&means, "in this run"));
    if let Some(summary) = trials {
        let count = summary.trial_means.first().map_or(0, Vec::len);
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "Over {count} trials (independent anchor-error draws): per-trial mean error (mm)"
        );
        let _ = writeln!(
            t,
            "{:<16} {:>10} {:>10} {:>10} {:>10} {:>20}",
            "method", "mean", "median", "p95", "max", "beats conventional"
        );
        let mut trial_means = Vec::new();
        for (name, s) in &summary.methods {
            let _ = writeln!(
                t,
                "{:<16} {:>10} {:>10} {:>10} {:>10} {:>19.1}%",
                name,
                mm(s.mean),
                mm(s.median),
                mm(s.p95),
                mm(s.max),
                s.beats_conventional * 100.0
            );
            trial_means.push((*name, s.mean));
        }
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "{}",
            claim(
                &trial_means,
                &format!("over {count} trials (mean of the trial means)")
            )
        );
    }
    t
}

fn summary_json(
    robot: &dscr::Robot,
    settings: &Settings,
    run: &SimRun,
    trials: Option<&TrialsSummary>,
) -> serde_json::Value {
    let mut methods = serde_json::Map::new();
    for m in &run.methods {
        let s = m.stats();
        methods.insert(
            m.name.to_owned(),
            json!({"mean": finite(s.mean), "rms": finite(s.rms), "max": finite(s.max), "failures": s.failures}),
        );
    }
    let mut value = json!({
        "robot": robot.name(),
        "points": run.path.len(),
        "seed": settings.seed,
        "anchor_radius": run.anchor_radius,
        "home": <[f64; 3]>::from(run.home),
        "methods": methods,
    });
    if let Some(summary) = trials {
        let mut t = serde_json::Map::new();
        for (name, s) in &summary.methods {
            t.insert(
                (*name).to_owned(),
                json!({
                    "mean": finite(s.mean),
                    "median": finite(s.median),
                    "p95": finite(s.p95),
                    "max": finite(s.max),
                    "beats_conventional": finite(s.beats_conventional),
                }),
            );
        }
        let count = summary.trial_means.first().map_or(0, Vec::len);
        value["trials"] = json!({"count": count, "methods": t});
    }
    value
}

/// JSON has no NaN: a method that failed everywhere reports null.
fn finite(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}

fn write_outputs(
    dir: &Path,
    robot: &dscr::Robot,
    run: &SimRun,
    trials: Option<&TrialsSummary>,
    text: &str,
) -> Result<()> {
    // Each file is written atomically; the folder as a whole is not (a run that fails half
    // way leaves the files it finished new and the others as they were).
    let create = |name: &str| AtomicFile::create(&dir.join(name));
    // path.csv: every point, the truth, every estimate and its error.
    let mut out = create("path.csv")?;
    let mut header = vec!["point".to_owned(), "x".into(), "y".into(), "z".into()];
    for m in &run.methods {
        for c in ["x", "y", "z", "error"] {
            header.push(format!("{}_{c}", m.name));
        }
    }
    writeln!(out, "{}", header.join(","))?;
    for (i, p) in run.path.iter().enumerate() {
        let mut row = vec![
            (i + 1).to_string(),
            number::format(p.x),
            number::format(p.y),
            number::format(p.z),
        ];
        for m in &run.methods {
            match m.estimates.get(i).copied().flatten() {
                Some(e) => {
                    row.extend(e.iter().map(|c| number::format(*c)));
                    row.push(number::format(m.errors[i]));
                }
                None => row.extend(std::iter::repeat_n(String::new(), 4)),
            }
        }
        writeln!(out, "{}", row.join(","))?;
    }
    out.commit()?;
    let mut out = create("summary.csv")?;
    writeln!(out, "method,mean,rms,max,failures")?;
    for m in &run.methods {
        let s = m.stats();
        writeln!(
            out,
            "{},{},{},{},{}",
            m.name,
            number::format(s.mean),
            number::format(s.rms),
            number::format(s.max),
            s.failures
        )?;
    }
    out.commit()?;

    let mut series = vec![plot::Path3dSeries {
        label: "true path".to_owned(),
        points: run.path.iter().map(|p| [p.x, p.y, p.z]).collect(),
        line: true,
    }];
    for m in &run.methods {
        series.push(plot::Path3dSeries {
            label: m.name.to_owned(),
            points: m
                .estimates
                .iter()
                .map(|e| e.map_or([f64::NAN; 3], |p| [p.x, p.y, p.z]))
                .collect(),
            line: false,
        });
    }
    plot::path3d(
        &dir.join("path.png"),
        &plot::Path3dFigure {
            title: robot_io::titled("True path and estimates", robot),
            series,
            anchors: robot.anchors().map(|a| [a.x, a.y, a.z]).collect(),
        },
    )?;
    plot::line_plot(
        &dir.join("errors.png"),
        &plot::LineFigure {
            title: robot_io::titled("Estimation error along the path", robot),
            x_label: "path point".to_owned(),
            y_label: "error (mm)".to_owned(),
            series: run
                .methods
                .iter()
                .map(|m| plot::Series {
                    label: m.name.to_owned(),
                    points: m
                        .errors
                        .iter()
                        .enumerate()
                        .map(|(i, e)| ((i + 1) as f64, e * 1000.0))
                        .collect(),
                })
                .collect(),
            log_y: false,
        },
    )?;
    let mut report = String::from("# dscr simulate\n\n```text\n");
    report += text;
    report += "```\n\n## The path and the estimates\n\n![path](path.png)\n\n## Error along the path\n\n![errors](errors.png)\n";
    if let Some(summary) = trials {
        let mut out = create("trials.csv")?;
        let names: Vec<&str> = summary.methods.iter().map(|(n, _)| *n).collect();
        writeln!(out, "trial,{}", names.join(","))?;
        let count = summary.trial_means.first().map_or(0, Vec::len);
        for k in 0..count {
            let row: Vec<String> = summary
                .trial_means
                .iter()
                .map(|m| m.get(k).map_or(String::new(), |v| number::format(*v)))
                .collect();
            writeln!(out, "{},{}", k + 1, row.join(","))?;
        }
        out.commit()?;
        plot::histogram(
            &dir.join("histogram.png"),
            &plot::HistogramFigure {
                title: robot_io::titled(
                    &format!("Mean error per trial over {count} anchor-error draws"),
                    robot,
                ),
                x_label: "mean error per trial (mm)".to_owned(),
                series: names
                    .iter()
                    .zip(&summary.trial_means)
                    .map(|(n, v)| plot::HistogramSeries {
                        label: (*n).to_owned(),
                        values: v.iter().map(|e| e * 1000.0).collect(),
                    })
                    .collect(),
                bins: 40,
            },
        )?;
        report += "\n## Trials\n\nPer-trial mean errors in `trials.csv`.\n\n![histogram](histogram.png)\n";
    }
    output::write(&dir.join("report.md"), report.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A method that failed everywhere has a NaN mean: no ratio, no claim, never "NaNx".
    #[test]
    fn non_finite_means_give_no_ratio_and_no_claim() {
        assert_eq!(ratio(f64::NAN, 0.2), "-");
        assert_eq!(ratio(0.3, f64::NAN), "-");
        assert_eq!(ratio(0.3, 0.2), "1.50x");
        let nan = [
            ("conventional", f64::NAN),
            ("least-squares", 0.2),
            ("geometric", 0.1),
        ];
        assert_eq!(
            claim(&nan, "in this run"),
            "the paper's claim cannot be checked: conventional failed everywhere"
        );
        let text = claim(
            &[
                ("conventional", 0.3),
                ("least-squares", f64::NAN),
                ("geometric", 0.1),
            ],
            "in this run",
        );
        assert!(
            text.contains("DOES NOT HOLD") && text.contains("least-squares failed"),
            "{text}"
        );
        assert!(!text.contains("NaN"), "{text}");
    }
}
