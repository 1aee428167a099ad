//! The kinematic sensitivity index (THEORY.md eq. 10): the largest first-order position error
//! that bounded errors of a set of parameters can cause.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::sensitivity::geometry::SensitivityGeometry;
use crate::sensitivity::jacobian::FirstOrder;
use crate::sensitivity::numerics::{binary_scale, symmetric_eigen};
use crate::sensitivity::parameters::{COMPONENTS, Norm, PER_CABLE, ParameterSet};
use crate::sensitivity::zonotope::zonotope_max_norm;

/// The sensitivity index at `position` (m) to unit errors of the parameters in `set`:
/// `sigma = max_{|dp_S|_C <= 1} |J_S dp_S|_2` (eq. 10), in metres of position per metre of
/// parameter error, `J_S` the columns of [`crate::sensitivity::Jacobians::j`] in `set`.
///
/// - [`Norm::Infinity`] (the paper's): `max over s in {-1, 1}^|S| of |J_S s|_2`, exactly, by
///   [`zonotope_max_norm`] on the columns of `J_S` (eqs. 11-12 read as the vertices of the
///   image of the box of errors).
/// - [`Norm::Two`]: the largest singular value of `J_S`.
///
/// `f64::INFINITY` where the Jacobian is singular. Fails as
/// [`crate::sensitivity::jacobians`] does, and with [`Error::NoPulleys`] for
/// [`ParameterSet::PulleyRadius`] on a robot without pulleys.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::{Norm, ParameterSet, sensitivity};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let p = Vector3::new(0.0, 0.0, -2.0);
/// // At the centre, equal length errors move the end effector straight up or down by
/// // l / |z| per metre: sqrt(29) / 2.
/// let sigma = sensitivity(&robot, &p, ParameterSet::Lengths, Norm::Infinity)?;
/// assert!((sigma - 29f64.sqrt() / 2.0).abs() < 1e-12);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn sensitivity(
    robot: &Robot,
    position: &Vector3<f64>,
    set: ParameterSet,
    norm: Norm,
) -> Result<f64> {
    set.check_for(robot)?;
    let geometry = SensitivityGeometry::new(robot);
    Ok(index(
        &FirstOrder::at(&geometry, position)?,
        set,
        norm,
        None,
    ))
}

/// The worst-case position error (m) at `position` (m) when every parameter in `set` is off by
/// at most its bound: the index of `J_S D`, `D = diag(bounds)` restricted to `set`.
///
/// `bounds` (m) holds one bound per parameter, all 4n in the order of eq. 9
/// (`x1, y1, z1, l1, ..., xn, yn, zn, ln`), then for a robot with pulleys optionally (for
/// [`ParameterSet::PulleyRadius`] necessarily) those of the n pulley radii `r1, ..., rn`; those
/// outside `set` are checked but not used. With [`Norm::Infinity`] this is the guaranteed
/// first-order error bound for independent errors within `+-bounds`. `f64::INFINITY` where
/// the Jacobian is singular.
///
/// Fails on a wrong number of bounds, a negative or non-finite bound (naming the parameter),
/// a set the robot does not have (as [`sensitivity`]), or a position
/// [`crate::sensitivity::jacobians`] rejects.
///
/// # Example
///
/// ```
/// use dscr::sensitivity::{Norm, ParameterSet, worst_case_error};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// // Anchors surveyed to 5 cm, encoders to 1 mm.
/// let bounds: Vec<f64> = (0..16).map(|k| if k % 4 == 3 { 0.001 } else { 0.05 }).collect();
/// let error = worst_case_error(&robot, &Vector3::new(1.0, 0.5, -2.0), ParameterSet::All, &bounds, Norm::Infinity)?;
/// assert!(error > 0.05 && error < 1.0);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn worst_case_error(
    robot: &Robot,
    position: &Vector3<f64>,
    set: ParameterSet,
    bounds: &[f64],
    norm: Norm,
) -> Result<f64> {
    set.check_for(robot)?;
    check_bounds(bounds, robot, set)?;
    let geometry = SensitivityGeometry::new(robot);
    Ok(index(
        &FirstOrder::at(&geometry, position)?,
        set,
        norm,
        Some(bounds),
    ))
}

/// The index of `J_S` (or `J_S D` with `bounds`), `f64::INFINITY` when singular.
pub(crate) fn index(
    first_order: &FirstOrder,
    set: ParameterSet,
    norm: Norm,
    bounds: Option<&[f64]>,
) -> f64 {
    if first_order.singular {
        return f64::INFINITY;
    }
    let n = first_order.cable_count();
    let generators: Vec<Vector3<f64>> = match bounds {
        None => first_order
            .columns()
            .enumerate()
            .filter(|(parameter, _)| set.covers(*parameter, n))
            .map(|(_, column)| column)
            .collect(),
        Some(bounds) => first_order
            .columns()
            .zip(bounds)
            .enumerate()
            .filter(|(parameter, _)| set.covers(*parameter, n))
            .map(|(_, (column, bound))| column * *bound)
            .collect(),
    };
    match norm {
        Norm::Infinity => zonotope_max_norm(&generators),
        Norm::Two => largest_singular_value(&generators),
    }
}

/// Largest singular value of the 3 x m matrix with these columns: the square root of the
/// largest eigenvalue of the 3 x 3 `G G^T`, accurate to round-off relative to itself.
fn largest_singular_value(columns: &[Vector3<f64>]) -> f64 {
    let largest = columns.iter().map(|g| g.amax()).fold(0.0, f64::max);
    if !(largest > 0.0 && largest.is_finite()) {
        return if largest == 0.0 { 0.0 } else { f64::INFINITY };
    }
    let scale = binary_scale(largest);
    let outer: Matrix3<f64> = columns
        .iter()
        .map(|g| g / scale)
        .map(|g| g * g.transpose())
        .sum();
    // The Frobenius norm bounds the largest singular value; it is only the fallback for a
    // decomposition that cannot fail on this finite matrix.
    let largest_eigenvalue =
        symmetric_eigen(outer).map_or(outer.norm(), |eigen| eigen.eigenvalues.max());
    largest_eigenvalue.max(0.0).sqrt() * scale
}

/// Checks `bounds` (m) for `set` on `robot`: 4n of them, or 5n with the pulley radii (which
/// [`ParameterSet::PulleyRadius`] needs), each finite and >= 0.
fn check_bounds(bounds: &[f64], robot: &Robot, set: ParameterSet) -> Result<()> {
    let geometric = PER_CABLE * robot.cable_count();
    let with_radii = geometric + robot.cable_count();
    let count_ok = if set == ParameterSet::PulleyRadius {
        bounds.len() == with_radii
    } else {
        bounds.len() == geometric || (robot.has_pulleys() && bounds.len() == with_radii)
    };
    if !count_ok {
        let radii = set == ParameterSet::PulleyRadius;
        return Err(Error::BoundCount {
            expected: if radii { with_radii } else { geometric },
            found: bounds.len(),
            radii,
        });
    }
    let component = |k: usize| match COMPONENTS.get(k % PER_CABLE) {
        Some(&c) if k < geometric => (k / PER_CABLE + 1, c),
        _ => (k.saturating_sub(geometric) + 1, "r"),
    };
    match bounds
        .iter()
        .enumerate()
        .find(|(_, b)| !(b.is_finite() && **b >= 0.0))
    {
        Some((k, &value)) => {
            let (cable, component) = component(k);
            Err(Error::InvalidBound {
                cable,
                component,
                value,
            })
        }
        None => Ok(()),
    }
}
