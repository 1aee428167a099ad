//! Self-calibration from a log of readings: the anchors (m) of a robot as installed, with
//! their standard deviations, and the robot file of the calibrated robot.
//!
//! ```text
//! cargo run -p dscr --release --example calibrate_from_log -- [LOG.csv [ROBOT.toml [NOISE]]]
//! ```
//!
//! `LOG.csv` has a header row, the columns `l1..ln` (m) and optionally `x`, `y`, `z` (m),
//! filled on the rows whose position is known (reference marks) and empty elsewhere.
//! `ROBOT.toml` is the nominal robot, as surveyed (default the built-in ARAS-CAM); `NOISE` the
//! standard deviation of the readings (m, default 0.0005).
//!
//! Without arguments it simulates the log: ARAS-CAM installed with every anchor coordinate up
//! to 5 cm off, driven to the 30 poses `plan_calibration` chooses, the 3 it makes reference
//! marks at their known positions, every reading with 0.5 mm of Gaussian noise. The table then also shows
//! the true anchors and how far the calibrated ones are from them.

mod common;

use std::error::Error;
use std::process::ExitCode;

use dscr::Robot;
use dscr::calibration::{
    Calibration, CalibrationOptions, Measurement, calibrate, plan_calibration,
};
use dscr::sim::AnchorError;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Normal;

use common::{Csv, read_robot, reading_columns};

/// Standard deviation of the readings (m) when none is given.
const DEFAULT_NOISE: f64 = 0.5e-3;

/// Bound on each anchor coordinate's installation error in the simulated log (m).
const ANCHOR_ERROR: f64 = 0.05;

/// Poses of the simulated log, and how many of them are at reference marks.
const POSES: usize = 30;
const MARKS: usize = 3;

/// Seed of the simulated log.
const SEED: u64 = 7;

fn main() -> ExitCode {
    common::main_with(run)
}

fn run(args: &[String]) -> Result<(), Box<dyn Error>> {
    let (nominal, measurements, truth, noise) = match args {
        [] => {
            let nominal = dscr::robots::aras_cam();
            let (measurements, truth) = simulated_log(&nominal)?;
            (nominal, measurements, Some(truth), DEFAULT_NOISE)
        }
        [log, rest @ ..] if rest.len() <= 2 => {
            let nominal = match rest.first() {
                Some(path) => read_robot(path)?,
                None => dscr::robots::aras_cam(),
            };
            let noise = match rest.get(1) {
                Some(noise) => noise
                    .parse()
                    .map_err(|_| format!("NOISE `{noise}` is not a number"))?,
                None => DEFAULT_NOISE,
            };
            (nominal.clone(), read_log(&nominal, log)?, None, noise)
        }
        _ => return Err("usage: calibrate_from_log [LOG.csv [ROBOT.toml [NOISE]]]".into()),
    };
    let known = measurements
        .iter()
        .filter(|m| m.known_position.is_some())
        .count();
    println!(
        "{}: {} poses ({known} at known positions), reading noise {} mm (1 sigma)\n",
        nominal.name(),
        measurements.len(),
        1e3 * noise
    );
    let options = CalibrationOptions::default().with_length_noise(noise)?;
    let calibration = calibrate(&nominal, &measurements, &options)?;
    print_anchors(&nominal, &calibration, truth.as_ref());
    print_fit(&calibration);
    println!(
        "\n# The calibrated robot file:\n{}",
        calibration.robot.to_toml_string()
    );
    Ok(())
}

/// A log of the poses [`plan_calibration`] chooses on `nominal` installed with anchor errors, and
/// the robot as installed.
fn simulated_log(nominal: &Robot) -> Result<(Vec<Measurement>, Robot), Box<dyn Error>> {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let truth = AnchorError::Bound(ANCHOR_ERROR).draw(nominal, &mut rng)?;
    let noise = Normal::new(0.0, DEFAULT_NOISE).map_err(|e| e.to_string())?;
    let mut measurements = Vec::with_capacity(POSES);
    let plan = plan_calibration(nominal, POSES, MARKS, false)?;
    for (k, pose) in plan.poses.iter().enumerate() {
        let mut readings = truth.inverse_kinematics(pose)?;
        for reading in &mut readings {
            *reading += rng.sample(noise);
        }
        measurements.push(if plan.marks.contains(&k) {
            Measurement::at(*pose, readings)
        } else {
            Measurement::new(readings)
        });
    }
    Ok((measurements, truth))
}

