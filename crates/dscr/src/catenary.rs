//! Irvine's elastic catenary: one cable that stretches and sags under its own weight, between
//! its exit point (the anchor, or the point where it leaves a pulley) and the end effector.
//!
//! # Convention
//!
//! In the vertical plane through the exit point and the end effector, `x` (m, > 0) is the
//! horizontal distance from the end effector to the exit point and `h` (m) the height of the
//! exit point above the end effector. `H` (N, > 0) and `V` (N) are the horizontal and
//! vertical components of the force the cable exerts **on the end effector**: `H` towards the
//! exit point, `V` upwards positive. `L0` (m) is the unstrained length, `w` (N/m, >= 0) the
//! weight per unstrained metre and `EA` (N, > 0, infinite for an inextensible cable) the axial
//! stiffness. In space, with `e` the horizontal unit vector from the exit point to the end
//! effector and `z` up, the cable pulls the end effector with `-H e + V z`.
//!
//! # Derivation
//!
//! Let `s` in `[0, L0]` be the unstrained arc length from the end effector. The piece `[0, s]`
//! of the cable is pulled by the end effector with `-(H, V)` (the reaction to the cable's pull),
//! by the rest of the cable with its tension vector `T(s)` (along the tangent, towards the
//! exit point), and by its weight `-(0, w s)`. Its equilibrium gives the tension
//!
//! ```text
//! T(s) = (H, V + w s),     |T(s)| = sqrt(H^2 + (V + w s)^2)
//! ```
//!
//! (`H` is the same all along: no horizontal load). An element `ds` stretches to
//! `(1 + |T| / EA) ds` (Hooke's law) along the unit tangent `T / |T|`, so the position
//! `(xi, eta)` along the cable (horizontal towards the exit point, vertical up, from the end
//! effector) obeys
//!
//! ```text
//! d xi / ds  = H / |T| + H / EA
//! d eta / ds = (V + w s) / |T| + (V + w s) / EA
//! ```
//!
//! and with `u = V + w s`, `int du / sqrt(H^2 + u^2) = asinh(u / H)` and
//! `int u du / sqrt(H^2 + u^2) = sqrt(H^2 + u^2)`, at `s = L0`:
//!
//! ```text
//! x = H L0 / EA + (H / w) [asinh((V + w L0) / H) - asinh(V / H)]
//! h = (V L0 + w L0^2 / 2) / EA + (1 / w) [sqrt(H^2 + (V + w L0)^2) - sqrt(H^2 + V^2)]
//! ```
//!
//! the equations of issue 14 (the elastic catenary of Irvine, *Cable Structures*, 1981,
//! chapter 2, here measured from the end effector). `T_E = sqrt(H^2 + V^2)` is the tension at the end effector and
//! `T_A = sqrt(H^2 + V_A^2)`, `V_A = V + w L0`, at the exit point; the cable pulls the exit
//! point with `H e - V_A z`.
//!
//! # Stable forms
//!
//! The bracketed differences cancel as `w -> 0`, and dividing by `w` would then lose all
//! digits. With `P = T_E T_A - V V_A` (computed as `H^2 (H^2 + V^2 + V_A^2) / (T_E T_A + V V_A)`
//! when `V V_A > 0`, where the plain difference cancels), `S = T_E + T_A`, `Q = (H^2 + P) /
//! (H S)` and `D = w L0 Q / H`:
//!
//! ```text
//! asinh(a) - asinh(b) = asinh(a sqrt(1 + b^2) - b sqrt(1 + a^2)) = asinh(D)
//!                                 (a = V_A / H, b = V / H; D = (a - b) (1 + sa sb - a b) / (sa + sb))
//! x = H L0 / EA + L0 Q asinh(D) / D
//! h = (V + w L0 / 2) L0 / EA + L0 (V + V_A) / S        (T_A - T_E = w L0 (V + V_A) / S)
//! ```
//!
//! No term divides by `w`: `w = 0` gives the elastic straight cable `x = L0 (1 + T / EA) H /
//! T`, `h = L0 (1 + T / EA) V / T` exactly, and `1 / EA = 0` the inextensible catenary.
//!
//! # Derivatives
//!
//! The Jacobian of `(x, h)` with respect to `(H, V)` is the Hessian of the complementary energy
//! `C(H, V) = int |T| ds + int |T|^2 ds / (2 EA)` (`dC/dH = x`, `dC/dV = h`): symmetric, and
//! positive definite for `w > 0` or finite `EA` (each `|T(s)|` is convex in `(H, V)`, flat only
//! along `T(s)` itself). With `c = 1 / EA`:
//!
//! ```text
//! dx/dH  = (L0 Q / H) (asinh(D) / D - H^2 / (T_E T_A)) + c L0
//! dx/dV  = dh/dH = -H L0 (V + V_A) / (S T_E T_A)
//! dh/dV  = H L0 Q / (T_E T_A) + c L0
//! dx/dL0 = H / T_A + c H,          dh/dL0 = V_A / T_A + c V_A
//! dx/dw  = (L0 H / T_A - x_r) / w  (x_r the rigid part; a Taylor series in w L0 / T_E below
//!                                   1e-3, where the difference cancels)
//! dh/dw  = L0^2 (H^2 + P) / (S^2 T_A) + c L0^2 / 2
//! dx/dEA = -c^2 H L0,              dh/dEA = -c^2 L0 (V + w L0 / 2)
//! ```
//!
//! # Stretched length and lowest point
//!
//! The stretched length is `L0 + c int |T| ds` with `int |T| ds = (G + H x_r) / 2`,
//! `G = (V_A T_A - V T_E) / w` (again as a quotient without `w` where it cancels). Where
//! `V < 0 < V_A` the cable leaves the end effector downwards: its lowest point is inside, at
//! `s* = -V / w`, below the end effector ([`Profile::lowest_point`]); the cable then holds the
//! end effector down, not up ([`Profile::is_slack`]).
//!
//! # Inverse problems
//!
//! [`ElasticCatenary::end_forces`] finds `(H, V)` for a given `(x, h, L0)`; the equations are
//! the stationarity conditions of the convex `C(H, V) - H x - V h`, so the solution is unique
//! when it exists, and Newton's method with a backtracking line search on the residual converges
//! from the start documented there. [`ElasticCatenary::hang_with_horizontal_force`] finds `V`
//! and `L0` for a given `(x, h, H)`: the inverse kinematics with a tension criterion chooses
//! the horizontal forces and reads the lengths from it.
//!
//! # Example
//!
//! ```
//! use dscr::catenary::{ElasticCatenary, EndForces, Span};
//!
//! // 2 mm steel cable, 0.015 kg/m, EA 200 kN, 5 m long, pulling with 10 N and 8 N.
//! let cable = ElasticCatenary::new(0.015 * 9.81, 200e3)?;
//! let profile = cable.profile(EndForces { horizontal: 10.0, vertical: 8.0 }, 5.0)?;
//! let span = profile.span();
//! // Back from the geometry to the forces.
//! let back = cable.end_forces(span, 5.0)?;
//! assert!((back.forces.horizontal - 10.0).abs() < 1e-9);
//! assert!((back.forces.vertical - 8.0).abs() < 1e-9);
//! # Ok::<(), dscr::Error>(())
//! ```

