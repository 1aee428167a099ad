//! What a forward-kinematics method returns: the position and what the caller needs to trust it.

use std::fmt;

use nalgebra::Vector3;

/// A reason not to trust a solution fully, though a position was found.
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
}

impl Warning {
    const ALL: [Warning; 7] = [
        Warning::NearSingular,
        Warning::InconsistentLengths,
        Warning::OutsideWorkspace,
        Warning::NotConverged,
        Warning::AmbiguousMirror,
        Warning::AboveAnchors,
        Warning::TruncatedRegion,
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
        }
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// A set of [`Warning`]s, stored without allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Warnings(u8);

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution {
    /// Estimated end-effector position `P` (m), in the robot's frame.
    pub position: Vector3<f64>,
    /// RMS over all cables of the length residual `|P - A_i| - l_i` (m), with the nominal
    /// anchors and the offset-corrected lengths.
    pub residual_rms: f64,
    /// Largest absolute length residual over all cables (m).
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

/// The intersection of the lower half-shells `l_i - R <= |P - A_i| <= l_i + R`, `z <= z_i`, of
/// every cable (THEORY.md, "Geometrical method"): where the end effector can be when every true
/// anchor lies within `R` of its nominal position and the lengths are exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeasibleRegion {
    /// Centroid of the region (m), before the home correction.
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
    pub max_distance: f64,
    /// The home correction added to the centroid to give the position (m); zero when off.
    pub home_offset: Vector3<f64>,
    /// Estimated bound on the distance from `centroid` to the region's exact centroid (m): the
    /// accuracy the integration reached, from how far the centroid moved as the grid was
    /// refined (and never more than the guaranteed box's diagonal). At most `tolerance` when
    /// the solution converged.
    pub centroid_error: f64,
    /// The centroid tolerance asked for (m).
    pub tolerance: f64,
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
}
