//! Forward kinematics with sagging, stretching cables ([`dscr::sag`]): the system's Jacobian
//! against finite differences, and the pose recovered exactly from exact readings on random
//! robots. The readings come from the *forward* problem ([`dscr::testing::sag_readings`]):
//! at a chosen pose, horizontal forces in horizontal equilibrium, scaled until the
//! catenaries' vertical forces hold the platform; each cable's unstrained length then follows
//! from its catenary.

mod common;

use common::sag_robot;
use dscr::Error;
use dscr::catenary::{ElasticCatenary, EndForces, Span};
use dscr::sag::{SagCable, SagModel, SagOptions};
use dscr::testing::sag_readings;
use nalgebra::Vector3;
use proptest::prelude::*;

/// The span of cable `exit` to the end effector at `p`, and the horizontal unit vector from
/// the exit point to `p`.
fn span(exit: &Vector3<f64>, p: &Vector3<f64>) -> (Span, Vector3<f64>) {
    let d = p - exit;
    let x = d.x.hypot(d.y);
    (
        Span {
            horizontal: x,
            height: -d.z,
        },
        Vector3::new(d.x / x, d.y / x, 0.0),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// From a start 1 % of the size away, the pose is found again to round-off, and it
    /// reproduces the readings and the equilibrium.
    #[test]
    fn the_pose_is_exact_on_exact_readings((cables, weight, truth, r) in sag_robot(0.5)) {
        let readings = sag_readings(&cables, weight, &truth);
        prop_assume!(readings.is_some());
        let (lengths, forces) = readings.unwrap();
        let model = SagModel::new(&cables, weight).unwrap();
        let start = truth + Vector3::new(0.006, -0.005, 0.007) * r;
        let solution = model.solve(&lengths, &start).unwrap();
        prop_assert!(solution.converged, "{solution:?}");
        prop_assert!((solution.position - truth).norm() <= 1e-12 * r, "{} m off", (solution.position - truth).norm());
        let scale = weight + cables.iter().zip(&lengths).map(|(c, l)| c.weight * l).sum::<f64>();
        for (found, expected) in solution.forces().iter().zip(&forces) {
            prop_assert!((found.horizontal - expected.horizontal).abs() <= 1e-7 * scale);
            prop_assert!((found.vertical - expected.vertical).abs() <= 1e-7 * scale);
        }
        // The equilibrium to round-off.
        let mut residuals = vec![0.0; 2 * cables.len() + 3];
        model.residuals(&lengths, &solution.position, solution.forces(), &mut residuals).unwrap();
        let (spans, equilibrium) = residuals.split_at(2 * cables.len());
        prop_assert!(spans.iter().all(|r_i| r_i.abs() <= 1e-12 * r), "{spans:?}");
        prop_assert!(equilibrium.iter().all(|r_eq| r_eq.abs() <= 1e-11 * scale), "{equilibrium:?}");
        // The readings again, from the recovered pose and horizontal forces.
        for ((c, f), l0) in cables.iter().zip(solution.forces()).zip(&lengths) {
            let hung = ElasticCatenary::new(c.weight, c.ea).unwrap()
                .hang_with_horizontal_force(span(&c.exit, &solution.position).0, f.horizontal)
                .unwrap();
            prop_assert!((hung.profile.unstrained_length() - l0).abs() <= 1e-11 * r);
        }
    }

    /// The analytic Jacobian of the 2n + 3 equations against central differences, away from
    /// the solution (forces and position perturbed).
    #[test]
    fn the_system_jacobian_matches_central_differences((cables, weight, truth, r) in sag_robot(0.5)) {
        let readings = sag_readings(&cables, weight, &truth);
        prop_assume!(readings.is_some());
        let (lengths, forces) = readings.unwrap();
        let model = SagModel::new(&cables, weight).unwrap();
        let p = truth + Vector3::new(0.01, 0.02, -0.01) * r;
        let forces: Vec<EndForces> = forces
            .iter()
            .enumerate()
            .map(|(i, f)| EndForces {
                horizontal: f.horizontal * (1.0 + 0.05 * i as f64),
                vertical: f.vertical * 0.9 + 1.0,
            })
            .collect();
        let analytic = model.jacobian(&lengths, &p, &forces).unwrap();
        let size = 2 * cables.len() + 3;
        let residuals = |p: &Vector3<f64>, f: &[EndForces]| {
            let mut out = vec![0.0; size];
            model.residuals(&lengths, p, f, &mut out).unwrap();
            out
        };
        for column in 0..size {
            let (mut p_up, mut p_down) = (p, p);
            let (mut f_up, mut f_down) = (forces.clone(), forces.clone());
            let step;
            if column < 3 {
                step = 1e-6 * r;
                p_up[column] += step;
                p_down[column] -= step;
            } else {
                let (i, k) = ((column - 3) / 2, (column - 3) % 2);
                step = 1e-6 * (forces[i].horizontal + forces[i].vertical.abs());
                if k == 0 {
                    f_up[i].horizontal += step;
                    f_down[i].horizontal -= step;
                } else {
                    f_up[i].vertical += step;
                    f_down[i].vertical -= step;
                }
            }
            let (up, down) = (residuals(&p_up, &f_up), residuals(&p_down, &f_down));
            for row in 0..size {
                let numeric = (up[row] - down[row]) / (2.0 * step);
                let exact = analytic[(row, column)];
                prop_assert!(
                    (numeric - exact).abs() <= 1e-5 * (exact.abs() + 1e-3 * analytic.column(column).amax()) + 1e-9,
                    "row {row} column {column}: {exact} vs {numeric}"
                );
            }
        }
    }
}

/// The built-in robot with 2 kg and 2 mm steel cable.
fn aras_cam(ea: f64, weight: f64) -> Vec<SagCable> {
    dscr::robots::aras_cam()
        .anchors()
        .map(|a| SagCable {
            exit: a,
            ea,
            weight,
        })
        .collect()
}

#[test]
fn one_equilibrium_from_every_start_on_the_built_in_robot() {
    let cables = aras_cam(200e3, 0.015 * 9.81);
    let model = SagModel::new(&cables, 2.0 * 9.81).unwrap();
    let truth = Vector3::new(1.0, -0.5, -2.0);
    let (lengths, _) = sag_readings(&cables, 2.0 * 9.81, &truth).unwrap();
    let solution = model.solve_checked(&lengths, &truth, 0.3).unwrap();
    assert!(solution.converged);
    assert_eq!(solution.other_equilibrium, None);
    assert!((solution.position - truth).norm() < 1e-10);
    assert!(solution.iterations >= 7);
}

#[test]
fn the_straight_cable_solution_is_a_start_that_converges() {
    use dscr::fk::{ForwardKinematics, Nonlinear};
    let robot = dscr::robots::aras_cam();
    let straight = Nonlinear::new(&robot).unwrap();
    let cables = aras_cam(200e3, 0.015 * 9.81);
    let model = SagModel::new(&cables, 2.0 * 9.81).unwrap();
    let mut solved = 0;
    for truth in dscr::testing::random_poses(&robot, 200, 17) {
        // Where a cable is nearly slack it sags by decimetres, and the straight model finds
        // no consistent position: no start from it.
        let Some((lengths, _)) = sag_readings(&cables, 2.0 * 9.81, &truth) else {
            continue;
        };
        let Ok(start) = straight.solve(&lengths) else {
            continue;
        };
        let start = start.position;
        solved += 1;
        let solution = model.solve(&lengths, &start).unwrap();
        assert!(solution.converged, "{truth}: {solution:?}");
        assert!((solution.position - truth).norm() < 1e-11, "{truth}");
        assert!(solution.iterations <= 8, "{truth}: {}", solution.iterations);
    }
    assert!(solved >= 100, "{solved} poses");
}

#[test]
fn elastic_straight_cables_are_determined_again() {
    // w = 0 with a finite EA: each tension follows from its stretch, for four cables too.
    let cables = aras_cam(200e3, 0.0);
    let model = SagModel::new(&cables, 2.0 * 9.81).unwrap();
    let truth = Vector3::new(-1.0, 0.5, -2.5);
    let (lengths, forces) = sag_readings(&cables, 2.0 * 9.81, &truth).unwrap();
    let solution = model
        .solve(&lengths, &(truth + Vector3::new(0.01, 0.01, 0.01)))
        .unwrap();
    assert!(solution.converged);
    assert!((solution.position - truth).norm() < 1e-10);
    for (found, expected) in solution.forces().iter().zip(&forces) {
        assert!((found.horizontal - expected.horizontal).abs() < 1e-6);
    }
}

#[test]
fn bad_models_and_readings_are_errors_that_say_so() {
    let message = |e: Error| e.to_string();
    assert_eq!(
        message(
            SagModel::new(&aras_cam(f64::INFINITY, 0.0), 10.0)
                .unwrap()
                .solve(&[5.0; 4], &Vector3::new(0.0, 0.0, -2.0))
                .unwrap_err()
        ),
        "cable 1 has weight 0 and ea = inf: a straight inextensible cable's tension is not fixed by its length; give it a weight or a finite ea, or use the straight-cable forward kinematics"
    );
    assert_eq!(
        message(SagModel::new(&aras_cam(-5.0, 0.1), 10.0).unwrap_err()),
        "cable 1: ea = -5 must be a stiffness > 0 N (inf for an inextensible cable)"
    );
    assert_eq!(
        message(SagModel::new(&aras_cam(1e5, 0.1)[..2], 10.0).unwrap_err()),
        "the sag model takes 3 to 16 cables, got 2"
    );
    let model = SagModel::new(&aras_cam(1e5, 0.1), 10.0).unwrap();
    assert_eq!(
        message(
            model
                .solve(&[5.0, 5.0, 5.0], &Vector3::zeros())
                .unwrap_err()
        ),
        "expected 4 cable lengths, got 3"
    );
    assert!(matches!(
        model.solve(&[5.0, f64::NAN, 5.0, 5.0], &Vector3::new(0.0, 0.0, -2.0)),
        Err(Error::InvalidCableLength { cable: 2, .. })
    ));
    assert_eq!(
        message(
            model
                .solve(&[5.0; 4], &Vector3::new(-4.0, -3.0, -2.0))
                .unwrap_err()
        ),
        "cable 1: the cable is vertical: the end effector is 0 m horizontally from its exit point, too close for the catenary's vertical plane"
    );
    assert_eq!(
        message(SagOptions::default().with_max_iterations(0).unwrap_err()),
        "max_iterations must be at least 1 (got 0)"
    );
}
