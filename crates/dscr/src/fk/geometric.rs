//! `geometric`: the centroid of the intersection of the cables' shells (the paper's
//! Section IV-B, THEORY.md "Geometrical method").

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::fk::difference::DifferenceSystem;
use crate::fk::geometry::CableGeometry;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::options::FkOptions;
use crate::fk::solution::{FeasibleRegion, FkSolution, Warning, Warnings};
use crate::robot::Robot;

/// Default [`Geometric::with_tolerance`] (m): 0.1 mm.
const DEFAULT_TOLERANCE: f64 = 1e-4;

/// Cells per axis of the (x, y) grid that locates the region.
const CELLS: usize = 16;

/// Cells per axis of the finer grid over the located box that the integration and the
/// bounds use (a multiple of `CELLS`, at most 32: one `u32` bit per cell).
const FINE_CELLS: usize = 32;

/// Fine cells per coarse cell and axis.
const PARTS: usize = FINE_CELLS / CELLS;

// The fine grid splits every coarse cell evenly, and a row of it fits in a `u32` mask.
const _: () = assert!(PARTS * CELLS == FINE_CELLS && FINE_CELLS <= 32);

/// Limit on the rounds that zoom the (x, y) box onto the region; each round shrinks it by a
/// factor of about 5 until it fits, so this reaches from a stadium down to round-off.
const MAX_ZOOM_ROUNDS: u32 = 48;

/// Midpoints per fine cell and axis at the first and last integration levels; the resolution
/// doubles from one to the next, up to `FINE_CELLS * LAST_SUBDIVISION` = 1024 points per axis.
const FIRST_SUBDIVISION: usize = 1;
const LAST_SUBDIVISION: usize = 32;

/// Midpoints on one line of the finest level.
const LINE: usize = FINE_CELLS * LAST_SUBDIVISION;

/// Relative round-off allowance of the guaranteed bounds: a few hundred times what the few
/// operations behind each bound can lose.
const MARGIN: f64 = 64.0 * f64::EPSILON;

/// The paper's geometrical method: the end effector lies in the shell
/// `l_i - R <= |P - A_i| <= l_i + R` of every cable when each true anchor is within `R` of its
/// nominal one and the lengths are exact; the estimate is the centroid of the intersection of
/// those shells below the anchors (GCIFS), and the intersection's extent bounds the error.
///
/// Below the anchors (`z <= z_i`) each shell is, at fixed (x, y), one interval of z,
/// `[z_i - b_i, z_i - a_i]` with `b_i = sqrt((l_i + R)^2 - rho_i^2)` and
/// `a_i = sqrt(max(0, (l_i - R)^2 - rho_i^2))`, `rho_i` the horizontal distance to anchor i;
/// the intersection's extent is `[max_i(z_i - b_i), min_i(z_i - a_i)]` in closed form. The
/// centroid is then a 2-D integral over (x, y):
///
/// 1. the (x, y) box is zoomed onto the region by interval subdivision: on a cell the
///    horizontal distances, hence `a_i`, `b_i`, the top and the bottom, are bounded exactly
///    (with outward rounding), a cell whose highest possible top is below its lowest possible
///    bottom holds no point, and the box shrinks to the cells that may;
/// 2. the integrals of the height, its first moments in x and y and `(top^2 - bottom^2) / 2`
///    are taken by the midpoint rule on the cells that may hold points, the resolution
///    doubling until the centroid moves less than the tolerance;
/// 3. the cells' bounds give a guaranteed bounding box and a guaranteed bound on the distance
///    from the estimate to any point of the region ([`FeasibleRegion`]).
///
/// With a home pose in the robot (paper Fig. 6) the offset from the home readings' centroid
/// to the home position is added to every estimate, unless turned off.
///
/// A solve allocates nothing: the grid is a bit mask on the stack.
///
/// # Example
///
/// ```
/// use dscr::fk::{ForwardKinematics, Geometric};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam(); // anchors known within 0.25 m
/// let truth = Vector3::new(1.0, -0.5, -2.0);
/// let lengths = robot.inverse_kinematics(&truth)?;
/// let solution = Geometric::new(&robot)?.solve(&lengths)?;
/// let region = solution.region.expect("the geometric method describes its region");
/// assert!((solution.position - truth).norm() <= region.max_distance);
/// assert!((0..3).all(|k| region.min[k] <= truth[k] && truth[k] <= region.max[k]));
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Geometric {
    geometry: CableGeometry,
    radius: f64,
    tolerance: f64,
    home: Option<HomeMapping>,
    home_correction: bool,
    /// Upward normal of the anchors' plane when they are coplanar in a tilted plane.
    tilted_plane: Option<Vector3<f64>>,
}

