//! Scenarios shared by the tests, the benches, `dscr bench` and the fuzz targets: random poses
//! in a workspace, the paper's installation error, simulated calibration logs, and the
//! references the fast algorithms are checked against. The canonical robots are in
//! [`crate::robots`].
//!
//! Behind the cargo feature `testing`, off by default: these are not part of the kinematics.
//! The crate's own unit tests see it through `cfg(test)`; its integration tests and benches
//! through a dev-dependency on itself with the feature (`[dev-dependencies] dscr = { path =
//! ".", features = ["testing"] }`); the CLI (for `dscr bench`) and the fuzz crate depend on
//! `dscr` with `features = ["testing"]`.
//!
//! Every scenario is reproducible: the random numbers come from [`ChaCha8Rng`]s seeded from
//! the `seed` argument, one stream per use (the true anchors from `seed`, the poses from
//! `seed ^ 0x5eed`, the noise from `seed ^ 0xa015e`), so changing the number of poses leaves
//! the true robot as it was.
//!
//! # Example
//!
//! A calibration from 30 poses, three of them reference marks, read with 0.5 mm of noise:
//!
//! ```
//! use dscr::calibration::{CalibrationOptions, calibrate};
//! use dscr::testing::CalibrationScenario;
//!
//! let scenario = CalibrationScenario::new(&dscr::robots::aras_cam(), 30, 1)?;
//! let result = calibrate(&scenario.nominal, &scenario.measurements, &CalibrationOptions::default())?;
//! assert!(scenario.largest_anchor_error(&result.anchors) < 0.01); // m
//! # Ok::<(), dscr::Error>(())
//! ```

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::calibration::Measurement;
use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::sim::AnchorError;

pub use crate::sensitivity::zonotope::{BRUTE_FORCE_MAX_GENERATORS, brute_force_max_norm};

/// Standard deviation of the simulated encoders' reading noise (m): 0.5 mm.
pub const READING_NOISE: f64 = 0.5e-3;

/// The paper's installation error: 5 % of each anchor's horizontal distance from the anchors'
/// centre.
pub const INSTALLATION_ERROR: AnchorError = AnchorError::Fraction(0.05);

/// Number of reference marks of [`reference_marks`].
pub const REFERENCE_MARKS: usize = 3;

/// A true robot for trial `seed`: `nominal` with its anchors moved by a draw of
/// [`INSTALLATION_ERROR`].
///
/// Fails when the drawn anchors make an invalid robot.
pub fn true_robot(nominal: &Robot, seed: u64) -> Result<Robot> {
    INSTALLATION_ERROR.draw(nominal, &mut ChaCha8Rng::seed_from_u64(seed))
}

/// [`REFERENCE_MARKS`] positions (m) spread over `robot`'s workspace (or its default box) in
/// x, y and height, as a surveyor would place them: the corner (min x, min y) at mid height,
/// (max x, min y) at the top, (mid x, max y) at the bottom.
pub fn reference_marks(robot: &Robot) -> Vec<Vector3<f64>> {
    let w = robot.workspace_or_default();
    let c = w.centre();
    vec![
        Vector3::new(w.min.x, w.min.y, c.z),
        Vector3::new(w.max.x, w.min.y, w.max.z),
        Vector3::new(c.x, w.max.y, w.min.z),
    ]
}

/// `count` positions (m) drawn uniformly from `robot`'s workspace (or its default box), each
/// coordinate from `[min, max)`.
pub fn random_poses(robot: &Robot, count: usize, seed: u64) -> Vec<Vector3<f64>> {
    let w = robot.workspace_or_default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    (0..count)
        .map(|_| w.min.zip_map(&w.max, |lo, hi| rng.random_range(lo..hi)))
        .collect()
}

/// The [`reference_marks`], then `count - 3` [`random_poses`] (m): `count` poses in all, at
/// least the three marks.
pub fn marks_and_random(robot: &Robot, count: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut poses = reference_marks(robot);
    poses.extend(random_poses(
        robot,
        count.saturating_sub(REFERENCE_MARKS),
        seed,
    ));
    poses
}

/// The readings of `truth` at `poses` (m), each with zero-mean Gaussian noise of standard
/// deviation `noise` (m; none for 0) added, cable 1 first, pose after pose; the first `known`
/// poses carry their position.
///
/// Fails on a negative or non-finite `noise` and on a pose the inverse kinematics rejects.
pub fn measure(
    truth: &Robot,
    poses: &[Vector3<f64>],
    known: usize,
    noise: f64,
    seed: u64,
) -> Result<Vec<Measurement>> {
    let invalid = Error::InvalidSetting {
        key: "noise",
        value: noise,
    };
    if !(noise >= 0.0) {
        return Err(invalid);
    }
    let normal = Normal::new(0.0, noise.max(f64::MIN_POSITIVE)).map_err(|_| invalid)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xa015e);
    poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let mut readings = truth.inverse_kinematics(p)?;
            if noise > 0.0 {
                for l in &mut readings {
                    *l += normal.sample(&mut rng);
                }
            }
            Ok(Measurement {
                readings,
                known_position: (k < known).then_some(*p),
            })
        })
        .collect()
}

