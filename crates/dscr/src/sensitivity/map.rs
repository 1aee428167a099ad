//! The sensitivity index on a grid of positions, in parallel.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::sensitivity::geometry::SensitivityGeometry;
use crate::sensitivity::index::index;
use crate::sensitivity::jacobian::FirstOrder;
use crate::sensitivity::parameters::{Norm, ParameterSet};

/// The sensitivity index (see [`crate::sensitivity::sensitivity`]) on the grid `xs x ys x
/// heights` (m).
///
/// Serialised with its fields as named here (the index's infinities as `null` in JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensitivityMap {
    /// The parameters the index covers.
    pub set: ParameterSet,
    /// The norm on the parameter errors.
    pub norm: Norm,
    /// Grid x coordinates (m).
    pub xs: Vec<f64>,
    /// Grid y coordinates (m).
    pub ys: Vec<f64>,
    /// Grid heights, z coordinates (m).
    pub heights: Vec<f64>,
    /// The index (m per m of parameter error), row-major `[height][iy][ix]`: value
    /// `(h * ys.len() + iy) * xs.len() + ix`. `f64::INFINITY` where it is unbounded or
    /// undefined: the Jacobian singular, the point at an anchor, or (for tilted anchor
    /// layouts, at a height that cuts their plane) the point not below the anchors.
    pub values: Vec<f64>,
}

impl SensitivityMap {
    /// The index at `xs[ix]`, `ys[iy]`, `heights[height]`; `None` outside the grid.
    pub fn get(&self, height: usize, iy: usize, ix: usize) -> Option<f64> {
        if height >= self.heights.len() || iy >= self.ys.len() || ix >= self.xs.len() {
            return None;
        }
        self.values
            .get((height * self.ys.len() + iy) * self.xs.len() + ix)
            .copied()
    }

    /// The index (m per m) at the height `heights[height]`, row-major `[iy][ix]`; empty
    /// outside the grid.
    pub fn at_height(&self, height: usize) -> &[f64] {
        let cells = self.xs.len() * self.ys.len();
        self.values
            .get(height * cells..(height + 1) * cells)
            .unwrap_or(&[])
    }

    /// The smallest, median (the upper of the middle two for an even count) and largest index
    /// (m per m) at the height `heights[height]`; NaN outside the grid.
    pub fn height_stats(&self, height: usize) -> [f64; 3] {
        let mut values = self.at_height(height).to_vec();
        values.sort_by(f64::total_cmp);
        let at = |k: Option<usize>| k.and_then(|k| values.get(k)).copied().unwrap_or(f64::NAN);
        [
            at(Some(0)),
            at(Some(values.len() / 2)),
            at(values.len().checked_sub(1)),
        ]
    }
}

/// The index of `set` with `norm` (THEORY.md eq. 10, m per m of parameter error) at every
/// point of `xs x ys x heights` (m), in parallel: the paper's sensitivity maps.
///
/// Calls `progress(k)` each time `k` more points are done (one call per row of `xs.len()`
/// points, from whichever thread finished it), so the calls sum to the grid size.
///
/// Fails when a coordinate is not finite, no point of the grid at some height is below the
/// anchors (for the built-in robot: a height `>= 0`), or the robot lacks the set (the pulley
/// radii of a robot without pulleys). Points where the index is undefined (exactly at an
/// anchor, on a pulley's swivel axis or within its circle) or unbounded get `f64::INFINITY`.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::{Norm, ParameterSet, sensitivity_map};
///
/// let robot = dscr::robots::aras_cam();
/// let xs = [-2.0, 0.0, 2.0];
/// let ys = [-1.0, 1.0];
/// let map = sensitivity_map(&robot, ParameterSet::AnchorX, Norm::Infinity, &xs, &ys, &[-1.0, -2.0], &|_| {})?;
/// assert_eq!(map.values.len(), 12);
/// // Higher up, the same anchor error moves the end effector further.
/// assert!(map.get(0, 1, 1) > map.get(1, 1, 1));
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn sensitivity_map(
    robot: &Robot,
    set: ParameterSet,
    norm: Norm,
    xs: &[f64],
    ys: &[f64],
    heights: &[f64],
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SensitivityMap> {
    for (axis, values) in [("xs", xs), ("ys", ys), ("heights", heights)] {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFiniteGrid { axis, index, value });
        }
    }
    set.check_for(robot)?;
    let geometry = SensitivityGeometry::new(robot);
    if !xs.is_empty() && !ys.is_empty() {
        let any_below = |z: f64| {
            ys.iter().any(|&y| {
                xs.iter()
                    .any(|&x| geometry.is_below(&Vector3::new(x, y, z)))
            })
        };
        if let Some(&height) = heights.iter().find(|&&z| !any_below(z)) {
            return Err(Error::HeightNotBelowAnchors { height });
        }
    }
    // One row of the map per (height, y), height by height.
    let row_coordinates: Vec<(f64, f64)> = heights
        .iter()
        .flat_map(|&z| ys.iter().map(move |&y| (z, y)))
        .collect();
    let rows: Vec<Vec<f64>> = row_coordinates
        .into_par_iter()
        .map(|(z, y)| {
            let values: Vec<f64> = xs
                .iter()
                .map(|&x| {
                    FirstOrder::at(&geometry, &Vector3::new(x, y, z))
                        .map_or(f64::INFINITY, |first_order| {
                            index(&first_order, set, norm, None)
                        })
                })
                .collect();
            if !values.is_empty() {
                progress(values.len());
            }
            values
        })
        .collect();
    Ok(SensitivityMap {
        set,
        norm,
        xs: xs.to_vec(),
        ys: ys.to_vec(),
        heights: heights.to_vec(),
        values: rows.concat(),
    })
}