use nalgebra::{Matrix2, Vector2};

use crate::error::{Error, Result};

/// Below this `w L0 / T_E` the derivative of `x` with respect to `w` comes from its Taylor
/// series, where the direct difference cancels.
const SERIES_BELOW: f64 = 1e-3;

/// Horizontal distance, relative to the chord, at or below which a cable is vertical.
const VERTICAL_BELOW: f64 = 1e-9;

/// Iterations of the single-cable Newton solves.
const MAX_ITERATIONS: u32 = 100;

/// The force a cable exerts on the end effector, in the cable's vertical plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndForces {
    /// `H` (N, > 0): the horizontal component, towards the exit point.
    pub horizontal: f64,
    /// `V` (N): the vertical component, upwards positive.
    pub vertical: f64,
}

/// Where the exit point is from the end effector, in the cable's vertical plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// `x` (m, >= 0): the horizontal distance.
    pub horizontal: f64,
    /// `h` (m): the height of the exit point above the end effector.
    pub height: f64,
}

impl Span {
    /// The straight distance from the end effector to the exit point (m).
    pub fn chord(&self) -> f64 {
        self.horizontal.hypot(self.height)
    }
}

/// One cable's material: weight per length and axial stiffness (see the [module
/// docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticCatenary {
    weight: f64,
    /// `1 / EA` (1/N), 0 for an inextensible cable.
    compliance: f64,
    ea: f64,
}

/// The partial derivatives of `(x, h)` (m) with respect to the five inputs of the catenary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CatenaryJacobian {
    /// `d(x, h)/dH` (m/N).
    pub d_horizontal_force: Vector2<f64>,
    /// `d(x, h)/dV` (m/N).
    pub d_vertical_force: Vector2<f64>,
    /// `d(x, h)/dL0` (m/m).
    pub d_unstrained_length: Vector2<f64>,
    /// `d(x, h)/dw` (m per N/m).
    pub d_weight: Vector2<f64>,
    /// `d(x, h)/dEA` (m/N); zero for an inextensible cable.
    pub d_ea: Vector2<f64>,
}

impl CatenaryJacobian {
    /// The symmetric 2 x 2 block `d(x, h)/d(H, V)` (m/N): the cable's compliance.
    pub fn forces(&self) -> Matrix2<f64> {
        Matrix2::from_columns(&[self.d_horizontal_force, self.d_vertical_force])
    }
}

