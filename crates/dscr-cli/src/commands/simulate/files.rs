//! The files `dscr simulate --out DIR` writes: the path and summary CSVs, the pictures, the
//! report, and with trials the per-trial means and their histogram.

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use dscr::sim::{SimRun, TrialsSummary};

use crate::number;
use crate::output::{self, AtomicFile};
use crate::plot;
use crate::robot_io;

/// The files `--out` writes (trials.csv and histogram.png only with `--trials`).
pub const OUTPUT_FILES: [&str; 7] = [
    "path.csv",
    "summary.csv",
    "path.png",
    "errors.png",
    "report.md",
    "trials.csv",
    "histogram.png",
];

/// Writes every file of `--out` into `dir`.
pub fn write(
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
            header.push(format!("{}_{c}", m.name()));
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
            m.name(),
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
            label: m.name().to_owned(),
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
                    label: m.name().to_owned(),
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
        let names: Vec<&str> = summary.methods.iter().map(|(e, _)| e.name()).collect();
        writeln!(out, "trial,{}", names.join(","))?;
        let count = summary.trials();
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
