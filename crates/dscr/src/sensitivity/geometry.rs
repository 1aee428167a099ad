//! Where the sensitivity is defined: below the anchors' best-fit plane and away from every
//! anchor.

use nalgebra::Vector3;

use crate::admissible::AnchorPlane;
use crate::error::{Error, Result};
use crate::robot::Robot;

/// Distance from an anchor, relative to the robot's span, within which a position counts as
/// at the anchor.
const AT_ANCHOR: f64 = 1e-9;

/// Distance from a vertical anchor plane, relative to the span, within which a position
/// counts as in it.
const IN_VERTICAL_PLANE: f64 = 1e-12;

/// The robot, its nominal anchors and their best-fit plane, prepared once per robot.
#[derive(Debug, Clone)]
pub(crate) struct SensitivityGeometry<'a> {
    /// The robot, whose cable models give the paths.
    pub(crate) robot: &'a Robot,
    /// Nominal anchors `A_i` (m), cable 1 first.
    pub(crate) anchors: Vec<Vector3<f64>>,
    /// A point of the best-fit plane (m).
    origin: Vector3<f64>,
    /// Unit normal of the best-fit plane, `z >= 0`.
    normal: Vector3<f64>,
    /// Whether the plane is vertical, so that no side of it is below.
    vertical: bool,
    span: f64,
}

impl<'a> SensitivityGeometry<'a> {
    pub(crate) fn new(robot: &'a Robot) -> Self {
        let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
        let plane = AnchorPlane::fit(&anchors);
        Self {
            robot,
            anchors,
            origin: plane.centroid,
            normal: plane.normal,
            vertical: plane.is_vertical(),
            span: robot.span(),
        }
    }

    /// Signed height of `position` (m) above the anchors' best-fit plane (m).
    fn height(&self, position: &Vector3<f64>) -> f64 {
        (position - self.origin).dot(&self.normal)
    }

    /// Whether `position` (m) is strictly below the anchors' best-fit plane; for a vertical
    /// plane, which has no side below, whether it is off the plane.
    pub(crate) fn is_below(&self, position: &Vector3<f64>) -> bool {
        let height = self.height(position);
        if self.vertical {
            height.abs() > IN_VERTICAL_PLANE * self.span
        } else {
            height < 0.0
        }
    }

    /// Checks that the sensitivity is defined at `position` (m): finite and within
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE), not at an anchor
    /// (within 1e-9 of the span), and below the anchors.
    pub(crate) fn check(&self, position: &Vector3<f64>) -> Result<()> {
        crate::robot::check_position("position", position)?;
        if let Some(i) = self
            .anchors
            .iter()
            .position(|a| (position - a).norm() <= AT_ANCHOR * self.span)
        {
            return Err(Error::PositionAtAnchor {
                cable: i + 1,
                position: (*position).into(),
            });
        }
        if !self.is_below(position) {
            return Err(Error::PositionNotBelowAnchors {
                position: (*position).into(),
                height: self.height(position),
            });
        }
        Ok(())
    }
}
