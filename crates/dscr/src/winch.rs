//! What lies between the motor and the end effector: a swivelling pulley at the anchor, and
//! the spool and transmission that turn motor angles into cable length.
//!
//! # Pulley
//!
//! The cable arrives at the anchor `A` along the pulley's swivel axis `a` (unit, in the
//! direction the cable travels: `[0, 0, 1]` for a winch at the foot of a mast and the pulley on
//! top), meets the groove at `A`, wraps over the pulley (radius `r`, its centre at distance `r`
//! from the axis on the side facing the end effector) through the wrap angle `beta`, and leaves
//! it at the exit point `C` along a straight line to the end effector `P`. The pulley swivels
//! about its axis so that its plane holds `P`. With `R` any rotation whose third column is `a`
//! and `b = R^T (P - A)`:
//!
//! ```text
//! rho = sqrt(bx^2 + by^2)                          distance of P from the swivel axis
//! BM  = sqrt((rho - r)^2 + bz^2)                   distance of P from the pulley's centre
//! l_free = sqrt(BM^2 - r^2)                        the straight part, C to P
//! beta = theta + alpha                             the wrap angle, in [0, 2 pi)
//!   theta = atan2(rho - r, bz) in [0, 2 pi)        direction of P seen from the centre
//!   alpha = atan2(r, l_free)                       = acos(l_free / BM): the tangent's angle
//! l = r beta + l_free                              the length from A to P
//! C = A + R Rz(gamma) (r (1 - cos beta), 0, r sin beta),  gamma = atan2(by, bx)
//! ```
//!
//! `beta = acos(l_free / BM) + acos(bz / BM)` where P is at least `r` from the axis (the form of
//! the cable-robot literature, e.g. Pott, *Cable-Driven Parallel Robots*, 2018); `theta` from
//! `atan2` keeps it right when P comes nearer the axis than the pulley's centre (the cable then
//! wraps more than half a turn). The gradient of `l` with respect to `P` is the unit vector from
//! `C` to `P` (the arc's length and the straight part's change cancel to first order, as for any
//! taut string over a convex guide), with respect to `A` its negative, and with respect to `r`
//! it is [`PulleyPath::d_radius`].
//!
//! # Spool
//!
//! A spool of radius `r0` winds a line of cross-section area `s_line` in a groove of width `w`:
//! wound line of length `s` fills `s_line s = pi (r^2 - r0^2) w`, so the radius is
//! `r(s) = sqrt(r0^2 + k s)` with the buildup `k = s_line / (pi w)` (m). Winding is
//! `ds = r dphi`, so `d(r^2)/dphi = k r`, `r = r0 + k phi / 2`, and
//!
//! ```text
//! s(phi) = r0 phi + k phi^2 / 4                    wound line (m) for a spool angle phi (rad)
//! phi(s) = 2 s / (r0 + sqrt(r0^2 + k s))           its inverse (the stable form of
//!                                                  (2 / k) (sqrt(r0^2 + k s) - r0))
//! ```
//!
//! A motor angle `theta` (degrees) turns the spool by `phi = theta pi / 180 / G` (G the gear
//! ratio, motor turns per spool turn) and the cable length changes by `s(phi) / M` (M the
//! mechanical advantage, line wound per metre of cable length). **Positive motor angles pay
//! out**: the cable gets longer. At `theta = 0` the cable (from the anchor to the end effector,
//! with the pulley) is `reference_length` long. A motor mounted the other way round has a
//! negative gear ratio.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::error::{Error, Result};

/// Why a position has no pulley path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PulleyTrouble {
    /// The position lies on the swivel axis: the pulley's plane is undefined.
    OnSwivelAxis,
    /// The position lies within the pulley's circle: no tangent reaches it.
    InsidePulley,
}

/// A swivelling pulley at a cable's anchor (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pulley {
    /// Pulley radius `r` (m): from the groove's bottom to the pulley's centre.
    radius: f64,
    /// Unit swivel axis, the direction the cable travels along it as it arrives.
    axis: Vector3<f64>,
    /// A rotation whose third column is `axis`.
    #[serde(skip)]
    frame: Matrix3<f64>,
    /// The axis as given, of any length: what the robot file writes, so that the pulley reads
    /// back bit for bit (normalising a unit vector again can move its last bits).
    #[serde(skip)]
    given_axis: [f64; 3],
    /// Whether `frame` is the identity (the axis straight up), whose products are skipped.
    #[serde(skip)]
    vertical: bool,
}

