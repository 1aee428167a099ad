//! Input decoding shared by the fuzz targets: numbers that reach the interesting cases
//! (NaN, infinities, subnormals, huge values, but mostly metre-scale values near a sensible
//! robot), fuzzed robots and positions.
//!
//! Every helper reads from an [`Unstructured`] and falls back to a plain value when the
//! input runs out, so every byte string decodes to something.

use arbitrary::Unstructured;
use dscr::winch::{Pulley, Spool};
use dscr::{Cable, Robot, Workspace};
use nalgebra::Vector3;

/// Special values: every class of f64 that breaks naive numerics.
const SPECIAL: [f64; 20] = [
    f64::NAN,
    -f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::MAX,
    f64::MIN,
    f64::EPSILON,
    1e-300,
    1e300,
    -1e300,
    1.0,
    -1.0,
    1e-9,
    1e9,
];

/// Any f64: raw bits, a special value, or (mostly) a metre-scale value.
pub fn num(u: &mut Unstructured) -> f64 {
    let tag: u8 = u.arbitrary().unwrap_or(2);
    match tag % 10 {
        0 => f64::from_bits(u.arbitrary().unwrap_or(0)),
        1 => SPECIAL[u.choose_index(SPECIAL.len()).unwrap_or(0)],
        2..=4 => f64::from(u.arbitrary::<i16>().unwrap_or(0)) / 1000.0,
        5 => f64::from(u.arbitrary::<i16>().unwrap_or(0)) / 16.0,
        6 => f64::from(f32::from_bits(u.arbitrary().unwrap_or(0))),
        7 => f64::from(u.arbitrary::<i32>().unwrap_or(0)) * 1e-6,
        // A power of ten times a small integer: 1e-320 .. 1e308.
        8 => {
            let mantissa = f64::from(u.arbitrary::<i8>().unwrap_or(1));
            let exponent = i32::from(u.arbitrary::<i16>().unwrap_or(0) % 330);
            mantissa * 10f64.powi(exponent)
        }
        _ => f64::from(u.arbitrary::<i8>().unwrap_or(0)),
    }
}

/// A small perturbation, mostly below a few millimetres, sometimes any [`num`].
pub fn perturbation(u: &mut Unstructured) -> f64 {
    let tag: u8 = u.arbitrary().unwrap_or(0);
    match tag % 8 {
        0 => 0.0,
        1 => num(u),
        2 => f64::from(u.arbitrary::<i8>().unwrap_or(0)) * 1e-9,
        _ => f64::from(u.arbitrary::<i16>().unwrap_or(0)) * 1e-6,
    }
}

/// A fraction in [lo, hi].
pub fn fraction(u: &mut Unstructured, lo: f64, hi: f64) -> f64 {
    let t = f64::from(u.arbitrary::<u16>().unwrap_or(0)) / f64::from(u16::MAX);
    lo + (hi - lo) * t
}

/// A vector of three [`num`]s.
pub fn vector(u: &mut Unstructured) -> Vector3<f64> {
    Vector3::new(num(u), num(u), num(u))
}

/// Anchors of a fuzzed robot, 3 to 8 of them, not validated.
pub fn anchors(u: &mut Unstructured) -> Vec<[f64; 3]> {
    let n = 3 + usize::from(u.arbitrary::<u8>().unwrap_or(1) % 6);
    let mode: u8 = u.arbitrary().unwrap_or(0);
    let mut anchors: Vec<[f64; 3]> = match mode % 4 {
        // Every coordinate arbitrary.
        0 => (0..n).map(|_| [num(u), num(u), num(u)]).collect(),
        // A ring (regular polygon) of a fuzzed size, height and tilt, each anchor perturbed.
        1 | 2 => {
            let radius = match u.arbitrary::<u8>().unwrap_or(0) % 4 {
                0 => num(u).abs(),
                _ => fraction(u, 0.1, 60.0),
            };
            let height = match u.arbitrary::<u8>().unwrap_or(0) % 4 {
                0 => num(u),
                _ => fraction(u, -5.0, 40.0),
            };
            let tilt = fraction(u, -1.0, 1.0) * f64::from(u.arbitrary::<u8>().unwrap_or(0) % 2);
            let phase = fraction(u, 0.0, std::f64::consts::TAU);
            (0..n)
                .map(|k| {
                    let angle = phase + std::f64::consts::TAU * k as f64 / n as f64;
                    let (s, c) = angle.sin_cos();
                    let x = radius * c;
                    [
                        x + perturbation(u),
                        radius * s + perturbation(u),
                        height + tilt * x + perturbation(u),
                    ]
                })
                .collect()
        }
        // Small integer grid points: duplicates and collinear layouts are likely.
        _ => (0..n)
            .map(|_| {
                let mut c = || f64::from(u.arbitrary::<i8>().unwrap_or(0) % 5);
                [c(), c(), c()]
            })
            .collect(),
    };
    // Sometimes overwrite one coordinate with an arbitrary number.
    if u.arbitrary::<u8>().unwrap_or(0) % 4 == 0 {
        let i = u.choose_index(anchors.len()).unwrap_or(0);
        let k = u.choose_index(3).unwrap_or(0);
        anchors[i][k] = num(u);
    }
    anchors
}