/// The lowest point of a cable that dips below its end effector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowestPoint {
    /// Unstrained arc length from the end effector, `s* = -V / w` (m).
    pub arc: f64,
    /// Horizontal distance from the end effector towards the exit point (m).
    pub horizontal: f64,
    /// Height above the end effector (m, negative: it is below).
    pub height: f64,
}

/// A cable's shape for given end forces and unstrained length ([`ElasticCatenary::profile`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    forces: EndForces,
    unstrained_length: f64,
    cable: ElasticCatenary,
    shape: Shape,
}

/// The intermediate values of one evaluation, which the Jacobian reuses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shape {
    /// `T_E` (N).
    end_tension: f64,
    /// `T_A` (N).
    anchor_tension: f64,
    /// `V_A = V + w L0` (N).
    anchor_vertical: f64,
    /// `P = T_E T_A - V V_A` (N^2).
    p: f64,
    /// `Q` (no unit).
    q: f64,
    /// `asinh(D) / D`.
    asinhc: f64,
    /// The rigid part of `x` (m).
    rigid_x: f64,
    /// `x` (m).
    pub(crate) x: f64,
    /// `h` (m).
    pub(crate) h: f64,
}

/// `asinh(d) / d`, 1 at 0.
fn asinhc(d: f64) -> f64 {
    if d == 0.0 { 1.0 } else { d.asinh() / d }
}

/// `sqrt(h2 + u^2) sqrt(h2 + v^2) - u v` (given those roots `tu`, `tv`) without cancellation.
fn cross_excess(h2: f64, u: f64, v: f64, tu: f64, tv: f64) -> f64 {
    if u * v > 0.0 {
        h2 * (h2 + u * u + v * v) / (tu * tv + u * v)
    } else {
        tu * tv - u * v
    }
}