/// The cable's path over a pulley to one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PulleyPath {
    /// Cable length from the anchor (where the cable meets the groove) to the end effector:
    /// arc plus straight part (m).
    pub length: f64,
    /// Exit point `C` minus the anchor `A` (m).
    pub exit: Vector3<f64>,
    /// Wrap angle `beta` (rad), in `[0, 2 pi)` for positions at least `r` from the axis.
    pub wrap: f64,
    /// Length of the straight part from `C` to the end effector (m).
    pub free_length: f64,
    /// Unit vector from `C` to the end effector: the gradient of the length with respect to
    /// the end-effector position.
    pub direction: Vector3<f64>,
    /// Derivative of the length with respect to the pulley radius, the position and the
    /// anchor fixed (m/m).
    pub d_radius: f64,
}

impl Pulley {
    /// A pulley of `radius` (m, > 0) swivelling about `axis` (any non-zero length; it is
    /// normalised). Fails on a radius that is not positive or beyond
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE), or an axis that is zero or not finite.
    pub fn new(radius: f64, axis: [f64; 3]) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0 && radius <= crate::MAX_MAGNITUDE) {
            return Err(Error::InvalidWinch {
                key: "pulley.radius",
                value: radius,
                requirement: "a radius > 0 m",
            });
        }
        let given_axis = axis;
        let axis = Vector3::from(axis);
        let norm = axis.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(Error::InvalidPulleyAxis { axis: given_axis });
        }
        let axis = axis / norm;
        let frame = frame_with_third_column(&axis);
        Ok(Self {
            radius,
            axis,
            frame,
            given_axis,
            vertical: frame == Matrix3::identity(),
        })
    }

    /// Pulley radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Unit swivel axis.
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// The swivel axis as given to [`Pulley::new`], of any non-zero length.
    pub fn given_axis(&self) -> [f64; 3] {
        self.given_axis
    }

    /// The same pulley with radius `radius` (m); fails as [`Pulley::new`] does.
    pub fn with_radius(&self, radius: f64) -> Result<Self> {
        Self::new(radius, self.given_axis)
    }

    /// The path to the end effector at `relative` = `P - A` (m). Fails on a position on the
    /// swivel axis (to 1e-12 of its distance) or within the pulley's circle.
    #[inline(always)]
    pub fn path(&self, relative: &Vector3<f64>) -> std::result::Result<PulleyPath, PulleyTrouble> {
        PathLanes::new([self], [*relative]).path(0, self)
    }
}

/// [`Pulley::path`] of `L` pulleys at once, each to its own position: the same arithmetic
/// lane by lane, which the compiler turns into instructions on pairs of lanes (a path then
/// takes about half the time of one alone; the forward kinematics evaluates a robot's
/// cables four at a time). Lane `k`'s path is [`PathLanes::path`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct PathLanes<const L: usize> {
    r: [f64; L],
    rho: [f64; L],
    bz: [f64; L],
    free_sq: [f64; L],
    free: [f64; L],
    wrap: [f64; L],
    cos_wrap: [f64; L],
    sin_wrap: [f64; L],
    /// cos and sin of the swivel angle `gamma`.
    cos_g: [f64; L],
    sin_g: [f64; L],
    /// `1 / l_free` and `1 / BM^2`.
    inv_free: [f64; L],
    inv_bm_sq: [f64; L],
}

