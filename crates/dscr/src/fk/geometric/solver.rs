//! The [`Geometric`] solver: its settings, the checks of its robot, and the solve that
//! puts the pieces of the sibling modules together.

use std::sync::OnceLock;

use nalgebra::Vector3;

use super::bounds::*;
use super::home::*;
use super::integration::*;
use super::zoom::*;
use crate::admissible::AnchorPlane;
use crate::error::{Error, Result};
use crate::fk::geometry::CableGeometry;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::nonlinear::Nonlinear;
use crate::fk::options::FkOptions;
use crate::fk::solution::{FeasibleRegion, FkSolution, Warning, Warnings};
use crate::robot::Robot;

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
    pub(super) geometry: CableGeometry,
    pub(super) radius: f64,
    pub(super) tolerance: f64,
    pub(super) home: Option<HomeMapping>,
    pub(super) home_correction: bool,
    /// The anchors' best-fit plane when it is vertical and every anchor lies within `R` of
    /// it: the region is then (nearly) symmetric about it and may hold a pose and its mirror
    /// image.
    pub(super) vertical_plane: Option<AnchorPlane>,
    /// The least-squares fit that says why a region is empty.
    pub(super) fit: Option<Nonlinear>,
    /// See [`Shells::lowest_below_highest`].
    pub(super) lowest_below_highest: Option<f64>,
}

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
    /// must be > 0, the centroid tolerance [`FkOptions::tolerance`] (m; see
    /// [`with_tolerance`](Self::with_tolerance)), and the home correction is on when the
    /// robot has a home pose and [`FkOptions::home_correction`] holds; it is computed at its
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
        let solver = Self {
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
            home_correction: options.home_correction(),
        };
        match options.tolerance() {
            Some(tolerance) => solver.with_tolerance(tolerance),
            None => Ok(solver),
        }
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

    /// Whether `point` (m) lies in the region for `readings` (m): in every cable's lower
    /// half-shell (within `R` of the offset-corrected length from the nominal anchor, and not
    /// above the anchor) and, for anchors in a tilted plane, at most `R` above the highest
    /// anchor along the plane's upward normal (no true anchor within `R` of the nominal ones
    /// could hold it higher). The shells are straight: with pulleys, pass
    /// [`Geometric::shell_readings`].
    pub fn contains(&self, readings: &[f64], point: &Vector3<f64>) -> Result<bool> {
        self.geometry.check(readings)?;
        crate::robot::check_position("point", point)?;
        let p = point - self.geometry.origin;
        Ok(self.geometry.in_lower_shells(&p, readings, self.radius))
    }

    /// Why no point lies in the region for checked `readings`: the best fit of the readings
    /// anywhere is either within `R` of every reading but above an anchor (the region lies
    /// outside the half-space searched), or some reading is off by more than `R`.
    pub(super) fn empty(&self, readings: &[f64]) -> Error {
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
}

impl ForwardKinematics for Geometric {
    fn method(&self) -> Method {
        Method::Geometric
    }

    /// With pulleys, the shells are straight shells about the anchors whose lengths are
    /// the readings' straight-cable equivalents (each reading less what its pulley adds to
    /// the straight distance), taken first at the nonlinear fit of the readings with the
    /// pulley model and then again at the centroid that gives (twice the straight cables'
    /// time; the second pass halves the distance to the pulley region's own centroid where
    /// the region is wide, 17 to 7.5 mm on one pose of the Monte Carlo test in
    /// `tests/winch.rs`); the solution carries
    /// [`Warning::StraightCableModel`] and [`FeasibleRegion::model_error`] bounds what the
    /// correction's variation over the region leaves out.
    fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
        let g = &self.geometry;
        if !g.has_pulleys() {
            return self.solve_shells(readings, readings);
        }
        g.check(readings)?;
        let Some((fit, _, _)) = self.fit.as_ref().and_then(|f| f.best_fit(readings)) else {
            return Err(self.empty(readings));
        };
        let mut corrected = vec![0.0; readings.len()];
        g.straight_equivalent(&(fit - g.origin), readings, &mut corrected);
        let first = self.solve_shells(&corrected, readings)?;
        let at = first.region.map_or(fit, |r| r.centroid);
        g.straight_equivalent(&(at - g.origin), readings, &mut corrected);
        let solution = self.solve_shells(&corrected, readings)?;
        let region = solution.region.map(|r| FeasibleRegion {
            model_error: g.pulley_variation(&(r.min - g.origin), &(r.max - g.origin)),
            ..r
        });
        let mut warnings = solution.warnings;
        warnings.insert(Warning::StraightCableModel);
        Ok(FkSolution {
            region,
            warnings,
            ..solution
        })
    }
}

impl Geometric {
    /// The readings (m) whose straight shells the method integrates, with pulleys corrected
    /// at `at` (m): each reading less what its pulley adds to the straight distance there
    /// (see [`Warning::StraightCableModel`]); the readings themselves without pulleys. For
    /// [`Geometric::section`] and [`Geometric::contains`] with pulleys, `at` the solution's
    /// region centroid. Fails on readings [`Geometric::contains`] rejects or a position that
    /// is not finite.
    pub fn shell_readings(&self, readings: &[f64], at: &Vector3<f64>) -> Result<Vec<f64>> {
        let g = &self.geometry;
        g.check(readings)?;
        crate::robot::check_position("position", at)?;
        let mut corrected = readings.to_vec();
        g.straight_equivalent(&(at - g.origin), readings, &mut corrected);
        Ok(corrected)
    }

    /// The solution from the shells of `shell_readings` (m), its diagnostics against
    /// `readings` (m) and the full cable model.
    fn solve_shells(&self, shell_readings: &[f64], readings: &[f64]) -> Result<FkSolution> {
        let home_offset = self.home_offset()?;
        let integral = self.integrate(shell_readings)?;
        let shells = self.shells(shell_readings);
        let position = integral.centroid + home_offset;
        let Some((min, max, max_distance)) =
            shells.bounds(&integral.grid, &integral.cells, &position)
        else {
            return Err(self.empty(shell_readings));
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
            Method::Geometric,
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
                model_error: 0.0,
            }),
            ..solution
        })
    }
}
