//! The physical side of a robot, for its statics ([`crate::statics`]) and the models of
//! cables that stretch and sag: the platform's mass, each cable's tension limits and its
//! material (axial stiffness, weight per length).
//!
//! Every type here is valid by construction: its constructors and setters check each value
//! and fail naming the robot-file key ([`Error::InvalidQuantity`]).

use crate::error::{Error, Requirement, Result};

/// Standard gravity (m/s^2): the default of [`Platform::gravity`] and the gravity that turns
/// a cable's `mass_per_length` into a weight when the robot has no platform.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The end effector as a point mass hanging in gravity along -z.
///
/// # Example
///
/// ```
/// use dscr::Platform;
///
/// let camera = Platform::new(2.0)?; // kg
/// assert_eq!(camera.weight(), 2.0 * 9.81); // N
/// assert!(Platform::new(-1.0).is_err());
/// let moon = camera.with_gravity(1.62)?;
/// assert_eq!(moon.gravity(), 1.62);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Platform {
    mass: f64,
    gravity: f64,
}

impl Platform {
    /// A platform of `mass` (kg, finite and >= 0) in [`STANDARD_GRAVITY`].
    pub fn new(mass: f64) -> Result<Self> {
        Ok(Self {
            mass: quantity(
                "platform.mass",
                mass,
                Requirement::NonNegative("number"),
                "kg",
            )?,
            gravity: STANDARD_GRAVITY,
        })
    }

    /// The same platform in gravity of `gravity` (m/s^2 along -z, finite and > 0).
    pub fn with_gravity(mut self, gravity: f64) -> Result<Self> {
        self.gravity = quantity(
            "platform.gravity",
            gravity,
            Requirement::Positive("number"),
            "m/s^2",
        )?;
        Ok(self)
    }

    /// The platform's mass (kg), with everything it carries.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The acceleration of gravity (m/s^2), along -z.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// The platform's weight (N): mass times gravity.
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }
}

/// The tensions a cable may carry (N): at least [`TensionLimits::min`], to stay taut, and at
/// most [`TensionLimits::max`], what its winch and the cable itself are rated for.
///
/// The default ([`TensionLimits::DEFAULT`]) is 1 N to no upper limit. A small positive
/// minimum is the cable-robot literature's usual choice: a cable at zero tension is slack, its
/// length no longer the straight distance its encoder is read as, and a tension that only
/// round-off keeps above zero says nothing; 1 N keeps a laboratory-scale cable taut without
/// ruling out poses a light platform reaches. No maximum is assumed because a robot file
/// that does not rate its winches says nothing about them: a suspended robot's tensions are
/// bounded by its weight anyway ([`crate::statics`]). Set `min_tension = 0` for the bare
/// condition that no cable pushes.
///
/// # Example
///
/// ```
/// use dscr::TensionLimits;
///
/// let winch = TensionLimits::new(5.0, 400.0)?; // N
/// assert_eq!(winch.margin(100.0), 95.0);
/// assert_eq!(winch.margin(450.0), -50.0);
/// assert_eq!(TensionLimits::DEFAULT.margin(3.0), 2.0);
/// assert!(TensionLimits::new(10.0, 5.0).is_err());
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionLimits {
    min: f64,
    max: f64,
}

impl TensionLimits {
    /// Default smallest tension (N) of [`TensionLimits::DEFAULT`].
    pub const DEFAULT_MIN: f64 = 1.0;

    /// The limits of a cable whose robot file gives none: [`TensionLimits::DEFAULT_MIN`] (1 N)
    /// to no upper limit.
    pub const DEFAULT: TensionLimits = TensionLimits {
        min: Self::DEFAULT_MIN,
        max: f64::INFINITY,
    };

    /// Limits from `min` (N, finite and >= 0) to `max` (N, >= `min`; infinity for none).
    /// Fails naming `min_tension` or `max_tension`.
    pub fn new(min: f64, max: f64) -> Result<Self> {
        let min = quantity("min_tension", min, Requirement::NonNegative("number"), "N")?;
        let max = quantity("max_tension", max, Requirement::AtLeast(0.0), "N")?;
        if min > max {
            return Err(Error::TensionLimitsOrder { min, max });
        }
        Ok(Self { min, max })
    }