// Lane indices run over 0..L by construction (`lanes`), and `path` takes its lane from a
// caller that iterates 0..L.
#[allow(clippy::indexing_slicing)]
impl<const L: usize> PathLanes<L> {
    /// The paths of `pulleys[k]` to `relatives[k]` = `P - A_k` (m).
    #[inline(always)]
    pub(crate) fn new(pulleys: [&Pulley; L], relatives: [Vector3<f64>; L]) -> Self {
        let b: [Vector3<f64>; L] = std::array::from_fn(|k| {
            if pulleys[k].vertical {
                relatives[k]
            } else {
                pulleys[k].frame.tr_mul(&relatives[k])
            }
        });
        let bx: [f64; L] = lanes(|k| b[k].x);
        let by: [f64; L] = lanes(|k| b[k].y);
        let bz: [f64; L] = lanes(|k| b[k].z);
        let r: [f64; L] = lanes(|k| pulleys[k].radius);
        let rho: [f64; L] = lanes(|k| (bx[k] * bx[k] + by[k] * by[k]).sqrt());
        let across: [f64; L] = lanes(|k| rho[k] - r[k]);
        let bm_sq: [f64; L] = lanes(|k| across[k] * across[k] + bz[k] * bz[k]);
        let free_sq: [f64; L] = lanes(|k| bm_sq[k] - r[k] * r[k]);
        // NaN within the pulley, which `path` reports.
        let free: [f64; L] = lanes(|k| free_sq[k].sqrt());
        // Reciprocals once: divisions cost as much as the rest of the arithmetic here.
        let inv_bm_sq: [f64; L] = lanes(|k| 1.0 / bm_sq[k]);
        let inv_free: [f64; L] = lanes(|k| 1.0 / free[k]);
        let inv_rho: [f64; L] = lanes(|k| 1.0 / rho[k]);
        // cos and sin of wrap = theta + alpha from those of its parts (cos theta = bz / BM,
        // sin theta = (rho - r) / BM, cos alpha = l_free / BM, sin alpha = r / BM).
        let cos_wrap: [f64; L] = lanes(|k| (bz[k] * free[k] - across[k] * r[k]) * inv_bm_sq[k]);
        let sin_wrap: [f64; L] = lanes(|k| (across[k] * free[k] + bz[k] * r[k]) * inv_bm_sq[k]);
        let angle = atan2(sin_wrap, cos_wrap);
        let mut wrap: [f64; L] = lanes(|k| {
            angle[k]
                + if angle[k] < 0.0 {
                    std::f64::consts::TAU
                } else {
                    0.0
                }
        });
        for k in 0..L {
            if across[k] < 0.0 && bz[k] > 0.0 {
                // theta in (3 pi / 2, 2 pi): the sum may pass a full turn, which one atan2 of
                // the sum cannot tell.
                let [theta, alpha] = atan2([across[k], r[k]], [bz[k], free[k]]);
                wrap[k] = theta + std::f64::consts::TAU + alpha;
            }
        }
        Self {
            r,
            rho,
            bz,
            free_sq,
            free,
            wrap,
            cos_wrap,
            sin_wrap,
            cos_g: lanes(|k| bx[k] * inv_rho[k]),
            sin_g: lanes(|k| by[k] * inv_rho[k]),
            inv_free,
            inv_bm_sq,
        }
    }

    /// Lane `k`'s path over `pulley` (the one it was computed for), or why it has none.
    #[inline(always)]
    pub(crate) fn path(
        &self,
        k: usize,
        pulley: &Pulley,
    ) -> std::result::Result<PulleyPath, PulleyTrouble> {
        let (r, rho, bz, free) = (self.r[k], self.rho[k], self.bz[k], self.free[k]);
        if !(rho > 1e-12 * bz.abs()) {
            return Err(PulleyTrouble::OnSwivelAxis);
        }
        if !(self.free_sq[k] > 0.0) {
            return Err(PulleyTrouble::InsidePulley);
        }
        let (cos_w, sin_w, cos_g, sin_g) = (
            self.cos_wrap[k],
            self.sin_wrap[k],
            self.cos_g[k],
            self.sin_g[k],
        );
        // The exit point in the pulley's plane, along the swivelled x axis and along the
        // axis, and the straight part's direction: the tangent there, perpendicular to the
        // radius (no division by its length).
        let out = r * (1.0 - cos_w);
        let exit = Vector3::new(out * cos_g, out * sin_g, r * sin_w);
        let direction = Vector3::new(sin_w * cos_g, sin_w * sin_g, cos_w);
        let (exit, direction) = if pulley.vertical {
            (exit, direction)
        } else {
            (pulley.frame * exit, pulley.frame * direction)
        };
        let (wrap, inv_free) = (self.wrap[k], self.inv_free[k]);
        // d l / d r = beta + r (d theta/dr + d alpha/dr) + d l_free/dr, with l_free^2 =
        // rho^2 - 2 rho r + bz^2 (so d l_free/dr = -rho / l_free), d theta/dr = -bz / BM^2 and
        // d alpha/dr = (l_free + r rho / l_free) / BM^2.
        let d_radius =
            wrap + r * ((free + r * rho * inv_free) - bz) * self.inv_bm_sq[k] - rho * inv_free;
        Ok(PulleyPath {
            length: r * wrap + free,
            exit,
            wrap,
            free_length: free,
            direction,
            d_radius,
        })
    }
}

