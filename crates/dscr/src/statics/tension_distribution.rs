//! The minimum 2-norm tension distribution within the cables' limits, by a dual active-set
//! method (Goldfarb and Idnani, "A numerically stable dual method for solving strictly convex
//! quadratic programs", Math. Programming 27, 1983) specialised to bound constraints.
//!
//! The problem is `min |t|^2 / 2` subject to `A t = b` (`b = -f`, three equations) and
//! `lo_i <= t_i <= hi_i`. A bound that is active fixes its cable at the limit, so for an active
//! set S (the fixed cables) the rest of the cables F carry the least-norm tensions that hold
//! what the fixed ones leave: `t_F = A_F^T nu` with `(A_F A_F^T) nu = b - A_S t_S`, a 3 x 3
//! solve. The Lagrange multiplier of a fixed cable j is `s_j (t_j - a_j . nu)` (`s_j = +1` at
//! its minimum, `-1` at its maximum) and must stay >= 0. The dual method starts from the
//! unconstrained optimum (no cable fixed, the pseudo-inverse solution) and adds the most
//! violated bound, moving along the direction that keeps the equations and the fixed cables
//! and dropping a fixed cable whose multiplier would turn negative; each step is one 3 x 3
//! solve and a pass over the cables. When a violated bound can be reached neither by the
//! primal step (the free cables could not then hold the load) nor by releasing a fixed cable,
//! no distribution within the limits exists.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::structure_matrix::{MAX_CABLES, StructureMatrix};
use crate::error::{Error, Requirement, Result};
use crate::linalg::{cholesky_solve, condition_from_gram};
use crate::physical::TensionLimits;
use crate::robot::Robot;

/// Tolerance on a limit, relative to the scale of the problem (the load and the finite
/// limits, N): a tension this close outside its limit counts as on it.
const TOLERANCE: f64 = 1e-9;

/// Below this squared length of the step direction (no unit: one minus the leverage of the
/// cable to fix), fixing the cable would leave the other free cables unable to hold the load.
const DEPENDENT: f64 = 1e-12;

/// Most steps of the active-set method; it ends in far fewer (at most a few per cable).
const MAX_STEPS: usize = 64 * MAX_CABLES;

/// The tensions that hold the end effector at one position, with how far they are inside
/// the cables' limits.
///
/// When no distribution within the limits exists ([`TensionDistribution::feasible`] is
/// false), the tensions are the least-norm ones that hold the load without limits (`t = A^T
/// (A A^T)^-1 (-f)`), which at least one cable's limit rules out: the cables they leave below
/// their minimum (those that would have to push: the cables that go slack) are named by
/// [`TensionDistribution::slack_cables`], those above their maximum by
/// [`TensionDistribution::overloaded_cables`], and the margin is negative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionDistribution {
    position: Vector3<f64>,
    tensions: [f64; MAX_CABLES],
    count: usize,
    feasible: bool,
    margin: f64,
    /// Bit i: cable i + 1 below its minimum.
    slack: u32,
    /// Bit i: cable i + 1 above its maximum.
    over: u32,
}

impl TensionDistribution {
    /// The tensions (N), cable 1 first.
    pub fn tensions(&self) -> &[f64] {
        self.tensions.get(..self.count).unwrap_or(&[])
    }

    /// The position (m) they hold the end effector at.
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }

    /// Whether every tension is within its cable's limits (to a round-off tolerance of
    /// 1e-9 of the load and limits).
    pub fn feasible(&self) -> bool {
        self.feasible
    }

    /// The smallest tension margin (N): the minimum over the cables of `min(t_i - t_min,i,
    /// t_max,i - t_i)`; negative when a cable is out of its limits. 0 where the distribution
    /// holds a cable at a limit.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The cables (numbered from 1) below their smallest tension: slack.
    pub fn slack_cables(&self) -> impl Iterator<Item = usize> + '_ {
        cables_of(self.slack, self.count)
    }

    /// The cables (numbered from 1) above their largest tension.
    pub fn overloaded_cables(&self) -> impl Iterator<Item = usize> + '_ {
        cables_of(self.over, self.count)
    }

    /// `Ok` when the distribution is feasible, else [`Error::NoTensionDistribution`] naming
    /// the cables out of their limits.
    pub fn check(&self) -> Result<()> {
        if self.feasible {
            return Ok(());
        }
        Err(Error::NoTensionDistribution {
            position: self.position.into(),
            slack: self.slack_cables().collect(),
            over: self.overloaded_cables().collect(),
        })
    }
}

/// The cable numbers (from 1) of the bits set in `mask`.
fn cables_of(mask: u32, count: usize) -> impl Iterator<Item = usize> {
    (0..count)
        .filter(move |i| mask >> i & 1 == 1)
        .map(|i| i + 1)
}

