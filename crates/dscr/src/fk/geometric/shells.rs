//! The cables' shells for one set of readings, and guaranteed bounds on the region's
//! bottom and top over an (x, y) cell, with the cables that can decide them there.

use nalgebra::Vector3;

use super::solver::*;
use crate::fk::geometry::{CableGeometry, PlaneCeiling};

/// Relative round-off allowance of the guaranteed bounds: a few hundred times what the few
/// operations behind each bound can lose.
pub(super) const MARGIN: f64 = 64.0 * f64::EPSILON;

/// The shells of one set of lengths.
pub(super) struct Shells<'a> {
    pub(super) geometry: &'a CableGeometry,
    pub(super) readings: &'a [f64],
    pub(super) radius: f64,
    /// A bound on the magnitude of every coordinate, length and distance involved (m), for the
    /// round-off allowances.
    pub(super) scale: f64,
    /// The tilted anchor plane raised by `R`, a ceiling on the region's top.
    pub(super) ceiling: Option<PlaneCeiling>,
    /// Height of the lowest anchor (m, relative to the origin) when it is below the highest:
    /// the lowest cut `z <= z_i` of the lower half-shells that may hide admissible points.
    pub(super) lowest_below_highest: Option<f64>,
}

/// Guaranteed bounds on the region over one (x, y) cell (m).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct CellBounds {
    pub(super) bottom: f64,
    pub(super) top: f64,
    /// Whether the top may be an anchor's own height below the highest anchor: the cut
    /// `z <= z_i` of the lower half-shells, above which the end effector could still hang.
    pub(super) cut: bool,
}

impl Geometric {
    pub(super) fn shells<'a>(&'a self, readings: &'a [f64]) -> Shells<'a> {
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
}

impl Shells<'_> {
    /// Anchor (relative to the origin), outer radius `l + R` and inner radius
    /// `max(0, l - R)` (m) of every cable.
    pub(super) fn cables(&self) -> impl Iterator<Item = (&Vector3<f64>, f64, f64)> + '_ {
        let r = self.radius;
        self.geometry
            .anchors
            .iter()
            .zip(self.geometry.lengths(self.readings))
            .map(move |(a, l)| (a, l + r, (l - r).max(0.0)))
    }

    /// Guaranteed bounds on the bottom and top over the cell `[x0, x1] x [y0, y1]` (m), or
    /// `None` when the cell certainly holds no point of the region.
    pub(super) fn cell(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> Option<CellBounds> {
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
    pub(super) fn deciding(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> Deciding {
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
}

/// The squared nearest and farthest horizontal distances (m^2) from the anchor `a` to the
/// cell `[x0, x1] x [y0, y1]` (m).
pub(super) fn horizontal_distances_sq(a: &Vector3<f64>, [x0, x1, y0, y1]: [f64; 4]) -> (f64, f64) {
    let near_x = (x0 - a.x).max(a.x - x1).max(0.0);
    let near_y = (y0 - a.y).max(a.y - y1).max(0.0);
    let far_x = (a.x - x0).abs().max((x1 - a.x).abs());
    let far_y = (a.y - y0).abs().max((y1 - a.y).abs());
    (
        near_x * near_x + near_y * near_y,
        far_x * far_x + far_y * far_y,
    )
}

/// The cables that may give the region's bottom and top in a cell: bit `k` of `bottom` and
/// `top` for cable `k` (from 0); cables from the 33rd on always count. `plane`: whether the
/// anchor plane's ceiling may give the top.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Deciding {
    pub(super) bottom: u32,
    pub(super) top: u32,
    pub(super) plane: bool,
}

impl Deciding {
    /// Cables with a bit of their own.
    const CABLES: usize = u32::BITS as usize;

    pub(super) fn bottom_of(self, cable: usize) -> bool {
        cable >= Self::CABLES || self.bottom >> cable & 1 != 0
    }

    pub(super) fn top_of(self, cable: usize) -> bool {
        cable >= Self::CABLES || self.top >> cable & 1 != 0
    }
}

/// The running minimum of `z - sqrt(q)` (m) over the cables, the top of the region: a square
/// root is taken only for a candidate that beats the minimum so far, which the comparison
/// `sqrt(q) > z - min` decides on squares.
pub(super) struct LowestTop(pub(super) f64);

impl LowestTop {
    pub(super) fn new() -> Self {
        Self(f64::INFINITY)
    }

    /// Offers `z - sqrt(q)`, `q >= 0` (m^2).
    pub(super) fn offer(&mut self, z: f64, q: f64) {
        let d = z - self.0;
        if d < 0.0 || q > d * d {
            self.0 = self.0.min(z - q.sqrt());
        }
    }
}

/// The running maximum of `z - sqrt(p)` (m), the bottom of the region; a negative `p` (the
/// shell has no point here) makes it infinite.
pub(super) struct HighestBottom(pub(super) f64);

impl HighestBottom {
    pub(super) fn new() -> Self {
        Self(f64::NEG_INFINITY)
    }

    /// Offers `z - sqrt(p)` (m^2 for `p`).
    pub(super) fn offer(&mut self, z: f64, p: f64) {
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
