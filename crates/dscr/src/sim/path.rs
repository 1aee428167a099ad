//! The paper's test path: a spiral down through the workspace.

use std::f64::consts::TAU;

use nalgebra::Vector3;

use crate::robot::Workspace;

/// Full turns of [`spiral_path`].
const TURNS: f64 = 3.0;

/// Radius of [`spiral_path`] at its start, as a fraction of the workspace's half-extents.
const START_RADIUS: f64 = 0.1;

/// The paper's spiral through `workspace` (m), `points` positions long.
///
/// Point k of n has the parameter `t = k / (n - 1)` (0 for a single point) and lies at angle
/// `2 pi * 3 t` (3 full turns) on an ellipse around the workspace's centre whose semi-axes are
/// `0.1 + 0.9 t` times the workspace's half-extents in x and y (10 % at the start, 100 % at
/// the end), at the height `(1 - t) z_max + t z_min`: from the workspace's top to its bottom.
/// So it starts near the top centre and ends on the bottom's edge; every point is clamped to
/// the box against round-off, so all lie in the workspace. The command line uses 200 points.
///
/// # Example
///
/// ```
/// let robot = dscr::robots::aras_cam();
/// let workspace = robot.workspace_or_default();
/// let path = dscr::sim::spiral_path(&workspace, 200);
/// assert_eq!(path.len(), 200);
/// assert!(path.iter().all(|p| workspace.contains(p)));
/// assert_eq!(path[0].z, workspace.max.z);
/// assert_eq!(path[199].z, workspace.min.z);
/// ```
pub fn spiral_path(workspace: &Workspace, points: usize) -> Vec<Vector3<f64>> {
    let centre = workspace.centre();
    let half = (workspace.max - workspace.min) / 2.0;
    let last = points.saturating_sub(1).max(1) as f64;
    (0..points)
        .map(|k| {
            let t = k as f64 / last;
            let angle = TAU * TURNS * t;
            let scale = START_RADIUS + (1.0 - START_RADIUS) * t;
            let p = Vector3::new(
                centre.x + scale * half.x * angle.cos(),
                centre.y + scale * half.y * angle.sin(),
                (1.0 - t) * workspace.max.z + t * workspace.min.z,
            );
            p.sup(&workspace.min).inf(&workspace.max)
        })
        .collect()
}