/// `L` values, lane `k` from `f(k)`: the arithmetic of [`Pulley::paths`] written lane by lane.
#[inline(always)]
fn lanes<const L: usize>(f: impl FnMut(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}

/// `atan2(y, x)` in `(-pi, pi]`, lane by lane, without libm's slow path: the pulley model
/// calls it once per cable and solve step, where libm's took a quarter of a
/// forward-kinematics solve. Cephes' rational approximation of `atan` (S. L. Moshier,
/// `atan.c`) after reducing the argument to `|t| <= tan(pi / 8)`; within 2 ulp of
/// `f64::atan2` (tested on random arguments of every sign and scale). Every choice is a
/// select, not a branch, so that lanes can share instructions (and which octant a cable's
/// angle falls in changes from pose to pose: mispredicted branches would cost more than the
/// arithmetic).
#[inline(always)]
#[allow(clippy::indexing_slicing)] // lanes 0..L by construction
fn atan2<const L: usize>(y: [f64; L], x: [f64; L]) -> [f64; L] {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let (ay, ax): ([f64; L], [f64; L]) = (lanes(|k| y[k].abs()), lanes(|k| x[k].abs()));
    // atan of small / large in [0, 1], reduced once more around pi / 4 (with
    // (t - 1) / (t + 1) = (small - large) / (small + large): one division either way).
    let swap: [bool; L] = std::array::from_fn(|k| ay[k] > ax[k]);
    let small: [f64; L] = lanes(|k| if swap[k] { ax[k] } else { ay[k] });
    let large: [f64; L] = lanes(|k| if swap[k] { ay[k] } else { ax[k] });
    let mid: [f64; L] = lanes(|k| {
        if small[k] > 0.414_213_562_373_095_03 * large[k] {
            1.0
        } else {
            0.0
        }
    });
    let u: [f64; L] = lanes(|k| (small[k] - mid[k] * large[k]) / (large[k] + mid[k] * small[k]));
    let z: [f64; L] = lanes(|k| u[k] * u[k]);
    let p: [f64; L] = lanes(|k| {
        (((-8.750_608_600_031_904e-1 * z[k] - 1.615_753_718_733_365e1) * z[k]
            - 7.500_855_792_314_705e1)
            * z[k]
            - 1.228_866_684_490_136_2e2)
            * z[k]
            - 6.485_021_904_942_025e1
    });
    let q: [f64; L] = lanes(|k| {
        ((((z[k] + 2.485_846_490_142_306_3e1) * z[k] + 1.650_270_098_316_988_5e2) * z[k]
            + 4.328_810_604_912_903e2)
            * z[k]
            + 4.853_903_996_359_137e2)
            * z[k]
            + 1.945_506_571_482_614e2
    });
    let reduced: [f64; L] = lanes(|k| mid[k] * FRAC_PI_4 + (u[k] + u[k] * z[k] * p[k] / q[k]));
    let first_octants: [f64; L] = lanes(|k| {
        if swap[k] {
            FRAC_PI_2 - reduced[k]
        } else {
            reduced[k]
        }
    });
    let angle: [f64; L] = lanes(|k| {
        if x[k] < 0.0 {
            PI - first_octants[k]
        } else {
            first_octants[k]
        }
    });
    // Negative for y < 0 and for y = -0, as libm's.
    let out: [f64; L] = lanes(|k| angle[k].copysign(y[k]));
    // Zeros, infinities and NaN (NaN fails every comparison, and so does an infinite sum) go
    // to libm: one test for all lanes.
    let regular = |k: usize| large[k] > 0.0 && small[k] + large[k] < f64::INFINITY;
    if (0..L).all(regular) {
        out
    } else {
        lanes(|k| if regular(k) { out[k] } else { y[k].atan2(x[k]) })
    }
}

/// A rotation whose third column is the unit vector `axis`.
fn frame_with_third_column(axis: &Vector3<f64>) -> Matrix3<f64> {
    // The coordinate axis least aligned with `axis` gives the first column.
    let helper = if axis.x.abs() <= axis.y.abs() && axis.x.abs() <= axis.z.abs() {
        Vector3::x()
    } else if axis.y.abs() <= axis.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let first = (helper - axis * helper.dot(axis)).normalize();
    let second = axis.cross(&first);
    Matrix3::from_columns(&[first, second, *axis])
}

/// A cable's spool and transmission (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spool {
    radius: f64,
    buildup: f64,
    gear_ratio: f64,
    mechanical_advantage: f64,
    reference_length: f64,
}