/// Which limit a fixed cable is held at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Lower,
    Upper,
}

impl Side {
    /// The sign of the bound's normal: `+1` for `t >= lo`, `-1` for `t <= hi`.
    fn sign(self) -> f64 {
        match self {
            Side::Lower => 1.0,
            Side::Upper => -1.0,
        }
    }

    fn limit(self, limits: &TensionLimits) -> f64 {
        match self {
            Side::Lower => limits.min(),
            Side::Upper => limits.max(),
        }
    }
}

/// The minimum 2-norm tensions (N) within `limits` (one per column of `matrix`) that hold
/// the external force `load` (N) on the end effector: `A t + load = 0` (see
/// [`crate::statics`]). Allocates nothing.
///
/// Fails on a wrong number of limits, a load that is not finite, and a structure matrix of
/// rank below 3 ([`Error::SingularStructureMatrix`]). A load no tensions within the limits
/// hold is no error: the result says so ([`TensionDistribution::feasible`]).
///
/// # Example
///
/// ```
/// use dscr::TensionLimits;
/// use dscr::statics::tension_distribution;
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let a = robot.structure_matrix(&Vector3::new(0.0, 0.0, -2.0))?;
/// let weight = Vector3::new(0.0, 0.0, -19.62); // a 2 kg camera, N
/// let t = tension_distribution(&a, &weight, &[TensionLimits::DEFAULT; 4])?;
/// // Under the centre the four cables share the weight equally: each pulls up with a
/// // quarter of it along a cable rising 2 m in sqrt(29) m.
/// let expected = 19.62 / 4.0 * 29f64.sqrt() / 2.0;
/// assert!(t.tensions().iter().all(|t| (t - expected).abs() < 1e-12));
/// assert!(t.feasible() && (t.margin() - (expected - 1.0)).abs() < 1e-12);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn tension_distribution(
    matrix: &StructureMatrix,
    load: &Vector3<f64>,
    limits: &[TensionLimits],
) -> Result<TensionDistribution> {
    let n = matrix.cable_count();
    if limits.len() != n {
        return Err(Error::CableCount {
            expected: n,
            found: limits.len(),
        });
    }
    if let Some(&value) = load.iter().find(|v| !v.is_finite()) {
        return Err(Error::InvalidQuantity {
            key: "load",
            value,
            requirement: Requirement::Finite,
            unit: "N",
        });
    }
    let singular = || Error::SingularStructureMatrix {
        position: matrix.position().into(),
    };
    let columns = matrix.columns();
    let all_free = [None; MAX_CABLES];
    if condition_from_gram(&gram(columns, &all_free)) == f64::INFINITY {
        return Err(singular());
    }
    let b = -load;
    let scale = limits
        .iter()
        .flat_map(|l| [l.min(), l.max()])
        .filter(|v| v.is_finite())
        .fold(b.norm(), f64::max);
    let tolerance = TOLERANCE * scale;

    let mut solver = Solver {
        columns,
        limits,
        b,
        fixed: all_free,
        multipliers: [0.0; MAX_CABLES],
        tensions: [0.0; MAX_CABLES],
    };
    let mut steps = 0;
    let feasible = 'outer: loop {
        solver.settle().ok_or_else(singular)?;
        let Some((p, side, violation)) = solver.most_violated() else {
            break true;
        };
        if violation <= tolerance {
            break true;
        }
        let mut multiplier = 0.0;
        loop {
            steps += 1;
            if steps > MAX_STEPS {
                return Err(Error::TensionDistributionStalled {
                    iterations: steps - 1,
                    position: matrix.position().into(),
                });
            }
            match solver.step(p, side, &mut multiplier) {
                Step::Fixed => continue 'outer,
                Step::Released => {}
                Step::Infeasible => break 'outer false,
            }
        }
    };
    if !feasible {
        // The least-norm tensions without limits: they show every cable the load would need
        // to push with, symmetrically and continuously, where the last iterate would show
        // the order the solver happened to fix cables in.
        solver.fixed = all_free;
        solver.settle().ok_or_else(singular)?;
    }
    Ok(solver.distribution(matrix.position(), feasible, tolerance))
}

/// What one step of the active-set method did.
enum Step {
    /// The violated cable reached its limit and is now fixed there.
    Fixed,
    /// A fixed cable was released; the violated one is still out of its limit.
    Released,
    /// The violated cable cannot reach its limit: no distribution exists.
    Infeasible,
}

