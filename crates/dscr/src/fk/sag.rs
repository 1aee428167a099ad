//! `sag`: forward kinematics with cables that sag and stretch ([`crate::sag`]).

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::fk::geometry::CableGeometry;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::nonlinear::Nonlinear;
use crate::fk::options::FkOptions;
use crate::fk::solution::{FkSolution, Warning, Warnings};
use crate::robot::Robot;
use crate::sag::{MAX_SAG_CABLES, SagModel, SagOptions, SagSolution};

/// Distance of the six extra starts of the equilibrium check from the first one, relative to
/// the robot's span.
pub const SAG_CHECK_SPREAD: f64 = 0.05;

/// The end-effector position from the readings of cables that sag under their own weight and
/// stretch under their tension: Irvine's elastic catenary per cable and the platform's
/// equilibrium, the `2 n + 3` equations of [`SagModel`] in the position and every cable's end
/// forces, for a robot whose file gives a `[platform] mass` and the cables' `ea` and
/// `mass_per_length` (or `weight`) ([`SagModel::for_robot`]).
///
/// A solve subtracts each cable's `length_offset` from its reading (the encoder reads the
/// unstrained length plus the offset), starts from the straight-cable [`Nonlinear`] solution
/// of the same readings (millimetres to centimetres from the sagging pose; its position is
/// used whatever its residuals: its consistency check is off for the start), and solves the
/// sag system by Newton's method from there ([`SagModel::solve`], about 3 steps on the
/// built-in robot with steel cable); when that fails or does not converge, it solves again
/// from the centre of the workspace box ([`Robot::workspace_or_default`]).
///
/// With [`FkOptions::with_equilibrium_check`] each solve is [`SagModel::solve_checked`]
/// instead: again from six starts [`SAG_CHECK_SPREAD`] of the span away along each axis,
/// which flags [`Warning::OtherEquilibrium`] when one of them ends at another equilibrium.
/// The position is still the equilibrium reached from the straight-cable estimate. The check
/// is off by default because it costs about eight times the solve (the extra starts take about
/// 8 Newton steps each), which would put the method over its 20 us budget.
///
/// The solution's numbers:
///
/// - `residual_rms` (m): the RMS over the cables of `|r_i|`, the distance by which cable
///   `i`'s catenary misses the end effector in its vertical plane (horizontal and vertical
///   span, [`crate::sag`]);
/// - `residual_max` (m): the largest of every span component's miss and of `|S^-1 r_eq|`, how
///   far the force left out of equilibrium `r_eq` (N) would move the platform (`S` the
///   platform's 3 x 3 stiffness at the solution): the force residual in metres. Both are at
///   round-off for exact readings;
/// - `condition`: that of the straight Jacobian (the unit vectors from the end effector to
///   the exit points, the chords) at the solution, as for the straight-cable methods, so that
///   [`FkOptions::condition_limit`] means the same;
/// - `iterations`: Newton steps (over all seven starts with the check); `converged`: whether
///   the solve that gave the position met its tolerance.
///
/// A solve allocates nothing. [`ForwardKinematics::solve_near`] starts from the given
/// position alone (one Newton solve, no check of other equilibria: a stream's previous pose
/// follows its branch) and falls back to [`ForwardKinematics::solve`] when it does not
/// converge.
///
/// # Example
///
/// ```
/// use dscr::fk::{FkOptions, ForwardKinematics, Method, Warning};
/// use dscr::sag::SagModel;
/// use dscr::{CableMaterial, Platform, Robot};
/// use nalgebra::Vector3;
///
/// // The built-in robot with a 2 kg camera on 2 mm steel cable.
/// let steel = CableMaterial::default().with_ea(200e3)?.with_mass_per_length(0.015)?;
/// let builtin = dscr::robots::aras_cam();
/// let cables = builtin.cables().iter().map(|c| c.clone().with_material(steel)).collect();
/// let robot = Robot::new("ARAS-CAM", cables)?.with_platform(Platform::new(2.0)?);
/// let truth = Vector3::new(0.5, 1.0, -2.5);
/// let readings = SagModel::for_robot(&robot)?.unwrap().inverse_kinematics(&truth)?;
/// let options = FkOptions::for_robot(&robot);
/// let sag = Method::Sag.solver(&robot, options)?.solve(readings.readings())?;
/// assert!((sag.position - truth).norm() < 1e-9);
/// // The straight cables miss the pose by millimetres, and say so.
/// let straight = Method::Nonlinear.solver(&robot, options)?.solve(readings.readings())?;
/// assert!((straight.position - truth).norm() > 1e-3);
/// assert!(straight.warnings.contains(Warning::StraightCableModel));
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Sag {
    model: SagModel,
    /// The straight-cable solver of the start.
    straight: Nonlinear,
    /// The robot for the diagnostics, without the straight-cable warning.
    geometry: CableGeometry,
    /// Where a solve starts when the straight-cable solver finds nothing (m).
    fallback: Vector3<f64>,
    /// Distance of the extra starts (m) when other equilibria are looked for.
    spread: Option<f64>,
}