impl Spool {
    /// A spool of `radius` r0 (m, > 0, at motor angle 0) whose cable is `reference_length` (m,
    /// >= 0) long at motor angle 0, with no buildup, gear ratio 1 and mechanical advantage 1.
    pub fn new(radius: f64, reference_length: f64) -> Result<Self> {
        Self {
            radius,
            buildup: 0.0,
            gear_ratio: 1.0,
            mechanical_advantage: 1.0,
            reference_length,
        }
        .checked()
    }

    /// The same spool with buildup `k` (m, >= 0): line cross-section area over pi times the
    /// spool's width.
    pub fn with_buildup(self, buildup: f64) -> Result<Self> {
        Self { buildup, ..self }.checked()
    }

    /// The same spool with gear ratio `G` (motor turns per spool turn; non-zero, negative for
    /// a motor that turns the other way).
    pub fn with_gear_ratio(self, gear_ratio: f64) -> Result<Self> {
        Self { gear_ratio, ..self }.checked()
    }

    /// The same spool with mechanical advantage `M` (> 0: line wound per metre of cable-length
    /// change; 2 for a two-fall block and tackle).
    pub fn with_mechanical_advantage(self, mechanical_advantage: f64) -> Result<Self> {
        Self {
            mechanical_advantage,
            ..self
        }
        .checked()
    }

    /// The same spool with radius r0 (m).
    pub fn with_radius(self, radius: f64) -> Result<Self> {
        Self { radius, ..self }.checked()
    }

    /// The same spool with its reference length (m).
    pub fn with_reference_length(self, reference_length: f64) -> Result<Self> {
        Self {
            reference_length,
            ..self
        }
        .checked()
    }

    fn checked(self) -> Result<Self> {
        let bad = |key, value, requirement| {
            Err(Error::InvalidWinch {
                key,
                value,
                requirement,
            })
        };
        let limit = crate::MAX_MAGNITUDE;
        if !(self.radius.is_finite() && self.radius > 0.0 && self.radius <= limit) {
            return bad("spool.radius", self.radius, "a radius > 0 m");
        }
        if !(self.buildup.is_finite() && self.buildup >= 0.0 && self.buildup <= limit) {
            return bad("spool.buildup", self.buildup, "a buildup >= 0 m");
        }
        if !(self.gear_ratio.is_finite()
            && self.gear_ratio != 0.0
            && self.gear_ratio.abs() <= limit)
        {
            return bad(
                "spool.gear_ratio",
                self.gear_ratio,
                "a finite, non-zero ratio",
            );
        }
        let m = self.mechanical_advantage;
        if !(m.is_finite() && m > 0.0 && m <= limit) {
            return bad("spool.mechanical_advantage", m, "a ratio > 0");
        }
        let l = self.reference_length;
        if !(l.is_finite() && l >= 0.0 && l <= limit) {
            return bad("spool.reference_length", l, "a length >= 0 m");
        }
        Ok(self)
    }

    /// Spool radius r0 at motor angle 0 (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Buildup k (m).
    pub fn buildup(&self) -> f64 {
        self.buildup
    }
    /// Gear ratio G (motor turns per spool turn).
    pub fn gear_ratio(&self) -> f64 {
        self.gear_ratio
    }
    /// Mechanical advantage M.
    pub fn mechanical_advantage(&self) -> f64 {
        self.mechanical_advantage
    }
    /// Cable length at motor angle 0 (m).
    pub fn reference_length(&self) -> f64 {
        self.reference_length
    }

    /// Spool angle phi (rad) for motor angle `theta` (degrees).
    fn spool_angle(&self, theta: f64) -> f64 {
        theta.to_radians() / self.gear_ratio
    }

    /// Line wound off the spool (m) from motor angle 0 to `theta` (degrees):
    /// `r0 phi + k phi^2 / 4`.
    pub fn wound(&self, theta: f64) -> f64 {
        let phi = self.spool_angle(theta);
        self.radius * phi + self.buildup * phi * phi / 4.0
    }

    /// Spool radius (m) at motor angle `theta` (degrees): `r0 + k phi / 2`.
    pub fn radius_at(&self, theta: f64) -> f64 {
        self.radius + self.buildup * self.spool_angle(theta) / 2.0
    }