/// A calibration log: the readings a robot installed with the paper's error gives at poses
/// whose first three are reference marks.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationScenario {
    /// The robot as surveyed.
    pub nominal: Robot,
    /// The robot as installed: [`true_robot`] of `nominal`.
    pub truth: Robot,
    /// The true poses (m): [`marks_and_random`].
    pub poses: Vec<Vector3<f64>>,
    /// The readings at the poses with [`READING_NOISE`], the three marks' positions known.
    pub measurements: Vec<Measurement>,
}

impl CalibrationScenario {
    /// The log of trial `seed` with `count` poses (at least the three marks) on `nominal`.
    ///
    /// Fails when the drawn anchors make an invalid robot.
    pub fn new(nominal: &Robot, count: usize, seed: u64) -> Result<Self> {
        let truth = true_robot(nominal, seed)?;
        let poses = marks_and_random(nominal, count, seed);
        let measurements = measure(&truth, &poses, REFERENCE_MARKS, READING_NOISE, seed)?;
        Ok(Self {
            nominal: nominal.clone(),
            truth,
            poses,
            measurements,
        })
    }

    /// Largest distance (m) of `anchors` (cable 1 first) from the true anchors.
    pub fn largest_anchor_error(&self, anchors: &[Vector3<f64>]) -> f64 {
        largest_anchor_error(anchors, &self.truth)
    }
}

/// Largest distance (m) of `anchors` (cable 1 first) from `truth`'s anchors.
pub fn largest_anchor_error(anchors: &[Vector3<f64>], truth: &Robot) -> f64 {
    anchors
        .iter()
        .zip(truth.anchors())
        .map(|(a, t)| (a - t).norm())
        .fold(0.0, f64::max)
}

/// Exact readings of the sag model ([`crate::sag`]) at the end-effector position `p` (m):
/// each cable's unstrained length (m) and its force on the end effector (N), cable 1 first,
/// for a platform of weight `platform_weight` (N). Computed by the *forward* problem, not the
/// forward kinematics it checks: horizontal forces in horizontal equilibrium, in the direction
/// of the least-norm straight-cable tensions `t = U^T (U U^T)^-1 b` (`U` the unit vectors to
/// the exit points, `b` the platform's weight and half the cables'), scaled by Newton until the
/// catenaries' vertical forces through the two points
/// ([`ElasticCatenary::hang_with_horizontal_force`](crate::catenary::ElasticCatenary::hang_with_horizontal_force))
/// hold the platform; the lengths follow from the catenaries. `None` where a straight tension
/// is below 5 % of the mean (a nearly slack cable) or a catenary fails.
pub fn sag_readings(
    cables: &[crate::sag::SagCable],
    platform_weight: f64,
    p: &Vector3<f64>,
) -> Option<(Vec<f64>, Vec<crate::catenary::EndForces>)> {
    use crate::catenary::{ElasticCatenary, Span};
    let n = cables.len() as f64;
    let span = |exit: &Vector3<f64>| {
        let d = p - exit;
        Span {
            horizontal: d.x.hypot(d.y),
            height: -d.z,
        }
    };
    let units: Vec<Vector3<f64>> = cables.iter().map(|c| (c.exit - p).normalize()).collect();
    let carried = platform_weight
        + cables
            .iter()
            .map(|c| 0.5 * c.weight * (c.exit - p).norm())
            .sum::<f64>();
    let gram: nalgebra::Matrix3<f64> = units.iter().map(|u| u * u.transpose()).sum();
    let y = gram.try_inverse()? * Vector3::new(0.0, 0.0, carried);
    let models: Vec<ElasticCatenary> = cables
        .iter()
        .map(|c| ElasticCatenary::new(c.weight, c.ea).ok())
        .collect::<Option<_>>()?;
    let mut base = Vec::with_capacity(cables.len());
    for (c, u) in cables.iter().zip(&units) {
        let t = u.dot(&y);
        if t < 0.05 * carried / n {
            return None;
        }
        let s = span(&c.exit);
        base.push(t * s.horizontal / s.chord());
    }
    let hang = |scale: f64| -> Option<Vec<crate::catenary::Hanging>> {
        cables
            .iter()
            .zip(&models)
            .zip(&base)
            .map(|((c, m), h)| m.hang_with_horizontal_force(span(&c.exit), scale * h).ok())
            .collect()
    };
    // sum_i V_i(s H_i) = W, by Newton on the scale s.
    let mut scale: f64 = 1.0;
    for _ in 0..100 {
        let hung = hang(scale)?;
        let total = hung
            .iter()
            .map(|h| h.profile.forces().vertical)
            .sum::<f64>()
            - platform_weight;
        let slope: f64 = hung.iter().zip(&base).map(|(h, b)| h.d_vertical * b).sum();
        let step = total / slope;
        scale -= step;
        if scale.is_nan() || scale <= 0.0 {
            return None;
        }
        if step.abs() <= 1e-15 * scale {
            break;
        }
    }
    let hung = hang(scale)?;
    Some((
        hung.iter().map(|h| h.profile.unstrained_length()).collect(),
        hung.iter().map(|h| h.profile.forces()).collect(),
    ))
}
