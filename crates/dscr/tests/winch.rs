//! The pulley and spool models ([`dscr::winch`]) checked against independent computations:
//! finite differences for the gradients, the straight cable as the radius goes to zero, a
//! brute-force tangent search and a polyline of the arc for the length, a numerical
//! integration of the growing spool radius for the wound length; and forward kinematics that
//! is exact on exact readings on random robots with pulleys and spools.

mod common;

use std::f64::consts::{PI, TAU};

use dscr::fk::{FkOptions, ForwardKinematics, Method, Nonlinear, Warning};
use dscr::winch::{Pulley, PulleyTrouble, Spool};
use dscr::{Cable, Robot};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A unit axis from two angles: any direction.
fn axis(polar: f64, azimuth: f64) -> [f64; 3] {
    [
        polar.sin() * azimuth.cos(),
        polar.sin() * azimuth.sin(),
        polar.cos(),
    ]
}

/// A position relative to the anchor at least `2 r` from the swivel axis and from the pulley.
fn relative_position() -> impl Strategy<Value = (f64, [f64; 3], Vector3<f64>)> {
    (
        0.005..0.3f64,
        0.0..PI,
        0.0..TAU,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        0.5..20.0f64,
    )
        .prop_filter_map(
            "far enough from the axis",
            |(r, pol, az, x, y, z, scale)| {
                let a = axis(pol, az);
                let p = Vector3::new(x, y, z) * scale;
                let along = Vector3::from(a).dot(&p);
                let rho = (p - Vector3::from(a) * along).norm();
                (rho > 3.0 * r && p.norm() > 4.0 * r).then_some((r, a, p))
            },
        )
}

/// The same path found by brute force: in the pulley's plane (axis and position), the exit
/// angle where the line to the position is tangent to the circle, by bisection on the
/// tangency condition; the arc measured as a polyline of many chords.
fn brute_force_length(r: f64, axis: [f64; 3], p: &Vector3<f64>) -> f64 {
    let a = Vector3::from(axis).normalize();
    let up = p.dot(&a);
    let out = (p - a * up).norm();
    let outward = (p - a * up) / out;
    // In-plane coordinates (u along `outward`, v along the axis); the centre is at (r, 0),
    // and the groove point (the anchor) at (0, 0). A point on the circle at wrap angle t
    // (from the anchor's side, over the top towards the position):
    let on_circle = |t: f64| (r - r * t.cos(), r * t.sin());
    // Tangency: the radius at t is perpendicular to the line from the point to P.
    let tangency = |t: f64| {
        let (cu, cv) = on_circle(t);
        let (ru, rv) = (cu - r, cv);
        ru * (out - cu) + rv * (up - cv)
    };
    // The wrap angle is where the tangency changes sign from the position's side: scan, then
    // bisect the first bracket after which the line no longer cuts the circle.
    let steps = 20000;
    let mut lo = 0.0;
    let mut found = None;
    for k in 1..=steps {
        let t = TAU * k as f64 / steps as f64;
        let (f0, f1) = (tangency(lo), tangency(t));
        if f0 != 0.0 && f0.signum() != f1.signum() {
            // The departing tangent goes away from the centre: the position lies on the
            // outward side of the radius' normal.
            let (mut a0, mut a1) = (lo, t);
            for _ in 0..200 {
                let m = 0.5 * (a0 + a1);
                if tangency(a0).signum() == tangency(m).signum() {
                    a0 = m;
                } else {
                    a1 = m;
                }
            }
            let t = 0.5 * (a0 + a1);
            let (cu, cv) = on_circle(t);
            // Direction of travel at t is (sin t, cos t) (d/dt of the point, over r); the
            // line to P must continue it.
            if (out - cu) * t.sin() + (up - cv) * t.cos() > 0.0 {
                found = Some(t);
                break;
            }
        }
        lo = t;
    }
    let wrap = found.expect("a tangent exists from a point outside the circle");
    let chords = 100_000;
    let arc: f64 = (0..chords)
        .map(|k| {
            let (u0, v0) = on_circle(wrap * k as f64 / chords as f64);
            let (u1, v1) = on_circle(wrap * (k + 1) as f64 / chords as f64);
            (u1 - u0).hypot(v1 - v0)
        })
        .sum();
    let (cu, cv) = on_circle(wrap);
    let _ = outward;
    arc + (out - cu).hypot(up - cv)
}

