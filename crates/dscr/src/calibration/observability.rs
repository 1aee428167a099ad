//! Which directions in the robot's parameters the readings determine, and which they leave
//! to the prior: the singular values and vectors of the readings' Jacobian in the parameters
//! after the poses are eliminated, scaled, for the conditioning; the eigenvectors of the
//! parameters' covariance, for the directions the calibration leaves uncertain; both with
//! the frame's free rigid motions set aside.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

use crate::calibration::parameters::Parameter;
use crate::calibration::parameters::named_parameters;
use crate::calibration::problem::{Problem, State, prior_std};
use crate::calibration::report::{AngleSpan, FrameMotion, FramePrior, WeakDirection};
use crate::calibration::schur::{ANALYSIS_RIDGE, Normal};
use crate::linalg::symmetric_eigen_dynamic;

/// Multiple of the reading noise above which a direction's standard deviation makes it
/// weakly determined: along it the calibration alone can make FK up to about 10 times worse
/// than the noise of the readings does.
pub(crate) const WEAK_FACTOR: f64 = 10.0;

/// Share of a direction's norm that a rigid motion of the anchors may leave unexplained for
/// the direction to count as that motion.
const RIGID_SHARE: f64 = 0.1;

/// The conditioning of the robot's parameters at a solution.
#[derive(Debug, Clone)]
pub(crate) struct Spectrum {
    /// Smallest singular value (no unit) of the pose-eliminated Jacobian of the readings with
    /// every column scaled by the information of its parameter (prior included).
    pub smallest: f64,
    /// Largest over smallest of those singular values (no unit).
    pub condition_number: f64,
    /// Every singular value of that scaled Jacobian with its unit direction over the
    /// parameters (in the parameters' own units, metres), smallest first.
    pub scaled: Vec<(f64, DVector<f64>)>,
}

/// The spectrum at `state`. `information` is the full information matrix of the parameters
/// (readings and prior, poses eliminated): its diagonal scales the columns, so that each is
/// measured against all that is known of its parameter. The rigid motions of the frame that
/// `frame` leaves to the prior are projected out: the readings cannot see them, and the
/// report names them apart. `None` when a pose block is singular or the matrix is not finite.
pub(crate) fn spectrum(
    problem: &Problem,
    state: &State,
    information: &DMatrix<f64>,
    frame: &FramePrior,
) -> Option<Spectrum> {
    let mut normal = Normal::new(problem);
    normal.linearise(problem, state, false);
    let (data, _) = normal
        .schur_complement_with_ridge(0.0, ANALYSIS_RIDGE)
        .or_else(|| normal.schur_complement(0.0))?;
    let scale: Vec<f64> = information
        .diagonal()
        .iter()
        .map(|d| 1.0 / d.max(f64::MIN_POSITIVE).sqrt())
        .collect();
    let m = scale.len();
    let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(0.0);
    let scaled = DMatrix::from_fn(m, m, |r, c| {
        data.get((r, c)).copied().unwrap_or(0.0) * at(&scale, r) * at(&scale, c)
    });
    let motions: Vec<DVector<f64>> = frame_motions(problem, state, frame)
        .iter()
        .map(|g| DVector::from_fn(m, |j, _| at(g.as_slice(), j) / at(&scale, j)))
        .collect();
    let free = complement(&motions, m)?;
    let eigen = symmetric_eigen_dynamic(free.transpose() * &scaled * &free)?;
    let mut found: Vec<(f64, DVector<f64>)> = eigen
        .eigenvalues
        .iter()
        .zip(eigen.eigenvectors.column_iter())
        .map(|(value, y)| {
            let in_scaled = &free * y;
            let physical = DVector::from_fn(m, |j, _| at(in_scaled.as_slice(), j) * at(&scale, j));
            let norm = physical.norm().max(f64::MIN_POSITIVE);
            (value.max(0.0).sqrt(), physical / norm)
        })
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let smallest = found.first().map_or(0.0, |(s, _)| *s);
    let largest = found.last().map_or(0.0, |(s, _)| *s);
    Some(Spectrum {
        smallest,
        condition_number: largest / smallest,
        scaled: found,
    })
}

