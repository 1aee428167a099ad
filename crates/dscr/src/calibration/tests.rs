//! Regression: a calibration where a plain joint Levenberg-Marquardt solve from the nominal
//! robot ends in a wrong local minimum, and `calibrate` (alternation, restarts) does not.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::calibration::alternation::initial_state;
use crate::calibration::calibrate::problem;
use crate::calibration::schur::levenberg_marquardt;
use crate::calibration::{CalibrationOptions, Measurement, calibrate};
use crate::sim::AnchorError;

/// Trial of the same data model as `tests/calibration.rs` (5 % anchor error, three reference
/// marks and 27 random poses, 0.5 mm noise), found by a seed search: the plain solve from the
/// nominal robot ends with chi-square per degree of freedom far above 1 (60000 with Gauss-Newton
/// pose starts, 83 with Newton's).
const HARD_SEED: u64 = 2;

#[test]
fn plain_levenberg_marquardt_fails_where_calibrate_succeeds() {
    let nominal = crate::robots::aras_cam();
    let truth = AnchorError::Fraction(0.05)
        .draw(&nominal, &mut ChaCha8Rng::seed_from_u64(HARD_SEED))
        .expect("valid model");
    let w = nominal.workspace_or_default();
    let c = w.centre();
    let mut poses = vec![
        Vector3::new(w.min.x, w.min.y, c.z),
        Vector3::new(w.max.x, w.min.y, w.max.z),
        Vector3::new(c.x, w.max.y, w.min.z),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(HARD_SEED ^ 0x5eed);
    poses.extend((0..27).map(|_| Vector3::from_fn(|k, _| rng.random_range(w.min[k]..w.max[k]))));
    let mut rng = ChaCha8Rng::seed_from_u64(HARD_SEED ^ 0xa015e);
    let noise = Normal::new(0.0, 0.5e-3).expect("finite");
    let measurements: Vec<Measurement> = poses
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
        .collect();
    let options = CalibrationOptions::default();

    let problem = problem(&nominal, &measurements, &options).expect("valid");
    let plain =
        levenberg_marquardt(&problem, initial_state(&problem, &nominal), 100).expect("finite");
    let plain_chi2 = plain.cost / problem.degrees_of_freedom() as f64;
    // At the optimum chi-square per degree of freedom is about 1; `calibrate` gives up
    // above 3.
    assert!(
        plain_chi2 > 10.0,
        "plain solve found the minimum: {plain_chi2}"
    );

    let calibration = calibrate(&nominal, &measurements, &options).expect("calibration");
    let chi2 = calibration.chi_square / calibration.degrees_of_freedom as f64;
    assert!(chi2 < 2.0, "{chi2}");
    for (a, t) in calibration.anchors.iter().zip(truth.anchors()) {
        assert!((a - t).norm() < 0.010);
    }
}
