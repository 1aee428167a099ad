//! `geometric`: the centroid of the intersection of the cables' shells (the paper's
//! Section IV-B, THEORY.md "Geometrical method").

use std::sync::OnceLock;

use nalgebra::Vector3;

use crate::admissible::AnchorPlane;
use crate::error::{Error, Result};
use crate::fk::geometry::{CableGeometry, PlaneCeiling};
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::nonlinear::Nonlinear;
use crate::fk::options::FkOptions;
use crate::fk::solution::{FeasibleRegion, FkSolution, Warning, Warnings};
use crate::robot::Robot;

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
/// doubles from one to the next, up to [`Geometric::FINEST_GRID`] points per axis.
const FIRST_SUBDIVISION: usize = 1;
const LAST_SUBDIVISION: usize = 256;
/// From this subdivision on (a 1024 x 1024 grid), a level that does not halve the error
/// estimate of two levels before ends the refinement, not converged.
const STALL_SUBDIVISION: usize = 32;

/// Midpoints of a line taken at once: buffers of this size stay on the stack at any
/// resolution.
const CHUNK: usize = 256;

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
///    are taken by the midpoint rule on the cells that may hold points, evaluating in each
///    cell only the cables that may give its bottom or top there (interval bounds again), the
///    resolution doubling (up to [`Geometric::FINEST_GRID`] points per axis) until an
///    estimate of the centroid's remaining error from its last three moves is below the
///    tolerance;
/// 3. the cells' bounds give a guaranteed bounding box and a guaranteed bound on the distance
///    from the estimate to any point of the region ([`FeasibleRegion`]).
///
/// With a home pose in the robot (paper Fig. 6) the offset from the home readings' centroid
/// to the home position is added to every estimate, unless turned off.
///
/// A solve allocates nothing: the grid is a bit mask on the stack, and a line of midpoints is
/// taken in pieces of fixed size.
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
    /// The anchors' best-fit plane when it is vertical and every anchor lies within `R` of
    /// it: the region is then (nearly) symmetric about it and may hold a pose and its mirror
    /// image.
    vertical_plane: Option<AnchorPlane>,
    /// The least-squares fit that says why a region is empty.
    fit: Option<Nonlinear>,
    /// See [`Shells::lowest_below_highest`].
    lowest_below_highest: Option<f64>,
}

/// The home pose and, once first needed, the offset from its readings' centroid to its
/// position.
#[derive(Debug, Clone)]
struct HomeMapping {
    /// Home position (m, robot frame).
    position: Vector3<f64>,
    /// Readings at home (m).
    readings: Vec<f64>,
    /// `position - centroid` (m), or why there is none; computed at the first use with the
    /// correction on, so that a solver with it off never integrates the home readings.
    offset: OnceLock<Result<Vector3<f64>>>,
}

/// The integrated region, relative to the geometry's origin.
#[derive(Debug, Clone)]
struct Integral {
    centroid: Vector3<f64>,
    volume: f64,
    grid: Grid,
    cells: FineCells,
    iterations: u32,
    /// Estimated bound on the centroid's distance from the exact one (m); infinite when no
    /// two levels found the region.
    error: f64,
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
    /// The tilted anchor plane raised by `R`, a ceiling on the region's top.
    ceiling: Option<PlaneCeiling>,
    /// Height of the lowest anchor (m, relative to the origin) when it is below the highest:
    /// the lowest cut `z <= z_i` of the lower half-shells that may hide admissible points.
    lowest_below_highest: Option<f64>,
}

/// Guaranteed bounds on the region over one (x, y) cell (m).
#[derive(Debug, Clone, Copy, Default)]
struct CellBounds {
    bottom: f64,
    top: f64,
    /// Whether the top may be an anchor's own height below the highest anchor: the cut
    /// `z <= z_i` of the lower half-shells, above which the end effector could still hang.
    cut: bool,
}

/// What the integration and the bounds need of a possibly non-empty cell of the fine grid.
#[derive(Debug, Clone, Copy, Default)]
struct FineCell {
    bounds: CellBounds,
    deciding: Deciding,
}

/// The fine grid's cells by row (`[j][i]` is cell `(i, j)`); only those of the grid's mask
/// are filled in.
type FineCells = [[FineCell; FINE_CELLS]; FINE_CELLS];

impl Geometric {
    /// Default [`with_tolerance`](Self::with_tolerance) (m): 0.1 mm.
    pub const DEFAULT_TOLERANCE: f64 = 1e-4;

