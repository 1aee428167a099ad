//! What a forward-kinematics method returns: the position and what the caller needs to trust it.

use std::fmt;

use nalgebra::Vector3;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::fk::Method;

/// A reason not to trust a solution fully, though a position was found. Serialises as its
/// [`Warning::code`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Warning {
    /// The cable directions at the solution are nearly dependent (the pose is close to a
    /// singularity, typically near the anchor plane): a small length error moves the estimate
    /// far. See [`FkSolution::condition`].
    NearSingular,
    /// Some cable's length residual at the solution exceeds what the anchor radius and the
    /// length tolerance allow: the lengths disagree with each other, or the estimate is poor.
    InconsistentLengths,
    /// The solution lies outside the robot's workspace box.
    OutsideWorkspace,
    /// The iterative method stopped at its iteration limit before converging.
    NotConverged,
    /// Two poses, mirror images across the plane of the anchors used, fit the readings (every
    /// residual of the other within the anchor radius and length tolerance), and both are
    /// admissible: the readings cannot tell them apart (anchors in a vertical plane; three
    /// cables; a redundant cable too close to the plane to decide). The one with the smaller
    /// residuals is returned (for closed forms on a tie, the one on the side of the plane's
    /// negative normal). For `geometric`: the anchors lie within R of a vertical plane and the
    /// region reaches more than R to both sides of it, so it holds a pose and its mirror
    /// image, and the centroid lies between them.
    AmbiguousMirror,
    /// The solution lies above the anchors that would hold it, where no suspended end
    /// effector can hang: above the highest anchor, or above the anchors' tilted plane
    /// ([`AdmissibleRegion`](crate::AdmissibleRegion)). Every method avoids such a root when
    /// the other one is admissible; this flags an estimate that found no other.
    AboveAnchors,
    /// `geometric` only: the region reaches the height of an anchor below the highest one,
    /// where the method stops looking (it integrates the shells below every anchor). The end
    /// effector may hang above that anchor, outside the region, and the bounds then do not
    /// hold for it.
    TruncatedRegion,
    /// Cables run over pulleys ([`crate::winch`]) and the method's own model is the straight
    /// cable's. The closed forms iterate to the pulley model (their readings corrected by
    /// what each pulley adds at the last estimate) and carry this only when that iteration
    /// did not converge; then the position may be off by about the pulleys' radii, times the
    /// pose's conditioning. `geometric` always carries it with pulleys: its region is that of
    /// straight shells whose lengths are corrected at the estimate, and the pulley model's
    /// region lies between the straight shells' regions with `R -+`
    /// [`FeasibleRegion::model_error`].
    ///
    /// The straight-cable methods also carry it on every solution for a robot whose cables
    /// sag or stretch (a `[platform]` and cable materials: [`crate::sag::SagModel::for_robot`]):
    /// they ignore the sag and the stretch, which move the end effector by millimetres to
    /// centimetres on a laboratory robot; `sag` ([`Sag`](crate::fk::Sag)) models them.
    StraightCableModel,
    /// `sag` only: the sag forward kinematics, started again from six points a distance away
    /// ([`Sag`](crate::fk::Sag)), found another equilibrium for the same readings (sagging
    /// cables can hold the platform at several positions with the same unstrained lengths).
    /// The position is the one reached from the straight-cable estimate; the other may be
    /// the true one.
    OtherEquilibrium,
}

impl Warning {
    /// Every warning, in the order of their codes in the CLI's `warning` column.
    pub const ALL: [Warning; 9] = [
        Warning::NearSingular,
        Warning::InconsistentLengths,
        Warning::OutsideWorkspace,
        Warning::NotConverged,
        Warning::AmbiguousMirror,
        Warning::AboveAnchors,
        Warning::TruncatedRegion,
        Warning::StraightCableModel,
        Warning::OtherEquilibrium,
    ];

