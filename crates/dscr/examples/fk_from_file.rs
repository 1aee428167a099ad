//! Forward kinematics of a log of encoder readings: each row's end-effector position (m) and
//! what it takes to trust it.
//!
//! ```text
//! cargo run -p dscr --release --example fk_from_file -- [ROBOT.toml READINGS.csv [METHOD]]
//! ```
//!
//! `READINGS.csv` has a header row and the columns `l1..ln` (m), found by name; other columns
//! are ignored. `METHOD` is `conventional`, `least-squares`, `nonlinear` (the default) or
//! `geometric`. Without arguments it uses the built-in ARAS-CAM and readings generated along
//! the paper's spiral with up to 1 mm of encoder error, plus a pose close under the anchor
//! plane (near-singular) and a row that no position has.

mod common;

use std::error::Error;
use std::process::ExitCode;

use dscr::Robot;
use dscr::fk::{FkOptions, FkSolution, Method};
use nalgebra::Vector3;

use common::{Csv, read_robot, reading_columns};

/// Poses of the generated spiral.
const SPIRAL_POINTS: usize = 12;

/// One row of readings (m), or why the row could not be read, with its label.
type Row = (String, Result<Vec<f64>, String>);

fn main() -> ExitCode {
    common::main_with(run)
}

fn run(args: &[String]) -> Result<(), Box<dyn Error>> {
    let (robot, rows, method) = match args {
        [] => {
            let robot = dscr::robots::aras_cam();
            let rows = generated_rows(&robot)?;
            (robot, rows, Method::Nonlinear)
        }
        [robot_path, readings_path, rest @ ..] if rest.len() <= 1 => {
            let robot = read_robot(robot_path)?;
            let rows = file_rows(&robot, readings_path)?;
            let method = rest.first().map_or(Ok(Method::Nonlinear), |m| m.parse())?;
            (robot, rows, method)
        }
        _ => {
            return Err("usage: fk_from_file [ROBOT.toml READINGS.csv [METHOD]]".into());
        }
    };
    let solver = method.solver(&robot, FkOptions::for_robot(&robot))?;
    println!(
        "{}: {} cables, method {method}, {} rows\n",
        robot.name(),
        robot.cable_count(),
        rows.len()
    );
    println!(
        "{:>8} {:>9} {:>9} {:>9} {:>12} {:>9} {:>5}  warnings",
        "row", "x (m)", "y (m)", "z (m)", "residual (m)", "condition", "iter"
    );
    let (mut failed, mut warned) = (0, 0);
    for (label, readings) in &rows {
        let solved = readings
            .as_ref()
            .map_err(Clone::clone)
            .and_then(|readings| solver.solve(readings).map_err(|e| e.to_string()));
        match solved {
            Ok(solution) => {
                warned += usize::from(!solution.warnings.is_empty());
                println!("{label:>8} {}", describe(&solution));
            }
            Err(e) => {
                failed += 1;
                println!("{label:>8} error: {e}");
            }
        }
    }
    println!(
        "\n{} rows: {} solved ({warned} with warnings), {failed} failed",
        rows.len(),
        rows.len() - failed
    );
    Ok(())
}

/// Position and diagnostics of one solve, in the columns of the table.
fn describe(s: &FkSolution) -> String {
    let warnings = if s.warnings.is_empty() {
        "-".to_owned()
    } else {
        s.warnings.to_string()
    };
    format!(
        "{:>9.4} {:>9.4} {:>9.4} {:>12.2e} {:>9.1} {:>5}  {warnings}",
        s.position.x, s.position.y, s.position.z, s.residual_rms, s.condition, s.iterations
    )
}

/// The readings of every record of the CSV file at `path`; a record that cannot be read is
/// a row error.
fn file_rows(robot: &Robot, path: &str) -> Result<Vec<Row>, Box<dyn Error>> {
    let csv = Csv::read(path)?;
    let columns = csv.columns(&reading_columns(robot.cable_count()))?;
    Ok(csv
        .records
        .iter()
        .map(|(line, fields)| (format!("line {line}"), csv.numbers(*line, fields, &columns)))
        .collect())
}

/// Readings along the paper's spiral through the workspace, each encoder off by -1, 0 or
/// +1 mm, then a pose 5 cm under the anchor plane and lengths no position has.
fn generated_rows(robot: &Robot) -> Result<Vec<Row>, Box<dyn Error>> {
    let mut poses = dscr::sim::spiral_path(&robot.workspace_or_default(), SPIRAL_POINTS);
    poses.push(Vector3::new(0.5, 0.5, -0.05));
    let mut rows = Vec::with_capacity(poses.len() + 1);
    for (k, pose) in poses.iter().enumerate() {
        let mut readings = robot.inverse_kinematics(pose)?;
        for (i, reading) in readings.iter_mut().enumerate() {
            *reading += 1e-3 * ((k + i) % 3) as f64 - 1e-3;
        }
        rows.push(((k + 1).to_string(), Ok(readings)));
    }
    let inconsistent = vec![1.0; robot.cable_count()];
    rows.push(((rows.len() + 1).to_string(), Ok(inconsistent)));
    Ok(rows)
}