    /// The smallest [`with_tolerance`](Self::with_tolerance) accepted, as a fraction of `R`:
    /// the integration error scales with the region, which scales with `R`. On the built-in
    /// robot (`R` = 0.25 m, so 0.25 um) all but about one pose in a hundred reach it within
    /// [`FINEST_GRID`](Self::FINEST_GRID), in about 0.1 s; a solution that does not is not
    /// converged, and [`FeasibleRegion::centroid_error`] gives the accuracy reached.
    pub const MIN_TOLERANCE_PER_RADIUS: f64 = 1e-6;

    /// Midpoints per axis of the finest integration grid over the region's (x, y) box.
    pub const FINEST_GRID: usize = FINE_CELLS * LAST_SUBDIVISION;

    /// The solver for `robot` with the robot's own options (its anchor radius is `R`).
    pub fn new(robot: &Robot) -> Result<Self> {
        Self::with_options(robot, FkOptions::for_robot(robot))
    }

    /// The solver for `robot` with `options`; `R` is [`FkOptions::anchor_radius`] (m), which
    /// must be > 0. When the robot has a home pose the correction is on; it is computed at its
    /// first use ([`home_offset`](Self::home_offset) or the first solve), never with the
    /// correction off. Home readings out of range (NaN, negative, beyond
    /// [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE)) fail here.
    pub fn with_options(robot: &Robot, options: FkOptions) -> Result<Self> {
        let radius = options.anchor_radius();
        if !(radius > 0.0) {
            return Err(Error::GeometricNeedsAnchorRadius {
                anchor_radius: radius,
            });
        }
        let geometry = CableGeometry::new(robot, options);
        // Home readings no cable can have are a bad robot file, correction or not; whether
        // they can be mapped is asked only when the correction is used.
        if let Some(home) = robot.home() {
            geometry.check(&home.cable_lengths)?;
        }
        if let Some(workspace) = robot.workspace()
            && geometry.region.is_printer_style()
        {
            let (cable, lowest) = robot.anchors().enumerate().map(|(i, a)| (i + 1, a.z)).fold(
                (1, f64::INFINITY),
                |low, c| if c.1 < low.1 { c } else { low },
            );
            return Err(Error::GeometricAboveAnchors {
                top: workspace.max.z,
                lowest,
                cable,
            });
        }
        let plane = AnchorPlane::fit(&geometry.anchors);
        let vertical_plane = (plane.is_vertical() && plane.deviation <= radius).then_some(plane);
        let heights = geometry.anchors.iter().map(|a| a.z);
        let lowest = heights.clone().fold(f64::INFINITY, f64::min);
        let highest = heights.fold(f64::NEG_INFINITY, f64::max);
        let lowest_below_highest = (lowest < highest - 1e-9 * geometry.span()).then_some(lowest);
        Ok(Self {
            lowest_below_highest,
            vertical_plane,
            fit: Nonlinear::with_options(robot, options).ok(),
            geometry,
            radius,
            tolerance: Self::DEFAULT_TOLERANCE,
            home: robot.home().map(|h| HomeMapping {
                position: h.position,
                readings: h.cable_lengths.clone(),
                offset: OnceLock::new(),
            }),
            home_correction: true,
        })
    }

