//! Forward kinematics with cables that stretch and sag ([`crate::catenary`]): the end-effector
//! position and every cable's end forces from the unstrained lengths the encoders measure.
//!
//! # The system
//!
//! For cables `i = 1..n` with exit points `A_i`, weights `w_i` (N/m) and stiffnesses `EA_i`
//! (N), a platform of weight `W = m g` (N) at `P`, and unstrained lengths `L0_i` (m), the
//! unknowns are `P` and `(H_i, V_i)` (the force cable `i` exerts on the end effector, as in
//! [`crate::catenary`]): `2 n + 3` of them. With `d_i = P - A_i`, the horizontal distance
//! `x_i(P) = |(d_i.x, d_i.y)|`, the unit vector `e_i = (d_i.x, d_i.y, 0) / x_i` (from the exit
//! point towards the end effector) and the height `h_i(P) = -d_i.z`, the equations are, in this
//! order,
//!
//! ```text
//! r_i  = (x_cat(H_i, V_i, L0_i) - x_i(P),  h_cat(H_i, V_i, L0_i) - h_i(P))   2 per cable (m)
//! r_eq = sum_i (-H_i e_i + V_i z) - W z                                        3 (N)
//! ```
//!
//! and [`SagModel::jacobian`] orders the unknowns `P, H_1, V_1, ..., H_n, V_n`. Its blocks are
//! `dr_i/dF_i = K_i` (the cable's symmetric compliance,
//! [`CatenaryJacobian::forces`](crate::catenary::CatenaryJacobian::forces)),
//! `dr_i/dP = B_i^T` and `dr_eq/dF_i = B_i` with `B_i = [-e_i, z]` (3 x 2), and
//! `dr_eq/dP = -G`, `G = sum_i (H_i / x_i) (I_xy - e_i e_i^T)` (the geometric stiffness).
//!
//! # Newton's step by elimination
//!
//! Each cable's forces appear only in its own two equations and in the equilibrium, so the
//! Newton step of the whole `(2n + 3)`-square system is found exactly by eliminating them:
//! `dF_i = K_i^-1 (-r_i - B_i^T dP)` and
//!
//! ```text
//! (sum_i B_i K_i^-1 B_i^T + G) dP = r_eq - sum_i B_i K_i^-1 r_i
//! ```
//!
//! a symmetric positive-definite 3 x 3 system (the platform's stiffness matrix), solved by
//! Cholesky on the stack: a step costs `O(n)` and allocates nothing. The step is damped by
//! backtracking on the scaled residual `sum_i |r_i|^2 / l^2 + |r_eq|^2 / f^2` (`l` the mean
//! unstrained length, `f` the platform's and the cables' weight) and shortened so that no `H_i`
//! falls below a tenth of its value. The iteration has converged when a step moves `P` by
//! less than the tolerance (relative to `l`, [`SagOptions::tolerance`]) and changes no cable's
//! span by more (`|K_i dF_i|`); that last step is taken, which leaves the error at round-off.
//!
//! # Start
//!
//! [`SagModel::solve`] starts from a given position (the straight-cable forward kinematics of
//! the same lengths is a good one, [`crate::fk::Nonlinear`]) and the straight-cable statics
//! there: unit vectors `u_i` to the exit points, the least-norm tensions `t = U^T (U U^T)^-1 b`
//! holding `b = (W + sum_i w_i L0_i / 2) z` (the platform and the half of each cable the end
//! effector carries), each at least 1 % of `|b| / n`, then `H_i = t_i x_i / |d_i|` and `V_i =
//! t_i h_i / |d_i| - w_i L0_i / 2`: in equilibrium at the start.
//!
//! # Regularity and several equilibria
//!
//! With sag or stretch, each cable's `(H_i, V_i)` is fixed by its own length and the geometry
//! (`K_i` is invertible), so the system is square and generically regular for any `n`. For
//! straight inextensible cables (`w = 0`, `EA` infinite) `K_i` is singular (the tension along
//! the cable is free) and for `n > 3` the tensions are undetermined: the forward kinematics
//! refuses such a cable ([`Error::RigidCable`]; the straight-cable methods of [`crate::fk`]
//! solve that case), while the inverse kinematics takes it (its length is its chord). An
//! elastic straight cable (`w = 0`, finite `EA`) is determined again.
//!
//! Sagging cable robots can have several equilibria for one set of lengths.
//! [`SagModel::solve_checked`] solves again from six starts moved by a given distance along
//! each axis and reports the farthest distinct equilibrium found
//! ([`SagSolution::other_equilibrium`]). It is a check, not a proof: in 3000 random 3- and
//! 4-cable robots with heavy cables (0.5 to 5 N/m, lengths up to 30 % longer than the chords)
//! all 18 000 starts moved by 1.5 m converged to the equilibrium of the unmoved start.
//!
//! A cable's shape at the solution (its tensions at both ends, its tangent at the exit point,
//! whether it dips below the end effector) is
//! `model.cables()[i].profile(solution.forces()[i], lengths[i])`.
//!
//! # Example
//!
//! ```
//! use dscr::catenary::ElasticCatenary;
//! use dscr::sag::{SagCable, SagModel};
//! use nalgebra::Vector3;
//!
//! // The built-in robot's anchors, 2 kg, 2 mm steel cable.
//! let cables: Vec<SagCable> = dscr::robots::aras_cam()
//!     .anchors()
//!     .map(|a| SagCable { exit: a, ea: 200e3, weight: 0.015 * 9.81 })
//!     .collect();
//! let model = SagModel::new(&cables, 2.0 * 9.81)?;
//! // The unstrained lengths the encoders read: here those of straight cables to a pose.
//! let straight = Vector3::new(0.5, 1.0, -2.5);
//! let lengths: Vec<f64> = cables.iter().map(|c| (c.exit - straight).norm()).collect();
//! let solution = model.solve(&lengths, &straight)?;
//! assert!(solution.converged && solution.length_residual < 1e-12);
//! // The cables sag and stretch: the end effector is millimetres from the straight model's
//! // pose, and each cable's forces hold it.
//! let moved = (solution.position - straight).norm();
//! assert!(moved > 1e-4 && moved < 0.05, "{moved}");
//! assert!(solution.force_residual < 1e-9);
//! # Ok::<(), dscr::Error>(())
//! ```

