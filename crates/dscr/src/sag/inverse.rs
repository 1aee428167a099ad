//! Inverse kinematics with cables that sag and stretch: the unstrained lengths and end forces
//! that hold the platform at a given position, closed by a tension criterion.
//!
//! A pose gives 3 equations (the equilibrium) for the `n` cables' states: each cable spanning
//! a fixed `(x_i, h_i)` is one curve of end forces `(H_i, V_i(H_i))` with unstrained lengths
//! `L0_i(H_i)` ([`ElasticCatenary::hang_with_horizontal_force`]), so `n - 3` choices remain.
//! A cable's horizontal force `H_i` is the same all along it, which gives a criterion that
//! reduces to the straight cables' ([`crate::statics`]) without weight:
//!
//! 1. the minimum 2-norm tensions `t_i` within the limits along the chords (the unit vectors
//!    from the end effector to the exit points) that hold the platform and half of each
//!    cable's weight (`W + sum_i w_i |A_i - P| / 2`, what the end effector carries of a
//!    shallow cable), whose horizontal parts `H0_i = t_i x_i / |A_i - P|` are in horizontal
//!    equilibrium (`sum_i H0_i e_i = 0`);
//! 2. the horizontal forces `H_i = s H0_i`, which stay in horizontal equilibrium for any
//!    scale `s`, with `s` the root of `sum_i V_i(s H0_i) = W` (the vertical equilibrium; Newton
//!    on `s` with `dV_i/dH_i`, from `s = 1`).
//!
//! For weightless cables `V_i = H_i h_i / x_i` and `s = 1`: the straight statics exactly, with
//! Hooke's law for the unstrained lengths. The criterion is continuous in the pose (the
//! distribution is, and so is the root), and a heavy cable whose end force points down (it
//! dips below the end effector) is no trouble to it.
//!
//! A first version chose the tensions as the distribution for the cables' end directions,
//! iterated to a fixed point; it ran away on heavy cables holding a light platform (a cable
//! given the smallest tension sags more, its end direction turns down, and the distribution
//! gives it less again), which the random robots of the tests found.

use nalgebra::Vector3;

use super::{MAX_SAG_CABLES, NO_FORCE, SagModel};
use crate::catenary::{EndForces, Span};
use crate::error::{Error, Result};
use crate::statics::{StructureMatrix, tension_distribution};

/// Vertical imbalance, relative to the weight the end effector carries, at which the scale's
/// Newton iteration has converged: the round-off of the sum.
const BALANCE: f64 = 1e-13;

/// Newton steps on the scale before it gives up.
const MAX_ROUNDS: u32 = 50;

/// The state that holds the platform at one position ([`SagModel::inverse_kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagPose {
    /// End-effector position (m).
    pub position: Vector3<f64>,
    unstrained: [f64; MAX_SAG_CABLES],
    readings: [f64; MAX_SAG_CABLES],
    forces: [EndForces; MAX_SAG_CABLES],
    tensions: [f64; MAX_SAG_CABLES],
    count: usize,
    /// Smallest distance of a tension from its limits (N; [`crate::TensionLimits::margin`]).
    pub margin: f64,
    /// Catenary rounds of the scale's Newton iteration.
    pub iterations: u32,
}

impl SagPose {
    /// Whether every tension is within its cable's limits ([`SagPose::margin`] not negative).
    pub fn within_limits(&self) -> bool {
        self.margin >= 0.0
    }

    /// Each cable's unstrained length `L0` (m), cable 1 first.
    pub fn unstrained_lengths(&self) -> &[f64] {
        self.unstrained.get(..self.count).unwrap_or(&[])
    }

    /// Each encoder's reading (m): the unstrained length plus the cable's length offset.
    pub fn readings(&self) -> &[f64] {
        self.readings.get(..self.count).unwrap_or(&[])
    }

    /// Each cable's force on the end effector (N), cable 1 first.
    pub fn forces(&self) -> &[EndForces] {
        self.forces.get(..self.count).unwrap_or(&[])
    }

    /// Each cable's tension at the end effector (N), cable 1 first.
    pub fn tensions(&self) -> &[f64] {
        self.tensions.get(..self.count).unwrap_or(&[])
    }
}

