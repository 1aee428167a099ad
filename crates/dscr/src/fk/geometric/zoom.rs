//! The zoom onto the region's support: interval subdivision of the (x, y) box down to the
//! cells that may hold points of the region.

use super::shells::*;

/// Cells per axis of the (x, y) grid that locates the region.
pub(super) const CELLS: usize = 16;

/// Cells per axis of the finer grid over the located box that the integration and the
/// bounds use (a multiple of `CELLS`, at most 32: one `u32` bit per cell).
pub(super) const FINE_CELLS: usize = 32;

/// Fine cells per coarse cell and axis.
pub(super) const PARTS: usize = FINE_CELLS / CELLS;

// The fine grid splits every coarse cell evenly, and a row of it fits in a `u32` mask.
const _: () = assert!(PARTS * CELLS == FINE_CELLS && FINE_CELLS <= 32);

/// Limit on the rounds that zoom the (x, y) box onto the region; each round shrinks it by a
/// factor of about 5 until it fits, so this reaches from a stadium down to round-off.
pub(super) const MAX_ZOOM_ROUNDS: u32 = 48;

/// A `cells` x `cells` grid over an (x, y) box (m, relative to the origin) and the cells that
/// may hold points of the region: bit `i` of `mask[j]` is cell `(i, j)`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Grid {
    pub(super) lo: [f64; 2],
    pub(super) hi: [f64; 2],
    pub(super) cells: usize,
    pub(super) mask: [u32; FINE_CELLS],
}

/// What the integration and the bounds need of a possibly non-empty cell of the fine grid.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct FineCell {
    pub(super) bounds: CellBounds,
    pub(super) deciding: Deciding,
}

/// The fine grid's cells by row (`[j][i]` is cell `(i, j)`); only those of the grid's mask
/// are filled in.
pub(super) type FineCells = [[FineCell; FINE_CELLS]; FINE_CELLS];