    /// The smallest tension (N) the cable may carry.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// The largest tension (N) the cable may carry; infinite for no limit.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// How far `tension` (N) is inside the limits (N): `min(t - min, max - t)`, negative when
    /// outside.
    pub fn margin(&self, tension: f64) -> f64 {
        (tension - self.min).min(self.max - tension)
    }
}

impl Default for TensionLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// How heavy a cable is, as its robot file gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineWeight {
    /// Weight per unstrained metre (N/m): the `weight` key.
    PerMetre(f64),
    /// Mass per unstrained metre (kg/m): the `mass_per_length` key, weighed in the robot's
    /// gravity.
    MassPerMetre(f64),
}

impl LineWeight {
    /// The weight per unstrained metre (N/m) in gravity `gravity` (m/s^2).
    pub fn newtons_per_metre(self, gravity: f64) -> f64 {
        match self {
            LineWeight::PerMetre(w) => w,
            LineWeight::MassPerMetre(m) => m * gravity,
        }
    }
}

/// What a cable is made of, for the models that let it stretch and sag: its axial stiffness
/// `EA` (N) and its weight per unstrained length. The default is the straight kinematics'
/// cable: inextensible and weightless. A weight without a stiffness is allowed: an
/// inextensible catenary.
///
/// # Example
///
/// ```
/// use dscr::CableMaterial;
///
/// // 2 mm steel: about 200 kN axial stiffness, 15 g per metre.
/// let steel = CableMaterial::default().with_ea(2e5)?.with_mass_per_length(0.015)?;
/// assert_eq!(steel.ea(), Some(2e5));
/// assert!((steel.weight_per_metre(9.81) - 0.14715).abs() < 1e-12); // N/m
/// assert!(CableMaterial::default().with_ea(0.0).is_err());
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CableMaterial {
    ea: Option<f64>,
    line_weight: Option<LineWeight>,
}

impl CableMaterial {
    /// The same material with axial stiffness `ea` (N: Young's modulus times the metallic or
    /// fibre cross-section; finite and > 0).
    pub fn with_ea(mut self, ea: f64) -> Result<Self> {
        self.ea = Some(quantity("ea", ea, Requirement::Positive("number"), "N")?);
        Ok(self)
    }

    /// The same material weighing `weight` (N per unstrained metre, finite and >= 0).
    pub fn with_weight(mut self, weight: f64) -> Result<Self> {
        let w = quantity(
            "weight",
            weight,
            Requirement::NonNegative("number"),
            "N per metre",
        )?;
        self.line_weight = Some(LineWeight::PerMetre(w));
        Ok(self)
    }

    /// The same material with a mass of `mass_per_length` (kg per unstrained metre, finite
    /// and >= 0).
    pub fn with_mass_per_length(mut self, mass_per_length: f64) -> Result<Self> {
        let m = quantity(
            "mass_per_length",
            mass_per_length,
            Requirement::NonNegative("number"),
            "kg per metre",
        )?;
        self.line_weight = Some(LineWeight::MassPerMetre(m));
        Ok(self)
    }

    /// The axial stiffness `EA` (N); `None` for an inextensible cable.
    pub fn ea(&self) -> Option<f64> {
        self.ea
    }

    /// The cable's weight as given; `None` for a weightless cable.
    pub fn line_weight(&self) -> Option<LineWeight> {
        self.line_weight
    }

    /// The weight per unstrained metre (N/m) in gravity `gravity` (m/s^2); 0 for a
    /// weightless cable.
    pub fn weight_per_metre(&self, gravity: f64) -> f64 {
        self.line_weight
            .map_or(0.0, |w| w.newtons_per_metre(gravity))
    }

    /// Whether the material is the straight kinematics' cable: inextensible and weightless
    /// (a weight of 0 counts as weightless).
    pub fn is_ideal(&self) -> bool {
        self.ea.is_none() && self.weight_per_metre(STANDARD_GRAVITY) == 0.0
    }
}

/// `value` when it meets `requirement`, else [`Error::InvalidQuantity`] naming `key` and
/// `unit`.
fn quantity(
    key: &'static str,
    value: f64,
    requirement: Requirement,
    unit: &'static str,
) -> Result<f64> {
    if requirement.holds(value) {
        Ok(value)
    } else {
        Err(Error::InvalidQuantity {
            key,
            value,
            requirement,
            unit,
        })
    }
}