impl SagModel {
    /// The unstrained lengths and end forces that hold the platform at `position` (m), with a
    /// tension criterion; allocates nothing.
    ///
    /// A pose gives 3 equations (the equilibrium) for the cables' states, each cable spanning
    /// its fixed `(x_i, h_i)` being one curve of end forces with its unstrained length, so
    /// `n - 3` choices remain. The criterion: (1) the minimum 2-norm tensions `t_i` within the
    /// limits ([`crate::statics`]) along the chords that hold the platform and half of each
    /// cable's weight (`W + sum_i w_i |A_i - P| / 2`), whose horizontal parts
    /// `H0_i = t_i x_i / |A_i - P|` are in horizontal equilibrium; (2) the horizontal forces
    /// `H_i = s H0_i`, in horizontal equilibrium for any scale `s`, with `s` the root of the
    /// vertical equilibrium `sum_i V_i(s H0_i) = W` (Newton on `s` from 1). Weightless cables
    /// give `s = 1`: the straight statics with Hooke's law. It is continuous in the pose.
    ///
    /// Fails where no tensions within the limits hold the platform
    /// ([`Error::NoTensionDistribution`], naming the cables that would go slack or over),
    /// where a cable is vertical or cannot hang with its tension
    /// ([`ElasticCatenary::hang_with_horizontal_force`], naming the cable), and when the
    /// vertical equilibrium is not reached ([`Error::SagInverseNotConverged`]).
    ///
    /// # Example
    ///
    /// ```
    /// use dscr::sag::{SagCable, SagModel};
    /// use nalgebra::Vector3;
    ///
    /// // The built-in robot's anchors, a 2 kg camera on 2 mm steel cable.
    /// let cables: Vec<SagCable> = dscr::robots::aras_cam()
    ///     .anchors()
    ///     .map(|exit| SagCable { exit, ea: 200e3, weight: 0.015 * 9.81 })
    ///     .collect();
    /// let model = SagModel::new(&cables, 2.0 * 9.81)?;
    /// let p = Vector3::new(0.5, 1.0, -2.5);
    /// let pose = model.inverse_kinematics(&p)?;
    /// // The readings bring the sag forward kinematics back to the pose.
    /// let found = model.solve(pose.readings(), &p)?;
    /// assert!((found.position - p).norm() < 1e-9);
    /// # Ok::<(), dscr::Error>(())
    /// ```
    ///
    /// [`ElasticCatenary::hang_with_horizontal_force`]: crate::catenary::ElasticCatenary::hang_with_horizontal_force
    pub fn inverse_kinematics(&self, position: &Vector3<f64>) -> Result<SagPose> {
        Self::check_position(position, "position")?;
        let n = self.count;
        let mut spans = [Span {
            horizontal: 0.0,
            height: 0.0,
        }; MAX_SAG_CABLES];
        // Horizontal unit vectors from each exit point to the end effector, and the chords'
        // directions and lengths.
        let mut e = [Vector3::zeros(); MAX_SAG_CABLES];
        let mut u = [Vector3::zeros(); MAX_SAG_CABLES];
        let mut carried = self.platform_weight;
        for ((((span, e), u), exit), cable) in spans
            .iter_mut()
            .zip(&mut e)
            .zip(&mut u)
            .zip(self.exits())
            .zip(self.cables())
        {
            let d = position - exit;
            let x = d.x.hypot(d.y);
            let chord = d.norm();
            *span = Span {
                horizontal: x,
                height: -d.z,
            };
            *e = if x > 0.0 {
                Vector3::new(d.x / x, d.y / x, 0.0)
            } else {
                Vector3::zeros()
            };
            *u = -d / chord;
            carried += 0.5 * cable.weight() * chord;
        }
        let matrix = StructureMatrix::new(*position, u.get(..n).unwrap_or(&[]))?;
        let load = Vector3::new(0.0, 0.0, -carried);
        let distribution = tension_distribution(&matrix, &load, self.tension_limits())?;
        distribution.check()?;
        let mut base = [0.0; MAX_SAG_CABLES];
        for (h0, (t, u)) in base.iter_mut().zip(distribution.tensions().iter().zip(&u)) {
            *h0 = t * u.x.hypot(u.y);
        }
        let mut pose = SagPose {
            position: *position,
            unstrained: [0.0; MAX_SAG_CABLES],
            readings: [0.0; MAX_SAG_CABLES],
            forces: [NO_FORCE; MAX_SAG_CABLES],
            tensions: [0.0; MAX_SAG_CABLES],
            count: n,
            margin: f64::INFINITY,
            iterations: 0,
        };
        // Newton on the scale s of the horizontal forces for the vertical equilibrium.
        let mut scale = 1.0;
        let mut imbalance = f64::INFINITY;
        for round in 1..=MAX_ROUNDS {
            let mut vertical = -self.platform_weight;
            let mut slope = 0.0;
            for (i, (((h0, span), cable), state)) in base
                .iter()
                .zip(&spans)
                .zip(self.cables())
                .zip(pose.forces.iter_mut().zip(&mut pose.unstrained))
                .enumerate()
            {
                let hanging = cable
                    .hang_with_horizontal_force(*span, scale * h0)
                    .map_err(Error::of_cable(i + 1))?;
                let forces = hanging.profile.forces();
                vertical += forces.vertical;
                slope += h0 * hanging.d_vertical;
                *state.0 = forces;
                *state.1 = hanging.profile.unstrained_length();
            }
            imbalance = vertical.abs();
            if imbalance <= BALANCE * carried {
                pose.iterations = round;
                for ((((t, f), reading), l0), (limits, offset)) in pose
                    .tensions
                    .iter_mut()
                    .zip(&pose.forces)
                    .zip(&mut pose.readings)
                    .zip(&pose.unstrained)
                    .zip(self.tension_limits().iter().zip(self.length_offsets()))
                {
                    *t = f.horizontal.hypot(f.vertical);
                    *reading = l0 + offset;
                    pose.margin = pose.margin.min(limits.margin(*t));
                }
                return Ok(pose);
            }
            // The vertical forces grow with the horizontal ones; a step that would make the
            // scale negative goes halfway to zero instead.
            let step = -vertical / slope;
            scale = if step.is_finite() && scale + step > 0.0 {
                scale + step
            } else {
                0.5 * scale
            };
        }
        Err(Error::SagInverseNotConverged {
            position: (*position).into(),
            iterations: MAX_ROUNDS,
            imbalance,
        })
    }
}
