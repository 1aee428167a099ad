//! One simulated installation: a true robot drawn from the anchor-error model, the readings it
//! gives along a path, and every method's estimates from the nominal robot.

use crate::calibration::{
    CalibrationOptions, CalibrationPlan, Measurement as CalibrationMeasurement, calibrate,
    plan_calibration,
};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Normal;

use crate::error::{Error, Result};
use crate::fk::{FkOptions, ForwardKinematics, Geometric, Method};
use crate::robot::{DEFAULT_LENGTH_TOLERANCE, Robot};
use crate::sim::config::SimConfig;
use crate::sim::estimator::{Claim, Estimator};

/// Accuracy of the geometric centroid in the simulation (m): the errors it measures are
/// hundreds of millimetres, and 1 mm (rather than the method's default 0.1 mm) makes the solve
/// three times faster, which keeps 1000 trials well inside a minute.
pub const SIMULATION_CENTROID_TOLERANCE: f64 = 1e-3;

/// Poses of the simulated calibration run behind `calibrated`, planned by
/// [`plan_calibration`] with [`CALIBRATION_MARKS`] reference marks; with simulated length
/// offsets (which the run then estimates) [`CALIBRATION_POSES_WITH_OFFSETS`].
pub(crate) const CALIBRATION_POSES: usize = 30;

/// Poses of the simulated calibration run when it estimates length offsets too.
pub(crate) const CALIBRATION_POSES_WITH_OFFSETS: usize = 40;

/// Reference marks (poses at known positions) of the simulated calibration run.
pub(crate) const CALIBRATION_MARKS: usize = 3;

/// Smallest anchor radius `R` (m) given to the geometric method: its shells need a thickness,
/// so an error model with no error (`Bound(0.0)`) is simulated with shells 2 mm thick.
const MIN_GEOMETRIC_RADIUS: f64 = 1e-3;

/// One estimator's estimates along the path.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRun {
    /// Which estimator this is.
    pub estimator: Estimator,
    /// The estimated position at each path point (m); `None` where the estimator failed.
    pub estimates: Vec<Option<Vector3<f64>>>,
    /// The estimation error `|estimate - truth|` at each path point (m); NaN where the
    /// estimator failed.
    pub errors: Vec<f64>,
    /// Where the estimator failed: the path index and the error.
    pub failures: Vec<(usize, Error)>,
}

/// Summary of a method's errors (m) over the path points it solved.
///
/// Serialised with its fields in alphabetical order (the keys of `dscr simulate --json`), NaN
/// as `null`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// Number of path points the method failed at.
    pub failures: usize,
    /// Largest error (m); NaN when no point was solved.
    pub max: f64,
    /// Mean error (m); NaN when no point was solved.
    pub mean: f64,
    /// Root-mean-square error (m); NaN when no point was solved.
    pub rms: f64,
}

impl MethodRun {
    /// The estimator's name: [`Estimator::name`].
    pub fn name(&self) -> &'static str {
        self.estimator.name()
    }

    /// The error of the estimator's failure at path point `index`, if it failed there.
    pub fn failure_at(&self, index: usize) -> Option<&Error> {
        self.failures
            .iter()
            .find(|(k, _)| *k == index)
            .map(|(_, e)| e)
    }

    /// Mean, RMS and largest error (m) over the points solved (the finite errors), and the
    /// number of failures.
    ///
    /// # Example
    ///
    /// ```
    /// use dscr::sim::{Estimator, MethodRun};
    ///
    /// let run = MethodRun {
    ///     estimator: Estimator::Conventional,
    ///     estimates: vec![None, None, None], // not used by the statistics
    ///     errors: vec![0.3, f64::NAN, 0.4],
    ///     failures: vec![(1, dscr::Error::EmptyPath)],
    /// };
    /// let stats = run.stats();
    /// assert!((stats.mean - 0.35).abs() < 1e-15 && stats.max == 0.4 && stats.failures == 1);
    /// ```
    pub fn stats(&self) -> ErrorStats {
        let solved: Vec<f64> = self
            .errors
            .iter()
            .copied()
            .filter(|e| e.is_finite())
            .collect();
        let (mean, rms, max) = if solved.is_empty() {
            (f64::NAN, f64::NAN, f64::NAN)
        } else {
            let count = solved.len() as f64;
            (
                solved.iter().sum::<f64>() / count,
                (solved.iter().map(|e| e * e).sum::<f64>() / count).sqrt(),
                solved.iter().copied().fold(0.0, f64::max),
            )
        };
        ErrorStats {
            mean,
            rms,
            max,
            failures: self.failures.len(),
        }
    }
}

