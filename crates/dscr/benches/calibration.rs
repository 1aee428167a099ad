//! Self-calibration of the built-in ARAS-CAM (5 % anchor error, 0.5 mm reading noise, three
//! reference marks) from K = 30 and K = 3000 poses. Reference: Ceres' DENSE_SCHUR on the same
//! problem takes 0.7 ms (30 poses) and 0.24 s (3000 poses).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dscr::calibration::{CalibrationOptions, Measurement, calibrate};
use dscr::sim::AnchorError;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Three reference marks, then `count - 3` random poses, read by a drawn true robot with noise.
fn measurements(count: usize) -> Vec<Measurement> {
    let nominal = dscr::robots::aras_cam();
    let mut rng = ChaCha8Rng::seed_from_u64(0x0d5c_ca11);
    let truth = AnchorError::Fraction(0.05)
        .draw(&nominal, &mut rng)
        .expect("valid model");
    let w = nominal.workspace_or_default();
    let c = w.centre();
    let mut poses = vec![
        Vector3::new(w.min.x, w.min.y, c.z),
        Vector3::new(w.max.x, w.min.y, w.max.z),
        Vector3::new(c.x, w.max.y, w.min.z),
    ];
    poses.extend((3..count).map(|_| Vector3::from_fn(|k, _| rng.random_range(w.min[k]..w.max[k]))));
    let noise = Normal::new(0.0, 0.5e-3).expect("finite");
    poses
        .iter()
        .enumerate()
        .map(|(k, p)| Measurement {
            readings: truth
                .inverse_kinematics(p)
                .expect("finite")
                .into_iter()
                .map(|l| l + noise.sample(&mut rng))
                .collect(),
            known_position: (k < 3).then_some(*p),
        })
        .collect()
}

fn calibration(c: &mut Criterion) {
    let nominal = dscr::robots::aras_cam();
    let options = CalibrationOptions::default();
    let mut group = c.benchmark_group("calibrate");
    for count in [30, 3000] {
        let data = measurements(count);
        calibrate(&nominal, &data, &options).expect("the bench problem calibrates");
        if count > 100 {
            group.sample_size(10);
        }
        group.bench_with_input(BenchmarkId::from_parameter(count), &data, |b, data| {
            b.iter(|| black_box(calibrate(&nominal, black_box(data), &options)));
        });
    }
    group.finish();
}

criterion_group!(benches, calibration);
criterion_main!(benches);