/// The directions over the parameters (unit vectors, all in metres) whose standard deviation
/// from `covariance` (m^2) times `std_scale` exceeds [`WEAK_FACTOR`] times the reading noise,
/// largest first, leaving out the rigid motions of the frame that `frame` leaves to the prior
/// (their uncertainty is the prior's by construction, and the report names them apart): the
/// eigenvectors of the covariance of the parameters' part orthogonal to those motions.
/// Empty when the covariance is not finite.
pub(crate) fn weak_directions(
    problem: &Problem,
    state: &State,
    covariance: &DMatrix<f64>,
    std_scale: f64,
    frame: &FramePrior,
) -> Vec<WeakDirection> {
    let m = problem.parameter_count();
    let Some(free) = complement(&frame_motions(problem, state, frame), m) else {
        return Vec::new();
    };
    let Some(eigen) = symmetric_eigen_dynamic(free.transpose() * covariance * &free) else {
        return Vec::new();
    };
    let mut found: Vec<WeakDirection> = eigen
        .eigenvalues
        .iter()
        .zip(eigen.eigenvectors.column_iter())
        .map(|(variance, y)| (variance.max(0.0).sqrt() * std_scale, &free * y))
        .filter(|(std, _)| *std > WEAK_FACTOR * problem.sigma)
        .map(|(std, direction)| weak_direction(problem, &direction, std, &state.anchors))
        .collect();
    let spools = weak_spool_radii(problem, state, covariance, std_scale);
    // A pair named on its own, with the angles it needs, replaces the same pair found above.
    found.retain(|w| !spools.iter().any(|s| s.parameters == w.parameters));
    found.extend(spools);
    found.sort_by(|a, b| b.std.total_cmp(&a.std));
    found
}

/// The rigid motions of the anchors that `frame` leaves to the prior, as vectors over the
/// parameters (m per unit motion; offsets do not move): translations along x, y, z, and
/// rotations about the anchors' centroid, the known point or the known line.
fn frame_motions(problem: &Problem, state: &State, frame: &FramePrior) -> Vec<DVector<f64>> {
    let m = problem.parameter_count();
    let known = |k: usize| problem.known.get(k).copied().flatten().unwrap_or_default();
    let centroid = state.anchors.iter().sum::<Vector3<f64>>() / state.anchors.len().max(1) as f64;
    // The anchors' displacements under `motion`, offsets unmoved.
    let vector = |motion: &dyn Fn(&Vector3<f64>) -> Vector3<f64>| {
        DVector::from_iterator(
            m,
            state
                .anchors
                .iter()
                .flat_map(|a| motion(a).into_iter().copied().collect::<Vec<f64>>())
                .chain(std::iter::repeat(0.0))
                .take(m),
        )
    };
    let rotation = |axis: Vector3<f64>, point: Vector3<f64>| vector(&|a| axis.cross(&(a - point)));
    let translation = |along: Vector3<f64>| vector(&|_| along);
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    match frame {
        FramePrior::None => Vec::new(),
        FramePrior::RotationAboutLine { through, axis } => vec![rotation(*axis, known(through[0]))],
        FramePrior::RotationsAboutPoint { at } => {
            axes.iter().map(|&w| rotation(w, known(*at))).collect()
        }
        FramePrior::RigidMotion => axes
            .iter()
            .map(|&t| translation(t))
            .chain(axes.iter().map(|&w| rotation(w, centroid)))
            .collect(),
    }
}

/// An orthonormal basis (as columns) of the complement of the span of `vectors` in
/// dimension `m`: the eigenvectors of the projector onto that complement with eigenvalue 1.
fn complement(vectors: &[DVector<f64>], m: usize) -> Option<DMatrix<f64>> {
    let mut basis: Vec<DVector<f64>> = Vec::new();
    for v in vectors {
        let mut v = v.clone();
        // Twice, for orthogonality to round-off.
        for _ in 0..2 {
            for q in &basis {
                v -= q * q.dot(&v);
            }
        }
        let norm = v.norm();
        if norm > 0.0 && norm.is_finite() {
            basis.push(v / norm);
        }
    }
    if basis.is_empty() {
        return Some(DMatrix::identity(m, m));
    }
    let mut projector = DMatrix::identity(m, m);
    for q in &basis {
        projector -= q * q.transpose();
    }
    let eigen = symmetric_eigen_dynamic(projector)?;
    let columns: Vec<DVector<f64>> = eigen
        .eigenvalues
        .iter()
        .zip(eigen.eigenvectors.column_iter())
        .filter(|(value, _)| **value > 0.5)
        .map(|(_, column)| column.into_owned())
        .collect();
    Some(DMatrix::from_columns(&columns))
}

