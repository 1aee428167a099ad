//! The centroid's integral: midpoint sums over the possibly non-empty cells, the resolution
//! doubling until the error estimate is below the tolerance.

use nalgebra::Vector3;

use super::bounds::*;
use super::shells::*;
use super::solver::*;
use super::zoom::*;
use crate::error::Result;

/// Midpoints per fine cell and axis at the first and last integration levels; the resolution
/// doubles from one to the next, up to [`Geometric::FINEST_GRID`] points per axis.
pub(super) const FIRST_SUBDIVISION: usize = 1;
pub(super) const LAST_SUBDIVISION: usize = 256;
/// From this subdivision on (a 1024 x 1024 grid), a level that does not halve the error
/// estimate of two levels before ends the refinement, not converged.
pub(super) const STALL_SUBDIVISION: usize = 32;

/// Midpoints of a line taken at once: buffers of this size stay on the stack at any
/// resolution.
pub(super) const CHUNK: usize = 256;

/// The integrated region, relative to the geometry's origin.
#[derive(Debug, Clone)]
pub(super) struct Integral {
    pub(super) centroid: Vector3<f64>,
    pub(super) volume: f64,
    pub(super) grid: Grid,
    pub(super) cells: FineCells,
    pub(super) iterations: u32,
    /// Estimated bound on the centroid's distance from the exact one (m); infinite when no
    /// two levels found the region.
    pub(super) error: f64,
    pub(super) converged: bool,
}

impl Geometric {
    /// The region's centroid and volume for `readings`, relative to the origin.
    pub(super) fn integrate(&self, readings: &[f64]) -> Result<Integral> {
        self.geometry.check(readings)?;
        let shells = self.shells(readings);
        let Some((grid, cells, mut iterations)) = shells.zoom() else {
            return Err(self.empty(readings));
        };
        let mut last: Option<(Vector3<f64>, f64)> = None;
        // The centroid's moves between the last levels, latest first.
        let mut moves: [Option<f64>; 3] = [None; 3];
        let mut error = f64::INFINITY;
        // The error estimates of the last two levels, latest first.
        let mut estimates = [f64::INFINITY; 2];
        let mut subdivision = FIRST_SUBDIVISION;
        while subdivision <= LAST_SUBDIVISION {
            iterations += 1;
            let (centroid, volume) = shells.moments(&grid, &cells, subdivision);
            if volume > 0.0 {
                if let Some((previous, _)) = last {
                    let [latest, before, _] = moves;
                    moves = [Some((centroid - previous).norm()), latest, before];
                    error = error_estimate(moves);
                }
                last = Some((centroid, volume));
                if error <= self.tolerance {
                    break;
                }
                // Beyond the grid of 1024 x 1024 a level costs millions of points: go on only
                // while the estimate falls (a region thinner than the cells can see makes it
                // jump about instead, and no finer grid within reach would settle it).
                if subdivision >= STALL_SUBDIVISION && error >= 0.5 * estimates[1] {
                    break;
                }
                estimates = [error, estimates[0]];
            }
            subdivision *= 2;
        }
        let (centroid, volume) = match last {
            Some(level) => level,
            None => {
                // No midpoint found a point: the region is too thin to integrate; the centre
                // of its guaranteed box is the estimate, flagged as not converged.
                let Some((min, max)) = bounding_box(&grid, &cells) else {
                    return Err(self.empty(readings));
                };
                ((min + max) / 2.0, 0.0)
            }
        };
        Ok(Integral {
            centroid,
            volume,
            grid,
            cells,
            iterations,
            error,
            converged: error <= self.tolerance,
        })
    }
}

