//! `dscr::calibration::calibrate` on arbitrary logs: 0 to 12 measurements of a built-in robot
//! (mostly ARAS-CAM) whose readings are the inverse kinematics of a perturbed robot (or
//! arbitrary numbers, NaN, wrong counts), some with known positions, and fuzzed options built
//! with the validating builders, with a small iteration limit (0, refused, to 8) so one
//! execution stays fast; an input whose options a builder refuses (an `Err`, never a panic)
//! ends there. It must return Ok or Err, never panic; an Ok calibration must have finite
//! anchors, poses and residual RMS, and not every pose an outlier. Then the planner: the
//! predicted accuracy of the log's known positions as a run (a number >= 0, never NaN), and in
//! one input of 32 a plan of up to 8 poses (in the workspace, the marks first). One input in 16
//! calibrates the shared scenario of `dscr::testing` instead, with a fuzzed seed.

#![no_main]

use arbitrary::Unstructured;
use dscr::Robot;
use dscr::calibration::{
    CalibrationOptions, Loss, Measurement, calibrate, plan_calibration, predicted_fk_ratio,
};
use dscr_fuzz::{fraction, num, perturbation, position};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;

/// Fuzzed options, built with the validating builders; `None` when a builder refused a value
/// (it must refuse with an `Err`, never panic).
fn options(u: &mut Unstructured) -> Option<CalibrationOptions> {
    let defaults = CalibrationOptions::default();
    let flags: u8 = u.arbitrary().unwrap_or(0);
    let length_noise = match flags % 8 {
        0 => num(u),
        1 => fraction(u, 1e-6, 0.05),
        _ => defaults.length_noise(),
    };
    let loss = match (flags >> 4) % 4 {
        0 => Loss::Huber(1.345),
        1 => Loss::Huber(num(u)),
        _ => Loss::Squared,
    };
    let max_iterations = match (flags >> 6) % 4 {
        0 => u32::from(u.arbitrary::<u8>().unwrap_or(0) % 9),
        _ => 1 + u32::from(u.arbitrary::<u8>().unwrap_or(0) % 8),
    };
    let options = defaults
        .with_length_noise(length_noise)
        .and_then(|o| o.with_loss(loss))
        .and_then(|o| o.with_max_iterations(max_iterations))
        .map(|o| o.with_estimate_offsets(flags & 8 != 0));
    match options {
        Ok(options) => {
            assert_eq!(options.check(), Ok(()), "the builders accepted {options:?}");
            Some(options)
        }
        Err(_) => None,
    }
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let nominal = match u.arbitrary::<u8>().unwrap_or(0) % 8 {
        0 => dscr::robots::tripod(),
        1 => dscr::robots::stadium(),
        _ => dscr::robots::aras_cam(),
    };
    // A builder that refuses a value returns an `Err` (checked above, no panic): nothing to
    // calibrate then.
    let Some(options) = options(&mut u) else {
        return;
    };
    // The installed robot: the nominal anchors moved by up to about the anchor radius.
    let radius = nominal.anchor_radius().unwrap_or(0.25);
    let anchors: Vec<[f64; 3]> = nominal
        .anchors()
        .map(|a| {
            let mut d = || match u.arbitrary::<u8>().unwrap_or(0) % 8 {
                0 => perturbation(&mut u),
                _ => fraction(&mut u, -radius, radius),
            };
            [a.x + d(), a.y + d(), a.z + d()]
        })
        .collect();
    let truth = Robot::from_anchors("truth", &anchors).unwrap_or_else(|_| nominal.clone());
    let count = usize::from(u.arbitrary::<u8>().unwrap_or(0) % 13);
    let measurements: Vec<Measurement> = (0..count)
        .map(|_| {
            let p = position(&mut u, &nominal);
            let mut readings = dscr_fuzz::lengths(&mut u, &truth, &p);
            if u.arbitrary::<u8>().unwrap_or(0) % 4 == 0 {
                for r in &mut readings {
                    *r += fraction(&mut u, -2e-3, 2e-3);
                }
            }
            let known = match u.arbitrary::<u8>().unwrap_or(0) % 8 {
                0 => Some(p),
                1 => Some(
                    p + Vector3::new(
                        perturbation(&mut u),
                        perturbation(&mut u),
                        perturbation(&mut u),
                    ),
                ),
                2 => Some(dscr_fuzz::vector(&mut u)),
                _ => None,
            };
            Measurement {
                readings,
                known_position: known,
            }
        })
        .collect();
    // One input in 16: the shared calibration scenario (the tests' data model) of a fuzzed
    // seed, the fuzzed count of poses (at least its three reference marks).
    let measurements = match u.arbitrary::<u8>().unwrap_or(1) % 16 {
        0 => {
            let seed = u.arbitrary::<u64>().unwrap_or(0);
            dscr::testing::CalibrationScenario::new(&nominal, count.max(3), seed)
                .map_or(measurements, |scenario| scenario.measurements)
        }
        _ => measurements,
    };
    if dscr_fuzz::debug() {
        eprintln!(
            "nominal: {}\noptions: {options:?}\nmeasurements: {measurements:#?}",
            nominal.name()
        );
    }
    if let Ok(c) = calibrate(&nominal, &measurements, &options) {
        assert_eq!(c.anchors.len(), nominal.cable_count());
        assert_eq!(c.poses.len(), measurements.len());
        assert!(
            c.anchors
                .iter()
                .chain(&c.poses)
                .all(|v| v.iter().all(|x| x.is_finite())),
            "calibration returned Ok with non-finite anchors or poses: {c:?}"
        );
        assert!(
            c.residual_rms.is_finite(),
            "calibration returned Ok with residual RMS {}",
            c.residual_rms
        );
        // An Ok fit must explain some pose: with every pose an outlier the noise model
        // explains none of the readings (findings F5 and F6, fuzz/README.md, fixed).
        assert!(
            c.outliers.len() < measurements.len(),
            "calibration returned Ok with every pose an outlier: {:?} of {}",
            c.outliers,
            measurements.len()
        );
    }
    let offsets = u.arbitrary::<bool>().unwrap_or(false);
    let poses: Vec<Vector3<f64>> = measurements
        .iter()
        .filter_map(|m| m.known_position)
        .collect();
    let marks: Vec<usize> = (0..poses.len() + 1).step_by(2).collect();
    if let Ok(ratio) = predicted_fk_ratio(&nominal, &poses, &marks, offsets) {
        assert!(
            ratio >= 0.0,
            "predicted_fk_ratio {ratio} for poses {poses:?}, marks {marks:?}"
        );
    }
    if u.arbitrary::<u8>().unwrap_or(0) % 32 == 0 {
        let count = usize::from(u.arbitrary::<u8>().unwrap_or(0) % 9);
        let marks = usize::from(u.arbitrary::<u8>().unwrap_or(0) % 5);
        match plan_calibration(&nominal, count, marks, offsets) {
            Ok(plan) => {
                assert_eq!(plan.poses.len(), count);
                assert_eq!(plan.marks, (0..marks).collect::<Vec<_>>());
                let workspace = nominal.workspace_or_default();
                assert!(plan.poses.iter().all(|p| workspace.contains(p)));
                assert!(plan.predicted_fk_ratio > 0.0, "{}", plan.predicted_fk_ratio);
            }
            Err(e) => assert!(count == 0 || marks > count, "plan {count}, {marks}: {e}"),
        }
    }
});
