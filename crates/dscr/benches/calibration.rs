//! Self-calibration of the built-in ARAS-CAM (5 % anchor error, 0.5 mm reading noise, three
//! reference marks) from K = 30 and K = 3000 poses. Reference: Ceres' DENSE_SCHUR on the same
//! problem takes 0.7 ms (30 poses) and 0.24 s (3000 poses).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dscr::calibration::{CalibrationOptions, calibrate};
use dscr::testing::CalibrationScenario;

/// Seed of the bench's calibration log.
const SEED: u64 = 0x0d5c_ca11;

fn calibration(c: &mut Criterion) {
    let nominal = dscr::robots::aras_cam();
    let options = CalibrationOptions::default();
    let mut group = c.benchmark_group("calibrate");
    for count in [30, 3000] {
        let data = CalibrationScenario::new(&nominal, count, SEED)
            .expect("the 5 % model is valid")
            .measurements;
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
