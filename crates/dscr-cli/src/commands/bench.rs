//! `dscr bench`: how fast ik and each fk method are on this machine.

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use dscr::fk::{FkOptions, ForwardKinematics, Method};
use dscr::testing::{CalibrationScenario, random_poses};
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
struct Measurement<'a> {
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
    fn new(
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
    for method in Method::ALL {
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
        geometric_against_monte_carlo(robot, &readings[..n], budget, &mut results)?;
    }
    sensitivity_tasks(robot, &truths, budget, &mut results)?;
    for count in CALIBRATION_POSES {
        calibration_task(robot, count, budget, &mut results)?;
    }
    track_task(robot, budget, &mut results)?;
    print(&results, json)?;
    Ok(Outcome::Success)
}

/// Samples of the recorded stream `track` is measured on.
const TRACK_SAMPLES: usize = 20_000;

/// `dscr track` on a recorded stream, as it runs on a pipe: CSV lines `t,l1..ln` along a
/// smooth loop through the workspace (about 2 cm between samples), through the whole line
/// loop (parse, warm-started `nonlinear` solve, format) into memory.
fn track_task<'a>(
    robot: &'a dscr::Robot,
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    use super::track::Tracker;
    use crate::args::StreamFormat;
    use std::io::BufReader;

    let w = robot.workspace_or_default();
    let (c, half) = (w.centre(), (w.max - w.min) / 2.0);
    let path: Vec<Vector3<f64>> = (0..TRACK_SAMPLES)
        .map(|k| {
            let a = k as f64 * 0.01;
            c + Vector3::new(
                0.8 * half.x * a.cos(),
                0.8 * half.y * a.sin(),
                0.6 * half.z * (0.37 * a).sin(),
            )
        })
        .collect();
    let n = robot.cable_count();
    let mut text = format!("t,{}\n", super::length_columns(n).join(","));
    for (k, p) in path.iter().enumerate() {
        text.push_str(&k.to_string());
        for l in robot.inverse_kinematics(p)? {
            text.push(',');
            crate::number::write(&mut text, l);
        }
        text.push('\n');
    }
    let solver = Method::Nonlinear.solver(robot, FkOptions::for_robot(robot))?;
    let stream = |output: &mut Vec<u8>| {
        Tracker::new(solver.as_ref(), Method::Nonlinear, n).run(
            "the bench stream",
            StreamFormat::Csv,
            BufReader::new(text.as_bytes()),
            output,
        )
    };
    // Once for the answers, checked against the path; then timed.
    let mut output = Vec::with_capacity(2 * text.len());
    let outcome = stream(&mut output)?;
    let failures = match outcome {
        Outcome::Success => 0,
        Outcome::RowsFailed(k) => k as u64,
    };
    let mut max_error: f64 = 0.0;
    for (line, truth) in String::from_utf8_lossy(&output).lines().skip(1).zip(&path) {
        let mut fields = line.split(',').skip(n + 1);
        let p: Vec<f64> = fields
            .by_ref()
            .take(3)
            .filter_map(|f| f.parse().ok())
            .collect();
        if let [x, y, z] = p[..] {
            max_error = max_error.max((Vector3::new(x, y, z) - truth).norm());
        }
    }
    let (ns, calls) = repeat(budget, 1, |_| {
        output.clear();
        let _ = black_box(stream(&mut output));
    });
    let ns_per_sample = ns / TRACK_SAMPLES as f64;
    results.push(Measurement {
        failures,
        max_error_m: max_error,
        samples_per_second: Some(1e9 / ns_per_sample),
        ..Measurement::new(
            "track",
            "nonlinear",
            n,
            (ns_per_sample, calls * TRACK_SAMPLES as u64),
            robot,
        )
    });
    Ok(())
}

/// The geometric centroid against Monte Carlo rejection sampling at the same accuracy, on the
/// first pose: Monte Carlo with as many samples as fit in `budget` (at least a pilot's
/// 100,000), then the geometric method with its tolerance set to the standard error Monte
/// Carlo reached.
fn geometric_against_monte_carlo<'a>(
    robot: &'a dscr::Robot,
    pose: &[f64],
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    use dscr::fk::{Geometric, monte_carlo_centroid};
    let radius = robot.anchor_radius().unwrap_or(0.0);
    let pilot = 100_000u64;
    let start = Instant::now();
    monte_carlo_centroid(robot, pose, radius, pilot, SEED)?;
    let per_sample = start.elapsed().as_secs_f64() / pilot as f64;
    let samples = ((budget.as_secs_f64() / per_sample) as u64).max(pilot);
    let start = Instant::now();
    let (mc_centroid, _, error) = monte_carlo_centroid(robot, pose, radius, samples, SEED)?;
    let mc_ns = start.elapsed().as_nanos() as f64;

    let geometric = Geometric::new(robot)?
        .with_home_correction(false)
        .with_tolerance(error)?;
    let (ns, solves) = repeat(budget, 1, |_| {
        let _ = black_box(geometric.solve(black_box(pose)));
    });
    let solution = geometric.solve(pose)?;
    let centroid = solution.region.map_or(solution.position, |r| r.centroid);
    results.push(Measurement {
        accuracy_m: Some(error),
        ..Measurement::new(
            "fk",
            "geometric-matched",
            robot.cable_count(),
            (ns, solves),
            robot,
        )
    });
    results.push(Measurement {
        // How far Monte Carlo's centroid lies from the geometric one (m).
        max_error_m: (mc_centroid - centroid).norm(),
        accuracy_m: Some(error),
        ..Measurement::new("fk", "monte-carlo", robot.cable_count(), (mc_ns, 1), robot)
    });
    Ok(())
}

