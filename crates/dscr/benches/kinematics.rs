//! Inverse kinematics, every forward-kinematics method and the tension distribution on the
//! built-in ARAS-CAM, over a fixed set of random poses in its workspace. Each iteration handles all poses, so the time
//! per pose is the reported time divided by [`POSES`] (criterion shows it as throughput).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dscr::Robot;
use dscr::fk::{FkOptions, ForwardKinematics, Geometric, Method, monte_carlo_centroid};
use nalgebra::Vector3;

/// Poses per iteration.
const POSES: usize = 1000;

/// `POSES` poses drawn uniformly from the robot's workspace, the same on every run.
fn poses(robot: &Robot) -> Vec<Vector3<f64>> {
    dscr::testing::random_poses(robot, POSES, 0x0d5c_0001)
}

/// `ik` on every pose into one reused buffer, as a benchmark of `group`.
fn bench_ik(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    robot: &Robot,
    poses: &[Vector3<f64>],
) {
    let mut lengths = vec![0.0; robot.cable_count()];
    group.bench_function("ik", |b| {
        b.iter(|| {
            for p in poses {
                robot
                    .inverse_kinematics_into(black_box(p), &mut lengths)
                    .expect("no pose is on a swivel axis");
                black_box(&lengths);
            }
        });
    });
}

/// `ik`, `nonlinear` and `least-squares` on the built-in ARAS-CAM with 30 mm pulleys, axis
/// up, on every cable (issue 13: under 1 us per nonlinear solve).
fn pulleys(c: &mut Criterion) {
    let pulley = dscr::winch::Pulley::new(0.03, [0.0, 0.0, 1.0]).expect("a valid pulley");
    let robot = dscr::robots::aras_cam()
        .with_pulleys(Some(pulley))
        .expect("pulleys fit the built-in robot");
    let n = robot.cable_count();
    let poses = poses(&robot);
    let readings: Vec<f64> = poses
        .iter()
        .flat_map(|p| {
            robot
                .inverse_kinematics(p)
                .expect("no pose is on a swivel axis")
        })
        .collect();
    let mut group = c.benchmark_group("aras-cam-pulleys");
    group.throughput(Throughput::Elements(POSES as u64));
    bench_ik(&mut group, &robot, &poses);
    for method in [Method::Nonlinear, Method::LeastSquares] {
        let solver = method
            .solver(&robot, FkOptions::for_robot(&robot))
            .expect("the method works with pulleys");
        group.bench_function(method.name(), |b| {
            b.iter(|| {
                for lengths in readings.chunks_exact(n) {
                    let _ = black_box(solver.solve(black_box(lengths)));
                }
            });
        });
    }
    group.finish();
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
    bench_ik(&mut group, &robot, &poses);
    // Geometric takes hundreds of times longer than the others: it has its own group below.
    for method in Method::STRAIGHT_CABLE
        .into_iter()
        .filter(|&m| m != Method::Geometric)
    {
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
        if matches!(method, Method::Conventional | Method::LeastSquares) {
            group.bench_function(format!("{}-position", method.name()), |b| {
                b.iter(|| {
                    for lengths in readings.chunks_exact(n) {
                        let _ = black_box(solver.solve_position(black_box(lengths)));
                    }
                });
            });
        }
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

/// Poses per iteration of the geometric method.
const GEOMETRIC_POSES: usize = 100;

/// Monte Carlo samples per timed estimate; the time at another accuracy follows from the
/// standard error falling as `1 / sqrt(samples)`.
const MONTE_CARLO_SAMPLES: u64 = 1_000_000;

/// The geometric method at its default tolerance (0.1 mm) on the first poses, and Monte Carlo
/// rejection sampling of the same region at one pose, with the samples it would need for the
/// same accuracy printed beside it.
fn geometric(c: &mut Criterion) {
    let robot = dscr::robots::aras_cam();
    let n = robot.cable_count();
    let readings: Vec<f64> = poses(&robot)
        .iter()
        .take(GEOMETRIC_POSES)
        .flat_map(|p| robot.inverse_kinematics(p).expect("poses are finite"))
        .collect();
    let solver = Geometric::new(&robot).expect("the built-in robot has an anchor radius");
    let radius = solver.anchor_radius();

    let mut group = c.benchmark_group("aras-cam-geometric");
    group.sample_size(20);
    group.throughput(Throughput::Elements(GEOMETRIC_POSES as u64));
    group.bench_function("geometric", |b| {
        b.iter(|| {
            for lengths in readings.chunks_exact(n) {
                let _ = black_box(solver.solve(black_box(lengths)));
            }
        });
    });
    group.finish();

    let lengths = &readings[..n];
    let (_, _, error) = monte_carlo_centroid(&robot, lengths, radius, MONTE_CARLO_SAMPLES, 1)
        .expect("the first pose has a region");
    let needed = MONTE_CARLO_SAMPLES as f64 * (error / solver.tolerance()).powi(2);
    eprintln!(
        "monte carlo: standard error {error:.3e} m with {MONTE_CARLO_SAMPLES} samples; {:.3e} m needs {needed:.3e} samples, {:.0} times the time below",
        solver.tolerance(),
        needed / MONTE_CARLO_SAMPLES as f64
    );
    let mut group = c.benchmark_group("aras-cam-monte-carlo");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1));
    group.bench_function("monte-carlo-1e6-samples", |b| {
        b.iter(|| {
            black_box(monte_carlo_centroid(
                &robot,
                black_box(lengths),
                radius,
                MONTE_CARLO_SAMPLES,
                1,
            ))
        });
    });
    group.bench_function("geometric-same-pose", |b| {
        b.iter(|| black_box(solver.solve(black_box(lengths))));
    });
    group.finish();
}