impl Shells<'_> {
    /// Centroid (m, relative to the origin) and volume (m^3) by the midpoint rule with
    /// `subdivision` points per axis in each possibly non-empty cell of `grid`, evaluating in
    /// each cell only the cables its [`FineCell::deciding`] says may decide there.
    pub(super) fn moments(
        &self,
        grid: &Grid,
        cells: &FineCells,
        subdivision: usize,
    ) -> (Vector3<f64>, f64) {
        let centre = [
            (grid.lo[0] + grid.hi[0]) / 2.0,
            (grid.lo[1] + grid.hi[1]) / 2.0,
        ];
        // Heights relative to the lowest anchor keep the squares small.
        let reference = self
            .geometry
            .anchors
            .iter()
            .map(|a| a.z)
            .fold(f64::INFINITY, f64::min);
        let points = (grid.cells * subdivision) as f64;
        let step = [
            (grid.hi[0] - grid.lo[0]) / points,
            (grid.hi[1] - grid.lo[1]) / points,
        ];
        let mut line = Line {
            xs: [0.0; CHUNK],
            bottom: [0.0; CHUNK],
            top: [0.0; CHUNK],
        };
        // Every piece has its points at the same offsets from its first.
        for (k, x) in line.xs.iter_mut().enumerate() {
            *x = k as f64 * step[0];
        }
        let [mut volume, mut sx, mut sy, mut sz] = [0.0; 4];
        for (j, (&row, cells)) in grid.mask.iter().zip(cells).enumerate() {
            if row == 0 {
                continue;
            }
            let (runs, run_count) = runs(row, cells);
            for q in 0..subdivision {
                let y = grid.lo[1] + ((j * subdivision + q) as f64 + 0.5) * step[1];
                let mut sums = [0.0; 3];
                // Runs of neighbouring cells with the same deciding cables, in pieces of at
                // most `CHUNK` midpoints.
                for run in runs.iter().take(run_count) {
                    let stop = run.end * subdivision;
                    let mut k = run.first * subdivision;
                    while k < stop {
                        let count = (stop - k).min(CHUNK);
                        let x0 = grid.lo[0] + (k as f64 + 0.5) * step[0];
                        let [v, x, z] = line.sums(self, [x0, y], count, reference, run.deciding);
                        sums[0] += v;
                        sums[1] += x + v * (x0 - centre[0]);
                        sums[2] += z;
                        k += count;
                    }
                }
                volume += sums[0];
                sx += sums[1];
                sy += sums[0] * (y - centre[1]);
                sz += sums[2];
            }
        }
        if !(volume > 0.0) {
            return (Vector3::zeros(), 0.0);
        }
        let centroid = Vector3::new(
            centre[0] + sx / volume,
            centre[1] + sy / volume,
            reference + sz / volume,
        );
        (centroid, volume * step[0] * step[1])
    }
}

/// Buffers for up to `CHUNK` midpoints of one line of constant y.
pub(super) struct Line {
    pub(super) xs: [f64; CHUNK],
    pub(super) bottom: [f64; CHUNK],
    pub(super) top: [f64; CHUNK],
}

impl Line {
    /// Sums over the `count` points `(x0 + xs[k], y)` (m), `k < count`, of the region's
    /// height, of the height times `xs[k]` and of the height times the middle height above
    /// `reference` (the first moment in z), with only the `deciding` cables: one loop per
    /// cable over the whole piece, which the compiler turns into vector instructions.
    pub(super) fn sums(
        &mut self,
        shells: &Shells<'_>,
        [x0, y]: [f64; 2],
        count: usize,
        reference: f64,
        deciding: Deciding,
    ) -> [f64; 3] {
        let (Some(xs), Some(bottom), Some(top)) = (
            self.xs.get(..count),
            self.bottom.get_mut(..count),
            self.top.get_mut(..count),
        ) else {
            return [0.0; 3];
        };
        // The first deciding cable sets the bottom and the top, the others raise or lower them.
        let (mut bottom_set, mut top_set) = (false, false);
        for (k, (a, outer, inner)) in shells.cables().enumerate() {
            let dy_sq = (y - a.y) * (y - a.y);
            let (ax, az) = (a.x - x0, a.z);
            if deciding.bottom_of(k) {
                let outer_sq = outer * outer - dy_sq;
                // Selects rather than branches or `max` (no NaN to handle), so that the loops
                // run on vectors. Beyond the outer sphere's reach the shell has no point here.
                let low = |x: f64| {
                    let b_sq = outer_sq - (x - ax) * (x - ax);
                    let root = if b_sq > 0.0 { b_sq } else { 0.0 }.sqrt();
                    if b_sq < 0.0 { f64::INFINITY } else { az - root }
                };
                if bottom_set {
                    for (x, b) in xs.iter().zip(bottom.iter_mut()) {
                        let low = low(*x);
                        *b = if low > *b { low } else { *b };
                    }
                } else {
                    for (x, b) in xs.iter().zip(bottom.iter_mut()) {
                        *b = low(*x);
                    }
                    bottom_set = true;
                }
            }
            if deciding.top_of(k) {
                let inner_sq = inner * inner - dy_sq;
                let high = |x: f64| {
                    let a_sq = inner_sq - (x - ax) * (x - ax);
                    az - if a_sq > 0.0 { a_sq } else { 0.0 }.sqrt()
                };
                if top_set {
                    for (x, t) in xs.iter().zip(top.iter_mut()) {
                        let high = high(*x);
                        *t = if high < *t { high } else { *t };
                    }
                } else {
                    for (x, t) in xs.iter().zip(top.iter_mut()) {
                        *t = high(*x);
                    }
                    top_set = true;
                }
            }
        }
        if let Some(ceiling) = shells.ceiling.filter(|_| deciding.plane) {
            let (start, slope) = (ceiling.at(x0, y), ceiling.gx);
            if top_set {
                for (x, t) in xs.iter().zip(top.iter_mut()) {
                    let high = start + slope * x;
                    *t = if high < *t { high } else { *t };
                }
            } else {
                for (x, t) in xs.iter().zip(top.iter_mut()) {
                    *t = start + slope * x;
                }
                top_set = true;
            }
        }
        if !bottom_set {
            bottom.fill(f64::NEG_INFINITY);
        }
        if !top_set {
            top.fill(f64::INFINITY);
        }
        // Four partial sums per moment, so that the additions need not wait for each other.
        let mut sums = [[0.0; 4]; 3];
        let (xs4, xs1) = xs.as_chunks::<4>();
        let (bottom4, bottom1) = bottom.as_chunks::<4>();
        let (top4, top1) = top.as_chunks::<4>();
        for ((x, b), t) in xs4.iter().zip(bottom4).zip(top4) {
            let [v, mx, mz] = &mut sums;
            let lanes = x.iter().zip(b).zip(t).zip(v).zip(mx).zip(mz);
            for (((((x, b), t), v), mx), mz) in lanes {
                add_moments([v, mx, mz], *x, *b, *t, reference);
            }
        }
        let [[v, ..], [mx, ..], [mz, ..]] = &mut sums;
        for ((x, b), t) in xs1.iter().zip(bottom1).zip(top1) {
            add_moments([v, mx, mz], *x, *b, *t, reference);
        }
        sums.map(|lanes| lanes.iter().sum())
    }
}