/// The home pose and the offset from its readings' centroid to its position.
#[derive(Debug, Clone)]
struct HomeMapping {
    /// Home position (m, robot frame).
    position: Vector3<f64>,
    /// Readings at home (m).
    readings: Vec<f64>,
    /// `position - centroid` (m).
    offset: Vector3<f64>,
}

/// The integrated region, relative to the geometry's origin.
#[derive(Debug, Clone, Copy)]
struct Integral {
    centroid: Vector3<f64>,
    volume: f64,
    grid: Grid,
    iterations: u32,
    converged: bool,
}

/// A `cells` x `cells` grid over an (x, y) box (m, relative to the origin) and the cells that
/// may hold points of the region: bit `i` of `mask[j]` is cell `(i, j)`.
#[derive(Debug, Clone, Copy)]
struct Grid {
    lo: [f64; 2],
    hi: [f64; 2],
    cells: usize,
    mask: [u32; FINE_CELLS],
}

/// The shells of one set of lengths.
struct Shells<'a> {
    geometry: &'a CableGeometry,
    readings: &'a [f64],
    radius: f64,
    /// A bound on the magnitude of every coordinate, length and distance involved (m), for the
    /// round-off allowances.
    scale: f64,
}

/// Guaranteed bounds on the region over one (x, y) cell (m).
#[derive(Debug, Clone, Copy)]
struct CellBounds {
    bottom: f64,
    top: f64,
}