/// A fuzzed robot (`None` when the library rejects its anchors), optionally with length
/// offsets, an anchor radius, a length tolerance, a workspace and a home pose.
pub fn robot(u: &mut Unstructured) -> Option<Robot> {
    let anchors = anchors(u);
    let flags: u8 = u.arbitrary().unwrap_or(0);
    let mut robot = if flags & (1 | 32 | 64) != 0 {
        let cables = anchors
            .iter()
            .map(|&a| {
                let mut cable = Cable::new(a);
                if flags & 1 != 0 {
                    cable = cable.with_length_offset(perturbation(u));
                }
                // Pulleys of any radius and axis the model accepts, on some cables.
                if flags & 32 != 0 && u.arbitrary::<bool>().unwrap_or(false) {
                    let r = match u.arbitrary::<u8>().unwrap_or(0) % 4 {
                        0 => num(u),
                        _ => fraction(u, 0.001, 0.5),
                    };
                    let axis = vector(u);
                    if let Ok(p) = Pulley::new(r, axis.into()) {
                        cable = cable.with_pulley(p);
                    }
                }
                if flags & 64 != 0 {
                    let spool = Spool::new(fraction(u, 0.001, 0.2), fraction(u, 0.0, 50.0))
                        .and_then(|s| s.with_buildup(fraction(u, 0.0, 1e-4)))
                        .and_then(|s| s.with_gear_ratio(num(u)));
                    if let Ok(s) = spool {
                        cable = cable.with_spool(s);
                    }
                }
                cable
            })
            .collect();
        Robot::new("fuzz", cables).ok()?
    } else {
        Robot::from_anchors("fuzz", &anchors).ok()?
    };
    if flags & 2 != 0 {
        let r = match u.arbitrary::<u8>().unwrap_or(0) % 4 {
            0 => num(u),
            _ => fraction(u, 0.0, 0.5),
        };
        robot = robot.clone().with_anchor_radius(r).unwrap_or(robot);
    }
    if flags & 4 != 0 {
        let t = match u.arbitrary::<u8>().unwrap_or(0) % 4 {
            0 => num(u),
            _ => fraction(u, 0.0, 0.05),
        };
        robot = robot.clone().with_length_tolerance(t).unwrap_or(robot);
    }
    if flags & 8 != 0 {
        let (min, max) = ([num(u), num(u), num(u)], [num(u), num(u), num(u)]);
        if let Ok(w) = Workspace::new(min, max) {
            robot = robot.clone().with_workspace(w).unwrap_or(robot);
        }
    }
    if flags & 16 != 0 {
        let p = position(u, &robot);
        let lengths = lengths(u, &robot, &p);
        robot = robot.clone().with_home(p.into(), lengths).unwrap_or(robot);
    }
    Some(robot)
}

/// A position for `robot`: mostly in (or near) its workspace box, sometimes at or above an
/// anchor, on the anchors' centroid, or arbitrary (NaN, infinite, huge).
pub fn position(u: &mut Unstructured, robot: &Robot) -> Vector3<f64> {
    let anchors: Vec<Vector3<f64>> = robot.anchors().collect();
    let pick = |u: &mut Unstructured| anchors[u.choose_index(anchors.len()).unwrap_or(0)];
    match u.arbitrary::<u8>().unwrap_or(0) % 10 {
        0 => vector(u),
        1 => pick(u),
        2 => pick(u) + Vector3::new(perturbation(u), perturbation(u), perturbation(u)),
        3 => pick(u) + Vector3::new(0.0, 0.0, fraction(u, 0.0, 10.0)),
        4 => {
            robot.anchor_centroid()
                + Vector3::new(perturbation(u), perturbation(u), perturbation(u))
        }
        5 => {
            let mut p = box_point(u, &robot.workspace_or_default());
            let k = u.choose_index(3).unwrap_or(0);
            p[k] = num(u);
            p
        }
        _ => box_point(u, &robot.workspace_or_default()),
    }
}

/// A point in `w` widened by half its size on every side.
fn box_point(u: &mut Unstructured, w: &Workspace) -> Vector3<f64> {
    Vector3::from_fn(|k, _| {
        let size = w.max[k] - w.min[k];
        w.min[k] + size * fraction(u, -0.5, 1.5)
    })
}

/// Cable-length readings for `robot`: mostly the inverse kinematics of `position` (which
/// includes the offsets) perturbed, sometimes arbitrary numbers, sometimes of the wrong count.
pub fn lengths(u: &mut Unstructured, robot: &Robot, position: &Vector3<f64>) -> Vec<f64> {
    let n = robot.cable_count();
    let mode: u8 = u.arbitrary().unwrap_or(0);
    let mut readings: Vec<f64> = match mode % 8 {
        0 => (0..n).map(|_| num(u)).collect(),
        _ => match robot.inverse_kinematics(position) {
            Ok(l) => l.iter().map(|l| l + perturbation(u)).collect(),
            Err(_) => (0..n).map(|_| num(u)).collect(),
        },
    };
    match u.arbitrary::<u8>().unwrap_or(0) % 32 {
        0 => {
            readings.pop();
        }
        1 => readings.push(num(u)),
        2 => readings.clear(),
        _ => {}
    }
    readings
}

/// Whether to print the decoded input (set `DSCR_FUZZ_DEBUG=1` when running one input).
pub fn debug() -> bool {
    static DEBUG: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *DEBUG.get_or_init(|| std::env::var_os("DSCR_FUZZ_DEBUG").is_some())
}