    /// Short machine-readable code, as in the CLI's `warning` column.
    pub fn code(self) -> &'static str {
        match self {
            Warning::NearSingular => "near-singular",
            Warning::InconsistentLengths => "inconsistent-lengths",
            Warning::OutsideWorkspace => "outside-workspace",
            Warning::NotConverged => "not-converged",
            Warning::AmbiguousMirror => "ambiguous-mirror",
            Warning::AboveAnchors => "above-anchors",
            Warning::TruncatedRegion => "truncated-region",
            Warning::StraightCableModel => "straight-cable-model",
            Warning::OtherEquilibrium => "other-equilibrium",
        }
    }

    fn bit(self) -> u16 {
        1 << (self as u8)
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

impl Serialize for Warning {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.code())
    }
}

impl Serialize for Warnings {
    /// The codes, in the order of [`Warnings::iter`]: `["near-singular"]`, `[]` for none.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.iter())
    }
}

/// A set of [`Warning`]s, stored without allocation; serialises as the list of their codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Warnings(u16);

impl Warnings {
    /// No warning.
    pub const NONE: Warnings = Warnings(0);

    /// Whether there is no warning.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether `warning` is in the set.
    pub fn contains(self, warning: Warning) -> bool {
        self.0 & warning.bit() != 0
    }

    /// Adds `warning` to the set.
    pub fn insert(&mut self, warning: Warning) {
        self.0 |= warning.bit();
    }

    /// The set with `warning` added when `condition` holds.
    pub(crate) fn with_if(mut self, warning: Warning, condition: bool) -> Self {
        if condition {
            self.insert(warning);
        }
        self
    }

    /// The warnings in the set, in a fixed order.
    pub fn iter(self) -> impl Iterator<Item = Warning> {
        Warning::ALL.into_iter().filter(move |w| self.contains(*w))
    }
}

impl fmt::Display for Warnings {
    /// The codes joined by `;`, empty for no warning.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, w) in self.iter().enumerate() {
            if k > 0 {
                f.write_str(";")?;
            }
            f.write_str(w.code())?;
        }
        Ok(())
    }
}

/// The result of one forward-kinematics solve.
///
/// It serialises (`serde::Serialize`) as a line of `dscr track --format jsonl`: the position
/// as `x`, `y`, `z` (m), `residual_rms`, `residual_max` (m), `condition` (null when
/// infinite), `iterations`, `converged`, `warnings` (their codes), and for the geometric
/// method its region's fields ([`FeasibleRegion`]); the method is left out.
///
/// # Example
///
/// ```
/// use dscr::fk::{FkOptions, Method};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let solver = Method::Nonlinear.solver(&robot, FkOptions::for_robot(&robot))?;
/// let solution = solver.solve(&robot.inverse_kinematics(&Vector3::new(0.5, 1.0, -2.0))?)?;
/// solution.check_converged()?;
/// let json = serde_json::to_value(solution).expect("a solution serialises");
/// assert_eq!(json["y"], solution.position.y); // m, within 1e-12 of 1
/// assert!((solution.position.y - 1.0).abs() < 1e-12);
/// assert_eq!(json["warnings"], serde_json::json!([]));
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution {
    /// The method that found it.
    pub method: Method,
    /// Estimated end-effector position `P` (m), in the robot's frame.
    pub position: Vector3<f64>,
    /// RMS over all cables of the length residual `l_i(P) - l_i` (m; `l_i(P)` the cable's
    /// model length, `|P - A_i|` for a straight cable, over the pulley with one), with the nominal
    /// anchors and the offset-corrected lengths. For `sag` ([`Sag`](crate::fk::Sag)): the RMS
    /// over the cables of the distance by which each catenary misses the end effector (m).
    pub residual_rms: f64,
    /// Largest absolute length residual over all cables (m). For `sag`: the largest span
    /// miss, or how far the force left out of equilibrium would move the platform (m),
    /// whichever is larger.
    pub residual_max: f64,
    /// Condition number (no unit) of the matrix `J` of unit cable directions of the cables the method
    /// used, at `position`: how much length errors can grow into position errors. It is
    /// `sqrt(|H|_F |H^-1|_F)` with `H = J^T J`, which lies between the 2-norm condition
    /// number of `J` and sqrt(3) times it (sqrt(3) for an ideal pose); infinite at a
    /// singularity. Large near the anchor plane.
    pub condition: f64,
    /// Iterations of an iterative method; 0 for a closed form.
    pub iterations: u32,
    /// Whether an iterative method met its tolerance; always true for a closed form.
    pub converged: bool,
    /// Reasons not to trust the position fully.
    pub warnings: Warnings,
    /// The intersection of the shells the geometric method integrates, with its guaranteed
    /// bounds; `None` for the other methods.
    pub region: Option<FeasibleRegion>,
}

