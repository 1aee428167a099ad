//! What the cargo-fuzz targets (`fuzz/`, see its README) found, each kept as a test. Every
//! case once returned a NaN or infinite position, Jacobian or residual as `Ok`; each is now
//! an error that says which value is out of range (`dscr::MAX_MAGNITUDE`, 1e9 m).

use dscr::fk::Method;
use dscr::{Error, Robot, robots};
use nalgebra::Vector3;

fn out_of_range<T: std::fmt::Debug>(result: dscr::Result<T>) -> bool {
    matches!(
        result,
        Err(Error::OutOfRange { .. } | Error::AnchorTooLarge { .. })
    )
}

/// `csv_rows/nonlinear-huge-reading-nan`, `fk_methods/least-squares-huge-reading-inf`:
/// readings of 1e200 to 1e308 m overflowed the squares; nonlinear returned NaN, least squares
/// infinity.
#[test]
fn huge_readings_are_out_of_range_for_every_method() {
    let robot = robots::aras_cam();
    for reading in [1e10, 1e200, 1e300, f64::MAX] {
        for method in Method::STRAIGHT_CABLE {
            let solver = method
                .solver(&robot, dscr::fk::FkOptions::for_robot(&robot))
                .expect("the built-in robot suits every method");
            let readings = [5.0, 5.0, reading, 5.0];
            assert!(
                out_of_range(solver.solve(&readings)),
                "{method} {reading:e}"
            );
            assert!(
                out_of_range(solver.solve_position(&readings)),
                "{method} {reading:e}"
            );
            assert!(
                out_of_range(solver.solve_near(&readings, &Vector3::new(0.0, 0.0, -2.0))),
                "{method} {reading:e}"
            );
        }
    }
}

/// `fk_methods/nonlinear-huge-anchors-nan`: a robot about 1e152 m across gave NaN positions.
#[test]
fn huge_anchors_are_out_of_range() {
    for scale in [2e9, 1e152, 1e300] {
        let anchors = [
            [scale, 0.0, 0.0],
            [0.0, scale, 0.0],
            [-scale, 0.0, 0.0],
            [0.0, -scale, 0.0],
        ];
        assert!(
            out_of_range(Robot::from_anchors("huge", &anchors)),
            "{scale:e}"
        );
    }
    // Near the limit the robot is valid and its kinematics exact.
    let s = dscr::MAX_MAGNITUDE / 2.0;
    let robot = Robot::from_anchors(
        "large",
        &[[s, 0.0, 0.0], [0.0, s, 0.0], [-s, 0.0, 0.0], [0.0, -s, 0.0]],
    )
    .expect("anchors at the limit are valid");
    let truth = Vector3::new(1e7, -2e7, -1e8);
    let lengths = robot.inverse_kinematics(&truth).expect("within range");
    for method in [
        Method::Conventional,
        Method::LeastSquares,
        Method::Nonlinear,
    ] {
        let solver = method
            .solver(&robot, dscr::fk::FkOptions::for_robot(&robot))
            .expect("valid");
        let p = solver.solve(&lengths).expect("solves").position;
        assert!((p - truth).norm() < 1e-6 * s, "{method}: {p}");
    }
}

/// `fk_methods/geometric-huge-anchor-radius-nan`, `fk_methods/geometric-huge-home-length-inf`:
/// an anchor radius of 1e300 m, or home lengths of 1e300 m, gave the geometric method a NaN
/// centroid or an infinite home offset.
#[test]
fn huge_radius_and_home_lengths_are_out_of_range() {
    let robot = robots::aras_cam();
    assert!(out_of_range(robot.clone().with_anchor_radius(1e300)));
    assert!(out_of_range(robot.clone().with_length_tolerance(1e300)));
    assert!(out_of_range(
        dscr::fk::FkOptions::for_robot(&robot).with_anchor_radius(1e300)
    ));
    // Home readings that far from the home position's distances are refused with the home
    // pose itself now, before any solver sees them.
    let home = robot.clone().with_home([0.0, 0.0, -2.0], vec![1e300; 4]);
    assert!(
        matches!(home, Err(dscr::Error::InconsistentHome { cable: 1, .. })),
        "{home:?}"
    );
}

/// `sensitivity/jacobians-overflow-singular-nan`: a position of 1e300 m gave a Jacobian with
/// NaN in it.
#[test]
fn huge_positions_are_out_of_range() {
    let robot = robots::aras_cam();
    let p = Vector3::new(1e300, -1e300, -1e300);
    assert!(out_of_range(dscr::sensitivity::jacobians(&robot, &p)));
    assert!(out_of_range(robot.inverse_kinematics(&p)));
}
