//! A sensitivity map of the built-in ARAS-CAM: the kinematic sensitivity index (THEORY.md
//! eq. 10), metres of end-effector error per metre of error in a set of parameters, on a 1 m
//! grid over the workspace at a few heights, printed as one table per height.
//!
//! ```text
//! cargo run -p dscr --release --example sensitivity_map -- [SET [NORM]]
//! ```
//!
//! `SET` is `lengths`, `anchor-x`, `anchor-y`, `anchor-z`, `anchors` (the default) or `all`;
//! `NORM` is `inf` (the paper's: every parameter off by at most 1 m independently, the
//! default) or `2`. The paper's findings show: the index is high near the anchor plane and
//! falls as the end effector goes lower, and (run it with `anchor-x`, then `anchor-z`) anchor
//! errors in x and y matter much more than in z.

// Only its `main_with`: this example reads no files.
#[allow(dead_code)]
mod common;

use std::error::Error;
use std::process::ExitCode;

use dscr::sensitivity::{Norm, ParameterSet, SensitivityMap, sensitivity_map};

/// Heights of the tables (m): from just under the anchor plane (z = 0) to the workspace's
/// bottom.
const HEIGHTS: [f64; 4] = [-0.5, -1.0, -2.0, -3.5];

/// Grid spacing (m).
const STEP: f64 = 1.0;

fn main() -> ExitCode {
    common::main_with(run)
}

fn run(args: &[String]) -> Result<(), Box<dyn Error>> {
    let (set, norm) = match args {
        [] => (ParameterSet::Anchors, Norm::Infinity),
        [set] => (set.parse()?, Norm::Infinity),
        [set, norm] => (set.parse()?, norm.parse()?),
        _ => return Err("usage: sensitivity_map [SET [NORM]]".into()),
    };
    let robot = dscr::robots::aras_cam();
    let workspace = robot.workspace_or_default();
    let xs = grid(workspace.min.x, workspace.max.x);
    let ys = grid(workspace.min.y, workspace.max.y);
    let map = sensitivity_map(&robot, set, norm, &xs, &ys, &HEIGHTS, &|_| {})?;
    println!(
        "{}: sensitivity index of `{set}` (norm {norm}), m of position error per m of error \
         in the parameters",
        robot.name()
    );
    for (h, z) in HEIGHTS.iter().enumerate() {
        print_table(&map, h, *z);
    }
    Ok(())
}

/// Points from `lo` to `hi` (m) every [`STEP`], `hi` included when it falls on the grid.
fn grid(lo: f64, hi: f64) -> Vec<f64> {
    let count = ((hi - lo) / STEP + 1e-9).floor() as usize + 1;
    (0..count).map(|k| lo + STEP * k as f64).collect()
}

/// The table of height `h` (at `z`, m): one row per y, one column per x, and the extremes.
fn print_table(map: &SensitivityMap, h: usize, z: f64) {
    println!("\nz = {z:.1} m");
    print!("{:>8}", "y \\ x");
    for x in &map.xs {
        print!("{x:>7.1}");
    }
    println!();
    let mut values = Vec::new();
    for (iy, y) in map.ys.iter().enumerate().rev() {
        print!("{y:>8.1}");
        for ix in 0..map.xs.len() {
            let value = map.get(h, iy, ix).unwrap_or(f64::NAN);
            values.push(value);
            print!("{value:>7.2}");
        }
        println!();
    }
    let (min, max) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    println!("{:>8} min {min:.2}, max {max:.2}", "");
}