/// One simulated installation and every estimator's estimates along the path.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRun {
    /// The robot as installed: the nominal robot with its anchors moved by the drawn error.
    pub true_robot: Robot,
    /// The anchor radius `R` given to the geometric method (m):
    /// [`AnchorError::radius`](crate::sim::AnchorError::radius) of the nominal robot, at
    /// least 1 mm.
    pub anchor_radius: f64,
    /// The true positions of the end effector (m).
    pub path: Vec<Vector3<f64>>,
    /// The home position of `geometric+home` (m): [`SimConfig::home_for`].
    pub home: Vector3<f64>,
    /// The cable-length readings at each path point (m, one per cable): the true robot's
    /// inverse kinematics (with its cables' known offsets) plus the unknown offsets and noise.
    pub readings: Vec<Vec<f64>>,
    /// Each estimator's estimates, in the order of [`Estimator::ALL`].
    pub methods: Vec<MethodRun>,
}

impl SimRun {
    /// Whether the paper's claim holds in this run, on the mean errors over the path.
    ///
    /// ```
    /// use dscr::sim::{SimConfig, simulate, spiral_path};
    ///
    /// let robot = dscr::robots::aras_cam();
    /// let path = spiral_path(&robot.workspace_or_default(), 20);
    /// let claim = simulate(&robot, &path, &SimConfig::default(), 0)?.claim();
    /// assert!(claim.conventional.is_some()); // conventional solved some points
    /// assert_eq!(claim.proposed.len(), 2); // least-squares and geometric
    /// # Ok::<(), dscr::Error>(())
    /// ```
    pub fn claim(&self) -> Claim {
        let means: Vec<(Estimator, f64)> = self
            .methods
            .iter()
            .map(|m| (m.estimator, m.stats().mean))
            .collect();
        Claim::from_means(&means)
    }
}

/// Simulates one installation of `nominal` (the robot as surveyed) and estimates every point
/// of `path` (m) with every estimator of [`Estimator::ALL`]: one run of the paper's Section V
/// experiment (THEORY.md, "Simulation").
///
/// The random numbers come from a [`ChaCha8Rng`] seeded with [`SimConfig::seed`] on stream
/// `trial`, so a run is reproducible and trial k of [`crate::sim::simulate_trials`] is this
/// run with `trial = k`. The true robot is drawn first (see
/// [`AnchorError::draw`](crate::sim::AnchorError::draw)), then the noise of each reading,
/// point after point, cable 1 first.
///
/// Every method works with the nominal robot: `conventional`, `least-squares` and `nonlinear`
/// with [`FkOptions::for_robot`] with the anchor radius `R` of the error model (so the
/// nonlinear method's consistency check allows the drawn error) and a length tolerance of at
/// least `4 * length_noise + 0.01 m + max |length_offsets|`; `geometric` with `R` (at least
/// 1 mm) and no home correction; `geometric+home` adds to the geometric centroid the offset
/// `home - centroid(home readings)`, the paper's mapping from a home pose surveyed exactly
/// ([`SimConfig::home_for`]: by default the centre of the workspace), whose readings are
/// taken with the true anchors, the same offsets and noise (drawn last). An estimator that
/// fails at a point records the error in [`MethodRun::failures`] (`geometric+home` fails
/// everywhere with [`Error::NoHomeCorrection`] when `geometric` fails at the home pose).
///
/// Fails on an empty path, a non-finite path point (naming its index), a path point or home
/// above the anchors, offsets neither empty nor one per cable, and when the drawn anchors
/// make an invalid robot; [`SimConfig`]'s setters have checked the rest.
///
/// # Example
///
/// ```
/// use dscr::sim::{Estimator, SimConfig, simulate, spiral_path};
///
/// let robot = dscr::robots::aras_cam();
/// let path = spiral_path(&robot.workspace_or_default(), 20);
/// // The home pose at the first path point: the home correction is exact there.
/// let config = SimConfig::default().with_home(path[0])?;
/// let run = simulate(&robot, &path, &config, 0)?;
/// assert_eq!(run.methods.len(), Estimator::ALL.len());
/// assert_eq!(run.methods[4].estimator, Estimator::GeometricHome);
/// assert!(run.methods[4].errors[0] < 1e-9);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn simulate(
    nominal: &Robot,
    path: &[Vector3<f64>],
    config: &SimConfig,
    trial: u64,
) -> Result<SimRun> {
    Estimators::new(nominal, path, config)?.run(trial)
}