/// Adds the height `t - b` at `x` (m), its moment in x and its moment in z above `reference`
/// to the sums `[v, mx, mz]`. Outside the region the bottom may be infinite: the height is
/// then 0 and so are its moments.
pub(super) fn add_moments([v, mx, mz]: [&mut f64; 3], x: f64, b: f64, t: f64, reference: f64) {
    let inside = t > b;
    let h = if inside { t - b } else { 0.0 };
    let middle = if inside {
        (t + b) / 2.0 - reference
    } else {
        0.0
    };
    *v += h;
    *mx += h * x;
    *mz += h * middle;
}

/// Cells `first..end` of a row, all possibly non-empty and with the same deciding cables.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Run {
    pub(super) first: usize,
    pub(super) end: usize,
    pub(super) deciding: Deciding,
}

/// The runs of the set bits of `row` whose `cells` have the same deciding cables, and how
/// many there are.
pub(super) fn runs(row: u32, cells: &[FineCell; FINE_CELLS]) -> ([Run; FINE_CELLS], usize) {
    let mut runs = [Run::default(); FINE_CELLS];
    let mut count: usize = 0;
    for (i, cell) in cells.iter().enumerate() {
        if row & (1 << i) == 0 {
            continue;
        }
        let cell = cell.deciding;
        match count.checked_sub(1).and_then(|last| runs.get_mut(last)) {
            Some(run) if run.end == i && run.deciding == cell => run.end = i + 1,
            _ => {
                if let Some(run) = runs.get_mut(count) {
                    *run = Run {
                        first: i,
                        end: i + 1,
                        deciding: cell,
                    };
                    count += 1;
                }
            }
        }
    }
    (runs, count)
}

/// Estimated bound (m) on the distance from the latest centroid to the exact one, from the
/// centroid's `moves` between the last levels, latest first.
///
/// The midpoint rule's error falls about 4 times per doubling of the resolution, but not
/// regularly: the region's edges and the lines where another shell takes over are kinks that
/// the grid meets at varying phases, and until the grid resolves a thin part of the region
/// the centroid can stall for two or three levels. One small move proves little (the latest
/// centroid was up to 6 times farther from the exact one than it had moved). The estimate is
/// twice the largest of the last three moves, each divided by 4 per level since, or 8 times a
/// first move. Measured against centroids converged far beyond the tolerance, on 6,000
/// poses of the built-in robot, a tripod, a hexagon and random robots with anchor errors up
/// to R, the error stayed below 0.46 of the tolerance at 1 mm and 0.1 mm; the rule "the last
/// move is below the tolerance" missed it on 12 to 33 of 4,500 poses at 0.1 mm to 1 um, by up
/// to 5 times. At finer tolerances this estimate is not a bound either: the re-measured audit
/// (`tolerance_audit_the_error_estimate_bounds_the_centroid_error` in tests/geometric.rs, and
/// docs/findings.md) found 0.65 of the tolerance at 10 um and 3.3 times it at 1 um (a tripod).
pub(super) fn error_estimate(moves: [Option<f64>; 3]) -> f64 {
    match moves {
        [Some(latest), None, _] => 8.0 * latest,
        [Some(latest), Some(before), earlier] => {
            2.0 * latest
                .max(before / 4.0)
                .max(earlier.map_or(0.0, |m| m / 16.0))
        }
        [None, ..] => f64::INFINITY,
    }
}