use nalgebra::{DMatrix, Matrix2, Matrix3, Vector2, Vector3};

use crate::catenary::{ElasticCatenary, EndForces};
use crate::error::{Error, Requirement, Result};
use crate::linalg::cholesky_solve;
use crate::physical::TensionLimits;
use crate::robot::Robot;

mod inverse;

pub use inverse::SagPose;

/// The most cables [`SagModel`] holds: its solver works on fixed-size arrays on the stack.
pub const MAX_SAG_CABLES: usize = 16;

/// Default [`SagOptions::tolerance`] (relative to the mean unstrained length).
pub const DEFAULT_SAG_TOLERANCE: f64 = 1e-10;

/// Default [`SagOptions::max_iterations`].
pub const DEFAULT_SAG_ITERATIONS: u32 = 100;

/// Halvings of a step before the line search gives up.
const MAX_HALVINGS: u32 = 40;

/// Distance between two equilibria, relative to the mean unstrained length, beyond which
/// they are distinct.
const DISTINCT: f64 = 1e-6;

const NO_FORCE: EndForces = EndForces {
    horizontal: 0.0,
    vertical: 0.0,
};

/// One cable of the sag model, as plain values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagCable {
    /// Exit point (m): the anchor, or where the cable leaves its pulley.
    pub exit: Vector3<f64>,
    /// Axial stiffness EA (N, > 0); `f64::INFINITY` for an inextensible cable.
    pub ea: f64,
    /// Weight per unstrained length w (N/m, >= 0); 0 for no sag.
    pub weight: f64,
}

/// Settings of a sag solve; each setter validates its value
/// ([`Error::OutOfRangeSetting`]).
///
/// ```
/// use dscr::sag::SagOptions;
///
/// let options = SagOptions::default().with_tolerance(1e-8)?.with_max_iterations(20)?;
/// assert_eq!(options.tolerance(), 1e-8);
/// assert_eq!(
///     SagOptions::default().with_tolerance(0.0).unwrap_err().to_string(),
///     "tolerance must be a finite tolerance > 0 (got 0)"
/// );
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagOptions {
    tolerance: f64,
    max_iterations: u32,
}

impl Default for SagOptions {
    fn default() -> Self {
        Self {
            tolerance: DEFAULT_SAG_TOLERANCE,
            max_iterations: DEFAULT_SAG_ITERATIONS,
        }
    }
}

impl SagOptions {
    /// The same options with the step tolerance `tolerance` (relative to the mean unstrained
    /// length; finite, > 0).
    pub fn with_tolerance(self, tolerance: f64) -> Result<Self> {
        Requirement::Positive("tolerance").check("tolerance", tolerance)?;
        Ok(Self { tolerance, ..self })
    }

