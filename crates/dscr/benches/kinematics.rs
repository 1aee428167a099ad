//! Inverse kinematics and every forward-kinematics method on the built-in ARAS-CAM, over a
//! fixed set of random poses in its workspace. Each iteration handles all poses, so the time
//! per pose is the reported time divided by [`POSES`] (criterion shows it as throughput).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dscr::Robot;
use dscr::fk::{FkOptions, Method};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Poses per iteration.
const POSES: usize = 1000;

/// `POSES` poses drawn uniformly from the robot's workspace, the same on every run.
fn poses(robot: &Robot) -> Vec<Vector3<f64>> {
    let workspace = robot
        .workspace()
        .expect("the built-in robot has a workspace");
    let mut rng = ChaCha8Rng::seed_from_u64(0x0d5c_0001);
    (0..POSES)
        .map(|_| Vector3::from_fn(|k, _| rng.random_range(workspace.min[k]..workspace.max[k])))
        .collect()
}

fn kinematics(c: &mut Criterion) {
    let robot = dscr::robots::aras_cam();
    let n = robot.cable_count();
    let poses = poses(&robot);
    let readings: Vec<f64> = poses
        .iter()
        .flat_map(|p| robot.inverse_kinematics(p).expect("poses are finite"))
        .collect();

    let mut group = c.benchmark_group("aras-cam");
    group.throughput(Throughput::Elements(POSES as u64));
    group.bench_function("ik", |b| {
        let mut lengths = vec![0.0; n];
        b.iter(|| {
            for p in &poses {
                robot
                    .inverse_kinematics_into(black_box(p), &mut lengths)
                    .expect("poses are finite");
                black_box(&lengths);
            }
        });
    });
    for method in Method::ALL {
        let solver = method
            .solver(&robot, FkOptions::for_robot(&robot))
            .expect("every method works on the built-in robot");
        group.bench_function(method.name(), |b| {
            b.iter(|| {
                for lengths in readings.chunks_exact(n) {
                    let _ = black_box(solver.solve(black_box(lengths)));
                }
            });
        });
    }
    // Tracking: each pose warm-started from a point 1.7 cm away, as from the previous sample.
    let nonlinear = Method::Nonlinear
        .solver(&robot, FkOptions::for_robot(&robot))
        .expect("nonlinear works on the built-in robot");
    let previous: Vec<Vector3<f64>> = poses
        .iter()
        .map(|p| p + Vector3::new(0.01, -0.01, 0.01))
        .collect();
    group.bench_function("nonlinear-warm", |b| {
        b.iter(|| {
            for (lengths, start) in readings.chunks_exact(n).zip(&previous) {
                let _ = black_box(nonlinear.solve_near(black_box(lengths), start));
            }
        });
    });
    group.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
