//! `dscr bench`: how fast ik and each fk method are on this machine. The scenarios come from
//! [`dscr::testing`]; the tasks beyond ik and fk are in [`tasks`].

mod tasks;

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use dscr::fk::{FkOptions, ForwardKinematics, Method};
use dscr::testing::random_poses;
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::number;

/// Seed of the random poses: every run measures the same poses.
const SEED: u64 = 2026;

/// Pose counts of the calibration measurements (`n` of their lines).
const CALIBRATION_POSES: [usize; 2] = [30, 3000];

/// Poses of the geometric method's measurement.
const GEOMETRIC_POSES: usize = 200;

/// The geometric method's default centroid tolerance (m).
const GEOMETRIC_TOLERANCE: f64 = 1e-4;

/// One measured task.
#[derive(serde::Serialize)]
pub(super) struct Measurement<'a> {
    task: &'static str,
    method: &'static str,
    n: usize,
    ns_per_solve: f64,
    solves: u64,
    failures: u64,
    max_error_m: f64,
    /// For the exact sensitivity index: the largest deviation from brute force, relative.
    #[serde(skip_serializing_if = "Option::is_none")]
    max_relative_deviation: Option<f64>,
    /// For the centroid estimators: the accuracy of the centroid (m), the geometric method's
    /// tolerance or Monte Carlo's standard error.
    #[serde(skip_serializing_if = "Option::is_none")]
    accuracy_m: Option<f64>,
    /// For `track`: samples per second through the whole line loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    samples_per_second: Option<f64>,
    robot: &'a str,
}

impl<'a> Measurement<'a> {
    /// A measurement with no failure, error or accuracy to report.
    pub(super) fn new(
        task: &'static str,
        method: &'static str,
        n: usize,
        (ns_per_solve, solves): (f64, u64),
        robot: &'a dscr::Robot,
    ) -> Self {
        Self {
            task,
            method,
            n,
            ns_per_solve,
            solves,
            failures: 0,
            max_error_m: 0.0,
            max_relative_deviation: None,
            accuracy_m: None,
            samples_per_second: None,
            robot: robot.name(),
        }
    }
}

pub fn run(robot: &dscr::Robot, json: bool, poses: usize, seconds: f64) -> Result<Outcome> {
    args::check("--poses", poses as f64, Rule::AtLeast(1.0))?;
    if !(seconds > 0.0 && seconds <= 600.0) {
        bail!(
            "--seconds must be in (0, 600] (got {})",
            number::format(seconds)
        );
    }
    let budget = Duration::from_secs_f64(seconds);
    let truths = random_poses(robot, poses, SEED);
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
    results.push(Measurement::new("ik", "ik", n, (ns, solves), robot));
    let options = FkOptions::for_robot(robot);
    for method in Method::STRAIGHT_CABLE {
        let solver = match method.solver(robot, options) {
            Ok(solver) => solver,
            // The geometric method needs an anchor radius; a robot without one skips it.
            Err(_) if method == Method::Geometric => continue,
            Err(e) => return Err(e.into()),
        };
        // The geometric method takes a fraction of a millisecond: fewer poses keep the bench short.
        let count = if method == Method::Geometric {
            poses.min(GEOMETRIC_POSES)
        } else {
            poses
        };
        let (failures, max_error) =
            accuracy(solver.as_ref(), &readings[..count * n], &truths[..count], n);
        let (ns, solves) = repeat(budget, count, |k| {
            let _ = black_box(solver.solve(black_box(&readings[k * n..(k + 1) * n])));
        });
        results.push(Measurement {
            failures,
            max_error_m: max_error,
            accuracy_m: (method == Method::Geometric).then_some(GEOMETRIC_TOLERANCE),
            ..Measurement::new("fk", method.name(), n, (ns, solves), robot)
        });
        // The closed forms' position alone, without the trust diagnostics.
        if matches!(method, Method::Conventional | Method::LeastSquares) {
            let (failures, max_error) = errors(&readings[..count * n], &truths[..count], n, |p| {
                solver.solve_position(p).ok()
            });
            let (ns, solves) = repeat(budget, count, |k| {
                let _ = black_box(solver.solve_position(black_box(&readings[k * n..(k + 1) * n])));
            });
            results.push(Measurement {
                failures,
                max_error_m: max_error,
                ..Measurement::new("fk-position", method.name(), n, (ns, solves), robot)
            });
        }
    }
    if robot.anchor_radius().is_some_and(|r| r > 0.0) {
        tasks::geometric_against_monte_carlo(robot, &readings[..n], budget, &mut results)?;
    }
    tasks::sensitivity_tasks(robot, &truths, budget, &mut results)?;
    for count in CALIBRATION_POSES {
        tasks::calibration_task(robot, count, budget, &mut results)?;
    }
    tasks::track_task(robot, budget, &mut results)?;
    tasks::statics_task(robot, &truths, budget, &mut results)?;
    tasks::sag_tasks(robot, &truths, budget, &mut results)?;
    print(&results, json)?;
    Ok(Outcome::Success)
}

/// Failed solves and the largest position error (m) over all poses.
pub(super) fn accuracy(
    solver: &dyn ForwardKinematics,
    readings: &[f64],
    truths: &[Vector3<f64>],
    n: usize,
) -> (u64, f64) {
    errors(readings, truths, n, |pose| {
        solver
            .solve(pose)
            .ok()
            .filter(|s| s.converged)
            .map(|s| s.position)
    })
}

/// Failures and the largest error (m) of `position` over the poses.
fn errors(
    readings: &[f64],
    truths: &[Vector3<f64>],
    n: usize,
    position: impl Fn(&[f64]) -> Option<Vector3<f64>>,
) -> (u64, f64) {
    let mut failures = 0;
    let mut max_error: f64 = 0.0;
    for (pose, truth) in readings.chunks(n).zip(truths) {
        match position(pose) {
            Some(p) => max_error = max_error.max((p - truth).norm()),
            None => failures += 1,
        }
    }
    (failures, max_error)
}

/// Calls `f(pose index)` over all poses, round after round, until `budget` has passed;
/// nanoseconds per call and the number of calls.
pub(super) fn repeat(budget: Duration, poses: usize, mut f: impl FnMut(usize)) -> (f64, u64) {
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

/// Calls `f` until `budget` has passed, at least once; nanoseconds per call and the number
/// of calls.
pub(super) fn repeat_whole(
    budget: Duration,
    mut f: impl FnMut() -> Result<()>,
) -> Result<(f64, u64)> {
    let start = Instant::now();
    let mut calls = 0u64;
    while calls == 0 || start.elapsed() < budget {
        f()?;
        calls += 1;
    }
    Ok((start.elapsed().as_nanos() as f64 / calls as f64, calls))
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
            "{:<15} {:<14} {:>3} {:>12} {:>12} {:>9} {:>14}",
            "task", "method", "n", "ns/solve", "solves", "failures", "max error"
        )?;
        for m in results {
            writeln!(
                out,
                "{:<15} {:<14} {:>3} {:>12.1} {:>12} {:>9} {:>14.3e}",
                m.task,
                m.method,
                m.n,
                m.ns_per_solve,
                m.solves,
                m.failures,
                m.max_relative_deviation.unwrap_or(m.max_error_m)
            )?;
        }
        writeln!(
            out,
            "max error: ik/fk, metres from the true pose; sensitivity, relative to brute force"
        )?;
    }
    out.flush()?;
    Ok(())
}