/// A weak direction in words: its standard deviation `std` (m) and the prior's along it,
/// the parameters it moves, and the rigid motion of the anchors it nearly is.
pub(crate) fn weak_direction(
    problem: &Problem,
    direction: &DVector<f64>,
    std: f64,
    anchors: &[Vector3<f64>],
) -> WeakDirection {
    let prior_std = direction
        .iter()
        .enumerate()
        .map(|(j, v)| (v * prior_std(&problem.layout, j, problem.prior_radius)).powi(2))
        .sum::<f64>()
        .sqrt();
    let direction: Vec<f64> = direction.iter().copied().collect();
    WeakDirection {
        std,
        prior_std,
        parameters: named_parameters(&direction, &problem.layout),
        frame_motion: frame_motion(&direction, anchors),
        direction,
        angle_span: None,
    }
}

/// Relative standard deviation of a spool radius (no unit) above which it is weakly
/// determined: the finding's 0.1 %.
const SPOOL_RADIUS_SHARE: f64 = 1e-3;

/// The spool radii that trade against their cables' offsets: for each cable with both
/// estimated whose radius's standard deviation (from `covariance`, m^2, times `std_scale`)
/// exceeds [`SPOOL_RADIUS_SHARE`] of the radius, the principal direction of the pair's
/// covariance, with the span of the cable's motor angles and the span that would bring the
/// radius to that share. With the offset free only the change of the angle over the poses
/// shows the radius, and its standard deviation falls as the span grows (for poses spread
/// alike it is `sigma M / (sqrt(K) std(phi))`), so the span needed is the span times the
/// ratio of the standard deviation to the share.
fn weak_spool_radii(
    problem: &Problem,
    state: &State,
    covariance: &DMatrix<f64>,
    std_scale: f64,
) -> Vec<WeakDirection> {
    let layout = &problem.layout;
    let m = layout.count;
    let mut found = Vec::new();
    for i in 0..problem.n {
        let (Some(Some(o)), Some(Some(r))) = (layout.offsets.get(i), layout.spool_radii.get(i))
        else {
            continue;
        };
        let at = |a: usize, b: usize| covariance.get((a, b)).copied().unwrap_or(0.0);
        let std = at(*r, *r).max(0.0).sqrt() * std_scale;
        let radius = state.spool_radii.get(i).copied().unwrap_or(0.0);
        if !(std > SPOOL_RADIUS_SHARE * radius) {
            continue;
        }
        let block = nalgebra::Matrix2::new(at(*o, *o), at(*o, *r), at(*r, *o), at(*r, *r));
        let eigen = block.symmetric_eigen();
        let largest = eigen.eigenvalues.imax();
        let principal: nalgebra::Vector2<f64> = eigen.eigenvectors.column(largest).into_owned();
        let mut direction = vec![0.0; m];
        for (c, v) in [(*o, principal.x), (*r, principal.y)] {
            if let Some(d) = direction.get_mut(c) {
                *d = v;
            }
        }
        let span = angle_span(problem, i);
        found.push(WeakDirection {
            std: eigen
                .eigenvalues
                .get(largest)
                .copied()
                .unwrap_or(0.0)
                .max(0.0)
                .sqrt()
                * std_scale,
            prior_std: (principal.x * prior_std(layout, *o, problem.prior_radius))
                .hypot(principal.y * prior_std(layout, *r, problem.prior_radius)),
            parameters: vec![
                Parameter::Offset { cable: i + 1 },
                Parameter::SpoolRadius { cable: i + 1 },
            ],
            frame_motion: None,
            direction,
            angle_span: Some(AngleSpan {
                cable: i + 1,
                span,
                needed: span * std / (SPOOL_RADIUS_SHARE * radius),
            }),
        });
    }
    found
}