    /// The same solver with the centroid computed to `tolerance` (m; default
    /// [`DEFAULT_TOLERANCE`](Self::DEFAULT_TOLERANCE), at least
    /// [`min_tolerance`](Self::min_tolerance)): the resolution doubles until the estimated
    /// distance from the exact centroid is below it (see [`FeasibleRegion::centroid_error`]).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return Err(Error::NonPositiveSetting {
                key: "tolerance",
                value: tolerance,
            });
        }
        let smallest = self.min_tolerance();
        if tolerance < smallest {
            return Err(Error::GeometricToleranceTooSmall {
                tolerance,
                smallest,
                anchor_radius: self.radius,
                points: Self::FINEST_GRID,
            });
        }
        self.tolerance = tolerance;
        // The home centroid is computed to the tolerance in use.
        if let Some(home) = &mut self.home {
            home.offset = OnceLock::new();
        }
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

    /// The smallest tolerance [`with_tolerance`](Self::with_tolerance) accepts (m):
    /// [`MIN_TOLERANCE_PER_RADIUS`](Self::MIN_TOLERANCE_PER_RADIUS) times `R`.
    pub fn min_tolerance(&self) -> f64 {
        Self::MIN_TOLERANCE_PER_RADIUS * self.radius
    }

    /// The offset added to every centroid (m): home position minus the centroid of the home
    /// readings, or zero without a home pose or with the correction off. The first call with
    /// the correction on computes it; when no point lies in every shell of the home lengths,
    /// this and every solve fail with [`Error::EmptyHomeIntersection`].
    pub fn home_offset(&self) -> Result<Vector3<f64>> {
        match &self.home {
            Some(home) if self.home_correction => {
                home.offset.get_or_init(|| self.map_home(home)).clone()
            }
            _ => Ok(Vector3::zeros()),
        }
    }

    /// Whether `point` (m) lies in the region for `readings` (m): in every cable's lower
    /// half-shell (within `R` of the offset-corrected length from the nominal anchor, and not
    /// above the anchor) and, for anchors in a tilted plane, at most `R` above the highest
    /// anchor along the plane's upward normal (no true anchor within `R` of the nominal ones
    /// could hold it higher).
    pub fn contains(&self, readings: &[f64], point: &Vector3<f64>) -> Result<bool> {
        self.geometry.check(readings)?;
        crate::robot::check_position("point", point)?;
        let p = point - self.geometry.origin;
        Ok(self.geometry.in_lower_shells(&p, readings, self.radius))
    }

    /// Why no point lies in the region for checked `readings`: the best fit of the readings
    /// anywhere is either within `R` of every reading but above an anchor (the region lies
    /// outside the half-space searched), or some reading is off by more than `R`.
    fn empty(&self, readings: &[f64]) -> Error {
        let g = &self.geometry;
        let Some((p, cable, residual)) = self.fit.as_ref().and_then(|f| f.best_fit(readings))
        else {
            return Error::EmptyIntersection {
                anchor_radius: self.radius,
            };
        };
        let relative = p - g.origin;
        let slack = 1e-9 * g.span();
        let lowest_below = g
            .anchors
            .iter()
            .enumerate()
            .filter(|(_, a)| relative.z > a.z + slack)
            .min_by(|(_, a), (_, b)| a.z.total_cmp(&b.z));
        match lowest_below {
            Some((i, a)) if residual <= self.radius * (1.0 + 1e-9) => Error::RegionAboveAnchors {
                anchor_radius: self.radius,
                position: p.into(),
                cable: i + 1,
                anchor_z: a.z + g.origin.z,
            },
            _ => Error::ShellsDoNotMeet {
                anchor_radius: self.radius,
                cable,
                residual,
            },
        }
    }

    /// The offset from the centroid of `home`'s readings to its position (m).
    fn map_home(&self, home: &HomeMapping) -> Result<Vector3<f64>> {
        let integral = self.integrate(&home.readings).map_err(|e| match e {
            Error::EmptyIntersection { anchor_radius }
            | Error::ShellsDoNotMeet { anchor_radius, .. }
            | Error::RegionAboveAnchors { anchor_radius, .. } => Error::EmptyHomeIntersection {
                position: home.position.into(),
                anchor_radius,
            },
            other => other,
        })?;
        Ok(home.position - (integral.centroid + self.geometry.origin))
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
            ceiling: g.plane_ceiling(self.radius),
            lowest_below_highest: self.lowest_below_highest,
        }
    }

    /// The region's centroid and volume for `readings`, relative to the origin.
    fn integrate(&self, readings: &[f64]) -> Result<Integral> {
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

impl ForwardKinematics for Geometric {
    fn method(&self) -> Method {
        Method::Geometric
    }

    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        let home_offset = self.home_offset()?;
        let integral = self.integrate(readings)?;
        let shells = self.shells(readings);
        let position = integral.centroid + home_offset;
        let Some((min, max, max_distance)) =
            shells.bounds(&integral.grid, &integral.cells, &position)
        else {
            return Err(self.empty(readings));
        };
        // The estimate and the exact centroid both lie in the guaranteed box (the estimate at
        // its centre when no midpoint found the region): a bound whatever the estimate says.
        let within_box = if integral.volume > 0.0 { 1.0 } else { 0.5 } * (max - min).norm();
        let g = &self.geometry;
        let n = g.cable_count();
        // Shells about anchors in (or within R of) a vertical plane are symmetric about it, and
        // both sides are admissible: a region that reaches more than R to both sides of the
        // plane may hold a pose and its mirror image, with the centroid between them. (A tilted
        // plane's upper side is cut off by the plane's ceiling.)
        let mirror = self.vertical_plane.is_some_and(|plane| {
            let (low, high) = height_range(&integral.grid, &integral.cells, &plane);
            low < -self.radius && high > self.radius
        });
        let mut truncated = false;
        for_each_bounded_cell(&integral.grid, &integral.cells, |_, b| truncated |= b.cut);
        let solution = g.finish(
            Method::Geometric.name(),
            &position,
            readings,
            n,
            integral.iterations,
            integral.converged,
            Warnings::NONE
                .with_if(Warning::AmbiguousMirror, mirror)
                .with_if(Warning::TruncatedRegion, truncated),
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
                centroid_error: integral.error.min(within_box),
                tolerance: self.tolerance,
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
            let (near_sq, far_sq) = horizontal_distances_sq(a, [x0, x1, y0, y1]);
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
        let mut top = top.0 + MARGIN * self.scale;
        if let Some(ceiling) = &self.ceiling {
            let (_, highest, magnitude) = ceiling.range([x0, x1, y0, y1]);
            top = top.min(highest + MARGIN * magnitude);
        }
        // Every shell's top is at most its anchor's height, so a top bound that reaches an
        // anchor's height is that anchor's cut.
        let cut = self
            .lowest_below_highest
            .is_some_and(|lowest| top + 2.0 * MARGIN * self.scale >= lowest);
        (top >= bottom).then_some(CellBounds { bottom, top, cut })
    }

    /// The cables that may give the bottom and the top of the region somewhere in the cell
    /// `[x0, x1] x [y0, y1]` (m), as bit masks ([`Deciding`]). Each shell's bottom
    /// `z_i - b_i` and top `z_i - a_i` rise with the horizontal distance to its anchor, so
    /// their ranges over the cell follow from the nearest and farthest distances, and a cable
    /// whose bottom is below another's everywhere in the cell (or whose top is above) cannot
    /// decide there.
    fn deciding(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> Deciding {
        let slack = MARGIN * self.scale;
        let distances = |a: &Vector3<f64>| horizontal_distances_sq(a, [x0, x1, y0, y1]);
        // The highest of the cables' lowest bottoms and the lowest of their highest tops.
        let (mut floor, mut ceiling) = (f64::NEG_INFINITY, f64::INFINITY);
        for (a, outer, inner) in self.cables() {
            let (near_sq, far_sq) = distances(a);
            floor = floor.max(a.z - (outer * outer - near_sq).max(0.0).sqrt());
            ceiling = ceiling.min(a.z - (inner * inner - far_sq).max(0.0).sqrt());
        }
        // The plane's ceiling lowers the region's top where it is below the shells' tops, and
        // decides it where it can reach below them.
        let plane = self.ceiling.map(|c| c.range([x0, x1, y0, y1]));
        if let Some((_, highest, _)) = plane {
            ceiling = ceiling.min(highest);
        }
        let mut deciding = Deciding {
            plane: plane.is_some_and(|(lowest, _, magnitude)| {
                lowest <= ceiling + slack + MARGIN * magnitude
            }),
            ..Deciding::default()
        };
        for (k, (a, outer, inner)) in self.cables().enumerate().take(Deciding::CABLES) {
            let (near_sq, far_sq) = distances(a);
            // The cable's highest bottom `z - sqrt(q)` reaches the floor when
            // `sqrt(q) <= z - floor`, its lowest top `z - sqrt(p)` the ceiling when
            // `sqrt(p) >= z - ceiling`: decided on squares. Beyond the outer sphere's reach
            // (`q < 0`) the bottom is infinite: it always decides.
            let q = outer * outer - far_sq;
            let reach = a.z - floor + slack;
            if q < 0.0 || (reach >= 0.0 && q <= reach * reach) {
                deciding.bottom |= 1 << k;
            }
            let p = (inner * inner - near_sq).max(0.0);
            let depth = a.z - ceiling - slack;
            if depth <= 0.0 || p >= depth * depth {
                deciding.top |= 1 << k;
            }
        }
        deciding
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
    /// testing only the parts of its possibly non-empty cells, and their bounds and deciding
    /// cables; `None` when they are all certainly empty.
    fn refine(&self, coarse: &Grid) -> Option<(Grid, FineCells)> {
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
    fn zoom(&self) -> Option<(Grid, FineCells, u32)> {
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

    /// Centroid (m, relative to the origin) and volume (m^3) by the midpoint rule with
    /// `subdivision` points per axis in each possibly non-empty cell of `grid`, evaluating in
    /// each cell only the cables its [`FineCell::deciding`] says may decide there.
    fn moments(&self, grid: &Grid, cells: &FineCells, subdivision: usize) -> (Vector3<f64>, f64) {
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

    /// The guaranteed bounding box (m, relative to the origin) and a guaranteed bound on the
    /// distance (m) from `position` (relative to the origin) to any point of the region.
    fn bounds(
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

/// The squared nearest and farthest horizontal distances (m^2) from the anchor `a` to the
/// cell `[x0, x1] x [y0, y1]` (m).
fn horizontal_distances_sq(a: &Vector3<f64>, [x0, x1, y0, y1]: [f64; 4]) -> (f64, f64) {
    let near_x = (x0 - a.x).max(a.x - x1).max(0.0);
    let near_y = (y0 - a.y).max(a.y - y1).max(0.0);
    let far_x = (a.x - x0).abs().max((x1 - a.x).abs());
    let far_y = (a.y - y0).abs().max((y1 - a.y).abs());
    (
        near_x * near_x + near_y * near_y,
        far_x * far_x + far_y * far_y,
    )
}

/// Calls `f` with the rectangle and bounds of every possibly non-empty cell of `grid`.
fn for_each_bounded_cell(grid: &Grid, cells: &FineCells, mut f: impl FnMut([f64; 4], CellBounds)) {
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
fn height_range(grid: &Grid, cells: &FineCells, plane: &AnchorPlane) -> (f64, f64) {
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
fn bounding_box(grid: &Grid, cells: &FineCells) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let mut min = Vector3::repeat(f64::INFINITY);
    let mut max = Vector3::repeat(f64::NEG_INFINITY);
    for_each_bounded_cell(grid, cells, |[x0, x1, y0, y1], b| {
        min = min.inf(&Vector3::new(x0, y0, b.bottom));
        max = max.sup(&Vector3::new(x1, y1, b.top));
    });
    (min.x <= max.x).then_some((min, max))
}

/// Buffers for up to `CHUNK` midpoints of one line of constant y.
struct Line {
    xs: [f64; CHUNK],
    bottom: [f64; CHUNK],
    top: [f64; CHUNK],
}

impl Line {
    /// Sums over the `count` points `(x0 + xs[k], y)` (m), `k < count`, of the region's
    /// height, of the height times `xs[k]` and of the height times the middle height above
    /// `reference` (the first moment in z), with only the `deciding` cables: one loop per
    /// cable over the whole piece, which the compiler turns into vector instructions.
    fn sums(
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
fn add_moments([v, mx, mz]: [&mut f64; 3], x: f64, b: f64, t: f64, reference: f64) {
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

/// The cables that may give the region's bottom and top in a cell: bit `k` of `bottom` and
/// `top` for cable `k` (from 0); cables from the 33rd on always count. `plane`: whether the
/// anchor plane's ceiling may give the top.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Deciding {
    bottom: u32,
    top: u32,
    plane: bool,
}

impl Deciding {
    /// Cables with a bit of their own.
    const CABLES: usize = u32::BITS as usize;

    fn bottom_of(self, cable: usize) -> bool {
        cable >= Self::CABLES || self.bottom >> cable & 1 != 0
    }

    fn top_of(self, cable: usize) -> bool {
        cable >= Self::CABLES || self.top >> cable & 1 != 0
    }
}

/// Cells `first..end` of a row, all possibly non-empty and with the same deciding cables.
#[derive(Debug, Clone, Copy, Default)]
struct Run {
    first: usize,
    end: usize,
    deciding: Deciding,
}

/// The runs of the set bits of `row` whose `cells` have the same deciding cables, and how
/// many there are.
fn runs(row: u32, cells: &[FineCell; FINE_CELLS]) -> ([Run; FINE_CELLS], usize) {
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
/// to R, at tolerances of 1 mm, 0.1 mm and 10 um (and 1 um on 4,500 of them), the error
/// stayed below 0.46 of the tolerance; the rule "the last move is below the tolerance" missed
/// it on 12 to 33 of 4,500 poses at 0.1 mm to 1 um, by up to 5 times.
fn error_estimate(moves: [Option<f64>; 3]) -> f64 {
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