/// The state of the active-set method: which cables are fixed at which limit, their
/// multipliers, and the tensions.
struct Solver<'a> {
    columns: &'a [Vector3<f64>],
    limits: &'a [TensionLimits],
    b: Vector3<f64>,
    fixed: [Option<Side>; MAX_CABLES],
    multipliers: [f64; MAX_CABLES],
    tensions: [f64; MAX_CABLES],
}

/// `sum a_i a_i^T` over the free cables (those with `fixed[i] == None`).
fn gram(columns: &[Vector3<f64>], fixed: &[Option<Side>; MAX_CABLES]) -> Matrix3<f64> {
    columns
        .iter()
        .zip(fixed)
        .filter(|(_, f)| f.is_none())
        .map(|(a, _)| a * a.transpose())
        .sum()
}

impl Solver<'_> {
    /// The optimum for the current fixed set: the fixed cables at their limits, the free ones
    /// with the least-norm tensions that hold the rest, and the fixed ones' multipliers.
    /// `None` when the free cables cannot hold a load (their directions span less than
    /// space).
    fn settle(&mut self) -> Option<()> {
        let mut rest = self.b;
        for ((a, fixed), limits) in self.columns.iter().zip(&self.fixed).zip(self.limits) {
            if let Some(side) = fixed {
                rest -= a * side.limit(limits);
            }
        }
        let nu = cholesky_solve(&gram(self.columns, &self.fixed), &rest)?;
        for (((a, fixed), limits), (t, multiplier)) in self
            .columns
            .iter()
            .zip(&self.fixed)
            .zip(self.limits)
            .zip(self.tensions.iter_mut().zip(self.multipliers.iter_mut()))
        {
            match fixed {
                None => *t = a.dot(&nu),
                Some(side) => {
                    *t = side.limit(limits);
                    // Round-off must not turn a multiplier negative: it would step backwards.
                    *multiplier = (side.sign() * (*t - a.dot(&nu))).max(0.0);
                }
            }
        }
        Some(())
    }

    /// The free cable furthest out of its limits, the limit it breaks and by how much (N).
    fn most_violated(&self) -> Option<(usize, Side, f64)> {
        let mut worst: Option<(usize, Side, f64)> = None;
        for (i, ((t, limits), fixed)) in self
            .tensions
            .iter()
            .zip(self.limits)
            .zip(&self.fixed)
            .enumerate()
        {
            if fixed.is_some() {
                continue;
            }
            for (side, violation) in [
                (Side::Lower, limits.min() - t),
                (Side::Upper, t - limits.max()),
            ] {
                if worst.is_none_or(|(_, _, v)| violation > v) {
                    worst = Some((i, side, violation));
                }
            }
        }
        worst
    }

    /// One step towards fixing cable `p` at its `side` limit; `multiplier` is the bound's
    /// multiplier so far.
    fn step(&mut self, p: usize, side: Side, multiplier: &mut f64) -> Step {
        let (Some(a_p), Some(limits_p)) = (self.columns.get(p), self.limits.get(p)) else {
            return Step::Infeasible;
        };
        let s = side.sign();
        // The direction keeps A t = b and the fixed cables: z_i = s delta_ip - a_i . r with
        // r = s G_F^-1 a_p; |z|^2 = 1 - a_p^T G_F^-1 a_p.
        let g_a = cholesky_solve(&gram(self.columns, &self.fixed), a_p);
        let (r, length_sq) = match g_a {
            Some(g_a) => (g_a * s, 1.0 - a_p.dot(&g_a)),
            None => (Vector3::zeros(), 0.0),
        };
        // The longest dual step before a fixed cable's multiplier reaches zero.
        let mut partial = f64::INFINITY;
        let mut release = None;
        for (j, ((a, fixed), multiplier)) in self
            .columns
            .iter()
            .zip(&self.fixed)
            .zip(&self.multipliers)
            .enumerate()
        {
            if let Some(side_j) = fixed {
                let r_j = -side_j.sign() * a.dot(&r);
                if r_j > 0.0 && multiplier / r_j < partial {
                    partial = multiplier / r_j;
                    release = Some(j);
                }
            }
        }
        let violation = s * (side.limit(limits_p) - self.tensions.get(p).copied().unwrap_or(0.0));
        let full = if length_sq > DEPENDENT {
            violation / length_sq
        } else {
            f64::INFINITY
        };
        let step = full.min(partial);
        if step == f64::INFINITY {
            return Step::Infeasible;
        }
        for (i, ((a, fixed), (t, multiplier))) in self
            .columns
            .iter()
            .zip(&self.fixed)
            .zip(self.tensions.iter_mut().zip(self.multipliers.iter_mut()))
            .enumerate()
        {
            match fixed {
                None => {
                    let own = if i == p { s } else { 0.0 };
                    *t += step * (own - a.dot(&r));
                }
                Some(side_j) => *multiplier -= step * (-side_j.sign() * a.dot(&r)),
            }
        }
        *multiplier += step;
        if full <= partial {
            if let (Some(f), Some(m)) = (self.fixed.get_mut(p), self.multipliers.get_mut(p)) {
                *f = Some(side);
                *m = *multiplier;
            }
            Step::Fixed
        } else {
            if let Some(j) = release
                && let (Some(f), Some(m)) = (self.fixed.get_mut(j), self.multipliers.get_mut(j))
            {
                *f = None;
                *m = 0.0;
            }
            Step::Released
        }
    }

    /// The result: the tensions, their margin and the cables out of their limits.
    fn distribution(
        &self,
        position: Vector3<f64>,
        feasible: bool,
        tolerance: f64,
    ) -> TensionDistribution {
        let mut slack = 0u32;
        let mut over = 0u32;
        let mut margin = f64::INFINITY;
        for (i, (t, limits)) in self.tensions.iter().zip(self.limits).enumerate() {
            margin = margin.min(limits.margin(*t));
            if *t < limits.min() - tolerance {
                slack |= 1 << i;
            }
            if *t > limits.max() + tolerance {
                over |= 1 << i;
            }
        }
        TensionDistribution {
            position,
            tensions: self.tensions,
            count: self.columns.len(),
            // An infeasible result names a cable: its least-norm tensions break a limit (had
            // they not, they would have been the optimum).
            feasible: feasible || (slack == 0 && over == 0),
            margin,
            slack,
            over,
        }
    }
}