    /// The same options with at most `max_iterations` (>= 1) Newton steps.
    pub fn with_max_iterations(self, max_iterations: u32) -> Result<Self> {
        Requirement::AtLeast(1.0).check("max_iterations", f64::from(max_iterations))?;
        Ok(Self {
            max_iterations,
            ..self
        })
    }

    /// Step tolerance, relative to the mean unstrained length.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Newton steps at most.
    pub fn max_iterations(&self) -> u32 {
        self.max_iterations
    }
}

/// Cables that sag and stretch, and the platform they hold (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct SagModel {
    exits: [Vector3<f64>; MAX_SAG_CABLES],
    cables: [ElasticCatenary; MAX_SAG_CABLES],
    /// Each cable's tension limits, for the inverse kinematics' tension criterion.
    limits: [TensionLimits; MAX_SAG_CABLES],
    /// Each encoder's constant offset (m): reading minus unstrained length.
    offsets: [f64; MAX_SAG_CABLES],
    count: usize,
    platform_weight: f64,
    options: SagOptions,
}

/// A sag solve's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagSolution {
    /// End-effector position (m).
    pub position: Vector3<f64>,
    forces: [EndForces; MAX_SAG_CABLES],
    count: usize,
    /// Largest `|r_i|` component at the solution: how far the catenaries miss the geometry
    /// (m).
    pub length_residual: f64,
    /// `|r_eq|` at the solution: the force left out of equilibrium (N).
    pub force_residual: f64,
    /// Newton steps taken (over all starts for [`SagModel::solve_checked`]).
    pub iterations: u32,
    /// Whether the iteration met its tolerance.
    pub converged: bool,
    /// The farthest other equilibrium found from the perturbed starts of
    /// [`SagModel::solve_checked`] (m); `None` when every start that converged found this
    /// one, and always from [`SagModel::solve`].
    pub other_equilibrium: Option<Vector3<f64>>,
}

impl SagSolution {
    /// Each cable's force on the end effector (N), cable 1 first.
    pub fn forces(&self) -> &[EndForces] {
        self.forces.get(..self.count).unwrap_or(&[])
    }
}

/// The system at one point: residuals, and what the Newton step needs.
#[derive(Debug, Clone, Copy)]
struct Evaluation {
    /// `e_i`.
    e: [Vector3<f64>; MAX_SAG_CABLES],
    /// `x_i(P)`.
    x: [f64; MAX_SAG_CABLES],
    /// `r_i`.
    r: [Vector2<f64>; MAX_SAG_CABLES],
    /// `K_i`.
    k: [Matrix2<f64>; MAX_SAG_CABLES],
    r_eq: Vector3<f64>,
    merit: f64,
    /// Whether every residual is at the round-off of its terms.
    at_round_off: bool,
}

/// Unknowns of the iteration.
#[derive(Debug, Clone, Copy)]
struct State {
    p: Vector3<f64>,
    f: [EndForces; MAX_SAG_CABLES],
}

impl SagModel {
    /// The model of `cables` (3 to [`MAX_SAG_CABLES`], cable 1 first) holding a platform of
    /// weight `platform_weight` (`m g`, N, finite, >= 0), with the default options. Fails on
    /// a cable count outside that range and an invalid weight or stiffness (naming the cable).
    /// A cable that neither sags nor stretches is taken; the forward kinematics then refuses
    /// to solve ([`Error::RigidCable`]), the inverse kinematics does not.
    pub fn new(cables: &[SagCable], platform_weight: f64) -> Result<Self> {
        let count = cables.len();
        if !(3..=MAX_SAG_CABLES).contains(&count) {
            return Err(Error::SagCableCount {
                count,
                max: MAX_SAG_CABLES,
            });
        }
        if !(platform_weight.is_finite() && platform_weight >= 0.0) {
            return Err(Error::InvalidCatenary {
                key: "platform weight",
                value: platform_weight,
                requirement: "a finite weight >= 0 N",
            });
        }
        let mut exits = [Vector3::zeros(); MAX_SAG_CABLES];
        let rigid = ElasticCatenary::new(0.0, f64::INFINITY)?;
        let mut models = [rigid; MAX_SAG_CABLES];
        for (i, ((cable, exit), model)) in cables
            .iter()
            .zip(exits.iter_mut())
            .zip(models.iter_mut())
            .enumerate()
        {
            if !cable.exit.iter().all(|c| c.is_finite()) {
                return Err(Error::NonFiniteAnchor {
                    cable: i + 1,
                    anchor: cable.exit.into(),
                });
            }
            *exit = cable.exit;
            *model =
                ElasticCatenary::new(cable.weight, cable.ea).map_err(Error::of_cable(i + 1))?;
        }
        Ok(Self {
            exits,
            cables: models,
            limits: [TensionLimits::DEFAULT; MAX_SAG_CABLES],
            offsets: [0.0; MAX_SAG_CABLES],
            count,
            platform_weight,
            options: SagOptions::default(),
        })
    }

