//! A regular grid over a workspace box, for maps and grid paths.

use nalgebra::Vector3;

/// The points `min + (i, j, k) * step` (m) of a workspace box, `i`, `j` and `k` counted from 0
/// along x, y and z up to the box's upper corner (within round-off: `1e-9` of a step), at
/// least one point per axis. Made by [`Workspace::grid`](crate::Workspace::grid); it holds
/// only the corner, the step and the counts, so a large grid costs nothing until its points
/// are asked for.
///
/// # Example
///
/// ```
/// let workspace = dscr::Workspace::new([0.0, 0.0, -1.0], [1.0, 0.5, 0.0])?;
/// let grid = workspace.grid(0.5)?; // m
/// assert_eq!(grid.counts(), [3, 2, 3]);
/// assert_eq!(grid.len(), 18);
/// assert_eq!(grid.axis(0).collect::<Vec<_>>(), [0.0, 0.5, 1.0]);
/// let points: Vec<_> = grid.points().collect();
/// assert_eq!(points[1], nalgebra::Vector3::new(0.5, 0.0, -1.0)); // x first
/// assert!(workspace.grid(0.0).is_err());
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkspaceGrid {
    min: Vector3<f64>,
    step: f64,
    counts: [usize; 3],
}

impl WorkspaceGrid {
    /// The grid from `min` (m) with `step` (m, > 0) over the extents `extent` (m, >= 0).
    pub(crate) fn new(min: Vector3<f64>, extent: Vector3<f64>, step: f64) -> Self {
        // A float-to-integer cast saturates: an absurdly fine step gives usize::MAX points,
        // which any caller's limit rejects.
        let count = |extent: f64| (extent / step + 1e-9).floor() as usize + 1;
        Self {
            min,
            step,
            counts: [count(extent.x), count(extent.y), count(extent.z)],
        }
    }

    /// The grid step (m).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Number of grid values along x, y and z.
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    /// Number of grid points (the product of [`WorkspaceGrid::counts`], saturating).
    pub fn len(&self) -> usize {
        self.counts.iter().fold(1, |n, c| n.saturating_mul(*c))
    }

    /// Whether the grid has no points: never, every axis has at least one.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The grid values (m) along `axis` (0 for x, 1 for y, 2 for z; none for another),
    /// `min + k * step`, increasing.
    pub fn axis(&self, axis: usize) -> impl Iterator<Item = f64> + use<> {
        let (min, step) = (self.min.get(axis).copied().unwrap_or(0.0), self.step);
        let count = self.counts.get(axis).copied().unwrap_or(0);
        (0..count).map(move |k| min + k as f64 * step)
    }

    /// Every grid point (m): x varies fastest, then y, then z.
    pub fn points(&self) -> impl Iterator<Item = Vector3<f64>> + use<> {
        let (min, step, [nx, ny, nz]) = (self.min, self.step, self.counts);
        (0..nz).flat_map(move |iz| {
            (0..ny).flat_map(move |iy| {
                (0..nx).map(move |ix| min + Vector3::new(ix as f64, iy as f64, iz as f64) * step)
            })
        })
    }
}