impl Robot {
    /// The tensions (N) that hold the platform ([`Robot::platform`]) at `position` (m): the
    /// minimum 2-norm distribution within the cables' limits ([`crate::statics`]), through
    /// each cable's pulley where it has one. Allocates nothing.
    ///
    /// Fails for a robot without a platform mass ([`Error::NoPlatformMass`]), where the
    /// cable directions do not span space, where a pulley model has no path, and for more
    /// than [`MAX_CABLES`] cables. A position where no tensions within the limits hold the
    /// platform is no error: see [`TensionDistribution::feasible`] and
    /// [`TensionDistribution::check`].
    ///
    /// # Example
    ///
    /// ```
    /// use dscr::Platform;
    /// use nalgebra::Vector3;
    ///
    /// let robot = dscr::robots::aras_cam().with_platform(Platform::new(2.0)?);
    /// let centre = robot.tension_distribution(&Vector3::new(0.0, 0.0, -2.0))?;
    /// assert!(centre.feasible() && centre.margin() > 10.0); // N
    /// // East of the anchors every cable pulls west: the two far ones would have to push.
    /// let outside = robot.tension_distribution(&Vector3::new(4.5, 0.0, -2.0))?;
    /// assert!(!outside.feasible() && outside.margin() < 0.0);
    /// assert_eq!(outside.slack_cables().collect::<Vec<_>>(), [1, 2]);
    /// assert!(dscr::robots::aras_cam().tension_distribution(&Vector3::zeros()).is_err());
    /// # Ok::<(), dscr::Error>(())
    /// ```
    pub fn tension_distribution(&self, position: &Vector3<f64>) -> Result<TensionDistribution> {
        let load = self.gravity_force()?;
        let matrix = self.structure_matrix(position)?;
        let mut limits = [TensionLimits::DEFAULT; MAX_CABLES];
        for (slot, cable) in limits.iter_mut().zip(self.cables()) {
            *slot = cable.tension_limits;
        }
        let n = self.cable_count();
        tension_distribution(&matrix, &load, limits.get(..n).unwrap_or(&[]))
    }
}

/// [`Robot::tension_distribution`] at many positions (m), in parallel, one result per
/// position in order: a position where it fails fails alone. Calls `progress(k)` each time
/// `k` more positions are done.
///
/// Fails as a whole only for a robot without a platform mass or with more than
/// [`MAX_CABLES`] cables.
pub fn tension_distributions(
    robot: &Robot,
    positions: &[Vector3<f64>],
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<Result<TensionDistribution>>> {
    robot.gravity_force()?;
    if robot.cable_count() > MAX_CABLES {
        return Err(Error::TooManyCablesForStatics {
            count: robot.cable_count(),
            max: MAX_CABLES,
        });
    }
    const CHUNK: usize = 256;
    let chunks: Vec<Vec<Result<TensionDistribution>>> = positions
        .par_chunks(CHUNK)
        .map(|chunk| {
            let done: Vec<_> = chunk
                .iter()
                .map(|p| robot.tension_distribution(p))
                .collect();
            progress(done.len());
            done
        })
        .collect();
    Ok(chunks.into_iter().flatten().collect())
}