    /// Cable length (m) at motor angle `theta` (degrees): `reference_length + s(phi) / M`.
    /// Fails where the angle is not finite or winds the spool below its core (radius <= 0).
    pub fn length(&self, theta: f64) -> Result<f64> {
        if !(theta.is_finite() && self.radius_at(theta) > 0.0) {
            return Err(Error::MotorAngleOutOfRange {
                angle: theta,
                reason: if theta.is_finite() {
                    "it winds the spool below its core (the radius r0 + k phi / 2 would be <= 0)"
                } else {
                    "it is not a finite number of degrees"
                },
            });
        }
        Ok(self.reference_length + self.wound(theta) / self.mechanical_advantage)
    }

    /// Derivative of [`Spool::length`] with respect to r0 (m/m): `phi / M`.
    pub fn d_length_d_radius(&self, theta: f64) -> f64 {
        self.spool_angle(theta) / self.mechanical_advantage
    }

    /// Motor angle (degrees) at cable length `length` (m): the inverse of [`Spool::length`].
    /// Fails for a length the spool cannot reach (winding in beyond the point where the
    /// radius would reach zero).
    pub fn motor_angle(&self, length: f64) -> Result<f64> {
        let s = self.mechanical_advantage * (length - self.reference_length);
        let r0 = self.radius;
        let disc = r0 * r0 + self.buildup * s;
        if !(length.is_finite() && disc > 0.0) {
            return Err(Error::MotorAngleOutOfRange {
                angle: f64::NAN,
                reason: "the cable length is shorter than the spool can wind in",
            });
        }
        let phi = 2.0 * s / (r0 + disc.sqrt());
        Ok((phi * self.gear_ratio).to_degrees())
    }

    /// The lengths (m) in `[shortest, longest]` this spool must reach: fails naming
    /// `spool.buildup` when winding in to `shortest` would take the radius to zero or below.
    pub(crate) fn check_range(&self, shortest: f64) -> Result<()> {
        let s = self.mechanical_advantage * (shortest - self.reference_length);
        if self.radius * self.radius + self.buildup * s > 0.0 {
            Ok(())
        } else {
            Err(Error::SpoolRadiusInRange {
                shortest,
                buildup: self.buildup,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_is_a_rotation_with_the_axis_third() {
        for axis in [
            [0.0, 0.0, 1.0],
            [1.0, 2.0, -3.0],
            [0.0, -1.0, 0.0],
            [1.0, 0.0, 0.0],
        ] {
            let p = Pulley::new(0.1, axis).unwrap();
            let f = p.frame;
            assert!((f.transpose() * f - Matrix3::identity()).norm() < 1e-14);
            assert!((f.determinant() - 1.0).abs() < 1e-14);
            assert!((f.column(2) - p.axis).norm() < 1e-15);
        }
    }

    #[test]
    fn the_fast_atan2_is_within_two_ulp_of_libm() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut worst: f64 = 0.0;
        for k in 0..1_000_000 {
            let scale = 10f64.powi(rng.random_range(-12..12));
            let (mut y, mut x): (f64, f64) = (
                rng.random_range(-1.0..1.0) * scale,
                rng.random_range(-1.0..1.0),
            );
            if k % 10 == 0 {
                x *= 1e-6; // near the y axis
            }
            if k % 7 == 0 {
                y = 0.0;
            }
            let exact = y.atan2(x);
            let ulp = (exact.abs().next_up() - exact.abs()).max(f64::MIN_POSITIVE);
            worst = worst.max((atan2([y], [x])[0] - exact).abs() / ulp);
        }
        assert!(worst <= 2.0, "{worst} ulp");
        for (y, x) in [
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (1.0, 1.0),
        ] {
            assert_eq!(atan2([y], [x])[0], f64::atan2(y, x), "atan2({y}, {x})");
        }
    }

    #[test]
    fn spool_length_and_angle_invert_each_other() {
        let spool = Spool::new(0.03, 5.0)
            .unwrap()
            .with_buildup(1e-6 / (std::f64::consts::PI * 0.02))
            .unwrap()
            .with_gear_ratio(-3.0)
            .unwrap()
            .with_mechanical_advantage(2.0)
            .unwrap();
        for theta in [-20000.0, -100.0, 0.0, 3.5, 45000.0] {
            let l = spool.length(theta).unwrap();
            assert!((spool.motor_angle(l).unwrap() - theta).abs() < 1e-9 * (1.0 + theta.abs()));
        }
    }
}