/// The solvers of a simulation, built once and shared by all its trials.
pub(crate) struct Estimators<'a> {
    /// The robot the estimators know: the nominal one, its cables straight when the true
    /// robot has pulleys of [`SimConfig::pulley_radius`].
    nominal: Robot,
    /// The robot the true one is drawn from: `nominal`, with the pulleys when there are.
    installed: Robot,
    path: &'a [Vector3<f64>],
    config: &'a SimConfig,
    home: Vector3<f64>,
    noise: Normal<f64>,
    geometric_radius: f64,
    /// conventional, least-squares, nonlinear: the first three of [`Estimator::ALL`].
    point_solvers: [Box<dyn ForwardKinematics>; 3],
    geometric: Geometric,
    /// The consistency settings of the point solvers, for the calibrated robot's solver.
    options: FkOptions,
    /// The poses of the calibration run, or why there are none.
    calibration_plan: Result<CalibrationPlan>,
}

impl<'a> Estimators<'a> {
    /// Checks the inputs against the robot and builds the solvers.
    pub(crate) fn new(
        nominal: &'a Robot,
        path: &'a [Vector3<f64>],
        config: &'a SimConfig,
    ) -> Result<Self> {
        check_path(path)?;
        let (nominal, installed) = match config.pulley_radius() {
            Some(radius) => (
                with_pulleys(nominal, None)?,
                with_pulleys(nominal, Some(radius))?,
            ),
            None => (nominal.clone(), nominal.clone()),
        };
        let nominal = &nominal;
        let home = config.home_for(nominal);
        let region = nominal.admissible_region();
        let above = path
            .iter()
            .enumerate()
            .map(|(k, p)| (Some(k), p))
            .chain(std::iter::once((None, &home)))
            .find(|(_, p)| !region.supports(p));
        if let Some((index, p)) = above {
            return Err(Error::SimulatedPoseAboveAnchors {
                index,
                position: (*p).into(),
            });
        }
        let sigma = config.length_noise();
        let noise = Normal::new(0.0, sigma).map_err(|_| Error::InvalidSetting {
            key: "length_noise",
            value: sigma,
        })?;
        let offsets = config.length_offsets();
        if !offsets.is_empty() && offsets.len() != nominal.cable_count() {
            return Err(Error::LengthOffsetCount {
                expected: nominal.cable_count(),
                found: offsets.len(),
            });
        }
        let radius = config.anchor_error().radius(nominal);
        let base = FkOptions::for_robot(nominal);
        let tolerance = base
            .length_tolerance()
            .max(4.0 * sigma + DEFAULT_LENGTH_TOLERANCE + config.largest_offset());
        let options = base
            .with_anchor_radius(radius)?
            .with_length_tolerance(tolerance)?;
        let point_solver = |m: Method| m.solver(nominal, options);
        let point_solvers = [
            point_solver(Method::Conventional)?,
            point_solver(Method::LeastSquares)?,
            point_solver(Method::Nonlinear)?,
        ];
        let geometric_radius = radius.max(MIN_GEOMETRIC_RADIUS);
        // Without its home pose the nominal robot's home mapping is neither computed nor used.
        let geometric = Geometric::with_options(
            &nominal.without_home(),
            options.with_anchor_radius(geometric_radius)?,
        )?
        .with_home_correction(false)
        .with_tolerance(config.centroid_tolerance())?;
        let with_offsets = !offsets.is_empty();
        let poses = if with_offsets {
            CALIBRATION_POSES_WITH_OFFSETS
        } else {
            CALIBRATION_POSES
        };
        let calibration_plan = plan_calibration(nominal, poses, CALIBRATION_MARKS, with_offsets)
            .map_err(|e| Error::NoCalibrationRun { error: Box::new(e) });
        Ok(Self {
            nominal: nominal.clone(),
            installed,
            path,
            config,
            home,
            noise,
            geometric_radius,
            point_solvers,
            geometric,
            options,
            calibration_plan,
        })
    }

