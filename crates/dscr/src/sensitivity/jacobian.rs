//! The Jacobians of the differentiated inverse kinematics (THEORY.md eqs. 5-9), with each
//! cable's model ([`crate::winch`]).
//!
//! Differentiating `|P - A_i|^2 = l_i^2` gives `(P - A_i) . dP = (P - A_i) . dA_i + l_i dl_i`,
//! stacked over the cables `Jx dP = Jp dp` (eq. 7), and for n >= 3 cables the least-squares
//! first-order position error `dP = J dp` with `J = Jx^+ Jp`, `Jx^+` the pseudo-inverse.
//!
//! Over a pulley the length's gradient is the unit vector `u_i` from the exit point `C_i` to
//! `P` (with respect to the anchor its negative, with respect to the pulley radius `r_i` the
//! path's `d_radius`), so the row of cable i is `w_i = P - C_i` (the straight part, of length
//! `f_i`): `w_i . dP = w_i . dA_i + f_i dl_i - f_i d_radius_i dr_i`. For a straight cable
//! `C_i = A_i` and `f_i = l_i`: the paper's equation, unchanged.
//!
//! `Jp` is block-diagonal, so column `4 i + k` of `J` is column i of `Jx^+` times the single
//! entry `v_i[k]` of `Jp`: the columns of a cable are parallel. The pseudo-inverse comes
//! from the singular value decomposition of `Jx` itself (the eigenvectors of `Jx^T Jx`, and
//! the singular values as the lengths `|Jx v|`, which stay accurate when the smallest one is
//! far below round-off of the Gram matrix), not from the normal equations, whose condition
//! is the square of `Jx`'s.

use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::error::Result;
use crate::robot::Robot;
use crate::sensitivity::geometry::SensitivityGeometry;
use crate::sensitivity::numerics::{binary_scale, symmetric_eigen};
use crate::sensitivity::parameters::PER_CABLE;

/// Smallest singular value of `Jx`, relative to its largest, below which `Jx` counts as
/// rank-deficient: the end effector is in a plane through all the anchors, to round-off.
const SINGULAR_TOLERANCE: f64 = 1e-12;

/// The Jacobians of `Jx dP = Jp dp` at one position (eq. 8) and `J = Jx^+ Jp` (eq. 7).
///
/// Parameters are ordered `x1, y1, z1, l1, ..., xn, yn, zn, ln` (eq. 9): nominal anchor
/// coordinates and cable lengths, then for a robot with pulleys the pulley radii
/// `r1, ..., rn` (zero columns for cables without one), all in metres, so `J` is
/// dimensionless (metres of position per metre of parameter error).
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobians {
    /// `Jx` (n x 3, m): row i is `(P - C_i)^T`, `C_i` the exit point (the anchor `A_i` for a
    /// straight cable).
    pub jx: DMatrix<f64>,
    /// `Jp` (n x 4n, or n x 5n with pulleys; m): block i (columns `4i .. 4i + 4`) is
    /// `v_i = [x - cx_i, y - cy_i, z - cz_i, f_i]` with `f_i = |P - C_i|` the straight part's
    /// length (for a straight cable `l_i = |P - A_i|`), and with pulleys column `4n + i` holds
    /// `-f_i d_radius_i`.
    pub jp: DMatrix<f64>,
    /// `J = Jx^+ Jp` (3 x 4n, or 3 x 5n with pulleys; dimensionless): `dP = J dp` to first
    /// order, the least-squares solution when n > 3. All zeros when [`Jacobians::singular`].
    ///
    /// For n > 3 this is the paper's unweighted least squares on the squared-length equations.
    /// It is the exact first-order move for consistent errors (lengths some pose of the
    /// perturbed robot has); for inconsistent ones [`crate::fk::Nonlinear`], which minimises
    /// the length residuals, responds with cable i weighted by `1 / l_i^2` instead, which
    /// agrees with `J` only where every cable has the same length.
    pub j: DMatrix<f64>,
    /// Whether `Jx` is rank-deficient to round-off (singular values below 1e-12 of the
    /// largest): the end effector is in a plane through every anchor, so some parameter error
    /// moves it without bound to first order and every index is `f64::INFINITY`. (Also set
    /// for a position so far away, beyond 1e308 m, that its distances overflow.)
    pub singular: bool,
}

