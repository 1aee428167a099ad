//! `dscr bench`: how fast ik and each fk method are on this machine.

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use dscr::fk::{FkOptions, ForwardKinematics, Method};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::Outcome;

/// Seed of the random poses: every run measures the same poses.
const SEED: u64 = 2026;

/// One measured task.
#[derive(serde::Serialize)]
struct Measurement<'a> {
    task: &'static str,
    method: &'static str,
    n: usize,
    ns_per_solve: f64,
    solves: u64,
    failures: u64,
    max_error_m: f64,
    robot: &'a str,
}

pub fn run(robot: &dscr::Robot, json: bool, poses: usize, seconds: f64) -> Result<Outcome> {
    if poses == 0 {
        bail!("--poses must be at least 1");
    }
    if !(seconds > 0.0 && seconds <= 600.0) {
        bail!("--seconds {seconds} must be in (0, 600]");
    }
    let budget = Duration::from_secs_f64(seconds);
    let truths = random_poses(robot, poses);
    let n = robot.cable_count();
    let mut readings = vec![0.0; poses * n];
    for (pose, out) in truths.iter().zip(readings.chunks_mut(n)) {
        robot.inverse_kinematics_into(pose, out)?;
    }

    let mut results = Vec::new();
    let mut scratch = vec![0.0; n];
    let (ns, solves) = repeat(budget, poses, |k| {
        let _ = black_box(robot.inverse_kinematics_into(black_box(&truths[k]), &mut scratch));
    });
    results.push(Measurement {
        task: "ik",
        method: "ik",
        n,
        ns_per_solve: ns,
        solves,
        failures: 0,
        max_error_m: 0.0,
        robot: robot.name(),
    });
    let options = FkOptions::for_robot(robot);
    for method in Method::ALL {
        let solver = method.solver(robot, options)?;
        let (failures, max_error) = accuracy(solver.as_ref(), &readings, &truths, n);
        let (ns, solves) = repeat(budget, poses, |k| {
            let _ = black_box(solver.solve(black_box(&readings[k * n..(k + 1) * n])));
        });
        results.push(Measurement {
            task: "fk",
            method: method.name(),
            n,
            ns_per_solve: ns,
            solves,
            failures,
            max_error_m: max_error,
            robot: robot.name(),
        });
    }
    print(&results, json)?;
    Ok(Outcome::Success)
}

/// Uniform random poses in the robot's workspace; without one, in a box below the anchors.
fn random_poses(robot: &dscr::Robot, count: usize) -> Vec<Vector3<f64>> {
    let (min, max) = match robot.workspace() {
        Some(w) => (w.min, w.max),
        None => {
            let lo = robot
                .anchors()
                .fold(Vector3::repeat(f64::INFINITY), |a, b| a.inf(&b));
            let hi = robot
                .anchors()
                .fold(Vector3::repeat(f64::NEG_INFINITY), |a, b| a.sup(&b));
            let centre = (lo + hi) / 2.0;
            let half = (hi - lo) * 0.3;
            let span = robot.span();
            (
                Vector3::new(centre.x - half.x, centre.y - half.y, lo.z - 0.5 * span),
                Vector3::new(centre.x + half.x, centre.y + half.y, lo.z - 0.05 * span),
            )
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    (0..count)
        .map(|_| Vector3::from_fn(|k, _| rng.random_range(min[k]..=max[k])))
        .collect()
}

/// Failed solves and the largest position error (m) over all poses.
fn accuracy(
    solver: &dyn ForwardKinematics,
    readings: &[f64],
    truths: &[Vector3<f64>],
    n: usize,
) -> (u64, f64) {
    let mut failures = 0;
    let mut max_error: f64 = 0.0;
    for (pose, truth) in readings.chunks(n).zip(truths) {
        match solver.solve(pose) {
            Ok(s) if s.converged => max_error = max_error.max((s.position - truth).norm()),
            _ => failures += 1,
        }
    }
    (failures, max_error)
}

/// Calls `f(pose index)` over all poses, round after round, until `budget` has passed;
/// nanoseconds per call and the number of calls.
fn repeat(budget: Duration, poses: usize, mut f: impl FnMut(usize)) -> (f64, u64) {
    let start = Instant::now();
    let mut calls = 0u64;
    while start.elapsed() < budget {
        for k in 0..poses {
            f(k);
        }
        calls += poses as u64;
    }
    (start.elapsed().as_nanos() as f64 / calls as f64, calls)
}

fn print(results: &[Measurement], json: bool) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if json {
        for m in results {
            writeln!(out, "{}", serde_json::to_string(m)?)?;
        }
    } else {
        writeln!(
            out,
            "{:<5} {:<14} {:>3} {:>12} {:>12} {:>9} {:>14}",
            "task", "method", "n", "ns/solve", "solves", "failures", "max error (m)"
        )?;
        for m in results {
            writeln!(
                out,
                "{:<5} {:<14} {:>3} {:>12.1} {:>12} {:>9} {:>14.3e}",
                m.task, m.method, m.n, m.ns_per_solve, m.solves, m.failures, m.max_error_m
            )?;
        }
    }
    out.flush()?;
    Ok(())
}