impl ElasticCatenary {
    /// A cable of `weight` w (N per unstrained metre, finite, >= 0; 0 for no sag) and axial
    /// stiffness `ea` (N, > 0; `f64::INFINITY` for an inextensible cable).
    pub fn new(weight: f64, ea: f64) -> Result<Self> {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(Error::InvalidCatenary {
                key: "weight",
                value: weight,
                requirement: "a finite weight >= 0 N/m",
            });
        }
        if !(ea > 0.0) {
            return Err(Error::InvalidCatenary {
                key: "ea",
                value: ea,
                requirement: "a stiffness > 0 N (inf for an inextensible cable)",
            });
        }
        Ok(Self {
            weight,
            compliance: 1.0 / ea,
            ea,
        })
    }

    /// Weight per unstrained length w (N/m).
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// Axial stiffness EA (N), infinite for an inextensible cable.
    pub fn ea(&self) -> f64 {
        self.ea
    }

    /// Whether the cable neither sags nor stretches (w = 0, EA infinite).
    pub fn is_rigid(&self) -> bool {
        self.weight == 0.0 && self.compliance == 0.0
    }

    /// The cable's shape pulled by `forces` (H > 0 finite, V finite; N) with unstrained
    /// length `unstrained_length` (m, finite, >= 0).
    pub fn profile(&self, forces: EndForces, unstrained_length: f64) -> Result<Profile> {
        if !(forces.horizontal.is_finite() && forces.horizontal > 0.0) {
            return Err(Error::InvalidCatenary {
                key: "horizontal force",
                value: forces.horizontal,
                requirement: "a finite force > 0 N",
            });
        }
        if !forces.vertical.is_finite() {
            return Err(Error::InvalidCatenary {
                key: "vertical force",
                value: forces.vertical,
                requirement: "a finite force (N)",
            });
        }
        if !(unstrained_length.is_finite() && unstrained_length >= 0.0) {
            return Err(Error::InvalidCatenary {
                key: "unstrained length",
                value: unstrained_length,
                requirement: "a finite length >= 0 m",
            });
        }
        Ok(self.profile_unchecked(forces, unstrained_length))
    }

    /// [`Self::profile`] on inputs known to be valid.
    pub(crate) fn profile_unchecked(&self, forces: EndForces, unstrained_length: f64) -> Profile {
        Profile {
            forces,
            unstrained_length,
            cable: *self,
            shape: self.shape(forces.horizontal, forces.vertical, unstrained_length),
        }
    }

    /// The forward catenary in its stable form (module docs).
    #[inline]
    pub(crate) fn shape(&self, h: f64, v: f64, l0: f64) -> Shape {
        let w = self.weight;
        let c = self.compliance;
        let h2 = h * h;
        let va = v + w * l0;
        let te = (h2 + v * v).sqrt();
        let ta = (h2 + va * va).sqrt();
        let p = cross_excess(h2, v, va, te, ta);
        let s = te + ta;
        let q = (h2 + p) / (h * s);
        let d = w * l0 * q / h;
        let asinhc = asinhc(d);
        let rigid_x = l0 * q * asinhc;
        let rigid_h = l0 * (v + va) / s;
        Shape {
            end_tension: te,
            anchor_tension: ta,
            anchor_vertical: va,
            p,
            q,
            asinhc,
            rigid_x,
            x: rigid_x + c * h * l0,
            h: rigid_h + c * l0 * (v + 0.5 * w * l0),
        }
    }

    /// The Jacobian of `(x, h)` from an evaluation's intermediate values.
    #[inline]
    pub(crate) fn jacobian_of(&self, shape: &Shape, h: f64, v: f64, l0: f64) -> CatenaryJacobian {
        let w = self.weight;
        let c = self.compliance;
        let Shape {
            end_tension: te,
            anchor_tension: ta,
            anchor_vertical: va,
            p,
            q,
            asinhc,
            rigid_x,
            ..
        } = *shape;
        let s = te + ta;
        let tt = te * ta;
        let cross = -h * l0 * (v + va) / (s * tt);
        let dx_dh = (l0 * q / h) * (asinhc - h * h / tt) + c * l0;
        let dh_dv = h * l0 * q / tt + c * l0;
        let delta = w * l0 / te;
        let dxr_dw = if delta < SERIES_BELOW {
            // (L0^2 / H) m'(d), m the difference quotient of asinh at b = V / H, step
            // d = w L0 / H: m' = f''/2 + f''' d/3 + f'''' d^2/8 + f''''' d^3/30.
            let b = v / h;
            let sb = te / h;
            let d = w * l0 / h;
            let sb2 = sb * sb;
            let b2 = b * b;
            let f2 = -b / (sb * sb2);
            let f3 = (2.0 * b2 - 1.0) / (sb * sb2 * sb2);
            let f4 = (9.0 * b - 6.0 * b * b2) / (sb * sb2 * sb2 * sb2);
            let f5 = (24.0 * b2 * b2 - 72.0 * b2 + 9.0) / (sb * sb2 * sb2 * sb2 * sb2);
            (l0 * l0 / h) * (f2 / 2.0 + d * (f3 / 3.0 + d * (f4 / 8.0 + d * f5 / 30.0)))
        } else {
            (l0 * h / ta - rigid_x) / w
        };
        CatenaryJacobian {
            d_horizontal_force: Vector2::new(dx_dh, cross),
            d_vertical_force: Vector2::new(cross, dh_dv),
            d_unstrained_length: Vector2::new(h / ta + c * h, va / ta + c * va),
            d_weight: Vector2::new(
                dxr_dw,
                l0 * l0 * (h * h + p) / (s * s * ta) + 0.5 * c * l0 * l0,
            ),
            d_ea: Vector2::new(-c * c * h * l0, -c * c * l0 * (v + 0.5 * w * l0)),
        }
    }

    /// The end forces `(H, V)` (N) with which a cable of unstrained length `unstrained_length`
    /// (m, > 0) spans `span` (x > 0, h any; m).
    ///
    /// Newton's method on `(x(H, V) - x, h(H, V) - h)` with the analytic (symmetric, positive
    /// definite) Jacobian, halving a step while it raises the residual or takes `H` below a
    /// tenth of its value, from the start:
    ///
    /// - `L0 > chord` and weight > 0: the **inextensible catenary** of that length, exactly:
    ///   `sinh(lambda) / lambda = sqrt(L0^2 - h^2) / x` (solved by Newton from above, where it
    ///   converges monotonically), `H = w x / (2 lambda)`, `V = (w / 2) (h coth(lambda) - L0)`.
    ///   A finite EA only lowers the tension from there.
    /// - `L0 <= chord` (the cable must stretch; needs a finite EA): the tension `T` where the
    ///   stretch `L0 T / EA` equals the chord's excess over `L0` plus the shallow (parabola)
    ///   sag's shortening `w^2 x^2 chord / (24 T^2)`, found by Newton on that monotone scalar
    ///   equation, then `H = T x / chord`, `V = T h / chord - w L0 / 2`.
    ///
    /// Fails with [`Error::VerticalCable`] when `x <= 1e-9 chord`, [`Error::CableCannotReach`]
    /// when an inextensible cable is no longer than the chord, [`Error::SlackCable`] when a
    /// weightless cable is at least as long as the chord (no tension then fits), and
    /// [`Error::CatenaryNotConverged`] when Newton stalls.
    pub fn end_forces(&self, span: Span, unstrained_length: f64) -> Result<Solved> {
        let (x, h, l0) = (span.horizontal, span.height, unstrained_length);
        check_span(span)?;
        if !(l0.is_finite() && l0 > 0.0) {
            return Err(Error::InvalidCatenary {
                key: "unstrained length",
                value: l0,
                requirement: "a finite length > 0 m",
            });
        }
        let chord = span.chord();
        let w = self.weight;
        if self.compliance == 0.0 && !(l0 > chord) {
            return Err(Error::CableCannotReach { length: l0, chord });
        }
        if w == 0.0 {
            if !(l0 < chord) {
                return Err(Error::SlackCable { length: l0, chord });
            }
            // The elastic straight cable, in closed form.
            let t = self.ea * (chord / l0 - 1.0);
            let forces = EndForces {
                horizontal: t * x / chord,
                vertical: t * h / chord,
            };
            return Ok(Solved {
                forces,
                profile: self.profile_unchecked(forces, l0),
                iterations: 0,
            });
        }
        let start = if l0 > chord {
            let lambda = catenary_parameter(x, l0, chord);
            let tanh = lambda.tanh();
            [w * x / (2.0 * lambda), 0.5 * w * (h / tanh - l0)]
        } else {
            let t = taut_tension(x, chord, l0, w, self.compliance);
            [t * x / chord, t * h / chord - 0.5 * w * l0]
        };
        let scale = x + h.abs() + l0;
        let (u, iterations) = newton2(
            start,
            scale,
            |u| {
                let shape = self.shape(u[0], u[1], l0);
                let j = self.jacobian_of(&shape, u[0], u[1], l0).forces();
                (Vector2::new(shape.x - x, shape.h - h), j)
            },
            |u, next| next[0] >= 0.1 * u[0] && next[1].is_finite(),
        )
        .ok_or(Error::CatenaryNotConverged {
            horizontal: x,
            height: h,
            iterations: MAX_ITERATIONS,
        })?;
        let forces = EndForces {
            horizontal: u[0],
            vertical: u[1],
        };
        Ok(Solved {
            forces,
            profile: self.profile_unchecked(forces, l0),
            iterations,
        })
    }

    /// The cable that spans `span` (x > 0, h any; m) pulling the end effector with the
    /// horizontal force `horizontal` (H, N, > 0): its vertical force V (N), unstrained length
    /// L0 (m) and their derivatives with respect to H, the per-cable step of an inverse
    /// kinematics with a tension criterion (which chooses the `H_i` so that `sum_i H_i e_i =
    /// 0` and `sum_i V_i(H_i) = m g`, with `dV_i/dH_i` for its Newton step).
    ///
    /// The inextensible catenary through the two points with parameter `a = H / w` is closed:
    /// with `lambda = w x / (2 H)`, `mu = asinh(h / (x sinh(lambda) / lambda))`,
    /// `L0 = x cosh(mu) sinh(lambda) / lambda` and `V = H sinh(mu - lambda)` (the slope at the end
    /// effector). With a finite EA, Newton on `(V, L0)` starts there with `L0` shortened by the
    /// mean of the end tensions over EA. A weightless cable is straight: `V = H h / x`,
    /// `L0 = chord / (1 + T / EA)`.
    ///
    /// Fails with [`Error::VerticalCable`] as [`Self::end_forces`] does, and with
    /// [`Error::CatenaryNotConverged`] when the cable would hang so deep that its equations
    /// overflow (`w x / H` beyond about 1400) or Newton stalls.
    pub fn hang_with_horizontal_force(&self, span: Span, horizontal: f64) -> Result<Hanging> {
        let (x, h, hf) = (span.horizontal, span.height, horizontal);
        check_span(span)?;
        if !(hf.is_finite() && hf > 0.0) {
            return Err(Error::InvalidCatenary {
                key: "horizontal force",
                value: hf,
                requirement: "a finite force > 0 N",
            });
        }
        let w = self.weight;
        let not_converged = Error::CatenaryNotConverged {
            horizontal: x,
            height: h,
            iterations: MAX_ITERATIONS,
        };
        let lambda = w * x / (2.0 * hf);
        let sinhc = if lambda == 0.0 {
            1.0
        } else {
            lambda.sinh() / lambda
        };
        let mu = (h / (x * sinhc)).asinh();
        let rigid_length = x * mu.cosh() * sinhc;
        let rigid_vertical = hf * (mu - lambda).sinh();
        if !(rigid_length.is_finite() && rigid_vertical.is_finite()) {
            return Err(not_converged);
        }
        let (vertical, l0, iterations) = if self.compliance == 0.0 {
            (rigid_vertical, rigid_length, 0)
        } else if w == 0.0 {
            // Straight and elastic: Hooke's law along the chord.
            let tension = hf.hypot(rigid_vertical);
            (
                rigid_vertical,
                rigid_length / (1.0 + tension * self.compliance),
                0,
            )
        } else {
            let te = hf.hypot(rigid_vertical);
            let ta = hf.hypot(rigid_vertical + w * rigid_length);
            let l0 = rigid_length / (1.0 + 0.5 * (te + ta) * self.compliance);
            let scale = x + h.abs() + rigid_length;
            let (u, iterations) = newton2(
                [rigid_vertical, l0],
                scale,
                |u| {
                    let shape = self.shape(hf, u[0], u[1]);
                    let j = self.jacobian_of(&shape, hf, u[0], u[1]);
                    (
                        Vector2::new(shape.x - x, shape.h - h),
                        Matrix2::from_columns(&[j.d_vertical_force, j.d_unstrained_length]),
                    )
                },
                |u, next| next[1] >= 0.1 * u[1] && next[0].is_finite(),
            )
            .ok_or(not_converged)?;
            (u[0], u[1], iterations)
        };
        let forces = EndForces {
            horizontal: hf,
            vertical,
        };
        let profile = self.profile_unchecked(forces, l0);
        // At fixed (x, h): d(V, L0)/dH = -[dx,h/dV  dx,h/dL0]^-1 dx,h/dH.
        let j = profile.jacobian();
        let block = Matrix2::from_columns(&[j.d_vertical_force, j.d_unstrained_length]);
        let d = block
            .try_inverse()
            .map(|inv| -(inv * j.d_horizontal_force))
            .unwrap_or_else(|| Vector2::repeat(f64::NAN));
        Ok(Hanging {
            profile,
            d_vertical: d.x,
            d_unstrained_length: d.y,
            iterations,
        })
    }
}

