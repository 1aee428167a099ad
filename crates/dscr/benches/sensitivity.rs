//! The sensitivity index on the built-in ARAS-CAM: the exact zonotope algorithm against corner
//! enumeration on the 16 columns of `J` over random poses of the workspace, the same on 16
//! random generators in general position, and a 141 x 101 x 4 map (0.05 m steps over the
//! workspace at the paper's heights). Each iteration handles all poses, so the time per index
//! is the reported time divided by [`POSES`] (criterion shows it as throughput).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dscr::Robot;
use dscr::sensitivity::{
    Norm, ParameterSet, jacobians, sensitivity, sensitivity_map, zonotope_max_norm,
};
use dscr::testing::brute_force_max_norm;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Poses per iteration.
const POSES: usize = 100;

/// `POSES` poses drawn uniformly from the robot's workspace, the same on every run.
fn poses(robot: &Robot) -> Vec<Vector3<f64>> {
    dscr::testing::random_poses(robot, POSES, 0x0d5c_0002)
}

/// The columns of `J` at each pose: the generators of the `all` index.
fn columns(robot: &Robot, poses: &[Vector3<f64>]) -> Vec<Vec<Vector3<f64>>> {
    poses
        .iter()
        .map(|p| {
            let j = jacobians(robot, p)
                .expect("workspace poses are below the anchors")
                .j;
            j.column_iter()
                .map(|c| Vector3::new(c[0], c[1], c[2]))
                .collect()
        })
        .collect()
}

/// `POSES` sets of 16 generators with independent uniform components: no two parallel.
fn random_generators() -> Vec<Vec<Vector3<f64>>> {
    let mut rng = ChaCha8Rng::seed_from_u64(0x0d5c_0003);
    (0..POSES)
        .map(|_| {
            (0..16)
                .map(|_| Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)))
                .collect()
        })
        .collect()
}

fn index(c: &mut Criterion) {
    let robot = dscr::robots::aras_cam();
    let poses = poses(&robot);
    let mut group = c.benchmark_group("sensitivity all inf");
    group.throughput(Throughput::Elements(POSES as u64));
    for (inputs, name) in [
        (columns(&robot, &poses), "columns of J"),
        (random_generators(), "16 random generators"),
    ] {
        group.bench_function(format!("zonotope, {name}"), |b| {
            b.iter(|| {
                for g in &inputs {
                    black_box(zonotope_max_norm(black_box(g)));
                }
            });
        });
        group.bench_function(format!("brute force, {name}"), |b| {
            b.iter(|| {
                for g in &inputs {
                    black_box(brute_force_max_norm(black_box(g)));
                }
            });
        });
    }
    group.bench_function("sensitivity(), whole call", |b| {
        b.iter(|| {
            for p in &poses {
                let _ = black_box(sensitivity(
                    &robot,
                    black_box(p),
                    ParameterSet::All,
                    Norm::Infinity,
                ));
            }
        });
    });
    group.finish();
}

fn map(c: &mut Criterion) {
    let robot = dscr::robots::aras_cam();
    let xs: Vec<f64> = (0..141).map(|i| -3.5 + 0.05 * i as f64).collect();
    let ys: Vec<f64> = (0..101).map(|i| -2.5 + 0.05 * i as f64).collect();
    let heights = [-0.5, -1.0, -2.0, -3.0];
    let mut group = c.benchmark_group("sensitivity map");
    group.sample_size(20);
    group.throughput(Throughput::Elements(
        (xs.len() * ys.len() * heights.len()) as u64,
    ));
    group.bench_function("all inf, 141 x 101 x 4", |b| {
        b.iter(|| {
            sensitivity_map(
                &robot,
                ParameterSet::All,
                Norm::Infinity,
                black_box(&xs),
                &ys,
                &heights,
                &|_| {},
            )
            .expect("the paper's heights are below the anchors")
        });
    });
    group.finish();
}

criterion_group!(benches, index, map);
criterion_main!(benches);