#[test]
fn the_length_agrees_with_a_brute_force_tangent_and_a_polyline_arc() {
    let cases = [
        (0.03, [0.0, 0.0, 1.0], Vector3::new(3.0, 4.0, -2.0)),
        (0.3, [0.0, 0.0, 1.0], Vector3::new(0.5, 0.1, -3.0)),
        (0.1, [0.3, -0.2, 1.0], Vector3::new(-2.0, 1.0, -0.5)),
        (0.05, [1.0, 0.0, 0.0], Vector3::new(0.5, 1.0, 2.0)),
        // Nearer the axis than the pulley's centre, below it: more than half a turn.
        (0.2, [0.0, 0.0, 1.0], Vector3::new(0.1, 0.0, -3.0)),
    ];
    for (r, axis, p) in cases {
        let path = Pulley::new(r, axis).unwrap().path(&p).unwrap();
        let brute = brute_force_length(r, axis, &p);
        // The polyline undercuts the arc by about r wrap^3 / (24 chords^2).
        assert!(
            (path.length - brute).abs() < 1e-9,
            "r {r} axis {axis:?} p {p}: {} vs brute force {brute}",
            path.length
        );
        // The exit point is on the circle and the straight part is tangent there.
        let centre_dir = (p - Vector3::from(axis).normalize()
            * p.dot(&Vector3::from(axis).normalize()))
        .normalize();
        let centre = centre_dir * r;
        assert!(((path.exit - centre).norm() - r).abs() < 1e-12);
        assert!((path.exit - centre).dot(&path.direction).abs() < 1e-9);
        assert!((path.free_length - (p - path.exit).norm()).abs() < 1e-12);
    }
}

#[test]
fn positions_without_a_path_are_errors_that_say_which() {
    let pulley = Pulley::new(0.1, [0.0, 0.0, 1.0]).unwrap();
    assert_eq!(
        pulley.path(&Vector3::new(0.0, 0.0, -2.0)),
        Err(PulleyTrouble::OnSwivelAxis)
    );
    assert_eq!(
        pulley.path(&Vector3::new(0.12, 0.0, -0.01)),
        Err(PulleyTrouble::InsidePulley)
    );
    let robot = Robot::new(
        "mast",
        vec![
            Cable::new([0.0, 0.0, 0.0]).with_pulley(pulley),
            Cable::new([4.0, 0.0, 0.0]),
            Cable::new([0.0, 4.0, 0.0]),
        ],
    )
    .unwrap();
    let error = robot
        .inverse_kinematics(&Vector3::new(0.0, 0.0, -2.0))
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("cable 1") && error.contains("swivel axis"),
        "{error}"
    );
    for bad in [
        Pulley::new(-0.01, [0.0, 0.0, 1.0]),
        Pulley::new(0.0, [0.0, 0.0, 1.0]),
        Pulley::new(0.01, [0.0, 0.0, 0.0]),
        Pulley::new(0.01, [f64::NAN, 0.0, 1.0]),
    ] {
        assert!(bad.is_err());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_gradients_match_finite_differences((r, axis, p) in relative_position()) {
        let pulley = Pulley::new(r, axis).unwrap();
        let path = pulley.path(&p).unwrap();
        let h = 1e-6 * p.norm();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let fd = (pulley.path(&(p + e)).unwrap().length
                - pulley.path(&(p - e)).unwrap().length)
                / (2.0 * h);
            prop_assert!((fd - path.direction[k]).abs() < 1e-6, "d/dP{k}: {fd} vs {}", path.direction[k]);
        }
        let hr = 1e-6 * r;
        let fd_r = (pulley.with_radius(r + hr).unwrap().path(&p).unwrap().length
            - pulley.with_radius(r - hr).unwrap().path(&p).unwrap().length)
            / (2.0 * hr);
        prop_assert!((fd_r - path.d_radius).abs() < 1e-5 * (1.0 + fd_r.abs()), "d/dr: {fd_r} vs {}", path.d_radius);
        prop_assert!((path.direction.norm() - 1.0).abs() < 1e-12);
        // The path is never shorter than the straight distance, and at most pi r plus the
        // exit point's 2 r longer.
        prop_assert!(path.length >= p.norm() - 1e-12 * p.norm());
        prop_assert!(path.length <= p.norm() + (PI + 2.0) * r);
    }

    #[test]
    fn a_vanishing_pulley_is_the_straight_cable((_, axis, p) in relative_position()) {
        let path = Pulley::new(1e-9, axis).unwrap().path(&p).unwrap();
        prop_assert!((path.length - p.norm()).abs() < 1e-8);
        prop_assert!((path.direction - p / p.norm()).norm() < 1e-8);
    }

    #[test]
    fn the_spool_length_is_the_integral_of_its_growing_radius(
        r0 in 0.005..0.1f64,
        buildup in 0.0..1e-4f64,
        gear in prop_oneof![0.1..50.0f64, -50.0..-0.1f64],
        advantage in 0.5..8.0f64,
        theta in -3600.0..36000.0f64,
    ) {
        let spool = Spool::new(r0, 5.0).unwrap()
            .with_buildup(buildup).unwrap()
            .with_gear_ratio(gear).unwrap()
            .with_mechanical_advantage(advantage).unwrap();
        prop_assume!(spool.radius_at(theta) > 0.2 * r0 && spool.radius_at(0.0) > 0.0);
        // ds = r(s) dphi with r(s) = sqrt(r0^2 + k s): integrate by RK4 from phi = 0.
        let phi = theta.to_radians() / gear;
        let steps = 2000;
        let h = phi / steps as f64;
        let f = |s: f64| (r0 * r0 + buildup * s).max(0.0).sqrt();
        let mut s = 0.0;
        for _ in 0..steps {
            let k1 = f(s);
            let k2 = f(s + 0.5 * h * k1);
            let k3 = f(s + 0.5 * h * k2);
            let k4 = f(s + h * k3);
            s += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
        }
        let length = spool.length(theta).unwrap();
        prop_assert!((length - (5.0 + s / advantage)).abs() < 1e-9 * (1.0 + s.abs()));
        let back = spool.motor_angle(length).unwrap();
        prop_assert!((back - theta).abs() < 1e-7 * (1.0 + theta.abs()));
        let h = 1e-6 * r0;
        let fd = (spool.with_radius(r0 + h).unwrap().length(theta).unwrap()
            - spool.with_radius(r0 - h).unwrap().length(theta).unwrap()) / (2.0 * h);
        prop_assert!((fd - spool.d_length_d_radius(theta)).abs() < 1e-6 * (1.0 + fd.abs()));
    }
}

