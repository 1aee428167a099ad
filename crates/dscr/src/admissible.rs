//! Where a suspended end effector can be: [`AdmissibleRegion`], the one definition every
//! forward-kinematics method uses to choose between roots and to flag its estimates.

use nalgebra::{Matrix3, Vector3};

use crate::linalg::symmetric_eigen;
use crate::robot::Workspace;

/// Below this `|normal.z|` the anchors' best-fit plane counts as vertical, with no side below
/// it.
pub(crate) const VERTICAL_PLANE: f64 = 1e-9;

/// Relative size (of the robot's span) of the round-off allowance of the region's faces.
const SLACK: f64 = 1e-10;

/// The anchors' best-fit plane: through their centroid, with the upward unit normal of least
/// scatter (exactly `z` when all anchors share one height).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AnchorPlane {
    /// Centroid of the anchors (m).
    pub(crate) centroid: Vector3<f64>,
    /// Unit normal, `z >= 0` (m/m).
    pub(crate) normal: Vector3<f64>,
    /// Largest distance of an anchor from the plane (m).
    pub(crate) deviation: f64,
}

impl AnchorPlane {
    /// The best-fit plane of `anchors` (m), at least one.
    pub(crate) fn fit(anchors: &[Vector3<f64>]) -> Self {
        let centroid = anchors.iter().sum::<Vector3<f64>>() / anchors.len().max(1) as f64;
        let first = anchors.first().copied().unwrap_or_default();
        let normal = if anchors.iter().all(|a| a.z == first.z) {
            // Exact for the usual layout, so that heights are exact.
            Vector3::z()
        } else {
            // Scaled to unit size so that the scatter cannot overflow.
            let scale = anchors
                .iter()
                .map(|a| (a - centroid).amax())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            let scatter: Matrix3<f64> = anchors
                .iter()
                .map(|a| (a - centroid) / scale)
                .map(|d| d * d.transpose())
                .sum();
            // Anchors are finite and within 1e9 m, so the decomposition converges; a
            // horizontal plane otherwise, as for a flat robot.
            let normal = symmetric_eigen(scatter).map_or(Vector3::z(), |eigen| {
                eigen
                    .eigenvectors
                    .column(eigen.eigenvalues.imin())
                    .into_owned()
            });
            if normal.z < 0.0 { -normal } else { normal }
        };
        let deviation = anchors
            .iter()
            .map(|a| (a - centroid).dot(&normal).abs())
            .fold(0.0, f64::max);
        Self {
            centroid,
            normal,
            deviation,
        }
    }

    /// Whether the plane is vertical: no side of it is below.
    pub(crate) fn is_vertical(&self) -> bool {
        self.normal.z < VERTICAL_PLANE
    }

    /// Signed height of `p` (m) above the plane (m).
    pub(crate) fn height(&self, p: &Vector3<f64>) -> f64 {
        (p - self.centroid).dot(&self.normal)
    }

    /// `p` (m) reflected across the plane.
    pub(crate) fn mirror(&self, p: &Vector3<f64>) -> Vector3<f64> {
        p - self.normal * (2.0 * self.height(p))
    }
}

/// Where a pose lies with respect to a robot's [`AdmissibleRegion`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Placement {
    /// Above the anchors that would hold it, where no suspended end effector can hang: above
    /// the highest anchor, or above the anchors' tilted plane (beyond the highest anchor along
    /// its upward normal).
    AboveAnchors,
    /// Where the cables can hold the end effector, but outside the robot's workspace box.
    OutsideWorkspace,
    /// In the region, and in the workspace box when the robot has one.
    Admissible,
}

impl Placement {
    /// Whether the cables can hold the end effector there (in the region, workspace or not).
    pub fn is_supported(self) -> bool {
        self != Placement::AboveAnchors
    }
}

