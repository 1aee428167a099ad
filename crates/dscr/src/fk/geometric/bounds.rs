//! Guaranteed bounds from the cells: the region's bounding box, the farthest distance from
//! the estimate, and its extent about a plane.

use nalgebra::Vector3;

use super::shells::*;
use super::zoom::*;
use crate::admissible::AnchorPlane;

impl Shells<'_> {
    /// The guaranteed bounding box (m, relative to the origin) and a guaranteed bound on the
    /// distance (m) from `position` (relative to the origin) to any point of the region.
    pub(super) fn bounds(
        &self,
        grid: &Grid,
        cells: &FineCells,
        position: &Vector3<f64>,
    ) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
        let mut min = Vector3::repeat(f64::INFINITY);
        let mut max = Vector3::repeat(f64::NEG_INFINITY);
        let mut farthest_sq: f64 = 0.0;
        for_each_bounded_cell(grid, cells, |[x0, x1, y0, y1], b| {
            min = min.inf(&Vector3::new(x0, y0, b.bottom));
            max = max.sup(&Vector3::new(x1, y1, b.top));
            let dx = (x0 - position.x).abs().max((x1 - position.x).abs());
            let dy = (y0 - position.y).abs().max((y1 - position.y).abs());
            let dz = (b.bottom - position.z)
                .abs()
                .max((b.top - position.z).abs());
            farthest_sq = farthest_sq.max(dx * dx + dy * dy + dz * dz);
        });
        let max_distance = farthest_sq.sqrt() * (1.0 + MARGIN) + MARGIN * self.scale;
        (min.x <= max.x).then_some((min, max, max_distance))
    }
}

/// Calls `f` with the rectangle and bounds of every possibly non-empty cell of `grid`.
pub(super) fn for_each_bounded_cell(
    grid: &Grid,
    cells: &FineCells,
    mut f: impl FnMut([f64; 4], CellBounds),
) {
    for (j, (&row, cells)) in grid.mask.iter().zip(cells).enumerate() {
        let (y0, y1) = grid.y_range(j, 1, 0);
        for (i, cell) in cells.iter().enumerate() {
            if row & (1 << i) != 0 {
                let (x0, x1) = grid.x_range(i, 1, 0);
                f([x0, x1, y0, y1], cell.bounds);
            }
        }
    }
}

/// The lowest and highest signed height (m) above `plane` of the cells of `grid` that may
/// hold points of the region (each cell's box, so a bound on the region's own).
pub(super) fn height_range(grid: &Grid, cells: &FineCells, plane: &AnchorPlane) -> (f64, f64) {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for_each_bounded_cell(grid, cells, |[x0, x1, y0, y1], b| {
        let corners = [Vector3::new(x0, y0, b.bottom), Vector3::new(x1, y1, b.top)];
        // The extremes of a linear function over a box, one axis at a time.
        let [lo, hi] = corners.map(|c| c - plane.centroid);
        let (mut l, mut h) = (0.0, 0.0);
        for ((n, lo), hi) in plane.normal.iter().zip(lo.iter()).zip(hi.iter()) {
            let (a, b) = (n * lo, n * hi);
            l += a.min(b);
            h += a.max(b);
        }
        low = low.min(l);
        high = high.max(h);
    });
    (low, high)
}

/// Guaranteed bounding box of the region (m, relative to the origin), `None` when the
/// fine cells prove it empty.
pub(super) fn bounding_box(grid: &Grid, cells: &FineCells) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let mut min = Vector3::repeat(f64::INFINITY);
    let mut max = Vector3::repeat(f64::NEG_INFINITY);
    for_each_bounded_cell(grid, cells, |[x0, x1, y0, y1], b| {
        min = min.inf(&Vector3::new(x0, y0, b.bottom));
        max = max.sup(&Vector3::new(x1, y1, b.top));
    });
    (min.x <= max.x).then_some((min, max))
}
