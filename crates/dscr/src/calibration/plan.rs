//! Planning the poses of a calibration run.

use nalgebra::{DMatrix, Vector3};

use crate::error::{Error, Result};
use crate::robot::Robot;

/// Grid points per axis of the candidate poses.
const GRID: usize = 7;

/// `count` poses (m) in `robot.workspace_or_default()` chosen to calibrate the anchors well:
/// greedy D-optimal design over a 7 x 7 x 7 grid of candidates.
///
/// Each step adds the candidate that most increases the determinant of the anchors'
/// information matrix: the prior `1 / R^2` per coordinate (R the robot's anchor radius, 0.25 m
/// without one) plus, for every pose chosen, what its readings say about the anchors once its
/// own unknown position is eliminated, weighed against the prior as for readings with 0.5 mm
/// noise. A candidate may be chosen more than once.
///
/// Fails when `count` is 0.
///
/// # Example
///
/// ```
/// let robot = dscr::robots::aras_cam();
/// let poses = dscr::calibration::plan_poses(&robot, 20)?;
/// assert_eq!(poses.len(), 20);
/// assert!(poses.iter().all(|p| robot.workspace_or_default().contains(p)));
/// # Ok::<(), dscr::Error>(())
/// ```
pub fn plan_poses(robot: &Robot, count: usize) -> Result<Vec<Vector3<f64>>> {
    if count == 0 {
        return Err(Error::NonPositiveSetting {
            key: "count",
            value: 0.0,
        });
    }
    let workspace = robot.workspace_or_default();
    let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
    let n = anchors.len();
    let m = 3 * n;
    let step = (workspace.max - workspace.min) / (GRID - 1) as f64;
    let candidates: Vec<(Vector3<f64>, DMatrix<f64>)> = (0..GRID * GRID * GRID)
        .map(|g| {
            let index = Vector3::new(g % GRID, (g / GRID) % GRID, g / (GRID * GRID));
            // Clamped against round-off at the far faces.
            (workspace.min + step.component_mul(&index.map(|v| v as f64)))
                .sup(&workspace.min)
                .inf(&workspace.max)
        })
        .filter_map(|p| reduced_jacobian(&anchors, &p).map(|g| (p, g)))
        .collect();
    // The readings' information is per unit noise variance: the prior relative to 0.5 mm noise.
    let prior = 0.25e-6
        / robot
            .anchor_radius()
            .filter(|r| *r > 0.0)
            .unwrap_or(0.25)
            .powi(2);
    let mut information = DMatrix::<f64>::identity(m, m) * prior;
    let mut chosen = Vec::with_capacity(count);
    for _ in 0..count {
        let Some(inverse) = information.clone().cholesky().map(|c| c.inverse()) else {
            break;
        };
        let best = candidates
            .iter()
            .map(|(p, g)| {
                let gain = DMatrix::<f64>::identity(n, n) + g * &inverse * g.transpose();
                let score = gain
                    .cholesky()
                    .map_or(f64::NEG_INFINITY, |c| c.ln_determinant());
                (p, g, score)
            })
            .max_by(|a, b| a.2.total_cmp(&b.2));
        let Some((p, g, _)) = best else {
            break;
        };
        information += g.transpose() * g;
        chosen.push(*p);
    }
    Ok(chosen)
}

/// The Jacobian of the n readings at `p` (m) in the 3n anchor coordinates, projected onto
/// the complement of the directions a change of `p` explains: `(I - U (U^T U)^-1 U^T) J_a`
/// with `U` the unit cable directions. `None` at a singular pose.
fn reduced_jacobian(anchors: &[Vector3<f64>], p: &Vector3<f64>) -> Option<DMatrix<f64>> {
    let n = anchors.len();
    let mut u = DMatrix::<f64>::zeros(n, 3);
    let mut ja = DMatrix::<f64>::zeros(n, 3 * n);
    let rows = u.row_iter_mut().zip(ja.row_iter_mut());
    for (i, (a, (mut u_row, mut ja_row))) in anchors.iter().zip(rows).enumerate() {
        let d = (p - a).try_normalize(1e-12)?;
        // Row i of `J_a` is `-u_i^T` in the columns of anchor i.
        for ((u, ja), d) in u_row
            .iter_mut()
            .zip(ja_row.iter_mut().skip(3 * i))
            .zip(d.iter())
        {
            *u = *d;
            *ja = -d;
        }
    }
    let gram_inverse = (u.transpose() * &u).try_inverse()?;
    let projection = DMatrix::<f64>::identity(n, n) - &u * gram_inverse * u.transpose();
    Some(projection * ja)
}