/// Sag forward kinematics (issue 14: under 20 us per solve) on the built-in robot with a 2 kg
/// platform and 2 mm steel cable (0.015 kg/m, EA 200 kN), from the straight-cable solution of
/// the same readings; and the per-cable step of an inverse kinematics with a tension criterion
/// (one cable hung with a given horizontal force) and the catenary with its Jacobian; the
/// `sag` method as `Method::Sag` solves (`fk-method`: straight start and the equilibrium
/// check; `fk-method-warm`: from the straight solution, as a tracker starts) and the inverse
/// kinematics with the tension criterion (`ik`, issue 14: under 20 us).
fn sag(c: &mut Criterion) {
    use dscr::catenary::{ElasticCatenary, EndForces, Span};
    use dscr::sag::{SagCable, SagModel};
    let robot = dscr::robots::aras_cam();
    let (mass, weight, ea) = (2.0, 0.015 * 9.81, 200e3);
    let cables: Vec<SagCable> = robot
        .anchors()
        .map(|a| SagCable {
            exit: a,
            ea,
            weight,
        })
        .collect();
    let model = SagModel::new(&cables, mass * 9.81).expect("a valid sag model");
    let straight = Method::Nonlinear
        .solver(&robot, FkOptions::for_robot(&robot))
        .expect("nonlinear works on the built-in robot");
    // Poses where every cable holds (no near-slack cable), their readings and the straight
    // solution of those readings as the start.
    let cases: Vec<(Vec<f64>, Vector3<f64>)> = poses(&robot)
        .iter()
        .filter_map(|p| dscr::testing::sag_readings(&cables, mass * 9.81, p))
        .filter_map(|(lengths, _)| {
            let start = straight.solve(&lengths).ok()?.position;
            Some((lengths, start))
        })
        .collect();
    eprintln!("sag: {} of {POSES} poses", cases.len());
    let mut group = c.benchmark_group("sag");
    group.throughput(Throughput::Elements(cases.len() as u64));
    group.bench_function("fk", |b| {
        b.iter(|| {
            for (lengths, start) in &cases {
                let _ = black_box(model.solve(black_box(lengths), black_box(start)));
            }
        });
    });
    // The whole method (`Method::Sag`: the straight-cable start, the six extra starts of the
    // equilibrium check, the diagnostics) on the same robot as a robot file gives it, and the
    // inverse kinematics with the tension criterion at the poses.
    let steel = dscr::CableMaterial::default()
        .with_ea(ea)
        .and_then(|m| m.with_mass_per_length(0.015))
        .expect("a valid material");
    let sagging = Robot::new(
        "ARAS-CAM on steel",
        robot
            .cables()
            .iter()
            .map(|c| c.clone().with_material(steel))
            .collect(),
    )
    .expect("a valid robot")
    .with_platform(dscr::Platform::new(mass).expect("a valid mass"));
    let method = Method::Sag
        .solver(&sagging, FkOptions::for_robot(&sagging))
        .expect("sag works on a sagging robot");
    group.bench_function("fk-method", |b| {
        b.iter(|| {
            for (lengths, _) in &cases {
                let _ = black_box(method.solve(black_box(lengths)));
            }
        });
    });
    group.bench_function("fk-method-warm", |b| {
        b.iter(|| {
            for (lengths, start) in &cases {
                let _ = black_box(method.solve_near(black_box(lengths), black_box(start)));
            }
        });
    });
    let all = poses(&robot);
    group.throughput(Throughput::Elements(all.len() as u64));
    group.bench_function("ik", |b| {
        b.iter(|| {
            for p in &all {
                let _ = black_box(model.inverse_kinematics(black_box(p)));
            }
        });
    });
    let cable = ElasticCatenary::new(weight, ea).expect("a valid cable");
    let spans: Vec<(Span, f64)> = poses(&robot)
        .iter()
        .map(|p| {
            let d = p - robot.anchors().next().unwrap_or_default();
            (
                Span {
                    horizontal: d.x.hypot(d.y),
                    height: -d.z,
                },
                5.0 + 10.0 * p.x.abs(),
            )
        })
        .collect();
    group.throughput(Throughput::Elements(POSES as u64));
    group.bench_function("hang-with-horizontal-force", |b| {
        b.iter(|| {
            for (span, h) in &spans {
                let _ = black_box(cable.hang_with_horizontal_force(black_box(*span), *h));
            }
        });
    });
    group.bench_function("catenary-jacobian", |b| {
        b.iter(|| {
            for (span, h) in &spans {
                let forces = EndForces {
                    horizontal: *h,
                    vertical: span.height,
                };
                let _ = black_box(cable.profile(forces, span.chord()).map(|p| p.jacobian()));
            }
        });
    });
    group.finish();
}

/// The minimum 2-norm tension distribution of a 2 kg platform on the built-in ARAS-CAM, and on
/// an 8-cable ring (every pose of the workspace feasible on both).
fn statics(c: &mut Criterion) {
    let platform = dscr::Platform::new(2.0).expect("a valid mass");
    let four = dscr::robots::aras_cam().with_platform(platform);
    let anchors: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            let angle = k as f64 * std::f64::consts::TAU / 8.0;
            [5.0 * angle.cos(), 4.0 * angle.sin(), 0.0]
        })
        .collect();
    let eight = Robot::from_anchors("ring", &anchors)
        .expect("a valid ring")
        .with_platform(platform);
    let mut group = c.benchmark_group("statics");
    group.throughput(Throughput::Elements(POSES as u64));
    for (name, robot) in [
        ("tension-distribution-4", &four),
        ("tension-distribution-8", &eight),
    ] {
        let poses = poses(robot);
        group.bench_function(name, |b| {
            b.iter(|| {
                for p in &poses {
                    let _ = black_box(robot.tension_distribution(black_box(p)));
                }
            });
        });
    }
    group.finish();
}

criterion_group!(benches, kinematics, pulleys, geometric, sag, statics);
criterion_main!(benches);