    /// Trial `trial`: see [`simulate`].
    pub(crate) fn run(&self, trial: u64) -> Result<SimRun> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.config.seed());
        rng.set_stream(trial);
        let true_robot = self.config.anchor_error().draw(&self.installed, &mut rng)?;
        let readings = self
            .path
            .iter()
            .map(|p| self.readings(&true_robot, p, &mut rng))
            .collect::<Result<Vec<_>>>()?;

        let mut point: [Vec<Result<Vector3<f64>>>; 3] = Default::default();
        let mut geometric = Vec::with_capacity(readings.len());
        for l in &readings {
            for (solver, out) in self.point_solvers.iter().zip(&mut point) {
                out.push(position(solver.solve(l).map(|s| s.position)));
            }
            geometric.push(position(self.geometric.solve(l).map(|s| s.position)));
        }
        let calibration = self.calibration_measurements(&true_robot, &mut rng);
        let calibrated_with = |nominal: &Robot| -> Vec<Result<Vector3<f64>>> {
            match calibration
                .as_ref()
                .map_err(Clone::clone)
                .and_then(|m| self.calibrated_solver(nominal, m))
            {
                Ok(solver) => readings
                    .iter()
                    .map(|l| position(solver.solve(l).map(|s| s.position)))
                    .collect(),
                Err(e) => vec![Err(e); readings.len()],
            }
        };
        let calibrated = calibrated_with(&self.nominal);
        let calibrated_pulley = self
            .config
            .pulley_radius()
            .map(|_| calibrated_with(&self.installed));

        // The home pose's readings last, so that every other method sees the same numbers
        // whatever the home.
        let home_readings = self.readings(&true_robot, &self.home, &mut rng)?;
        let home_offset = position(self.geometric.solve(&home_readings).map(|s| s.position))
            .map(|centroid| self.home - centroid)
            .map_err(|e| Error::NoHomeCorrection {
                home: self.home.into(),
                error: Box::new(e),
            });
        let geometric_home = geometric
            .iter()
            .map(|c| match (c, &home_offset) {
                (Ok(c), Ok(offset)) => Ok(c + offset),
                (Err(e), _) | (_, Err(e)) => Err(e.clone()),
            })
            .collect();

        // In the order of Estimator::ALL.
        let [conventional, least_squares, nonlinear] = point;
        let estimates = [
            conventional,
            least_squares,
            nonlinear,
            geometric,
            geometric_home,
            calibrated,
        ];
        let methods = Estimator::ALL
            .into_iter()
            .zip(estimates)
            .chain(calibrated_pulley.map(|r| (Estimator::CalibratedPulley, r)))
            .map(|(estimator, results)| method_run(estimator, results, self.path))
            .collect();
        Ok(SimRun {
            true_robot,
            anchor_radius: self.geometric_radius,
            path: self.path.to_vec(),
            home: self.home,
            readings,
            methods,
        })
    }

    /// The readings at `p` (m): the true robot's inverse kinematics plus the unknown offsets
    /// and a draw of noise per cable, cable 1 first.
    fn readings(
        &self,
        true_robot: &Robot,
        p: &Vector3<f64>,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<f64>> {
        let mut l = true_robot.inverse_kinematics(p)?;
        for (i, reading) in l.iter_mut().enumerate() {
            *reading += self.config.length_offsets().get(i).copied().unwrap_or(0.0)
                + rng.sample(self.noise);
        }
        Ok(l)
    }
}

