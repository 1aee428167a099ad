//! A start that separates the shape from the frame: the calibration solved as if no position
//! were known, then moved rigidly onto the known positions.
//!
//! When the known positions disagree with the frame the nominal anchors imply, a joint solve
//! from the nominal robot can stall in a wrong minimum; the shape alone has no such conflict.

use nalgebra::{Matrix3, Vector3};

use crate::calibration::alternation::alternate;
use crate::calibration::problem::{Problem, State};
use crate::calibration::schur::levenberg_marquardt;
use crate::error::Result;

/// `start` solved with every position unknown (after `rounds` of alternation), then moved by
/// the rigid motion that best maps the poses of the known measurements onto their known
/// positions (least squares, Kabsch; a translation only with fewer than three known
/// positions), the known poses put back in place.
pub(crate) fn shape_then_frame(
    problem: &Problem,
    start: &State,
    rounds: u32,
    max_iterations: u32,
) -> Result<State> {
    let free = Problem {
        known: vec![None; problem.pose_count()],
        ..problem.clone()
    };
    let mut state = start.clone();
    alternate(&free, &mut state, rounds);
    let solved = levenberg_marquardt(&free, state, max_iterations)?.state;
    let pairs: Vec<(Vector3<f64>, Vector3<f64>)> = solved
        .poses
        .iter()
        .zip(&problem.known)
        .filter_map(|(p, k)| k.map(|k| (*p, k)))
        .collect();
    let count = pairs.len().max(1) as f64;
    let from = pairs.iter().map(|(p, _)| p).sum::<Vector3<f64>>() / count;
    let to = pairs.iter().map(|(_, k)| k).sum::<Vector3<f64>>() / count;
    let rotation = if pairs.len() >= 3 {
        let h: Matrix3<f64> = pairs
            .iter()
            .map(|(p, k)| (p - from) * (k - to).transpose())
            .sum();
        let svd = h.svd(true, true);
        match (svd.u, svd.v_t) {
            (Some(u), Some(v_t)) => {
                let d = (v_t.transpose() * u.transpose()).determinant().signum();
                v_t.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose()
            }
            _ => Matrix3::identity(),
        }
    } else {
        Matrix3::identity()
    };
    let moved = |x: &Vector3<f64>| rotation * (x - from) + to;
    Ok(State {
        anchors: solved.anchors.iter().map(moved).collect(),
        offsets: solved.offsets.clone(),
        pulley_radii: solved.pulley_radii.clone(),
        spool_radii: solved.spool_radii.clone(),
        poses: solved
            .poses
            .iter()
            .zip(&problem.known)
            .map(|(p, k)| k.unwrap_or_else(|| moved(p)))
            .collect(),
    })
}