/// The measurements of the log at `path`: readings `l1..ln`, and a known position where `x`,
/// `y` and `z` are all filled.
fn read_log(nominal: &Robot, path: &str) -> Result<Vec<Measurement>, Box<dyn Error>> {
    let csv = Csv::read(path)?;
    let readings = csv.columns(&reading_columns(nominal.cable_count()))?;
    let position = csv.columns(&["x", "y", "z"].map(String::from)).ok();
    let mut measurements = Vec::with_capacity(csv.records.len());
    for (line, fields) in &csv.records {
        let readings = csv.numbers(*line, fields, &readings)?;
        let known = match &position {
            Some(columns) => {
                let coordinates = columns
                    .iter()
                    .map(|&c| csv.number(*line, fields, c))
                    .collect::<Result<Vec<_>, _>>()?;
                match coordinates.as_slice() {
                    [Some(x), Some(y), Some(z)] => Some(Vector3::new(*x, *y, *z)),
                    [None, None, None] => None,
                    _ => {
                        return Err(
                            format!("{path}, line {line}: x, y, z only partly filled").into()
                        );
                    }
                }
            }
            None => None,
        };
        measurements.push(Measurement {
            readings,
            known_position: known,
        });
    }
    Ok(measurements)
}

/// Nominal and calibrated anchors (m) with their standard deviations (mm), and with the truth
/// the calibrated anchors' errors (mm).
fn print_anchors(nominal: &Robot, calibration: &Calibration, truth: Option<&Robot>) {
    let mut header = format!(
        "{:>5}  {:<27}  {:<27}  {:<20}",
        "cable", "nominal (m)", "calibrated (m)", "std (mm)"
    );
    if truth.is_some() {
        header += &format!("  {:<27}  {:>10}", "true (m)", "error (mm)");
    }
    println!("{}", header.trim_end());
    let true_anchors: Vec<Vector3<f64>> = truth.map(|t| t.anchors().collect()).unwrap_or_default();
    let rows = nominal
        .anchors()
        .zip(&calibration.anchors)
        .zip(&calibration.anchor_std);
    for (i, ((nominal, calibrated), std)) in rows.enumerate() {
        print!(
            "{:>5}  {}  {}  {:>6.2} {:>6.2} {:>6.2}",
            i + 1,
            metres(&nominal),
            metres(calibrated),
            1e3 * std.x,
            1e3 * std.y,
            1e3 * std.z
        );
        if let Some(true_anchor) = true_anchors.get(i) {
            print!(
                "  {}  {:>10.2}",
                metres(true_anchor),
                1e3 * (calibrated - true_anchor).norm()
            );
        }
        println!();
    }
}

/// How far to trust the fit.
fn print_fit(c: &Calibration) {
    println!(
        "\nresidual RMS {:.3} mm; chi-square {:.1} for {} degrees of freedom ({:.2} each)",
        1e3 * c.residual_rms,
        c.chi_square,
        c.degrees_of_freedom,
        c.chi_square / c.degrees_of_freedom.max(1) as f64
    );
    println!(
        "observability: smallest scaled singular value {:.3}, condition number {:.1}",
        c.smallest_singular_value, c.condition_number
    );
    println!(
        "{} iterations ({}), outlier poses: {:?}",
        c.iterations,
        if c.converged {
            "converged"
        } else {
            "not converged"
        },
        c.outliers
    );
    println!(
        "model fit: {} (p = {:.2e}); frame from the nominal anchors: {}",
        c.model_fit.verdict.name(),
        c.model_fit.p_value,
        c.frame_prior
    );
    for w in &c.weak_directions {
        println!("weakly determined: {w} (std {:.2} mm)", 1e3 * w.std);
    }
}

/// `(x, y, z)` in metres, in fixed columns.
fn metres(v: &Vector3<f64>) -> String {
    format!("({:>7.4}, {:>7.4}, {:>7.4})", v.x, v.y, v.z)
}
