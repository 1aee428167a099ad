//! The grid of a sensitivity map: x and y over the workspace, and a few heights.

use crate::error::{Error, Result};
use crate::robot::Workspace;

/// The grid a sensitivity map is evaluated on ([`crate::sensitivity::sensitivity_map`]): x and
/// y over the workspace box from its lower corner with one step (m), at some heights (m).
///
/// The defaults are the paper's figures: a step of 1/140 of the workspace's x extent
/// ([`MapGrid::default_step`]) and four heights evenly spread over its z range, rounded to the
/// centimetre ([`MapGrid::default_heights`]). Grid values are rounded to the nanometre, so a
/// table of them reads `-3.45` rather than `-3.4499999999999997`.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::MapGrid;
///
/// let workspace = dscr::robots::aras_cam().workspace_or_default(); // 7 m x 5 m
/// let grid = MapGrid::new(&workspace, MapGrid::default_heights(&workspace), 0.05)?;
/// assert_eq!((grid.xs.len(), grid.ys.len(), grid.heights.len()), (141, 101, 4));
/// assert_eq!(grid.heights, [-0.3, -1.37, -2.43, -3.5]);
/// assert!(MapGrid::new(&workspace, vec![-1.0], 1e-4).is_err()); // 70,001 points along x
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MapGrid {
    /// Grid x coordinates (m), increasing.
    pub xs: Vec<f64>,
    /// Grid y coordinates (m), increasing.
    pub ys: Vec<f64>,
    /// Heights, z coordinates (m), as given.
    pub heights: Vec<f64>,
}

impl MapGrid {
    /// Most grid points along x or along y.
    pub const MAX_AXIS_POINTS: usize = 4001;

    /// Number of heights of [`MapGrid::default_heights`].
    pub const DEFAULT_HEIGHTS: usize = 4;

    /// Grid steps per x extent of [`MapGrid::default_step`].
    const DEFAULT_STEPS: f64 = 140.0;

    /// The grid over `workspace` with `step` (m) at `heights` (m). Fails on a step that is zero,
    /// negative or not finite, and on one that gives more than [`MapGrid::MAX_AXIS_POINTS`]
    /// along x or y ([`Error::MapGridTooLarge`]).
    pub fn new(workspace: &Workspace, heights: Vec<f64>, step: f64) -> Result<Self> {
        let grid = workspace.grid(step)?;
        let [nx, ny, _] = grid.counts();
        if let Some(points) = [nx, ny].into_iter().find(|&n| n > Self::MAX_AXIS_POINTS) {
            return Err(Error::MapGridTooLarge {
                step,
                points,
                limit: Self::MAX_AXIS_POINTS,
            });
        }
        let axis = |k| grid.axis(k).map(|v| (v * 1e9).round() / 1e9).collect();
        Ok(Self {
            xs: axis(0),
            ys: axis(1),
            heights,
        })
    }

    /// The default step (m): 1/140 of the workspace's x extent (0.05 m for ARAS-CAM).
    pub fn default_step(workspace: &Workspace) -> f64 {
        (workspace.max.x - workspace.min.x) / Self::DEFAULT_STEPS
    }

    /// The default heights (m): [`MapGrid::DEFAULT_HEIGHTS`] evenly spread from the top of
    /// the workspace to its bottom, rounded to the centimetre (for readable panel titles and
    /// tables).
    pub fn default_heights(workspace: &Workspace) -> Vec<f64> {
        let (top, bottom) = (workspace.max.z, workspace.min.z);
        let last = (Self::DEFAULT_HEIGHTS - 1) as f64;
        (0..Self::DEFAULT_HEIGHTS)
            .map(|k| {
                let z = top + (bottom - top) * k as f64 / last;
                (z * 100.0).round() / 100.0
            })
            .collect()
    }

    /// Number of grid points: `xs.len() * ys.len() * heights.len()`.
    pub fn len(&self) -> usize {
        self.xs.len() * self.ys.len() * self.heights.len()
    }

    /// Whether the grid has no points (no heights).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
