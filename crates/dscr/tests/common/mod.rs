//! Random robots and poses shared by the integration tests.
//!
//! A layout puts 3 to 8 anchors on an ellipse (so no three are collinear: the layout is in
//! general position) at increasing, jittered angles, with a span from 2 m to 100 m, a centre up
//! to 1000 m from the origin, and the anchors either at one height or spread over up to 30 %
//! of the span. Poses hang below the lowest anchor, horizontally within 60 % of the ellipse.

// Each test file uses its own subset of these helpers.
#![allow(dead_code)]

use std::f64::consts::TAU;

use dscr::winch::{Pulley, Spool};
use dscr::{Cable, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;

/// Anchors on a jittered ellipse, and the ellipse they were drawn from.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Anchor positions (m), cable 1 first.
    pub anchors: Vec<[f64; 3]>,
    /// Centre of the ellipse (m); its z is the height the anchors are spread around.
    pub centre: Vector3<f64>,
    /// Semi-axes of the ellipse along x and y (m).
    pub radii: [f64; 2],
}

impl Layout {
    /// The robot with these anchors, no offsets, no radius, no workspace.
    pub fn robot(&self) -> Robot {
        Robot::from_anchors("random", &self.anchors).expect("a layout on an ellipse is valid")
    }

    /// Height of the lowest anchor (m).
    pub fn lowest(&self) -> f64 {
        self.anchors
            .iter()
            .map(|a| a[2])
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest distance between two anchors (m).
    pub fn span(&self) -> f64 {
        self.robot().span()
    }

    /// The robot as installed: anchor i moved by `errors[i]` times the span (m per m).
    pub fn installed(&self, errors: &[[f64; 3]]) -> dscr::Result<Robot> {
        let span = self.span();
        let anchors: Vec<[f64; 3]> = self
            .anchors
            .iter()
            .zip(errors)
            .map(|(a, e)| [a[0] + e[0] * span, a[1] + e[1] * span, a[2] + e[2] * span])
            .collect();
        Robot::from_anchors("installed", &anchors)
    }
}

/// Span (m), log-uniform from 2 m to 100 m.
fn span() -> impl Strategy<Value = f64> {
    (2f64.ln()..100f64.ln()).prop_map(f64::exp)
}

/// How the anchor heights of a layout differ.
#[derive(Debug, Clone, Copy)]
pub enum Heights {
    /// All anchors at one height.
    Flat,
    /// Heights spread uniformly over this fraction of the span (centred on the layout's).
    Spread(f64),
    /// Flat or spread over 30 % of the span, at random.
    Any,
}

/// A random layout of `cables` anchors with `heights`.
pub fn layout_with(
    cables: std::ops::RangeInclusive<usize>,
    heights: Heights,
) -> impl Strategy<Value = Layout> {
    let spread = match heights {
        Heights::Flat => Just(0.0).boxed(),
        Heights::Spread(s) => Just(s).boxed(),
        Heights::Any => prop_oneof![Just(0.0), Just(0.3)].boxed(),
    };
    (
        cables,
        span(),
        proptest::array::uniform3(-1000.0f64..1000.0),
        0.6f64..1.0,
        0.0..TAU,
        spread,
    )
        .prop_flat_map(|(n, span, centre, aspect, rotation, spread)| {
            (
                Just((span, centre, aspect, rotation, spread)),
                proptest::collection::vec(-0.35f64..0.35, n),
                proptest::collection::vec(-0.5f64..0.5, n),
            )
        })
        .prop_map(
            |((span, centre, aspect, rotation, spread), jitter, heights)| {
                let n = jitter.len();
                let rx = span / 2.0;
                let ry = rx * aspect;
                let anchors = jitter
                    .iter()
                    .zip(&heights)
                    .enumerate()
                    .map(|(k, (j, h))| {
                        // Jitter below half the spacing keeps the angles increasing.
                        let angle = rotation + (k as f64 + j) * TAU / n as f64;
                        let z = if spread == 0.0 {
                            centre[2]
                        } else {
                            centre[2] + h * spread * span
                        };
                        [
                            centre[0] + rx * angle.cos(),
                            centre[1] + ry * angle.sin(),
                            z,
                        ]
                    })
                    .collect();
                Layout {
                    anchors,
                    centre: Vector3::from(centre),
                    radii: [rx, ry],
                }
            },
        )
}

/// A random layout of 3 to 8 cables, flat or not.
pub fn layout() -> impl Strategy<Value = Layout> {
    layout_with(3..=8, Heights::Any)
}

/// A pose below `layout`: horizontally within 60 % of the ellipse, and from
/// `depth.start` to `depth.end` spans (fractions of the span) below the lowest anchor. With
/// three anchors also that far below their plane (measured vertically): a pose above a tilted
/// triangle's plane has the same lengths as its mirror image below it, and a suspended robot
/// cannot hang there.
pub fn position_below(
    layout: &Layout,
    depth: std::ops::Range<f64>,
) -> impl Strategy<Value = Vector3<f64>> + use<> {
    let centre = layout.centre;
    let [rx, ry] = layout.radii;
    let lowest = layout.lowest();
    let span = layout.span();
    let plane = (layout.anchors.len() == 3).then(|| {
        let a: Vec<Vector3<f64>> = layout.anchors.iter().map(|a| Vector3::from(*a)).collect();
        let normal = (a[1] - a[0]).cross(&(a[2] - a[0]));
        (a[0], normal / normal.z)
    });
    (0.0f64..0.6, 0.0..TAU, depth).prop_map(move |(rho, angle, depth)| {
        let x = centre.x + rho * rx * angle.cos();
        let y = centre.y + rho * ry * angle.sin();
        let mut z = lowest - depth * span;
        if let Some((a, n)) = plane {
            let on_plane = a.z - n.x * (x - a.x) - n.y * (y - a.y);
            z = z.min(on_plane - depth * span);
        }
        Vector3::new(x, y, z)
    })
}

/// A random layout and a pose from 5 % to 150 % of the span below its lowest anchor.
pub fn layout_and_position() -> impl Strategy<Value = (Layout, Vector3<f64>)> {
    layout().prop_flat_map(|l| {
        let p = position_below(&l, 0.05..1.5);
        (Just(l), p)
    })
}

/// A random robot and a pose below it.
pub fn robot_and_position() -> impl Strategy<Value = (Robot, Vector3<f64>)> {
    layout_and_position().prop_map(|(l, p)| (l.robot(), p))
}

/// Distance (m) of `p` below the plane through anchors 1-3 (normal pointing up); negative
/// when `p` is above it.
pub fn depth_below_first_three(robot: &Robot, p: &Vector3<f64>) -> f64 {
    let a: Vec<Vector3<f64>> = robot.anchors().take(3).collect();
    let mut normal = (a[1] - a[0]).cross(&(a[2] - a[0])).normalize();
    if normal.z < 0.0 {
        normal = -normal;
    }
    -(p - a[0]).dot(&normal)
}

/// A robot with `layout`'s anchors and a length offset per cable (m).
pub fn with_offsets(layout: &Layout, offsets: &[f64]) -> Robot {
    let cables = layout
        .anchors
        .iter()
        .zip(offsets)
        .map(|(&a, &o)| Cable::new(a).with_length_offset(o))
        .collect();
    Robot::new("offsets", cables).expect("a layout on an ellipse is valid")
}

/// `|p - a|` for every anchor of `robot` (m), computed here rather than by the library.
pub fn distances(robot: &Robot, p: &Vector3<f64>) -> Vec<f64> {
    robot
        .cables()
        .iter()
        .map(|c| {
            let d = p - c.anchor;
            (d.x * d.x + d.y * d.y + d.z * d.z).sqrt()
        })
        .collect()
}

/// A unit axis from two angles: any direction.
pub fn axis(polar: f64, azimuth: f64) -> [f64; 3] {
    [
        polar.sin() * azimuth.cos(),
        polar.sin() * azimuth.sin(),
        polar.cos(),
    ]
}

/// A random robot of the shared layouts, with a pulley (random radius and axis, the axis
/// pointing up within 60 degrees) on some cables and a spool on every cable or none.
pub fn winch_robot() -> impl Strategy<Value = (Robot, Vector3<f64>)> {
    (
        layout_and_position(),
        proptest::collection::vec((any::<bool>(), 0.005..0.3f64, 0.0..1.0f64, 0.0..TAU), 8),
        any::<bool>(),
        0.0..2e-5f64,
    )
        .prop_map(|((layout, p), pulleys, spools, buildup)| {
            let robot = layout.robot();
            let cables: Vec<Cable> = robot
                .cables()
                .iter()
                .zip(&pulleys)
                .enumerate()
                .map(|(i, (c, &(on, r, tilt, az)))| {
                    let mut cable = c.clone();
                    // Cable 1 always has one, so every case tests a pulley.
                    if on || i == 0 {
                        cable = cable.with_pulley(Pulley::new(r, axis(tilt, az)).unwrap());
                    }
                    if spools {
                        // Motor angle 0 at the anchor: every length pays out, and the spool
                        // radius grows with it.
                        cable = cable.with_spool(
                            Spool::new(0.03, 0.0)
                                .unwrap()
                                .with_buildup(buildup)
                                .unwrap(),
                        );
                    }
                    cable
                })
                .collect();
            (Robot::new("winches", cables).unwrap(), p)
        })
}

/// A random robot for the sag model: 3 to 8 exit points around a circle of radius `r` (3 to
/// 30 m) at heights up to 0.3 r, a pose below them and horizontally within `reach` r of the
/// centre, the platform's weight (N) of a mass of 0.5 to 30 kg, and per cable a weight of 0 to
/// 1 N/m and an EA of 1e4 to 1e7 N. Gives the cables, the weight, the pose and `r`.
pub fn sag_robot(
    reach: f64,
) -> impl Strategy<Value = (Vec<dscr::sag::SagCable>, f64, Vector3<f64>, f64)> {
    (3usize..=8, 3.0..30.0f64, 0.5..30.0f64).prop_flat_map(move |(n, r, mass)| {
        (
            proptest::collection::vec((-0.3..0.3f64, 0.0..0.3f64, 0.0..1.0f64, 4.0..7.0f64), n),
            (-reach..reach, -reach..reach, 0.2..1.0f64),
            Just((r, mass)),
        )
            .prop_map(move |(per_cable, (px, py, depth), (r, mass))| {
                let cables = per_cable
                    .iter()
                    .enumerate()
                    .map(|(k, &(jitter, height, weight, log_ea))| {
                        let angle = (k as f64 + jitter) * TAU / n as f64;
                        dscr::sag::SagCable {
                            exit: Vector3::new(r * angle.cos(), r * angle.sin(), height * r),
                            ea: 10f64.powf(log_ea),
                            weight,
                        }
                    })
                    .collect();
                (
                    cables,
                    mass * 9.81,
                    Vector3::new(px * r, py * r, -depth * r),
                    r,
                )
            })
    })
}