    /// The sag model of `robot`: its anchors, each cable's `ea` and weight
    /// ([`CableMaterial`](crate::CableMaterial), in the robot's gravity), its tension limits
    /// and its platform's weight; `None` for a robot without a `[platform]` or whose cables
    /// are all ideal (neither `ea` nor a weight), which the straight-cable models describe.
    ///
    /// A cable without a material among others with one is a straight inextensible cable, which
    /// the forward kinematics refuses ([`Error::RigidCable`]: give it its `ea`). Fails on
    /// pulleys (the catenary's exit point on a
    /// pulley moves with the cable's tangent, which this model does not follow yet:
    /// [`Error::SagWithPulleys`]), and as [`SagModel::new`] does.
    pub fn for_robot(robot: &Robot) -> Result<Option<Self>> {
        let Some(platform) = robot.platform() else {
            return Ok(None);
        };
        if robot.cables().iter().all(|c| c.material.is_ideal()) {
            return Ok(None);
        }
        if let Some(i) = robot.cables().iter().position(|c| c.pulley.is_some()) {
            return Err(Error::SagWithPulleys { cable: i + 1 });
        }
        let gravity = robot.gravity();
        let cables: Vec<SagCable> = robot
            .cables()
            .iter()
            .map(|c| SagCable {
                exit: c.anchor,
                ea: c.material.ea().unwrap_or(f64::INFINITY),
                weight: c.material.weight_per_metre(gravity),
            })
            .collect();
        let mut model = Self::new(&cables, platform.weight())?;
        for ((limits, offset), cable) in model
            .limits
            .iter_mut()
            .zip(model.offsets.iter_mut())
            .zip(robot.cables())
        {
            *limits = cable.tension_limits;
            *offset = cable.length_offset;
        }
        Ok(Some(model))
    }

    /// The same model with the tension limits `limits` (one per cable, cable 1 first) for
    /// [`SagModel::inverse_kinematics`]; fails on a wrong count.
    pub fn with_tension_limits(mut self, limits: &[TensionLimits]) -> Result<Self> {
        if limits.len() != self.count {
            return Err(Error::CableCount {
                expected: self.count,
                found: limits.len(),
            });
        }
        for (slot, l) in self.limits.iter_mut().zip(limits) {
            *slot = *l;
        }
        Ok(self)
    }

    /// Each encoder's length offset (m, reading minus unstrained length), cable 1 first: the
    /// robot's `length_offset`s from [`SagModel::for_robot`], zeros from [`SagModel::new`].
    pub fn length_offsets(&self) -> &[f64] {
        self.offsets.get(..self.count).unwrap_or(&[])
    }

    /// Each cable's tension limits, cable 1 first.
    pub fn tension_limits(&self) -> &[TensionLimits] {
        self.limits.get(..self.count).unwrap_or(&[])
    }

    /// The same model with `options`.
    pub fn with_options(self, options: SagOptions) -> Self {
        Self { options, ..self }
    }

    /// Number of cables.
    pub fn cable_count(&self) -> usize {
        self.count
    }

    /// The platform's weight `m g` (N).
    pub fn platform_weight(&self) -> f64 {
        self.platform_weight
    }

    /// The cables' models, cable 1 first.
    pub fn cables(&self) -> &[ElasticCatenary] {
        self.cables.get(..self.count).unwrap_or(&[])
    }

    /// The cables' exit points (m), cable 1 first.
    pub fn exits(&self) -> &[Vector3<f64>] {
        self.exits.get(..self.count).unwrap_or(&[])
    }