impl Sag {
    /// The solver for `robot` with the robot's own options.
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options` (their iteration limit is the Newton
    /// iteration's). Fails with [`Error::SagModelMissing`] naming the robot-file keys a robot
    /// without a platform or without cable materials lacks, and as [`SagModel::for_robot`]
    /// does.
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        let model = SagModel::for_robot(robot)?.ok_or(Error::SagModelMissing {
            missing: match (
                robot.platform().is_some(),
                robot.cables().iter().any(|c| !c.material.is_ideal()),
            ) {
                (false, false) => {
                    "`[platform] mass` (kg) and the cables' `ea` (N) and `mass_per_length` (kg/m) or `weight` (N/m)"
                }
                (false, true) => "`[platform] mass` (kg)",
                _ => "the cables' `ea` (N) and `mass_per_length` (kg/m) or `weight` (N/m)",
            },
        })?;
        let sag_options = SagOptions::default().with_max_iterations(options.max_iterations())?;
        // The straight cables miss sagging readings by up to centimetres, more than a
        // straight-cable consistency check allows: the start takes their best admissible fit
        // whatever its residuals.
        let lenient = options.with_length_tolerance(robot.span())?;
        Ok(Self {
            model: model.with_options(sag_options),
            straight: Nonlinear::with_options(robot, lenient)?,
            geometry: CableGeometry::new(robot, options).modelling_sag(),
            fallback: robot.workspace_or_default().centre(),
            spread: options
                .equilibrium_check()
                .then_some(SAG_CHECK_SPREAD * robot.span()),
        })
    }

    /// The sag model it solves.
    pub fn model(&self) -> &SagModel {
        &self.model
    }

    /// The unstrained lengths (m) of checked `readings`: each less its offset; an error for
    /// one that is not above 0.
    fn unstrained(&self, readings: &[f64]) -> Result<[f64; MAX_SAG_CABLES]> {
        self.geometry.check(readings)?;
        let mut lengths = [0.0; MAX_SAG_CABLES];
        for (i, ((l, &reading), &offset)) in lengths
            .iter_mut()
            .zip(readings)
            .zip(self.model.length_offsets())
            .enumerate()
        {
            *l = reading - offset;
            if !(*l > 0.0) {
                return Err(Error::InvalidCableLength {
                    cable: i + 1,
                    reading,
                    offset,
                });
            }
        }
        Ok(lengths)
    }

    /// The sag solve from `start` (m), with the check for other equilibria when it is on.
    fn solve_from(&self, lengths: &[f64], start: &Vector3<f64>) -> Result<SagSolution> {
        match self.spread {
            Some(spread) => self.model.solve_checked(lengths, start, spread),
            None => self.model.solve(lengths, start),
        }
    }

    /// The straight-cable start for `readings` (module docs).
    fn start(&self, readings: &[f64]) -> Vector3<f64> {
        match self.straight.solve(readings) {
            Ok(solution) => solution.position,
            Err(_) => self
                .straight
                .best_fit(readings)
                .map_or(self.fallback, |(p, _, _)| p),
        }
    }

    /// The solution value of a sag solve.
    fn finish(
        &self,
        readings: &[f64],
        lengths: &[f64],
        solution: &SagSolution,
    ) -> Result<FkSolution> {
        let (rms, largest, force) = self
            .model
            .residuals_in_metres(lengths, solution)
            .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        let n = self.geometry.cable_count();
        let p = solution.position - self.geometry.origin;
        let mut e = self.geometry.evaluate(&p, readings, n);
        e.cost = rms * rms * n as f64;
        e.max_abs = largest.max(force);
        self.geometry.finish_evaluated(
            Method::Sag,
            &p,
            &e,
            solution.iterations,
            solution.converged,
            Warnings::NONE.with_if(
                Warning::OtherEquilibrium,
                solution.other_equilibrium.is_some(),
            ),
        )
    }
}

impl ForwardKinematics for Sag {
    fn method(&self) -> Method {
        Method::Sag
    }

    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        let lengths = self.unstrained(readings)?;
        let lengths = lengths.get(..readings.len()).unwrap_or(&[]);
        let first = self.solve_from(lengths, &self.start(readings));
        if let Ok(solution) = &first
            && solution.converged
        {
            return self.finish(readings, lengths, solution);
        }
        let solution = match (first, self.solve_from(lengths, &self.fallback)) {
            (_, Ok(second)) if second.converged => second,
            (Ok(first), _) | (Err(_), Ok(first)) => first,
            (Err(e), Err(_)) => return Err(e),
        };
        self.finish(readings, lengths, &solution)
    }

    fn solve_near(&self, readings: &[f64], previous: &Vector3<f64>) -> Result<FkSolution> {
        let lengths = self.unstrained(readings)?;
        let lengths = lengths.get(..readings.len()).unwrap_or(&[]);
        match self.model.solve(lengths, previous) {
            Ok(solution) if solution.converged => self.finish(readings, lengths, &solution),
            _ => self.solve(readings),
        }
    }
}
