//! The structure matrix: the unit vectors along which the cables pull the end effector.

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::robot::Robot;

/// The most cables the statics handle: their fixed-size storage, on the stack.
pub const MAX_CABLES: usize = 16;

/// The structure matrix `A` (3 x n, no unit) at one position: column `i` is the unit vector
/// from the end effector to cable `i`'s exit point (its anchor, or where it leaves its
/// pulley), the direction in which the cable pulls. `A t` is the force (N) that tensions `t`
/// (N) exert on the end effector.
///
/// Held on the stack for up to [`MAX_CABLES`] cables.
///
/// # Example
///
/// ```
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let a = robot.structure_matrix(&Vector3::new(0.0, 0.0, -3.0))?;
/// // Anchor 1 at (-4, -3, 0) is 5 m off the vertical and 3 m up: (-4, -3, 3) / sqrt(34).
/// let u = a.columns()[0];
/// assert!((u - Vector3::new(-4.0, -3.0, 3.0) / 34f64.sqrt()).norm() < 1e-15);
/// // Equal tensions pull straight up.
/// let f = a.force(&[1.0; 4]);
/// assert!(f.x.abs() < 1e-15 && f.y.abs() < 1e-15 && f.z > 0.0);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructureMatrix {
    position: Vector3<f64>,
    columns: [Vector3<f64>; MAX_CABLES],
    count: usize,
}

impl StructureMatrix {
    /// The matrix at `position` (m) with these columns (unit vectors from the end effector to
    /// the exit points, cable 1 first). Fails with fewer than 3 or more than [`MAX_CABLES`]
    /// columns, or a column that is not finite.
    pub fn new(position: Vector3<f64>, columns: &[Vector3<f64>]) -> Result<Self> {
        if columns.len() < 3 {
            return Err(Error::TooFewCables {
                count: columns.len(),
            });
        }
        let mut matrix = Self {
            position,
            columns: [Vector3::zeros(); MAX_CABLES],
            count: 0,
        };
        for (i, column) in columns.iter().enumerate() {
            let Some(slot) = matrix.columns.get_mut(i) else {
                return Err(Error::TooManyCablesForStatics {
                    count: columns.len(),
                    max: MAX_CABLES,
                });
            };
            if !column.iter().all(|v| v.is_finite()) {
                return Err(Error::SingularStructureMatrix {
                    position: position.into(),
                });
            }
            *slot = *column;
        }
        matrix.count = columns.len();
        Ok(matrix)
    }

    /// The position (m) the matrix belongs to.
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }

    /// The columns, cable 1 first: unit vectors (zero for an end effector exactly at an
    /// exit point).
    pub fn columns(&self) -> &[Vector3<f64>] {
        self.columns.get(..self.count).unwrap_or(&[])
    }

    /// Number of cables n.
    pub fn cable_count(&self) -> usize {
        self.count
    }

    /// The force `A t` (N) that `tensions` (N, cable 1 first) exert on the end effector;
    /// extra tensions are ignored, missing ones count as zero.
    pub fn force(&self, tensions: &[f64]) -> Vector3<f64> {
        self.columns()
            .iter()
            .zip(tensions)
            .map(|(u, t)| u * *t)
            .sum()
    }
}

impl Robot {
    /// The structure matrix at `position` (m), through each cable's pulley where it has one:
    /// see [`StructureMatrix`]. Fails where a pulley model has no path, on a position that is
    /// not finite, and for a robot of more than [`MAX_CABLES`] cables.
    pub fn structure_matrix(&self, position: &Vector3<f64>) -> Result<StructureMatrix> {
        crate::robot::check_position("position", position)?;
        let n = self.cable_count();
        if n > MAX_CABLES {
            return Err(Error::TooManyCablesForStatics {
                count: n,
                max: MAX_CABLES,
            });
        }
        let mut columns = [Vector3::zeros(); MAX_CABLES];
        for (i, column) in columns.iter_mut().take(n).enumerate() {
            // The path's direction runs from the exit point to the end effector.
            *column = -self.cable_path(i, position)?.direction;
        }
        StructureMatrix::new(*position, columns.get(..n).unwrap_or(&[]))
    }

    /// The force of gravity on the platform (N): `(0, 0, -m g)`. Fails with
    /// [`Error::NoPlatformMass`] for a robot without a `[platform]`.
    pub fn gravity_force(&self) -> Result<Vector3<f64>> {
        let platform = self.platform().ok_or(Error::NoPlatformMass)?;
        Ok(Vector3::new(0.0, 0.0, -platform.weight()))
    }
}
