//! The tasks of `dscr bench` beyond ik and fk: `track` on a recorded stream, the geometric
//! centroid against Monte Carlo, a self-calibration and the sensitivity index.

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use dscr::fk::{FkOptions, ForwardKinematics, Method};
use dscr::testing::CalibrationScenario;
use nalgebra::Vector3;

use super::{Measurement, SEED, repeat, repeat_whole};
use crate::Outcome;

/// Samples of the recorded stream `track` is measured on.
const TRACK_SAMPLES: usize = 20_000;

/// `dscr track` on a recorded stream, as it runs on a pipe: CSV lines `t,l1..ln` along a
/// smooth loop through the workspace (about 2 cm between samples), through the whole line
/// loop (parse, warm-started `nonlinear` solve, format) into memory.
pub(super) fn track_task<'a>(
    robot: &'a dscr::Robot,
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    use crate::args::StreamFormat;
    use crate::commands::track::Tracker;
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
    let mut text = format!("t,{}\n", crate::commands::length_columns(n).join(","));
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
        Tracker::new(solver.as_ref(), robot).run(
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
pub(super) fn geometric_against_monte_carlo<'a>(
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
pub(super) fn calibration_task<'a>(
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
    let (ns, solves) = repeat_whole(budget, || {
        black_box(calibrate(robot, black_box(measurements), &options)?);
        Ok(())
    })?;
    results.push(Measurement {
        failures: u64::from(!result.converged),
        max_error_m: scenario.largest_anchor_error(&result.anchors),
        ..Measurement::new("calibrate", "schur", count, (ns, solves), robot)
    });
    Ok(())
}

/// The exact index of all 4n parameters (inf-norm) by the zonotope and by corner enumeration,
/// and a whole default map (141 x 101 x 4 points for the built-in robot).
pub(super) fn sensitivity_tasks<'a>(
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
    let grid = crate::commands::sensitivity::map_grid(robot, &[], None)?;
    let points = grid.len();
    let (ns, rounds) = repeat_whole(budget, || {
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
        Ok(())
    })?;
    let ns = ns / points as f64;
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

/// The tension distribution at the random poses, with the robot's platform or, for a robot
/// without one, a 2 kg platform (the speed does not depend on the mass); `failures` counts
/// the poses where no distribution within the limits exists.
pub(super) fn statics_task<'a>(
    robot: &'a dscr::Robot,
    poses: &[Vector3<f64>],
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    let loaded = match robot.platform() {
        Some(_) => robot.clone(),
        None => robot.clone().with_platform(dscr::Platform::new(2.0)?),
    };
    let mut failures = 0;
    for p in poses {
        if !loaded.tension_distribution(p).is_ok_and(|d| d.feasible()) {
            failures += 1;
        }
    }
    let timing = repeat(budget, poses.len(), |k| {
        let _ = black_box(loaded.tension_distribution(black_box(&poses[k])));
    });
    results.push(Measurement {
        failures,
        ..Measurement::new("statics", "min-2-norm", robot.cable_count(), timing, robot)
    });
    Ok(())
}

/// The sag model's inverse kinematics (the tension criterion) and forward kinematics
/// (`--method sag`, and with its check for other equilibria, `sag-fk-checked`) at the random poses, on the robot's own sag
/// model or, for a robot without one, on its anchors with a 2 kg platform on 2 mm steel cable
/// (0.015 kg/m, EA 200 kN); none for a robot with pulleys (the sag model takes none yet) or
/// where no pose is held. `failures` counts the poses without readings (a cable would go
/// slack) for ik, and the solves that fail or miss their pose for fk; `max_error_m` is fk's
/// largest distance from the pose.
pub(super) fn sag_tasks<'a>(
    robot: &'a dscr::Robot,
    poses: &[Vector3<f64>],
    budget: Duration,
    results: &mut Vec<Measurement<'a>>,
) -> Result<()> {
    use dscr::sag::SagModel;
    use dscr::{CableMaterial, Platform};
    // The sag model takes no pulleys yet: a robot with pulleys has no sag lines.
    if robot.has_pulleys() {
        return Ok(());
    }
    let sagging = match SagModel::for_robot(robot)? {
        Some(_) => robot.clone(),
        None => {
            let steel = CableMaterial::default()
                .with_ea(200e3)?
                .with_mass_per_length(0.015)?;
            let cables = robot
                .cables()
                .iter()
                .map(|c| c.clone().with_material(steel))
                .collect();
            dscr::Robot::new(robot.name(), cables)?.with_platform(
                robot
                    .platform()
                    .copied()
                    .map_or_else(|| Platform::new(2.0), Ok)?,
            )
        }
    };
    let Some(model) = SagModel::for_robot(&sagging)? else {
        bail!("the sag bench's robot has no sag model");
    };
    let n = robot.cable_count();
    let mut held = Vec::new();
    let mut readings = Vec::new();
    for p in poses {
        if let Ok(pose) = model.inverse_kinematics(p) {
            held.push(*p);
            readings.extend_from_slice(pose.readings());
        }
    }
    if held.is_empty() {
        // Every pose leaves a cable slack: nothing to time.
        return Ok(());
    }
    let timing = repeat(budget, poses.len(), |k| {
        let _ = black_box(model.inverse_kinematics(black_box(&poses[k])));
    });
    results.push(Measurement {
        failures: (poses.len() - held.len()) as u64,
        ..Measurement::new("sag-ik", "tension-criterion", n, timing, robot)
    });
    let options = FkOptions::for_robot(&sagging);
    for (task, check) in [("sag-fk", false), ("sag-fk-checked", true)] {
        let solver = Method::Sag.solver(&sagging, options.with_equilibrium_check(check))?;
        let (failures, max_error) = super::accuracy(solver.as_ref(), &readings, &held, n);
        let timing = repeat(budget, held.len(), |k| {
            let _ = black_box(solver.solve(black_box(&readings[k * n..(k + 1) * n])));
        });
        results.push(Measurement {
            failures,
            max_error_m: max_error,
            ..Measurement::new(task, "sag", n, timing, robot)
        });
    }
    Ok(())
}