/// A solved inverse catenary ([`ElasticCatenary::end_forces`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solved {
    /// The end forces (N).
    pub forces: EndForces,
    /// The cable's shape with them.
    pub profile: Profile,
    /// Newton iterations taken.
    pub iterations: u32,
}

/// A cable hung with a given horizontal force ([`ElasticCatenary::hang_with_horizontal_force`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hanging {
    /// The cable's shape: its forces and unstrained length L0 ([`Profile::unstrained_length`]).
    pub profile: Profile,
    /// `dV/dH` at the fixed span (no unit).
    pub d_vertical: f64,
    /// `dL0/dH` at the fixed span (m/N).
    pub d_unstrained_length: f64,
    /// Newton iterations taken (0 for an inextensible or weightless cable).
    pub iterations: u32,
}

fn check_span(span: Span) -> Result<()> {
    let (x, h) = (span.horizontal, span.height);
    if !(x.is_finite() && h.is_finite() && x >= 0.0) {
        return Err(Error::InvalidCatenary {
            key: "span",
            value: if x.is_finite() { h } else { x },
            requirement: "finite, with a horizontal distance >= 0 m",
        });
    }
    if !(x > VERTICAL_BELOW * span.chord()) {
        return Err(Error::VerticalCable { horizontal: x });
    }
    Ok(())
}