impl Geometric {
    /// The solver for `robot` with the robot's own options (its anchor radius is `R`).
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options`; `R` is [`FkOptions::anchor_radius`] (m), which
    /// must be > 0. When the robot has a home pose its correction is computed here, and an
    /// empty intersection at the home lengths fails with [`Error::EmptyHomeIntersection`].
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        let radius = options.anchor_radius();
        if !(radius > 0.0) {
            return Err(Error::GeometricNeedsAnchorRadius {
                anchor_radius: radius,
            });
        }
        let geometry = CableGeometry::new(robot, options);
        let tilted_plane = DifferenceSystem::new(&geometry, geometry.cable_count(), "geometric")
            .ok()
            .and_then(|system| system.tilted_plane_normal());
        let mut solver = Self {
            tilted_plane,
            geometry,
            radius,
            tolerance: DEFAULT_TOLERANCE,
            home: robot.home().map(|h| HomeMapping {
                position: h.position,
                readings: h.cable_lengths.clone(),
                offset: Vector3::zeros(),
            }),
            home_correction: true,
        };
        solver.map_home()?;
        Ok(solver)
    }

    /// The same solver with the centroid computed to `tolerance` (m, > 0; default 1e-4 m):
    /// the resolution doubles until the centroid moves less than this.
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(Error::NonPositiveSetting {
                key: "tolerance",
                value: tolerance,
            });
        }
        self.tolerance = tolerance;
        self.map_home()?;
        Ok(self)
    }

    /// The same solver with the home correction on or off (on by default when the robot has a
    /// home pose; without one there is nothing to add).
    pub fn with_home_correction(mut self, on: bool) -> Self {
        self.home_correction = on;
        self
    }

    /// The anchor radius `R` (m).
    pub fn anchor_radius(&self) -> f64 {
        self.radius
    }

    /// The centroid tolerance (m).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The offset added to every centroid (m): home position minus the centroid of the home
    /// readings, or zero without a home pose or with the correction off.
    pub fn home_offset(&self) -> Vector3<f64> {
        match &self.home {
            Some(home) if self.home_correction => home.offset,
            _ => Vector3::zeros(),
        }
    }

    /// Whether `point` (m) lies in every cable's lower half-shell for `readings` (m): within
    /// `R` of the offset-corrected length from the nominal anchor, and not above the anchor.
    pub fn contains(&self, readings: &[f64], point: &Vector3<f64>) -> Result<bool> {
        self.geometry.check(readings)?;
        crate::robot::check_position("point", point)?;
        let p = point - self.geometry.origin;
        let r = self.radius;
        Ok(self
            .geometry
            .anchors
            .iter()
            .zip(self.geometry.lengths(readings))
            .all(|(a, l)| {
                let d_sq = (p - a).norm_squared();
                p.z <= a.z && d_sq <= (l + r) * (l + r) && d_sq >= (l - r).max(0.0).powi(2)
            }))
    }

    /// Computes the home offset, when there is a home pose.
    fn map_home(&mut self) -> Result<()> {
        let Some(home) = &self.home else {
            return Ok(());
        };
        let integral = self.integrate(&home.readings).map_err(|e| match e {
            Error::EmptyIntersection { anchor_radius } => Error::EmptyHomeIntersection {
                position: home.position.into(),
                anchor_radius,
            },
            other => other,
        })?;
        let offset = home.position - (integral.centroid + self.geometry.origin);
        if let Some(home) = &mut self.home {
            home.offset = offset;
        }
        Ok(())
    }

    fn shells<'a>(&'a self, readings: &'a [f64]) -> Shells<'a> {
        let g = &self.geometry;
        let reach = g.anchors.iter().map(|a| a.amax()).fold(0.0, f64::max);
        let longest = g.lengths(readings).fold(0.0, f64::max);
        Shells {
            geometry: g,
            readings,
            radius: self.radius,
            scale: 2.0 * (reach + longest + self.radius),
        }
    }

    /// The region's centroid and volume for `readings`, relative to the origin.
    fn integrate(&self, readings: &[f64]) -> Result<Integral> {
        self.geometry.check(readings)?;
        let shells = self.shells(readings);
        let empty = Error::EmptyIntersection {
            anchor_radius: self.radius,
        };
        let (grid, mut iterations) = shells.zoom().ok_or(empty.clone())?;
        let mut previous: Option<Vector3<f64>> = None;
        let mut subdivision = FIRST_SUBDIVISION;
        let mut last = (Vector3::zeros(), 0.0);
        while subdivision <= LAST_SUBDIVISION {
            iterations += 1;
            let (centroid, volume) = shells.moments(&grid, subdivision);
            if volume > 0.0 {
                last = (centroid, volume);
                if previous.is_some_and(|p| (centroid - p).norm() <= self.tolerance) {
                    return Ok(Integral {
                        centroid,
                        volume,
                        grid,
                        iterations,
                        converged: true,
                    });
                }
                previous = Some(centroid);
            }
            subdivision *= 2;
        }
        let (centroid, volume) = if last.1 > 0.0 {
            last
        } else {
            // No midpoint found a point: the region is too thin to integrate; the centre of
            // its guaranteed box is the estimate, flagged as not converged.
            let (min, max) = shells.bounding_box(&grid).ok_or(empty)?;
            ((min + max) / 2.0, 0.0)
        };
        Ok(Integral {
            centroid,
            volume,
            grid,
            iterations,
            converged: false,
        })
    }
}

impl ForwardKinematics for Geometric {
    fn method(&self) -> Method {
        Method::Geometric
    }

    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        let integral = self.integrate(readings)?;
        let shells = self.shells(readings);
        let empty = Error::EmptyIntersection {
            anchor_radius: self.radius,
        };
        let home_offset = self.home_offset();
        let position = integral.centroid + home_offset;
        let (min, max, max_distance) = shells.bounds(&integral.grid, &position).ok_or(empty)?;
        let g = &self.geometry;
        let n = g.cable_count();
        // With the anchors in a tilted plane, the lower half-shells also hold the mirror image
        // of a pose across that plane; a suspended robot cannot hang above the plane of its
        // anchors, so a region that reaches more than R above it may hold both poses.
        let mirror = self.tilted_plane.is_some_and(|normal| {
            let a1 = g.anchors.first().copied().unwrap_or_default();
            (0..8).any(|corner: u32| {
                let pick = |bit: u32, lo: f64, hi: f64| if corner & bit != 0 { hi } else { lo };
                let p = Vector3::new(
                    pick(1, min.x, max.x),
                    pick(2, min.y, max.y),
                    pick(4, min.z, max.z),
                );
                (p - a1).dot(&normal) > self.radius
            })
        });
        let solution = g.finish(
            Method::Geometric.name(),
            &position,
            readings,
            n,
            integral.iterations,
            integral.converged,
            Warnings::NONE.with_if(Warning::AmbiguousMirror, mirror),
        )?;
        let origin = g.origin;
        Ok(FkSolution {
            region: Some(FeasibleRegion {
                centroid: integral.centroid + origin,
                volume: integral.volume,
                min: (min + origin).map(f64::next_down),
                max: (max + origin).map(f64::next_up),
                max_distance,
                home_offset,
            }),
            ..solution
        })
    }
}

impl Shells<'_> {
    /// Anchor (relative to the origin), outer radius `l + R` and inner radius
    /// `max(0, l - R)` (m) of every cable.
    fn cables(&self) -> impl Iterator<Item = (&Vector3<f64>, f64, f64)> + '_ {
        let r = self.radius;
        self.geometry
            .anchors
            .iter()
            .zip(self.geometry.lengths(self.readings))
            .map(move |(a, l)| (a, l + r, (l - r).max(0.0)))
    }

    /// Guaranteed bounds on the bottom and top over the cell `[x0, x1] x [y0, y1]` (m), or
    /// `None` when the cell certainly holds no point of the region.
    fn cell(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> Option<CellBounds> {
        let slack_sq = MARGIN * self.scale * self.scale;
        let mut bottom = HighestBottom::new();
        let mut top = LowestTop::new();
        for (a, outer, inner) in self.cables() {
            // Nearest and farthest horizontal distances from the anchor to the cell.
            let near_x = (x0 - a.x).max(a.x - x1).max(0.0);
            let near_y = (y0 - a.y).max(a.y - y1).max(0.0);
            let far_x = (a.x - x0).abs().max((x1 - a.x).abs());
            let far_y = (a.y - y0).abs().max((y1 - a.y).abs());
            let near_sq = near_x * near_x + near_y * near_y;
            let far_sq = far_x * far_x + far_y * far_y;
            // The largest b_i^2 and the smallest a_i^2 over the cell, rounded outwards, and
            // scaled so that their square roots are too.
            let b_sq_hi = outer * outer - near_sq + slack_sq;
            if b_sq_hi < 0.0 {
                return None;
            }
            bottom.offer(a.z, b_sq_hi * (1.0 + 3.0 * MARGIN));
            let a_sq_lo = (inner * inner - far_sq - slack_sq).max(0.0);
            top.offer(a.z, a_sq_lo * (1.0 - 2.0 * MARGIN));
        }
        let bottom = bottom.0 - MARGIN * self.scale;
        let top = top.0 + MARGIN * self.scale;
        (top >= bottom).then_some(CellBounds { bottom, top })
    }

    /// The `CELLS` x `CELLS` grid over `[lo, hi]` with its possibly non-empty cells; `None`
    /// when every cell is certainly empty.
    fn scan(&self, lo: [f64; 2], hi: [f64; 2]) -> Option<Grid> {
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
    /// testing only the parts of its possibly non-empty cells; `None` when they are all
    /// certainly empty.
    fn refine(&self, coarse: &Grid) -> Option<Grid> {
        let mut fine = Grid {
            cells: FINE_CELLS,
            mask: [0; FINE_CELLS],
            ..*coarse
        };
        // Coarse row j becomes fine rows `PARTS j .. PARTS (j + 1)`.
        let fine_rows = fine.mask.chunks_exact_mut(PARTS);
        for (j, (&row, fine_rows)) in coarse.mask.iter().zip(fine_rows).enumerate() {
            for i in (0..coarse.cells).filter(|i| row & (1 << i) != 0) {
                for (q, fine_row) in fine_rows.iter_mut().enumerate() {
                    let (y0, y1) = coarse.y_range(j, PARTS, q);
                    for p in 0..PARTS {
                        let (x0, x1) = coarse.x_range(i, PARTS, p);
                        if self.cell(x0, x1, y0, y1).is_some() {
                            *fine_row |= 1 << (i * PARTS + p);
                        }
                    }
                }
            }
        }
        fine.mask.iter().any(|&row| row != 0).then_some(fine)
    }

    /// The horizontal box of the discs `rho_i <= l_i + R`, zoomed onto the region until it
    /// shrinks no more; the grid and the rounds taken, or `None` when the region is
    /// certainly empty.
    fn zoom(&self) -> Option<(Grid, u32)> {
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
                return Some((self.refine(&grid)?, rounds));
            }
            let [(x_first, x_last), (y_first, y_last)] = used;
            let ((x0, _), (_, x1)) = (grid.x_range(x_first, 1, 0), grid.x_range(x_last, 1, 0));
            let ((y0, _), (_, y1)) = (grid.y_range(y_first, 1, 0), grid.y_range(y_last, 1, 0));
            lo = [x0, y0];
            hi = [x1, y1];
        }
    }

    /// Centroid (m, relative to the origin) and volume (m^3) by the midpoint rule with
    /// `subdivision` points per axis in each possibly non-empty cell of `grid`.
    fn moments(&self, grid: &Grid, subdivision: usize) -> (Vector3<f64>, f64) {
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
        let [mut volume, mut sx, mut sy, mut sz] = [0.0; 4];
        // One line of midpoints at a time, cable by cable over the whole line: loops the
        // compiler turns into vector instructions.
        let mut xs = [0.0; LINE];
        let mut bottom = [0.0; LINE];
        let mut top = [0.0; LINE];
        for (j, &row) in grid.mask.iter().enumerate() {
            if row == 0 {
                continue;
            }
            let mut count = 0;
            for i in (0..grid.cells).filter(|i| row & (1 << i) != 0) {
                for p in 0..subdivision {
                    if let Some(x) = xs.get_mut(count) {
                        *x = grid.lo[0] + ((i * subdivision + p) as f64 + 0.5) * step[0];
                        count += 1;
                    }
                }
            }
            // `count` is at most `LINE`, the length of the three (`get_mut` above).
            let (Some(xs), Some(bottom), Some(top)) = (
                xs.get(..count),
                bottom.get_mut(..count),
                top.get_mut(..count),
            ) else {
                continue;
            };
            for q in 0..subdivision {
                let y = grid.lo[1] + ((j * subdivision + q) as f64 + 0.5) * step[1];
                bottom.fill(f64::NEG_INFINITY);
                top.fill(f64::INFINITY);
                for (a, outer, inner) in self.cables() {
                    let dy_sq = (y - a.y) * (y - a.y);
                    let outer_sq = outer * outer - dy_sq;
                    let inner_sq = inner * inner - dy_sq;
                    for ((x, b), t) in xs.iter().zip(bottom.iter_mut()).zip(top.iter_mut()) {
                        let dx_sq = (x - a.x) * (x - a.x);
                        let b_sq = outer_sq - dx_sq;
                        // Beyond the outer sphere's reach the shell has no point here.
                        let low = if b_sq < 0.0 {
                            f64::INFINITY
                        } else {
                            a.z - b_sq.sqrt()
                        };
                        *b = b.max(low);
                        *t = t.min(a.z - (inner_sq - dx_sq).max(0.0).sqrt());
                    }
                }
                let [mut line_v, mut line_x, mut line_z] = [0.0; 3];
                for ((x, b), t) in xs.iter().zip(bottom.iter()).zip(top.iter()) {
                    // Outside the region the bottom may be infinite: the height is then 0 and
                    // so are its moments.
                    let inside = t > b;
                    let h = if inside { t - b } else { 0.0 };
                    let middle = if inside {
                        (t + b) / 2.0 - reference
                    } else {
                        0.0
                    };
                    line_v += h;
                    line_x += h * (x - centre[0]);
                    line_z += h * middle;
                }
                volume += line_v;
                sx += line_x;
                sy += line_v * (y - centre[1]);
                sz += line_z;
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

    /// Calls `f` with the rectangle and bounds of every possibly non-empty cell of `grid`.
    fn for_each_bounded_cell(&self, grid: &Grid, mut f: impl FnMut([f64; 4], CellBounds)) {
        for (j, &row) in grid.mask.iter().enumerate() {
            let (y0, y1) = grid.y_range(j, 1, 0);
            for i in (0..grid.cells).filter(|i| row & (1 << i) != 0) {
                let (x0, x1) = grid.x_range(i, 1, 0);
                if let Some(bounds) = self.cell(x0, x1, y0, y1) {
                    f([x0, x1, y0, y1], bounds);
                }
            }
        }
    }

    /// Guaranteed bounding box of the region (m, relative to the origin), `None` when the
    /// finer cells prove it empty.
    fn bounding_box(&self, grid: &Grid) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let mut min = Vector3::repeat(f64::INFINITY);
        let mut max = Vector3::repeat(f64::NEG_INFINITY);
        self.for_each_bounded_cell(grid, |[x0, x1, y0, y1], b| {
            min = min.inf(&Vector3::new(x0, y0, b.bottom));
            max = max.sup(&Vector3::new(x1, y1, b.top));
        });
        (min.x <= max.x).then_some((min, max))
    }

    /// The guaranteed bounding box (m, relative to the origin) and a guaranteed bound on the
    /// distance (m) from `position` (relative to the origin) to any point of the region.
    fn bounds(
        &self,
        grid: &Grid,
        position: &Vector3<f64>,
    ) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
        let mut min = Vector3::repeat(f64::INFINITY);
        let mut max = Vector3::repeat(f64::NEG_INFINITY);
        let mut farthest_sq: f64 = 0.0;
        self.for_each_bounded_cell(grid, |[x0, x1, y0, y1], b| {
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

impl Grid {
    /// The x extent of part `part` of `parts` of column `index` (m); see [`split`].
    fn x_range(&self, index: usize, parts: usize, part: usize) -> (f64, f64) {
        split(
            self.lo[0],
            self.hi[0],
            self.cells * parts,
            index * parts + part,
        )
    }

    /// The y extent of part `part` of `parts` of row `index` (m); see [`split`].
    fn y_range(&self, index: usize, parts: usize, part: usize) -> (f64, f64) {
        split(
            self.lo[1],
            self.hi[1],
            self.cells * parts,
            index * parts + part,
        )
    }

    /// The first and last used cell index along x and y (the mask is not empty).
    fn used(&self) -> [(usize, usize); 2] {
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
fn split(lo: f64, hi: f64, count: usize, k: usize) -> (f64, f64) {
    let edge = |k: usize| {
        if k >= count {
            hi
        } else {
            lo + (hi - lo) * (k as f64 / count as f64)
        }
    };
    (edge(k), edge(k + 1))
}

/// The running minimum of `z - sqrt(q)` (m) over the cables, the top of the region: a square
/// root is taken only for a candidate that beats the minimum so far, which the comparison
/// `sqrt(q) > z - min` decides on squares.
struct LowestTop(f64);

impl LowestTop {
    fn new() -> Self {
        Self(f64::INFINITY)
    }

    /// Offers `z - sqrt(q)`, `q >= 0` (m^2).
    fn offer(&mut self, z: f64, q: f64) {
        let d = z - self.0;
        if d < 0.0 || q > d * d {
            self.0 = self.0.min(z - q.sqrt());
        }
    }
}

/// The running maximum of `z - sqrt(p)` (m), the bottom of the region; a negative `p` (the
/// shell has no point here) makes it infinite.
struct HighestBottom(f64);

impl HighestBottom {
    fn new() -> Self {
        Self(f64::NEG_INFINITY)
    }

    /// Offers `z - sqrt(p)` (m^2 for `p`).
    fn offer(&mut self, z: f64, p: f64) {
        if p < 0.0 {
            self.0 = f64::INFINITY;
            return;
        }
        let d = z - self.0;
        if d > 0.0 && p < d * d {
            self.0 = self.0.max(z - p.sqrt());
        }
    }
}