    fn check_lengths(&self, lengths: &[f64]) -> Result<()> {
        if let Some(i) = self.cables().iter().position(ElasticCatenary::is_rigid) {
            return Err(Error::RigidCable { cable: i + 1 });
        }
        if lengths.len() != self.count {
            return Err(Error::CableCount {
                expected: self.count,
                found: lengths.len(),
            });
        }
        for (i, &l) in lengths.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(Error::InvalidCableLength {
                    cable: i + 1,
                    reading: l,
                    offset: 0.0,
                });
            }
        }
        Ok(())
    }

    /// An error naming the position as `what` unless it is finite.
    fn check_position(position: &Vector3<f64>, what: &'static str) -> Result<()> {
        if position.iter().all(|c| c.is_finite()) {
            Ok(())
        } else {
            Err(Error::NonFinitePosition {
                what,
                position: (*position).into(),
            })
        }
    }

    /// The mean unstrained length `l` (m) and the weight scale `f` (N) of the merit function.
    fn scales(&self, lengths: &[f64]) -> (f64, f64) {
        let mean = lengths.iter().sum::<f64>() / self.count as f64;
        let weight = self.platform_weight
            + lengths
                .iter()
                .zip(self.cables())
                .map(|(l, c)| l * c.weight())
                .sum::<f64>();
        (mean, if weight > 0.0 { weight } else { 1.0 })
    }

    /// A solution's residuals in metres, for the forward-kinematics method
    /// ([`crate::fk::Sag`]): the RMS over the cables of `|r_i|` (m), the largest component of
    /// any `r_i` (m), and `|S^-1 r_eq|` (m), how far the force left out of equilibrium would
    /// move the platform (`S` its stiffness, module docs); `None` where the system has no
    /// value there.
    pub(crate) fn residuals_in_metres(
        &self,
        lengths: &[f64],
        solution: &SagSolution,
    ) -> Option<(f64, f64, f64)> {
        let state = State {
            p: solution.position,
            f: solution.forces,
        };
        let mut ev = self.evaluate(lengths, &state)?;
        let (mut sum, mut largest) = (0.0, 0.0_f64);
        for r in ev.r.iter_mut().take(self.count) {
            sum += r.norm_squared();
            largest = largest.max(r.amax());
            // Without the span misses, the step is the force residual's alone.
            *r = Vector2::zeros();
        }
        let (dp, _, _) = self.newton_step(&state, &ev)?;
        Some(((sum / self.count as f64).sqrt(), largest, dp.norm()))
    }

    /// The straight-cable statics start at `position` (module docs): each cable's force on the
    /// end effector (N). Fails when a cable is vertical there.
    pub fn start_forces(
        &self,
        lengths: &[f64],
        position: &Vector3<f64>,
    ) -> Result<[EndForces; MAX_SAG_CABLES]> {
        self.check_lengths(lengths)?;
        Self::check_position(position, "start position")?;
        self.start_forces_unchecked(lengths, position)
    }

    fn start_forces_unchecked(
        &self,
        lengths: &[f64],
        position: &Vector3<f64>,
    ) -> Result<[EndForces; MAX_SAG_CABLES]> {
        let n = self.count;
        let carried = self.platform_weight
            + 0.5
                * lengths
                    .iter()
                    .zip(self.cables())
                    .map(|(l, c)| l * c.weight())
                    .sum::<f64>();
        let b = Vector3::new(0.0, 0.0, carried);
        let mut units = [Vector3::zeros(); MAX_SAG_CABLES];
        let mut gram = Matrix3::zeros();
        for (u, exit) in units.iter_mut().zip(self.exits()) {
            let d = exit - position;
            *u = d / d.norm();
            gram += *u * u.transpose();
        }
        let y = cholesky_solve(&gram, &b)
            .or_else(|| gram.try_inverse().map(|inv| inv * b))
            .unwrap_or_else(|| b / n as f64);
        let floor = 0.01 * carried.max(f64::MIN_POSITIVE) / n as f64;
        let mut forces = [NO_FORCE; MAX_SAG_CABLES];
        for (i, ((force, u), (exit, (l0, cable)))) in forces
            .iter_mut()
            .zip(&units)
            .zip(self.exits().iter().zip(lengths.iter().zip(self.cables())))
            .enumerate()
        {
            let d = position - exit;
            let x = d.x.hypot(d.y);
            let chord = d.norm();
            if !(x > 1e-9 * chord) {
                return Err(Error::Cable {
                    cable: i + 1,
                    problem: Box::new(Error::VerticalCable { horizontal: x }),
                });
            }
            let t = u.dot(&y).max(floor);
            *force = EndForces {
                horizontal: t * x / chord,
                vertical: t * (-d.z) / chord - 0.5 * cable.weight() * l0,
            };
        }
        Ok(forces)
    }

    /// The system at `state`; `None` where a cable is vertical or the numbers overflow.
    fn evaluate(&self, lengths: &[f64], state: &State) -> Option<Evaluation> {
        let (mean, weight) = self.scales(lengths);
        let mut ev = Evaluation {
            e: [Vector3::zeros(); MAX_SAG_CABLES],
            x: [0.0; MAX_SAG_CABLES],
            r: [Vector2::zeros(); MAX_SAG_CABLES],
            k: [Matrix2::zeros(); MAX_SAG_CABLES],
            r_eq: Vector3::new(0.0, 0.0, -self.platform_weight),
            merit: 0.0,
            at_round_off: true,
        };
        let eps16 = 16.0 * f64::EPSILON;
        let mut tension_sum = self.platform_weight;
        let p = state.p;
        for i in 0..self.count {
            let (Some(exit), Some(cable), Some(f), Some(&l0)) = (
                self.exits.get(i),
                self.cables.get(i),
                state.f.get(i),
                lengths.get(i),
            ) else {
                return None;
            };
            let d = p - exit;
            let x = d.x.hypot(d.y);
            if !(x > 0.0 && f.horizontal > 0.0) {
                return None;
            }
            let e = Vector3::new(d.x / x, d.y / x, 0.0);
            let shape = cable.shape(f.horizontal, f.vertical, l0);
            let jac = cable.jacobian_of(&shape, f.horizontal, f.vertical, l0);
            let r = Vector2::new(shape.x - x, shape.h + d.z);
            let size = l0 + exit.norm() + p.norm();
            if !(r.amax() <= eps16 * size) {
                ev.at_round_off = false;
            }
            tension_sum += f.horizontal + f.vertical.abs();
            ev.r_eq += -e * f.horizontal + Vector3::z() * f.vertical;
            ev.merit += r.norm_squared() / (mean * mean);
            if let (Some(se), Some(sx), Some(sr), Some(sk)) = (
                ev.e.get_mut(i),
                ev.x.get_mut(i),
                ev.r.get_mut(i),
                ev.k.get_mut(i),
            ) {
                *se = e;
                *sx = x;
                *sr = r;
                *sk = jac.forces();
            }
        }
        ev.merit += ev.r_eq.norm_squared() / (weight * weight);
        if !(ev.r_eq.amax() <= eps16 * tension_sum) {
            ev.at_round_off = false;
        }
        ev.merit.is_finite().then_some(ev)
    }

    /// The Newton step `(dP, dF_i)` at an evaluation, by elimination (module docs), with the
    /// span changes `|K_i dF_i|`' largest; `None` when a block is singular.
    fn newton_step(
        &self,
        state: &State,
        ev: &Evaluation,
    ) -> Option<(Vector3<f64>, [Vector2<f64>; MAX_SAG_CABLES], f64)> {
        let mut inverses = [Matrix2::zeros(); MAX_SAG_CABLES];
        let mut s = Matrix3::zeros();
        let mut rhs = ev.r_eq;
        let z = Vector3::z();
        for i in 0..self.count {
            let (Some(k), Some(e), Some(r), Some(&x), Some(f), Some(m_out)) = (
                ev.k.get(i),
                ev.e.get(i),
                ev.r.get(i),
                ev.x.get(i),
                state.f.get(i),
                inverses.get_mut(i),
            ) else {
                return None;
            };
            let m = k.try_inverse()?;
            *m_out = m;
            let (m11, m12, m22) = (m.m11, m.m12, m.m22);
            let ez = e * z.transpose();
            s += e * e.transpose() * m11 - (ez + ez.transpose()) * m12 + z * z.transpose() * m22;
            // G: (H / x) (I_xy - e e^T).
            let g = f.horizontal / x;
            s.m11 += g * (1.0 - e.x * e.x);
            s.m22 += g * (1.0 - e.y * e.y);
            s.m12 -= g * e.x * e.y;
            s.m21 -= g * e.x * e.y;
            let mr = m * r;
            rhs -= -e * mr.x + z * mr.y;
        }
        let dp = cholesky_solve(&s, &rhs).or_else(|| s.try_inverse().map(|inv| inv * rhs))?;
        let mut df = [Vector2::zeros(); MAX_SAG_CABLES];
        let mut largest: f64 = 0.0;
        for i in 0..self.count {
            let (Some(m), Some(e), Some(r), Some(out)) =
                (inverses.get(i), ev.e.get(i), ev.r.get(i), df.get_mut(i))
            else {
                return None;
            };
            let bt_dp = Vector2::new(-e.dot(&dp), dp.z);
            let change = -r - bt_dp;
            *out = m * change;
            largest = largest.max(change.norm());
        }
        Some((dp, df, largest))
    }

    /// Damped Newton from `state` (module docs).
    fn iterate(&self, lengths: &[f64], mut state: State) -> (State, Option<Evaluation>, u32, bool) {
        let (mean, _) = self.scales(lengths);
        let tolerance = self.options.tolerance * mean;
        let Some(mut ev) = self.evaluate(lengths, &state) else {
            return (state, None, 0, false);
        };
        for iteration in 1..=self.options.max_iterations {
            let Some((dp, df, span_change)) = self.newton_step(&state, &ev) else {
                return (state, Some(ev), iteration - 1, ev.at_round_off);
            };
            let small = dp.norm() <= tolerance && span_change <= tolerance;
            // Fraction to the boundary H > 0.
            let mut alpha: f64 = 1.0;
            for (f, d) in state.f.iter().zip(&df).take(self.count) {
                if d.x < 0.0 {
                    alpha = alpha.min(0.9 * f.horizontal / -d.x);
                }
            }
            let mut taken = false;
            for _ in 0..MAX_HALVINGS {
                let mut trial = state;
                trial.p += dp * alpha;
                for (f, d) in trial.f.iter_mut().zip(&df).take(self.count) {
                    f.horizontal += alpha * d.x;
                    f.vertical += alpha * d.y;
                }
                if let Some(next) = self.evaluate(lengths, &trial)
                    && (next.merit <= ev.merit * (1.0 - 1e-4 * alpha) || next.at_round_off || small)
                {
                    state = trial;
                    ev = next;
                    taken = true;
                    break;
                }
                alpha *= 0.5;
            }
            if small || (taken && ev.at_round_off) {
                return (state, Some(ev), iteration, true);
            }
            if !taken {
                return (state, Some(ev), iteration, ev.at_round_off);
            }
        }
        (state, Some(ev), self.options.max_iterations, false)
    }

    /// The position and forces from the unstrained `lengths` (m, > 0, cable 1 first), started
    /// at `start` (m) with the straight-cable statics there. A solve that does not converge is
    /// returned with `converged` false; fails on invalid lengths, a non-finite start, or a
    /// start where a cable is vertical.
    pub fn solve(&self, lengths: &[f64], start: &Vector3<f64>) -> Result<SagSolution> {
        self.check_lengths(lengths)?;
        Self::check_position(start, "start position")?;
        let forces = self.start_forces_unchecked(lengths, start)?;
        Ok(self.solve_state(
            lengths,
            State {
                p: *start,
                f: forces,
            },
        ))
    }

    /// [`Self::solve`] from a position and forces (N, cable 1 first), such as the previous
    /// sample's solution when tracking.
    pub fn solve_from(
        &self,
        lengths: &[f64],
        start: &Vector3<f64>,
        forces: &[EndForces],
    ) -> Result<SagSolution> {
        self.check_lengths(lengths)?;
        Self::check_position(start, "start position")?;
        if forces.len() != self.count {
            return Err(Error::CableCount {
                expected: self.count,
                found: forces.len(),
            });
        }
        let mut f = [NO_FORCE; MAX_SAG_CABLES];
        for (i, (slot, given)) in f.iter_mut().zip(forces).enumerate() {
            if !(given.horizontal > 0.0
                && given.horizontal.is_finite()
                && given.vertical.is_finite())
            {
                return Err(Error::Cable {
                    cable: i + 1,
                    problem: Box::new(Error::InvalidCatenary {
                        key: "start force",
                        value: given.horizontal,
                        requirement: "a finite H > 0 N and a finite V",
                    }),
                });
            }
            *slot = *given;
        }
        Ok(self.solve_state(lengths, State { p: *start, f }))
    }

    fn solve_state(&self, lengths: &[f64], start: State) -> SagSolution {
        let (state, ev, iterations, converged) = self.iterate(lengths, start);
        let (length_residual, force_residual) = ev.map_or((f64::NAN, f64::NAN), |ev| {
            let worst =
                ev.r.iter()
                    .take(self.count)
                    .fold(0.0, |m: f64, r| m.max(r.amax()));
            (worst, ev.r_eq.norm())
        });
        SagSolution {
            position: state.p,
            forces: state.f,
            count: self.count,
            length_residual,
            force_residual,
            iterations,
            converged: converged && ev.is_some(),
            other_equilibrium: None,
        }
    }

    /// [`Self::solve`], then again from `start` moved by `spread` (m, > 0) along +-x, +-y and
    /// +-z: the solution from `start` (or the first start that converged), with
    /// [`SagSolution::other_equilibrium`] the farthest converged end more than 1e-6 of the mean
    /// length away from it, and the iterations of all seven solves.
    pub fn solve_checked(
        &self,
        lengths: &[f64],
        start: &Vector3<f64>,
        spread: f64,
    ) -> Result<SagSolution> {
        Requirement::Positive("distance").check("spread", spread)?;
        let first = self.solve(lengths, start)?;
        let (mean, _) = self.scales(lengths);
        let mut best = first;
        let mut iterations = first.iterations;
        let mut other: Option<(f64, Vector3<f64>)> = None;
        for k in 0..6 {
            let mut offset = Vector3::zeros();
            if let Some(c) = offset.get_mut(k / 2) {
                *c = if k % 2 == 0 { spread } else { -spread };
            }
            let Ok(solution) = self.solve(lengths, &(start + offset)) else {
                continue;
            };
            iterations += solution.iterations;
            if !solution.converged {
                continue;
            }
            if !best.converged {
                best = solution;
                continue;
            }
            let distance = (solution.position - best.position).norm();
            if distance > DISTINCT * mean && other.is_none_or(|(d, _)| distance > d) {
                other = Some((distance, solution.position));
            }
        }
        Ok(SagSolution {
            iterations,
            other_equilibrium: other.map(|(_, p)| p),
            ..best
        })
    }

    fn state_of(&self, position: &Vector3<f64>, forces: &[EndForces]) -> Result<State> {
        if forces.len() != self.count {
            return Err(Error::CableCount {
                expected: self.count,
                found: forces.len(),
            });
        }
        let mut f = [NO_FORCE; MAX_SAG_CABLES];
        for (slot, given) in f.iter_mut().zip(forces) {
            *slot = *given;
        }
        Ok(State { p: *position, f })
    }

    /// The `2 n + 3` residuals at `position` (m) and `forces` (N) into `out`, in the order of
    /// the [module docs](self): `r_1, ..., r_n` (m, x then h) and `r_eq` (N). Fails on a
    /// length or force count that does not match, or where a cable is vertical or has
    /// `H <= 0`.
    pub fn residuals(
        &self,
        lengths: &[f64],
        position: &Vector3<f64>,
        forces: &[EndForces],
        out: &mut [f64],
    ) -> Result<()> {
        self.check_lengths(lengths)?;
        let state = self.state_of(position, forces)?;
        if out.len() != 2 * self.count + 3 {
            return Err(Error::CableCount {
                expected: 2 * self.count + 3,
                found: out.len(),
            });
        }
        let ev = self
            .evaluate(lengths, &state)
            .ok_or(Error::VerticalCable { horizontal: 0.0 })?;
        let values =
            ev.r.iter()
                .take(self.count)
                .flat_map(|r| [r.x, r.y])
                .chain(ev.r_eq.iter().copied());
        for (o, v) in out.iter_mut().zip(values) {
            *o = v;
        }
        Ok(())
    }

    /// The `(2 n + 3)`-square Jacobian of [`Self::residuals`] with respect to `P, H_1, V_1,
    /// ..., H_n, V_n` (module docs), for checks and diagnostics: it allocates, the solver does
    /// not.
    pub fn jacobian(
        &self,
        lengths: &[f64],
        position: &Vector3<f64>,
        forces: &[EndForces],
    ) -> Result<DMatrix<f64>> {
        self.check_lengths(lengths)?;
        let state = self.state_of(position, forces)?;
        let ev = self
            .evaluate(lengths, &state)
            .ok_or(Error::VerticalCable { horizontal: 0.0 })?;
        let n = self.count;
        let size = 2 * n + 3;
        let mut j = DMatrix::zeros(size, size);
        let mut set = |row: usize, col: usize, value: f64| {
            if let Some(entry) = j.get_mut((row, col)) {
                *entry += value;
            }
        };
        let eq = 2 * n;
        for i in 0..n {
            let (Some(e), Some(k), Some(&x), Some(f)) =
                (ev.e.get(i), ev.k.get(i), ev.x.get(i), state.f.get(i))
            else {
                continue;
            };
            let (row, col) = (2 * i, 3 + 2 * i);
            let e = [e.x, e.y, e.z];
            for (c, ec) in e.iter().enumerate() {
                // dr_i/dP = B_i^T = [-e^T; z^T] and dr_eq/dF_i = B_i = [-e, z].
                set(row, c, -ec);
                set(eq + c, col, -ec);
            }
            set(row + 1, 2, 1.0);
            set(eq + 2, col + 1, 1.0);
            // dr_i/dF_i = K_i.
            set(row, col, k.m11);
            set(row, col + 1, k.m12);
            set(row + 1, col, k.m21);
            set(row + 1, col + 1, k.m22);
            // dr_eq/dP = -G.
            let g = f.horizontal / x;
            for (a, ea) in e.iter().take(2).enumerate() {
                for (b, eb) in e.iter().take(2).enumerate() {
                    let identity = if a == b { 1.0 } else { 0.0 };
                    set(eq + a, b, -g * (identity - ea * eb));
                }
            }
        }
        Ok(j)
    }
}