impl FkSolution {
    /// The members of the serialisation, in its order; the last four (the region's) only
    /// for the geometric method.
    pub const FIELDS: [&'static str; 13] = [
        "x",
        "y",
        "z",
        "residual_rms",
        "residual_max",
        "condition",
        "iterations",
        "converged",
        "warnings",
        "volume",
        "min",
        "max",
        "max_error",
    ];

    /// `Ok` when the method met its tolerance ([`FkSolution::converged`]); otherwise the error
    /// that says how far it got: [`Error::NotConverged`] with the iterations and residual of
    /// an iterative method, [`Error::CentroidNotConverged`] with the accuracy the geometric
    /// centroid reached. A solution that did not converge is still a position, but not one
    /// to report or to warm-start from.
    pub fn check_converged(&self) -> Result<()> {
        if self.converged {
            return Ok(());
        }
        Err(match &self.region {
            Some(region) => Error::CentroidNotConverged {
                centroid_error: region.centroid_error,
                tolerance: region.tolerance,
                points: crate::fk::Geometric::FINEST_GRID,
            },
            None => Error::NotConverged {
                method: self.method,
                iterations: self.iterations,
                residual_rms: self.residual_rms,
            },
        })
    }
}

impl Serialize for FkSolution {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        /// The solution as it serialises: flat, the region's fields after the others.
        #[derive(Serialize)]
        struct Flat<'a> {
            x: f64,
            y: f64,
            z: f64,
            residual_rms: f64,
            residual_max: f64,
            condition: f64,
            iterations: u32,
            converged: bool,
            warnings: Warnings,
            #[serde(flatten)]
            region: Option<&'a FeasibleRegion>,
        }
        Flat {
            x: self.position.x,
            y: self.position.y,
            z: self.position.z,
            residual_rms: self.residual_rms,
            residual_max: self.residual_max,
            condition: self.condition,
            iterations: self.iterations,
            converged: self.converged,
            warnings: self.warnings,
            region: self.region.as_ref(),
        }
        .serialize(serializer)
    }
}