/// Span of cable `i`'s motor angles over the poses (degrees), from the readings' slopes
/// `phi / M` (phi = theta pi / 180 / G).
pub(crate) fn angle_span(problem: &Problem, i: usize) -> f64 {
    let Some(spool) = problem.spools.get(i).copied().flatten() else {
        return 0.0;
    };
    let (low, high) = problem
        .spool_slopes
        .iter()
        .skip(i)
        .step_by(problem.n.max(1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &d| {
            (l.min(d), h.max(d))
        });
    ((high - low) * spool.mechanical_advantage() * spool.gear_ratio())
        .to_degrees()
        .abs()
}

/// The rigid motion `t + w x (A_i - c)` of the anchors (c their centroid) that `direction`
/// (over the parameters) is, when it leaves at most [`RIGID_SHARE`] of the direction's norm
/// unexplained (offsets never move in one); a rotation when the rotation moves the anchors
/// more than a tenth of the translation does.
fn frame_motion(direction: &[f64], anchors: &[Vector3<f64>]) -> Option<FrameMotion> {
    let centroid = anchors.iter().sum::<Vector3<f64>>() / anchors.len().max(1) as f64;
    let skew = |r: Vector3<f64>| r.cross_matrix();
    // Least squares on the normal equations of [I, -[r_i]x] [t; w] = d_i.
    let mut normal = Matrix6::zeros();
    let mut rhs = Vector6::zeros();
    for (i, a) in anchors.iter().enumerate() {
        let d = Vector3::from_fn(|c, _| direction.get(3 * i + c).copied().unwrap_or(0.0));
        let r = a - centroid;
        let mut row = nalgebra::Matrix3x6::zeros();
        row.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        row.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
        normal += row.transpose() * row;
        rhs += row.transpose() * d;
    }
    let solution = normal.cholesky()?.solve(&rhs);
    let t: Vector3<f64> = solution.fixed_rows::<3>(0).into_owned();
    let w: Vector3<f64> = solution.fixed_rows::<3>(3).into_owned();
    // Offsets never move in a rigid motion: their components are unexplained.
    let mut unexplained: f64 = direction
        .iter()
        .skip(3 * anchors.len())
        .map(|v| v * v)
        .sum();
    let mut rotated = 0.0;
    for (a, d) in anchors.iter().zip(direction.chunks(3)) {
        let turned = w.cross(&(a - centroid));
        let fitted = t + turned;
        unexplained += d
            .iter()
            .zip(fitted.iter())
            .map(|(v, f)| (v - f).powi(2))
            .sum::<f64>();
        rotated += turned.norm_squared();
    }
    let norm: f64 = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(unexplained.sqrt() <= RIGID_SHARE * norm) {
        return None;
    }
    let moved_by_translation = t.norm() * (anchors.len() as f64).sqrt();
    if rotated.sqrt() > 0.1 * moved_by_translation && w.norm() > 0.0 {
        Some(FrameMotion::Rotation {
            axis: w.normalize(),
            point: centroid + w.cross(&t) / w.norm_squared(),
        })
    } else if t.norm() > 0.0 {
        Some(FrameMotion::Translation {
            along: t.normalize(),
        })
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn anchors() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(-4.0, -3.0, 0.2),
            Vector3::new(-4.0, 3.0, 0.0),
            Vector3::new(4.0, 3.0, -0.1),
            Vector3::new(4.0, -3.0, 0.0),
        ]
    }

    /// The displacements of `anchors` under `motion`, then `offsets` zero offsets, normalised.
    fn direction(motion: impl Fn(&Vector3<f64>) -> Vector3<f64>, offsets: usize) -> Vec<f64> {
        let mut v: Vec<f64> = anchors()
            .iter()
            .flat_map(|a| {
                let d = motion(a);
                [d.x, d.y, d.z]
            })
            .collect();
        v.extend(std::iter::repeat_n(0.0, offsets));
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter().map(|x| x / norm).collect()
    }

    /// A spool radius whose standard deviation exceeds 0.1 % of it is named with its cable's
    /// offset, with the span of that cable's motor angles and the span needed: the span times
    /// the standard deviation over 0.1 % of the radius.
    #[test]
    fn a_weak_spool_radius_names_the_angle_span_it_needs() {
        use crate::calibration::alternation::initial_state;
        use crate::calibration::calibrate::problem;
        use crate::calibration::{CalibrationOptions, Measurement};
        use crate::winch::Spool;
        let base = crate::robots::aras_cam();
        let spool = Spool::new(0.03, 5.0).expect("valid");
        let cables = base
            .cables()
            .iter()
            .map(|c| c.clone().with_spool(spool))
            .collect();
        let robot = crate::Robot::new("spools", cables).expect("valid");
        let angles = [
            [100.0, 200.0, 300.0, 400.0],
            [-500.0, 250.0, 310.0, 420.0],
            [1500.0, 0.0, 0.0, 0.0],
        ];
        let measurements: Vec<Measurement> = angles
            .iter()
            .map(|a| Measurement::new(a.to_vec()))
            .collect();
        let options = CalibrationOptions::default()
            .with_motor_angles(true)
            .with_estimate_offsets(true)
            .with_estimate_spool_radius(true);
        let problem = problem(&robot, &measurements, &options).expect("valid");
        let state = initial_state(&problem, &robot);
        let m = problem.layout.count;
        let mut covariance = DMatrix::<f64>::identity(m, m) * 1e-12;
        let (o, r) = (12, 16);
        let (so, sr) = (5e-3, 1e-4);
        covariance[(o, o)] = so * so;
        covariance[(r, r)] = sr * sr;
        covariance[(o, r)] = 0.999 * so * sr;
        covariance[(r, o)] = 0.999 * so * sr;
        let weak = weak_spool_radii(&problem, &state, &covariance, 1.0);
        assert_eq!(weak.len(), 1, "{weak:?}");
        let w = &weak[0];
        assert_eq!(
            w.parameters,
            [
                Parameter::Offset { cable: 1 },
                Parameter::SpoolRadius { cable: 1 }
            ]
        );
        let span = w.angle_span.expect("an angle span");
        assert_eq!(span.cable, 1);
        assert!((span.span - 2000.0).abs() < 1e-9, "{span:?}");
        assert!(
            (span.needed - 2000.0 * sr / (1e-3 * 0.03)).abs() < 1e-6,
            "{span:?}"
        );
        assert!(w.to_string().ends_with(
            "(the motor angles of cable 1 span 2000 degrees; about 6667 degrees would fix the spool radius to 0.1 %)"
        ), "{w}");
    }

    #[test]
    fn rigid_motions_are_recognised_with_their_axis() {
        let axis = Vector3::new(1.0, 2.0, 0.5).normalize();
        let point = Vector3::new(0.5, -1.0, -2.0);
        let turned = direction(|a| axis.cross(&(a - point)), 4);
        let Some(FrameMotion::Rotation {
            axis: found,
            point: on,
        }) = frame_motion(&turned, &anchors())
        else {
            panic!("{:?}", frame_motion(&turned, &anchors()));
        };
        assert!(found.cross(&axis).norm() < 1e-12, "{found}");
        // The point found lies on the axis through `point`.
        assert!((on - point).cross(&axis).norm() < 1e-12, "{on}");

        let shifted = direction(|_| Vector3::new(0.0, 3.0, 4.0), 0);
        let Some(FrameMotion::Translation { along }) = frame_motion(&shifted, &anchors()) else {
            panic!("{:?}", frame_motion(&shifted, &anchors()));
        };
        assert!(
            (along - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-12,
            "{along}"
        );

        // One anchor's height, or an offset: no rigid motion of the whole.
        let mut height = vec![0.0; 16];
        height[8] = 1.0;
        assert_eq!(frame_motion(&height, &anchors()), None);
        let mut offset = vec![0.0; 16];
        offset[13] = 1.0;
        assert_eq!(frame_motion(&offset, &anchors()), None);
    }
}