/// The Jacobians at `position` (m) with the robot's nominal anchors and cable models.
///
/// Fails when `position` is not finite, is at an anchor (within 1e-9 of the span), is not
/// below the anchors (on or above their best-fit plane; for a vertical plane, in it), or has
/// no path over some cable's pulley (on its swivel axis, within its circle).
///
/// # Example
///
/// ```
/// use dscr::sensitivity::jacobians;
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let jacobians = jacobians(&robot, &Vector3::new(0.0, 0.0, -2.0))?;
/// assert_eq!(jacobians.j.shape(), (3, 16));
/// // Raising every anchor by 1 mm raises the end effector by 1 mm.
/// let dz: f64 = (0..4).map(|i| jacobians.j[(2, 4 * i + 2)]).sum();
/// assert!((dz - 1.0).abs() < 1e-12);
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn jacobians(robot: &Robot, position: &Vector3<f64>) -> Result<Jacobians> {
    let geometry = SensitivityGeometry::new(robot);
    Ok(FirstOrder::at(&geometry, position)?.jacobians())
}

/// `Jx`, the blocks of `Jp` and the columns of `Jx^+` at one position.
#[derive(Debug, Clone)]
pub(crate) struct FirstOrder {
    /// `P - C_i` (m): row i of `Jx` and the first three entries of `v_i`.
    rows: Vec<Vector3<f64>>,
    /// `f_i = |P - C_i|` (m): the last entry of `v_i`.
    lengths: Vec<f64>,
    /// `d l_i / d r_i` (m/m) of each cable's pulley, when the robot has pulleys (0 for a
    /// cable without one); empty without pulleys.
    d_radius: Vec<f64>,
    /// Column i of `Jx^+` (1/m); zeros when singular.
    directions: Vec<Vector3<f64>>,
    pub(crate) singular: bool,
}

impl FirstOrder {
    /// The first-order quantities at `position` (m), checked by `geometry`.
    pub(crate) fn at(geometry: &SensitivityGeometry, position: &Vector3<f64>) -> Result<Self> {
        geometry.check(position)?;
        let robot = geometry.robot;
        let paths = (0..robot.cable_count())
            .map(|i| robot.cable_path(i, position))
            .collect::<Result<Vec<_>>>()?;
        let rows: Vec<Vector3<f64>> = paths.iter().map(|path| position - path.exit).collect();
        let d_radius = if robot.has_pulleys() {
            paths.iter().map(|path| path.d_radius).collect()
        } else {
            Vec::new()
        };
        // Scaled exactly to unit size, so that no product overflows whatever the coordinates.
        let scale = binary_scale(rows.iter().map(|r| r.amax()).fold(0.0, f64::max));
        let unit_rows: Vec<Vector3<f64>> = rows.iter().map(|r| r / scale).collect();
        let lengths: Vec<f64> = unit_rows.iter().map(|r| r.norm() * scale).collect();
        let gram: Matrix3<f64> = unit_rows.iter().map(|r| r * r.transpose()).sum();
        let eigen = symmetric_eigen(gram);
        let (singular, directions) = match eigen {
            Some(eigen) if lengths.iter().all(|l: &f64| l.is_finite()) => {
                pseudo_inverse_columns(&unit_rows, &eigen.eigenvectors, scale)
            }
            // Only for a position so far away (beyond 1e308 m) that its distances overflow:
            // no index is representable there.
            _ => (true, vec![Vector3::zeros(); rows.len()]),
        };
        Ok(Self {
            rows,
            lengths,
            d_radius,
            directions,
            singular,
        })
    }

    pub(crate) fn cable_count(&self) -> usize {
        self.rows.len()
    }