/// A whole self-calibration from `count` poses: the shared calibration scenario
/// ([`CalibrationScenario`]: 5 % anchor error, three reference marks, random poses in the
/// workspace, 0.5 mm length noise). `max_error_m` is the largest anchor error of the result.
fn calibration_task<'a>(
    robot: &'a dscr::Robot,
    count: usize,
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    use dscr::calibration::{CalibrationOptions, calibrate};
    let scenario = CalibrationScenario::new(robot, count, SEED)?;
    let measurements = &scenario.measurements;
    let options = CalibrationOptions::default();
    let result = calibrate(robot, measurements, &options)?;
    let start = Instant::now();
    let mut solves = 0u64;
    while solves == 0 || start.elapsed() < budget {
        black_box(calibrate(robot, black_box(measurements), &options)?);
        solves += 1;
    }
    let ns = start.elapsed().as_nanos() as f64 / solves as f64;
    results.push(Measurement {
        failures: u64::from(!result.converged),
        max_error_m: scenario.largest_anchor_error(&result.anchors),
        ..Measurement::new("calibrate", "schur", count, (ns, solves), robot)
    });
    Ok(())
}

/// The exact index of all 4n parameters (inf-norm) by the zonotope and by corner enumeration,
/// and a whole default map (141 x 101 x 4 points for the built-in robot).
fn sensitivity_tasks<'a>(
    robot: &'a dscr::Robot,
    truths: &[Vector3<f64>],
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    use dscr::sensitivity::{Norm, ParameterSet, jacobians, sensitivity_map, zonotope_max_norm};
    use dscr::testing::{BRUTE_FORCE_MAX_GENERATORS, brute_force_max_norm};
    let n = robot.cable_count();
    let generators: Vec<Vec<Vector3<f64>>> = truths
        .iter()
        .take(200)
        .filter_map(|p| jacobians(robot, p).ok())
        .filter(|j| !j.singular)
        .map(|j| {
            j.j.column_iter()
                .map(|c| Vector3::new(c[0], c[1], c[2]))
                .collect()
        })
        .collect();
    if generators.is_empty() {
        bail!("no pose of the workspace gives a regular Jacobian");
    }
    let (ns, solves) = repeat(budget, generators.len(), |k| {
        black_box(zonotope_max_norm(black_box(&generators[k])));
    });
    let mut zonotope = Measurement::new("sensitivity", "zonotope", n, (ns, solves), robot);
    // Corner enumeration doubles with every parameter: measure it up to 5 cables (2^20
    // corners, milliseconds per index), as the reference the zonotope is compared with.
    if 4 * n <= BRUTE_FORCE_MAX_GENERATORS.min(20) {
        // The zonotope's deviation from the reference, relative to the index.
        let deviation = generators
            .iter()
            .filter_map(|g| brute_force_max_norm(g).map(|b| (zonotope_max_norm(g) - b).abs() / b))
            .fold(0.0, f64::max);
        zonotope.max_relative_deviation = Some(deviation);
        let (ns, solves) = repeat(budget, generators.len(), |k| {
            black_box(brute_force_max_norm(black_box(&generators[k])));
        });
        results.push(zonotope);
        results.push(Measurement::new(
            "sensitivity",
            "brute-force",
            n,
            (ns, solves),
            robot,
        ));
    } else {
        results.push(zonotope);
    }
    let grid = super::sensitivity::map_grid(robot, &[], None)?;
    let points = grid.len();
    let start = Instant::now();
    let mut rounds = 0u64;
    while rounds == 0 || start.elapsed() < budget {
        let map = sensitivity_map(
            robot,
            ParameterSet::All,
            Norm::Infinity,
            &grid.xs,
            &grid.ys,
            &grid.heights,
            &|_| {},
        )?;
        black_box(map);
        rounds += 1;
    }
    let ns = start.elapsed().as_nanos() as f64 / (rounds as f64 * points as f64);
    let solves = rounds * points as u64;
    results.push(Measurement::new(
        "sensitivity-map",
        "zonotope",
        n,
        (ns, solves),
        robot,
    ));
    Ok(())
}

/// Failed solves and the largest position error (m) over all poses.
fn accuracy(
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