impl Estimators<'_> {
    /// The estimators of this simulation, in the order of [`SimRun::methods`].
    pub(crate) fn estimators(&self) -> Vec<Estimator> {
        let pulley = self
            .config
            .pulley_radius()
            .map(|_| Estimator::CalibratedPulley);
        Estimator::ALL.into_iter().chain(pulley).collect()
    }

    /// The readings of a simulated calibration run on the true robot: the planned poses,
    /// three of them known, the same noise and offsets, drawn after the path's.
    fn calibration_measurements(
        &self,
        true_robot: &Robot,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<CalibrationMeasurement>> {
        let plan = self.calibration_plan.as_ref().map_err(Clone::clone)?;
        let poses = &plan.poses;
        let mut measurements = Vec::with_capacity(poses.len());
        for (k, p) in poses.iter().enumerate() {
            let readings = self.readings(true_robot, p, rng)?;
            measurements.push(CalibrationMeasurement {
                readings,
                known_position: plan.marks.contains(&k).then_some(*p),
            });
        }
        Ok(measurements)
    }

    /// `calibrated` (`nominal` straight) and `calibrated+pulley` (`nominal` with the pulleys):
    /// the calibration of `nominal` from `measurements`, and the nonlinear solver of the
    /// calibrated robot.
    fn calibrated_solver(
        &self,
        nominal: &Robot,
        measurements: &[CalibrationMeasurement],
    ) -> Result<Box<dyn ForwardKinematics>> {
        // The calibration needs a stated noise; exact lengths get a tiny one.
        let options = CalibrationOptions::default()
            .with_length_noise(self.config.length_noise().max(1e-6))
            .map_err(|e| Error::SimulatedCalibrationFailed { error: Box::new(e) })?
            .with_estimate_offsets(!self.config.length_offsets().is_empty());
        let calibration = calibrate(nominal, measurements, &options)
            .map_err(|e| Error::SimulatedCalibrationFailed { error: Box::new(e) })?;
        Method::Nonlinear.solver(&calibration.robot, self.options)
    }
}

/// `robot` with a swivelling pulley of `radius` (m), axis up, on every cable, or with
/// straight cables for `None`.
fn with_pulleys(robot: &Robot, radius: Option<f64>) -> Result<Robot> {
    let pulley = radius
        .map(|r| crate::winch::Pulley::new(r, [0.0, 0.0, 1.0]))
        .transpose()?;
    robot.with_pulleys(pulley)
}

/// A solver's position; a non-finite position counts as a failure.
fn position(result: Result<Vector3<f64>>) -> Result<Vector3<f64>> {
    match result {
        Ok(p) if p.iter().all(|c| c.is_finite()) => Ok(p),
        Ok(p) => Err(Error::NonFiniteEstimate { position: p.into() }),
        Err(e) => Err(e),
    }
}

/// The estimates, errors and failures of one method along `path`.
fn method_run(
    estimator: Estimator,
    results: Vec<Result<Vector3<f64>>>,
    path: &[Vector3<f64>],
) -> MethodRun {
    let mut run = MethodRun {
        estimator,
        estimates: Vec::with_capacity(path.len()),
        errors: Vec::with_capacity(path.len()),
        failures: Vec::new(),
    };
    for (index, (result, truth)) in results.into_iter().zip(path).enumerate() {
        match result {
            Ok(p) => {
                run.estimates.push(Some(p));
                run.errors.push((p - truth).norm());
            }
            Err(error) => {
                run.estimates.push(None);
                run.errors.push(f64::NAN);
                run.failures.push((index, error));
            }
        }
    }
    run
}

fn check_path(path: &[Vector3<f64>]) -> Result<()> {
    if path.is_empty() {
        return Err(Error::EmptyPath);
    }
    match path
        .iter()
        .enumerate()
        .find(|(_, p)| p.iter().any(|c| !c.is_finite()))
    {
        Some((index, p)) => Err(Error::NonFinitePathPoint {
            index,
            position: (*p).into(),
        }),
        None => Ok(()),
    }
}