    /// `v_i = [x - x_i, y - y_i, z - z_i, l_i]` (m), block i of `Jp`, cable 1 first.
    fn blocks(&self) -> impl Iterator<Item = [f64; PER_CABLE]> + '_ {
        self.rows
            .iter()
            .zip(&self.lengths)
            .map(|(r, &l)| [r.x, r.y, r.z, l])
    }

    /// Number of parameters: 4n, or 5n with the pulley radii.
    pub(crate) fn parameter_count(&self) -> usize {
        PER_CABLE * self.cable_count() + self.d_radius.len()
    }

    /// The columns of `J` (dimensionless) in the order of eq. 9: column `4 i + k` is column i
    /// of `Jx^+` times `v_i[k]`; then, with pulleys, column `4n + i` is column i of `Jx^+`
    /// times `-f_i d_radius_i`.
    pub(crate) fn columns(&self) -> impl Iterator<Item = Vector3<f64>> + '_ {
        let cables = self
            .directions
            .iter()
            .zip(self.blocks())
            .flat_map(|(direction, v)| v.map(|entry| direction * entry));
        let radii = self
            .directions
            .iter()
            .zip(self.radius_entries())
            .map(|(direction, entry)| direction * entry);
        cables.chain(radii)
    }

    /// The entries `-f_i d_radius_i` (m) of `Jp`'s pulley-radius columns, cable 1 first;
    /// none without pulleys.
    fn radius_entries(&self) -> impl Iterator<Item = f64> + '_ {
        self.d_radius.iter().zip(&self.lengths).map(|(d, f)| -f * d)
    }

    fn jacobians(&self) -> Jacobians {
        let n = self.cable_count();
        let mut jx = DMatrix::zeros(n, 3);
        let mut jp = DMatrix::zeros(n, self.parameter_count());
        let rows = jx.row_iter_mut().zip(jp.row_iter_mut());
        for (i, ((mut jx_row, mut jp_row), v)) in rows.zip(self.blocks()).enumerate() {
            // Row i of `Jx` is the first three entries of `v_i`; row i of `Jp` holds `v_i`
            // in the columns of cable i.
            for (out, entry) in jx_row.iter_mut().zip(v) {
                *out = entry;
            }
            for (out, entry) in jp_row.iter_mut().skip(PER_CABLE * i).zip(v) {
                *out = entry;
            }
        }
        for (i, entry) in self.radius_entries().enumerate() {
            if let Some(out) = jp.get_mut((i, PER_CABLE * n + i)) {
                *out = entry;
            }
        }
        let mut j = DMatrix::zeros(3, self.parameter_count());
        for (mut out, column) in j.column_iter_mut().zip(self.columns()) {
            for (out, entry) in out.iter_mut().zip(column.iter()) {
                *out = *entry;
            }
        }
        Jacobians {
            jx,
            jp,
            j,
            singular: self.singular,
        }
    }
}

/// Whether `Jx` is singular, and the columns of `Jx^+` (zeros when singular), from the rows of
/// `Jx / scale` and the eigenvectors `axes` of their Gram matrix:
/// `Jx^+ = sum_k v_k (Jx v_k)^T / sigma_k^2`, `sigma_k = |Jx v_k|`.
fn pseudo_inverse_columns(
    unit_rows: &[Vector3<f64>],
    axes: &Matrix3<f64>,
    scale: f64,
) -> (bool, Vec<Vector3<f64>>) {
    let singular_values: [f64; 3] = std::array::from_fn(|k| {
        let axis = axes.column(k);
        unit_rows
            .iter()
            .map(|r| r.dot(&axis).powi(2))
            .sum::<f64>()
            .sqrt()
    });
    let largest = singular_values.iter().copied().fold(0.0, f64::max);
    let smallest = singular_values.iter().copied().fold(largest, f64::min);
    if !(smallest > SINGULAR_TOLERANCE * largest) {
        return (true, vec![Vector3::zeros(); unit_rows.len()]);
    }
    let columns = unit_rows
        .iter()
        .map(|r| {
            axes.column_iter()
                .zip(&singular_values)
                .map(|(axis, sigma)| axis * (r.dot(&axis) / (sigma.powi(2) * scale)))
                .sum()
        })
        .collect();
    (false, columns)
}