/// A random robot of the shared layouts, with a pulley (random radius and axis, the axis
/// pointing up within 60 degrees) on some cables and a spool on every cable or none.
fn winch_robot() -> impl Strategy<Value = (Robot, Vector3<f64>)> {
    (
        common::layout_and_position(),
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// `nonlinear` with the full model is exact on exact readings (lengths, or motor angles
    /// through the spools); the closed forms iterate to the model and are exact on the
    /// cables they use.
    #[test]
    fn forward_kinematics_is_exact_on_exact_readings_with_pulleys((robot, truth) in winch_robot()) {
        let readings = match robot.inverse_kinematics(&truth) {
            Ok(r) => r,
            // A random pose on a pulley's swivel axis or in its circle has no path.
            Err(_) => return Ok(()),
        };
        let scale = robot.span() + truth.norm();
        let solution = Nonlinear::new(&robot).unwrap().solve(&readings).unwrap();
        prop_assert!(solution.converged);
        prop_assert!(solution.residual_max < 1e-9 * scale);
        // Three cables near their plane can have two admissible poses for one set of
        // lengths; the solver then says so, and returns one of them.
        if !solution.warnings.contains(Warning::AmbiguousMirror) {
            prop_assert!((solution.position - truth).norm() < 1e-7 * scale,
                "nonlinear off by {:e}: {solution:?}", (solution.position - truth).norm());
        }
        if robot.has_spools() {
            let angles = robot.motor_angles(&truth).unwrap();
            let back = robot.readings_from_motor_angles(&angles).unwrap();
            for (a, b) in back.iter().zip(&readings) {
                prop_assert!((a - b).abs() < 1e-9 * scale);
            }
        }
        let least_squares = Method::LeastSquares
            .solver(&robot, FkOptions::for_robot(&robot))
            .unwrap()
            .solve(&readings);
        // Exact unless it says why not (it did not reach the model, the pose is near a
        // singularity, or the fixed point it reached does not fit the readings).
        if let Ok(s) = least_squares
            && s.warnings.is_empty()
        {
            prop_assert!((s.position - truth).norm() < 1e-6 * scale,
                "least squares off by {:e}: {s:?} n={}", (s.position - truth).norm(), robot.cable_count());
        }
    }
}
