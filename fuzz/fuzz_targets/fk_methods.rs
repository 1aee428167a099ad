//! Every forward-kinematics method on a fuzzed robot (3 to 8 anchors, any layout the library
//! accepts), anchor radius and readings: `solve`, `solve_position` and `solve_near` never
//! panic, an `Ok` position is finite, and `solve_position` agrees with `solve` (same position,
//! same success), as `ForwardKinematics::solve_position` documents.
//!
//! The geometric solver gets a coarse centroid tolerance (0.4 % to 40 % of the anchor radius,
//! at least 1 mm, times the readings over the span when they exceed it) so one execution
//! stays fast: its cost grows with the region's width over the tolerance.

#![no_main]

use arbitrary::Unstructured;
use dscr::fk::{FkOptions, ForwardKinematics, Geometric, Method};
use dscr_fuzz::{fraction, lengths, num, position};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;

fn finite(p: &Vector3<f64>) -> bool {
    p.iter().all(|c| c.is_finite())
}

fn options(u: &mut Unstructured, robot: &dscr::Robot) -> FkOptions {
    let mut options = FkOptions::for_robot(robot);
    let flags: u8 = u.arbitrary().unwrap_or(0);
    if flags & 1 != 0 {
        options = options.with_length_tolerance(num(u)).unwrap_or(options);
    }
    if flags & 2 != 0 {
        options = options.with_condition_limit(num(u)).unwrap_or(options);
    }
    if flags & 4 != 0 {
        let iterations = 1 + u32::from(u.arbitrary::<u8>().unwrap_or(0));
        options = options.with_max_iterations(iterations).unwrap_or(options);
    }
    options
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Some(robot) = dscr_fuzz::robot(&mut u) else {
        return;
    };
    // The anchor radius the geometric method needs: set only when positive and finite.
    let radius = match u.arbitrary::<u8>().unwrap_or(0) % 4 {
        0 => num(&mut u),
        _ => fraction(&mut u, 0.0, 0.5),
    };
    let robot = if radius > 0.0 && radius.is_finite() {
        robot.clone().with_anchor_radius(radius).unwrap_or(robot)
    } else {
        robot
    };
    let options = options(&mut u, &robot);
    let truth = position(&mut u, &robot);
    let readings = lengths(&mut u, &robot, &truth);
    // Readings far beyond the robot make a wide, thin region: its width over the tolerance
    // sets the grid, so the tolerance grows with them as well.
    let far = readings
        .iter()
        .filter(|l| l.is_finite())
        .fold(0.0f64, |m, l| m.max(l.abs()))
        / robot.span().max(1e-9);
    let tolerance = fraction(&mut u, 4e-3, 0.4) * options.anchor_radius().max(0.25) * far.max(1.0);
    let previous = position(&mut u, &robot);
    if dscr_fuzz::debug() {
        eprintln!(
            "robot:\n{}\noptions: {options:?}\ngeometric tolerance: {tolerance:?}\nreadings: {readings:?}\nprevious: {previous:?}",
            robot.to_toml_string()
        );
    }

    for method in Method::ALL {
        let solver: Box<dyn ForwardKinematics> = if method == Method::Geometric {
            match Geometric::with_options(&robot, options).and_then(|g| g.with_tolerance(tolerance))
            {
                Ok(g) => {
                    // The home offset, computed at first use: Ok only when finite.
                    if let Ok(offset) = g.home_offset() {
                        assert!(
                            finite(&offset),
                            "geometric: a non-finite home offset {offset:?}"
                        );
                    }
                    Box::new(g)
                }
                Err(_) => continue,
            }
        } else {
            match method.solver(&robot, options) {
                Ok(s) => s,
                Err(_) => continue,
            }
        };
        assert_eq!(solver.method(), method);
        let solved = solver.solve(&readings);
        if let Ok(s) = &solved {
            assert!(
                finite(&s.position),
                "{method}: solve returned Ok with a non-finite position {:?} for readings {readings:?}",
                s.position
            );
        }
        let position = solver.solve_position(&readings);
        if let Ok(p) = &position {
            assert!(
                finite(p),
                "{method}: solve_position returned Ok with a non-finite position {p:?} for readings {readings:?}"
            );
        }
        match (&solved, &position) {
            (Ok(s), Ok(p)) => assert_eq!(
                s.position, *p,
                "{method}: solve and solve_position disagree for readings {readings:?}"
            ),
            (Err(_), Err(_)) => {}
            _ => panic!(
                "{method}: solve gives {:?} but solve_position gives {position:?} for readings {readings:?}",
                solved.map(|s| s.position)
            ),
        }
        if let Ok(s) = solver.solve_near(&readings, &previous) {
            assert!(
                finite(&s.position),
                "{method}: solve_near returned Ok with a non-finite position {:?} for readings {readings:?}, previous {previous:?}",
                s.position
            );
        }
    }
});