/// `lambda > 0` with `sinh(lambda) / lambda = sqrt(L0^2 - h^2) / x`, for `L0 > chord`: Newton
/// on the convex `sinh(lambda) - r lambda` from above (two upper bounds of the root), which
/// converges monotonically.
fn catenary_parameter(x: f64, l0: f64, chord: f64) -> f64 {
    let root = ((l0 - chord) * (l0 + chord) + x * x).sqrt();
    let r = root / x;
    // r - 1 without cancellation.
    let excess = (l0 - chord) * (l0 + chord) / (x * (root + x));
    let mut lambda = (6.0 * excess).sqrt().min(2.0 * (2.0 * r).ln() + 1.0);
    for _ in 0..60 {
        // f = sinh(l)/l - r written as (sinh(l)/l - 1) - (r - 1).
        let sinhc_minus_one = if lambda < 1e-3 {
            let l2 = lambda * lambda;
            l2 / 6.0 * (1.0 + l2 / 20.0 * (1.0 + l2 / 42.0))
        } else {
            lambda.sinh() / lambda - 1.0
        };
        let f = lambda * (sinhc_minus_one - excess);
        let df = lambda.cosh() - r;
        if !(df > 0.0) {
            break;
        }
        let step = f / df;
        lambda -= step;
        if !(step.abs() > 1e-14 * lambda) {
            break;
        }
    }
    lambda
}

/// The tension `T` (N) of a taut cable: `L0 (1 + c T) = chord + w^2 x^2 chord / (24 T^2)`,
/// increasing in `T`; Newton in `log T` from the larger of the pure stretch and the pure sag
/// estimates.
fn taut_tension(x: f64, chord: f64, l0: f64, w: f64, c: f64) -> f64 {
    let sag = w * w * x * x * chord / 24.0;
    let stretch = (chord / l0 - 1.0) / c;
    let mut t = stretch.max((sag / (l0 * c)).cbrt());
    for _ in 0..60 {
        let f = l0 * (1.0 + c * t) - chord - sag / (t * t);
        // df / dlog T
        let df = t * (l0 * c + 2.0 * sag / (t * t * t));
        let step = f / df;
        t *= (-step).clamp(-1.0, 1.0).exp();
        if !(step.abs() > 1e-12) {
            break;
        }
    }
    t
}