impl Shells<'_> {
    /// The `CELLS` x `CELLS` grid over `[lo, hi]` with its possibly non-empty cells; `None`
    /// when every cell is certainly empty.
    pub(super) fn scan(&self, lo: [f64; 2], hi: [f64; 2]) -> Option<Grid> {
        let mut grid = Grid {
            lo,
            hi,
            cells: CELLS,
            mask: [0; FINE_CELLS],
        };
        let mut mask = grid.mask;
        for (j, row) in mask.iter_mut().enumerate().take(CELLS) {
            let (y0, y1) = grid.y_range(j, 1, 0);
            for i in 0..CELLS {
                let (x0, x1) = grid.x_range(i, 1, 0);
                if self.cell(x0, x1, y0, y1).is_some() {
                    *row |= 1 << i;
                }
            }
        }
        grid.mask = mask;
        grid.mask.iter().any(|&row| row != 0).then_some(grid)
    }

    /// The `FINE_CELLS` grid over the box of `coarse` (a grid of [`scan`](Self::scan)),
    /// testing only the parts of its possibly non-empty cells, and their bounds and deciding
    /// cables; `None` when they are all certainly empty.
    pub(super) fn refine(&self, coarse: &Grid) -> Option<(Grid, FineCells)> {
        let mut fine = Grid {
            cells: FINE_CELLS,
            mask: [0; FINE_CELLS],
            ..*coarse
        };
        let mut cells = [[FineCell::default(); FINE_CELLS]; FINE_CELLS];
        // Coarse row j becomes fine rows `PARTS j .. PARTS (j + 1)`.
        let fine_rows = fine
            .mask
            .chunks_exact_mut(PARTS)
            .zip(cells.chunks_exact_mut(PARTS));
        for (j, (&row, (fine_rows, cell_rows))) in coarse.mask.iter().zip(fine_rows).enumerate() {
            for i in (0..coarse.cells).filter(|i| row & (1 << i) != 0) {
                let rows = fine_rows.iter_mut().zip(cell_rows.iter_mut());
                for (q, (fine_row, cell_row)) in rows.enumerate() {
                    let (y0, y1) = coarse.y_range(j, PARTS, q);
                    for p in 0..PARTS {
                        let (x0, x1) = coarse.x_range(i, PARTS, p);
                        let (Some(bounds), Some(cell)) =
                            (self.cell(x0, x1, y0, y1), cell_row.get_mut(i * PARTS + p))
                        else {
                            continue;
                        };
                        *fine_row |= 1 << (i * PARTS + p);
                        *cell = FineCell {
                            bounds,
                            deciding: self.deciding(x0, x1, y0, y1),
                        };
                    }
                }
            }
        }
        fine.mask
            .iter()
            .any(|&row| row != 0)
            .then_some((fine, cells))
    }

    /// The horizontal box of the discs `rho_i <= l_i + R`, zoomed onto the region until it
    /// shrinks no more; the fine grid, its cells and the rounds taken, or `None` when the
    /// region is certainly empty.
    pub(super) fn zoom(&self) -> Option<(Grid, FineCells, u32)> {
        let mut lo = [f64::NEG_INFINITY; 2];
        let mut hi = [f64::INFINITY; 2];
        for (a, outer, _) in self.cables() {
            for ((lo, hi), centre) in lo.iter_mut().zip(&mut hi).zip([a.x, a.y]) {
                *lo = lo.max(centre - outer);
                *hi = hi.min(centre + outer);
            }
        }
        let slack = MARGIN * self.scale;
        for (lo, hi) in lo.iter_mut().zip(&mut hi) {
            *lo -= slack;
            *hi += slack;
            if !(*lo <= *hi) {
                return None;
            }
        }
        let mut rounds = 0;
        loop {
            rounds += 1;
            let grid = self.scan(lo, hi)?;
            let used = grid.used();
            let full = used
                .iter()
                .all(|&(first, last)| first == 0 && last == CELLS - 1);
            if full || rounds >= MAX_ZOOM_ROUNDS {
                let (grid, cells) = self.refine(&grid)?;
                return Some((grid, cells, rounds));
            }
            let [(x_first, x_last), (y_first, y_last)] = used;
            let ((x0, _), (_, x1)) = (grid.x_range(x_first, 1, 0), grid.x_range(x_last, 1, 0));
            let ((y0, _), (_, y1)) = (grid.y_range(y_first, 1, 0), grid.y_range(y_last, 1, 0));
            lo = [x0, y0];
            hi = [x1, y1];
        }
    }
}

impl Grid {
    /// The x extent of part `part` of `parts` of column `index` (m); see [`split`].
    pub(super) fn x_range(&self, index: usize, parts: usize, part: usize) -> (f64, f64) {
        split(
            self.lo[0],
            self.hi[0],
            self.cells * parts,
            index * parts + part,
        )
    }

    /// The y extent of part `part` of `parts` of row `index` (m); see [`split`].
    pub(super) fn y_range(&self, index: usize, parts: usize, part: usize) -> (f64, f64) {
        split(
            self.lo[1],
            self.hi[1],
            self.cells * parts,
            index * parts + part,
        )
    }

    /// The first and last used cell index along x and y (the mask is not empty).
    pub(super) fn used(&self) -> [(usize, usize); 2] {
        let columns = self.mask.iter().fold(0u32, |a, &row| a | row);
        let x = (
            columns.trailing_zeros() as usize,
            (u32::BITS - 1 - columns.leading_zeros()) as usize,
        );
        let first_row = self.mask.iter().position(|&r| r != 0).unwrap_or(0);
        let last_row = self.mask.iter().rposition(|&r| r != 0).unwrap_or(0);
        [x, (first_row, last_row)]
    }
}

/// Edges `k` and `k + 1` of `count` equal parts of `[lo, hi]` (m). Neighbours share their
/// edge value, and the outer edges are the interval's own, so the parts cover it without gaps.
pub(super) fn split(lo: f64, hi: f64, count: usize, k: usize) -> (f64, f64) {
    let edge = |k: usize| {
        if k >= count {
            hi
        } else {
            lo + (hi - lo) * (k as f64 / count as f64)
        }
    };
    (edge(k), edge(k + 1))
}