/// The intersection of the lower half-shells `l_i - R <= |P - A_i| <= l_i + R`, `z <= z_i`, of
/// every cable (THEORY.md, "Geometrical method"): where the end effector can be when every true
/// anchor lies within `R` of its nominal position and the lengths are exact.
///
/// It serialises as its guaranteed bounds, under the names of the CLI's outputs: `volume`
/// (m^3), `min` and `max` (`[x, y, z]`, m) and `max_error` ([`FeasibleRegion::max_distance`],
/// m); the integration's own numbers (centroid, home offset, centroid error, tolerance) are
/// left out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeasibleRegion {
    /// Centroid of the region (m), before the home correction.
    #[serde(skip)]
    pub centroid: Vector3<f64>,
    /// Volume of the region (m^3).
    pub volume: f64,
    /// Lower corner of a guaranteed axis-aligned bounding box (m): every point of the region
    /// has every coordinate at least this.
    pub min: Vector3<f64>,
    /// Upper corner of the guaranteed bounding box (m).
    pub max: Vector3<f64>,
    /// Guaranteed upper bound on the distance from the estimate (the solution's `position`)
    /// to any point of the region (m): the worst-case error of the estimate.
    #[serde(rename = "max_error")]
    pub max_distance: f64,
    /// The home correction added to the centroid to give the position (m); zero when off.
    #[serde(skip)]
    pub home_offset: Vector3<f64>,
    /// Estimated bound on the distance from `centroid` to the region's exact centroid (m): the
    /// accuracy the integration reached, from how far the centroid moved as the grid was
    /// refined (and never more than the guaranteed box's diagonal). At most `tolerance` when
    /// the solution converged.
    #[serde(skip)]
    pub centroid_error: f64,
    /// The centroid tolerance asked for (m).
    #[serde(skip)]
    pub tolerance: f64,
    /// With pulleys, a bound on how far the straight-shell model of the region is from the
    /// pulley model (m): over the region's box, every cable's pulley correction (its pulley
    /// length minus its straight distance) differs from its value at the estimate by at most
    /// this, so the pulley model's region lies between the straight shells' regions with
    /// `R - model_error` and `R + model_error`. It is the box's diagonal times the largest
    /// `asin(2 r / d)` (r the pulley radius, d the distance from its anchor to the box),
    /// which bounds the correction's gradient. Zero without pulleys.
    #[serde(skip)]
    pub model_error: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_set_round_trip() {
        let mut w = Warnings::NONE;
        assert!(w.is_empty());
        assert_eq!(w.to_string(), "");
        w.insert(Warning::OutsideWorkspace);
        w.insert(Warning::NearSingular);
        assert!(w.contains(Warning::NearSingular));
        assert!(!w.contains(Warning::NotConverged));
        assert_eq!(w.to_string(), "near-singular;outside-workspace");
        assert_eq!(w.iter().count(), 2);
    }

    /// A solution of the built-in robot's readings (5, 5.1, 5.2, 5.3 m) by `method`.
    fn solved(method: Method) -> FkSolution {
        let robot = crate::robots::aras_cam();
        method
            .solver(&robot, crate::fk::FkOptions::for_robot(&robot))
            .and_then(|solver| solver.solve(&[5.0, 5.1, 5.2, 5.3]))
            .expect("a solvable pose")
    }

    /// A geometric centroid short of its tolerance is reported with the accuracy reached and
    /// the one asked, not as an iterative method's residual.
    #[test]
    fn a_centroid_short_of_its_tolerance_says_how_short() {
        let mut s = solved(Method::Geometric);
        assert_eq!(s.check_converged(), Ok(()));
        s.converged = false;
        let region = s.region.as_mut().expect("geometric describes its region");
        region.centroid_error = 3.14e-7;
        region.tolerance = 2.5e-7;
        assert_eq!(
            s.check_converged().map_err(|e| e.to_string()),
            Err(format!(
                "geometric: the centroid is accurate to about 3.1e-7 m, not the 2.5e-7 m asked, \
                 even on the finest grid ({0} x {0} points); use a larger --tolerance",
                crate::fk::Geometric::FINEST_GRID
            ))
        );
    }

    /// An iterative method that stopped at its limit says after how many iterations, and
    /// where.
    #[test]
    fn an_iterative_method_short_of_its_tolerance_says_where_it_stopped() {
        let mut s = solved(Method::Nonlinear);
        s.converged = false;
        s.iterations = 100;
        s.residual_rms = 1e-7;
        assert_eq!(
            s.check_converged().map_err(|e| e.to_string()),
            Err("nonlinear did not converge in 100 iterations (RMS residual 1e-7 m)".to_owned())
        );
    }

    /// The serialisation is the JSON line of `track`: flat, the region's bounds after the
    /// rest, an infinite condition number as null.
    #[test]
    fn a_solution_serialises_as_a_track_line() {
        let mut s = solved(Method::Geometric);
        s.condition = f64::INFINITY;
        s.warnings.insert(Warning::NearSingular);
        let json = serde_json::to_value(s).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut fields = FkSolution::FIELDS;
        fields.sort_unstable();
        assert_eq!(keys, fields);
        assert_eq!(json["condition"], serde_json::Value::Null);
        assert_eq!(json["warnings"], serde_json::json!(["near-singular"]));
        let region = s.region.unwrap();
        assert_eq!(
            json["max"],
            serde_json::json!([region.max.x, region.max.y, region.max.z])
        );
    }
}