/// Damped Newton for two unknowns: `eval` gives the residual (m) and Jacobian at `u`,
/// `acceptable(u, next)` whether `next` stays in the domain; a step is halved while it is not
/// acceptable or raises the residual. Done when the residual is at round-off of `scale` (m)
/// or a step is below round-off of the unknowns; `None` when it stalls or fails to converge.
fn newton2(
    start: [f64; 2],
    scale: f64,
    eval: impl Fn(&[f64; 2]) -> (Vector2<f64>, Matrix2<f64>),
    acceptable: impl Fn(&[f64; 2], &[f64; 2]) -> bool,
) -> Option<([f64; 2], u32)> {
    let floor = 4.0 * f64::EPSILON * scale;
    let mut u = start;
    let (mut r, mut j) = eval(&u);
    for iteration in 1..=MAX_ITERATIONS {
        let norm = r.amax();
        if !norm.is_finite() {
            return None;
        }
        if norm <= floor {
            return Some((u, iteration - 1));
        }
        let step = j.try_inverse().map(|inv| -(inv * r))?;
        let mut alpha = 1.0;
        let mut taken = false;
        for _ in 0..40 {
            let next = [u[0] + alpha * step.x, u[1] + alpha * step.y];
            if acceptable(&u, &next) {
                let (rn, jn) = eval(&next);
                // Near the solution the residual's own round-off hides the decrease.
                if rn.amax() <= norm * (1.0 - 1e-4 * alpha) || rn.amax() <= 4.0 * floor {
                    u = next;
                    r = rn;
                    j = jn;
                    taken = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        let tiny = step.x.abs() <= 4.0 * f64::EPSILON * u[0].abs()
            && step.y.abs() <= 4.0 * f64::EPSILON * (u[0].abs() + u[1].abs());
        if tiny {
            return Some((u, iteration));
        }
        if !taken {
            return (norm <= 1e3 * floor).then_some((u, iteration));
        }
    }
    None
}

impl Profile {
    /// The end forces (N).
    pub fn forces(&self) -> EndForces {
        self.forces
    }

    /// Unstrained length L0 (m).
    pub fn unstrained_length(&self) -> f64 {
        self.unstrained_length
    }

    /// The cable's material.
    pub fn cable(&self) -> ElasticCatenary {
        self.cable
    }

    /// Where the exit point is from the end effector: `(x, h)` (m).
    pub fn span(&self) -> Span {
        Span {
            horizontal: self.shape.x,
            height: self.shape.h,
        }
    }

    /// The partial derivatives of `(x, h)` with respect to H, V, L0, w and EA.
    pub fn jacobian(&self) -> CatenaryJacobian {
        self.cable.jacobian_of(
            &self.shape,
            self.forces.horizontal,
            self.forces.vertical,
            self.unstrained_length,
        )
    }

    /// Tension at the end effector, `T_E = sqrt(H^2 + V^2)` (N).
    pub fn end_effector_tension(&self) -> f64 {
        self.shape.end_tension
    }

    /// Tension at the exit point, `T_A = sqrt(H^2 + (V + w L0)^2)` (N).
    pub fn exit_tension(&self) -> f64 {
        self.shape.anchor_tension
    }

    /// Vertical component of the tension at the exit point, `V_A = V + w L0` (N, upwards
    /// positive): the cable pulls the exit point down with it.
    pub fn exit_vertical_force(&self) -> f64 {
        self.shape.anchor_vertical
    }

    /// The unit tangent at the exit point, in the direction from the end effector to the exit
    /// point: `(H, V + w L0) / T_A` as (horizontal towards the exit point, vertical up). In
    /// space `(-H e + V_A z) / T_A`; a pulley's exit point moves with this tangent, not the
    /// chord.
    pub fn exit_tangent(&self) -> [f64; 2] {
        let t = self.shape.anchor_tension;
        [self.forces.horizontal / t, self.shape.anchor_vertical / t]
    }

    /// The unit tangent at the end effector, from it towards the cable: `(H, V) / T_E`.
    pub fn end_effector_tangent(&self) -> [f64; 2] {
        let t = self.shape.end_tension;
        [self.forces.horizontal / t, self.forces.vertical / t]
    }

    /// Stretched length `L0 + (1 / EA) int |T| ds` (m).
    pub fn stretched_length(&self) -> f64 {
        let l0 = self.unstrained_length;
        let c = self.cable.compliance;
        if c == 0.0 {
            return l0;
        }
        let (hf, v) = (self.forces.horizontal, self.forces.vertical);
        let Shape {
            end_tension: te,
            anchor_tension: ta,
            anchor_vertical: va,
            rigid_x,
            ..
        } = self.shape;
        let w = self.cable.weight;
        // G = (V_A T_A - V T_E) / w.
        let g = if v * va > 0.0 {
            l0 * (v + va) * (hf * hf + v * v + va * va) / (va * ta + v * te)
        } else if w > 0.0 {
            (va * ta - v * te) / w
        } else {
            l0 * hf
        };
        l0 + 0.5 * c * (g + hf * rigid_x)
    }

    /// Whether the cable leaves the end effector downwards (`V < 0`): it holds the end effector
    /// down, not up, and dips below it.
    pub fn is_slack(&self) -> bool {
        self.forces.vertical < 0.0
    }

    /// The lowest point, where the cable dips below the end effector inside its span
    /// (`V < 0 < V + w L0`); `None` when the end effector (`V >= 0`) or the exit point
    /// (`V + w L0 <= 0`) is the lowest point.
    pub fn lowest_point(&self) -> Option<LowestPoint> {
        let v = self.forces.vertical;
        let w = self.cable.weight;
        if !(v < 0.0 && self.shape.anchor_vertical > 0.0 && w > 0.0) {
            return None;
        }
        let arc = -v / w;
        let part = self.cable.shape(self.forces.horizontal, v, arc);
        Some(LowestPoint {
            arc,
            horizontal: part.x,
            height: part.h,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(cable: ElasticCatenary, h: f64, v: f64, l0: f64) {
        let p = cable
            .profile(
                EndForces {
                    horizontal: h,
                    vertical: v,
                },
                l0,
            )
            .unwrap();
        let j = p.jacobian();
        let at = |cable: ElasticCatenary, h: f64, v: f64, l0: f64| {
            let s = cable
                .profile(
                    EndForces {
                        horizontal: h,
                        vertical: v,
                    },
                    l0,
                )
                .unwrap()
                .span();
            Vector2::new(s.horizontal, s.height)
        };
        // Second-order differences, one-sided at 0 (weight 0 has no left side).
        let central = |f: &dyn Fn(f64) -> Vector2<f64>, x: f64, step: f64| {
            if x > step {
                (f(x + step) - f(x - step)) / (2.0 * step)
            } else {
                (-3.0 * f(x) + 4.0 * f(x + step) - f(x + 2.0 * step)) / (2.0 * step)
            }
        };
        let cases: [(Vector2<f64>, Vector2<f64>); 4] = [
            (
                j.d_horizontal_force,
                central(&|t| at(cable, t, v, l0), h, 1e-6 * h),
            ),
            (
                j.d_vertical_force,
                central(&|t| at(cable, h, t, l0), v, 1e-6 * (h + v.abs())),
            ),
            (
                j.d_unstrained_length,
                central(&|t| at(cable, h, v, t), l0, 1e-6 * l0),
            ),
            (
                j.d_weight,
                central(
                    &|t| at(ElasticCatenary::new(t, cable.ea).unwrap(), h, v, l0),
                    cable.weight,
                    1e-5 * cable.weight.max(0.1),
                ),
            ),
        ];
        let mut cases = cases.to_vec();
        if cable.ea.is_finite() {
            let ea_column = central(
                &|t| at(ElasticCatenary::new(cable.weight, t).unwrap(), h, v, l0),
                cable.ea,
                1e-5 * cable.ea,
            );
            cases.push((j.d_ea, ea_column));
        } else {
            assert_eq!(j.d_ea, Vector2::zeros());
        }
        for (k, (analytic, numeric)) in cases.iter().enumerate() {
            let scale = analytic.amax().max(numeric.amax()).max(1e-12);
            assert!(
                (analytic - numeric).amax() <= 1e-6 * scale,
                "column {k}: {analytic} vs {numeric} at H {h} V {v} L0 {l0} {cable:?}"
            );
        }
    }

    #[test]
    fn the_jacobian_matches_central_differences() {
        for (w, ea) in [
            (0.15, 2e5),
            (1.0, f64::INFINITY),
            (0.0, 1e4),
            (1e-5, 1e6),
            (5.0, 1e5),
        ] {
            let cable = ElasticCatenary::new(w, ea).unwrap();
            for (h, v, l0) in [
                (10.0, 8.0, 5.0),
                (3.0, -2.0, 7.0),
                (50.0, 0.1, 2.0),
                (1.0, -30.0, 3.0),
            ] {
                fd_check(cable, h, v, l0);
            }
        }
    }

    #[test]
    fn catenary_parameter_solves_its_equation() {
        for (x, h, l0) in [
            (3.0, 1.0, 3.17),
            (3.0, -1.0, 3.1623),
            (1.0, 0.0, 100.0),
            (5.0, 2.0, 8.0),
        ] {
            let chord = f64::hypot(x, h);
            let lambda = catenary_parameter(x, l0, chord);
            let r = (l0 * l0 - h * h).sqrt() / x;
            assert!(
                (lambda.sinh() / lambda - r).abs() <= 1e-10 * r,
                "{x} {h} {l0}: {lambda}"
            );
        }
    }
}