/// The region where a robot's end effector can hang (m). Every forward-kinematics method uses
/// it to choose between the two roots of a sphere intersection, and flags an estimate outside
/// it ([`Warning::AboveAnchors`](crate::fk::Warning::AboveAnchors)) or outside the workspace
/// box ([`Warning::OutsideWorkspace`](crate::fk::Warning::OutsideWorkspace)).
///
/// A suspended robot's end effector hangs below the anchors that hold it: the cables pull, and
/// together they must hold up its weight. For a point mass held by cables in tension that
/// means, for every upward direction `n` (`n_z > 0`), `n . P <= max_i n . A_i`: were the end
/// effector beyond every anchor along `n`, every cable would pull it back along `-n` and none
/// could balance the weight's component along `n`. Two such directions make the region:
///
/// 1. **Not above the highest anchor** (`n = z`): no cable pulls up there.
/// 2. **Not above the anchors' tilted plane** (`n` the upward normal of their best-fit plane,
///    unless it is vertical): this rules out the mirror image of a pose across a tilted plane
///    of anchors, the second root of every closed form. A vertical plane has no side below it:
///    both sides stay admissible, and a pose and its mirror image fit the same readings.
///
/// These are statics, not conventions: a printer-style layout (three anchors low and one high,
/// the end effector above the low ones) is admissible where its cables can hold it. The
/// robot file's `[workspace]` says where the end effector is meant to be; an estimate outside
/// it is flagged ([`Placement::OutsideWorkspace`]), but the box never chooses a root (a pose
/// just outside it would then silently get its mirror image inside). The geometric method
/// searches a smaller region, below every anchor (see [`crate::fk::Geometric`]).
///
/// # Example
///
/// ```
/// use dscr::Placement;
/// use nalgebra::Vector3;
///
/// let region = dscr::robots::aras_cam().admissible_region();
/// assert_eq!(region.ceiling(), 0.0); // the anchors' height
/// assert_eq!(region.placement(&Vector3::new(0.5, 1.0, -2.0)), Placement::Admissible);
/// assert_eq!(region.placement(&Vector3::new(0.5, 1.0, 2.0)), Placement::AboveAnchors);
/// // Below the anchors, but outside the workspace (which ends 0.3 m below them).
/// assert_eq!(region.placement(&Vector3::new(0.5, 1.0, -0.1)), Placement::OutsideWorkspace);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmissibleRegion {
    ceiling: f64,
    lowest: f64,
    /// The tilted best-fit plane's upward normal and the highest anchor's height along it
    /// (m); `None` for a vertical plane.
    plane: Option<(Vector3<f64>, f64)>,
    workspace: Option<Workspace>,
    slack: f64,
}

impl AdmissibleRegion {
    /// The region of a robot with these `anchors` (m) and `workspace`, whose span is `span`
    /// (m).
    pub(crate) fn new(anchors: &[Vector3<f64>], workspace: Option<&Workspace>, span: f64) -> Self {
        let lowest = anchors.iter().map(|a| a.z).fold(f64::INFINITY, f64::min);
        let highest = anchors
            .iter()
            .map(|a| a.z)
            .fold(f64::NEG_INFINITY, f64::max);
        let fit = AnchorPlane::fit(anchors);
        let plane = (!fit.is_vertical()).then(|| {
            let top = anchors
                .iter()
                .map(|a| a.dot(&fit.normal))
                .fold(f64::NEG_INFINITY, f64::max);
            (fit.normal, top)
        });
        Self {
            ceiling: highest,
            lowest,
            plane,
            workspace: workspace.copied(),
            slack: SLACK * span,
        }
    }

    /// Height (m) above which the end effector cannot be: the highest anchor's.
    pub fn ceiling(&self) -> f64 {
        self.ceiling
    }

    /// Whether the robot is printer-style: its workspace box reaches above its lowest anchor,
    /// so that the end effector may be above some anchors.
    pub fn is_printer_style(&self) -> bool {
        self.workspace
            .is_some_and(|w| w.max.z > self.lowest + self.slack)
    }

    /// Where `position` (m) lies with respect to the region and the workspace box. Faces
    /// count as inside, with a round-off allowance of 1e-10 of the robot's span.
    pub fn placement(&self, position: &Vector3<f64>) -> Placement {
        if !self.supports(position) {
            return Placement::AboveAnchors;
        }
        match &self.workspace {
            Some(w) if !w.contains_within(position, self.slack) => Placement::OutsideWorkspace,
            _ => Placement::Admissible,
        }
    }

    /// Whether the cables can hold the end effector at `position` (m), in the workspace box
    /// or not.
    pub fn supports(&self, position: &Vector3<f64>) -> bool {
        let above_plane = self
            .plane
            .is_some_and(|(normal, top)| position.dot(&normal) > top + self.slack);
        !(position.z > self.ceiling + self.slack || above_plane)
    }

    /// The same region in coordinates relative to `origin` (m), as the solvers compute.
    pub(crate) fn relative_to(&self, origin: &Vector3<f64>) -> Self {
        Self {
            ceiling: self.ceiling - origin.z,
            lowest: self.lowest - origin.z,
            plane: self
                .plane
                .map(|(normal, top)| (normal, top - origin.dot(&normal))),
            workspace: self.workspace.map(|w| Workspace {
                min: w.min - origin,
                max: w.max - origin,
            }),
            slack: self.slack,
        }
    }

    /// The tilted best-fit plane's upward unit normal and the highest anchor's height along
    /// it (m), if the plane is not vertical: every admissible `P` has `n . P <= top`.
    pub(crate) fn plane(&self) -> Option<(Vector3<f64>, f64)> {
        self.plane
    }
}
