//! A solve and an inverse kinematics into a buffer allocate nothing, for every cable count.
//!
//! A counting wrapper around the system allocator counts, per thread, the allocations made
//! while a flag is set, so the test harness's own threads do not disturb the count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::TAU;

use dscr::Robot;
use dscr::fk::{FkOptions, Method};
use nalgebra::Vector3;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with` because the allocator also runs while thread-locals are torn down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded unchanged to `System`; counting touches only const
// thread-locals, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread by `f`.
fn allocations<T>(f: impl FnOnce() -> T) -> (usize, T) {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|on| on.set(true));
    let value = f();
    COUNTING.with(|on| on.set(false));
    (ALLOCATIONS.with(Cell::get), value)
}

/// n anchors on a circle of radius 5 m, `step` (m) higher each.
fn robot(n: usize, step: f64) -> Robot {
    let anchors: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let angle = k as f64 * TAU / n as f64 + 0.1;
            [5.0 * angle.cos(), 5.0 * angle.sin(), step * k as f64]
        })
        .collect();
    Robot::from_anchors("circle", &anchors).unwrap()
}

#[test]
fn the_counter_sees_an_allocation() {
    let (count, v) = allocations(|| vec![1.0f64; 8]);
    assert!(count >= 1, "the counting allocator does not count");
    assert_eq!(v.len(), 8);
}

#[test]
fn a_solve_allocates_nothing() {
    let truth = Vector3::new(0.3, -0.4, -3.0);
    // One height (the paper's form) and different heights (coplanar for 3, else full rank).
    for (n, step) in (3..=8).flat_map(|n| [(n, 0.0), (n, 0.4)]) {
        let robot = robot(n, step);
        let readings = robot.inverse_kinematics(&truth).unwrap();
        let mut noisy = readings.clone();
        noisy[0] += 0.003;
        let too_short = vec![0.5; n];
        let mut invalid = readings.clone();
        invalid[n - 1] = f64::NAN;
        // Every method, geometric included (it needs an anchor radius and gives the centroid
        // of a region of that size, not the pose to round-off).
        let options = FkOptions::for_robot(&robot)
            .with_anchor_radius(0.05)
            .unwrap();
        for method in Method::STRAIGHT_CABLE {
            let solver = method.solver(&robot, options).unwrap();
            for lengths in [&readings, &noisy] {
                let (count, solution) = allocations(|| solver.solve(lengths));
                let solution = solution.unwrap();
                assert_eq!(count, 0, "{method} with {n} cables");
                if lengths == &readings && method == Method::Geometric {
                    let region = solution.region.unwrap();
                    assert!((solution.position - truth).norm() <= region.max_distance);
                } else if lengths == &readings {
                    assert!(
                        (solution.position - truth).norm() < 1e-9,
                        "{method}, {n}: {solution:?}"
                    );
                }
                let (count, solution) = allocations(|| solver.solve_near(lengths, &truth));
                assert!(solution.is_ok());
                assert_eq!(count, 0, "{method} warm, {n} cables");
            }
            // A failure is a value built without the heap too: an invalid reading, and
            // lengths too short to meet (an error or a flagged estimate, by method).
            let (count, result) = allocations(|| solver.solve(&invalid));
            assert!(result.is_err(), "{method}, {n}");
            assert_eq!(count, 0, "{method} failing, {n} cables");
            let (count, _) = allocations(|| solver.solve(&too_short));
            assert_eq!(count, 0, "{method} on short lengths, {n} cables");
        }
    }
}

#[test]
fn inverse_kinematics_into_allocates_nothing() {
    for n in 3..=8 {
        let robot = robot(n, 0.4);
        let mut lengths = vec![0.0; n];
        let p = Vector3::new(0.5, 0.25, -2.0);
        let (count, result) = allocations(|| robot.inverse_kinematics_into(&p, &mut lengths));
        assert!(result.is_ok());
        assert_eq!(count, 0, "{n} cables");
        for (l, a) in lengths.iter().zip(robot.anchors()) {
            assert!((l - (p - a).norm()).abs() < 1e-12);
        }
    }
}

#[test]
fn a_sag_solve_allocates_nothing() {
    use dscr::catenary::{ElasticCatenary, Span};
    use dscr::sag::{SagCable, SagModel};
    let truth = Vector3::new(0.3, -0.4, -3.0);
    for n in 3..=8 {
        let cables: Vec<SagCable> = robot(n, 0.4)
            .anchors()
            .map(|exit| SagCable {
                exit,
                ea: 200e3,
                weight: 0.15,
            })
            .collect();
        let model = SagModel::new(&cables, 20.0).unwrap();
        let (lengths, forces) = dscr::testing::sag_readings(&cables, 20.0, &truth).unwrap();
        let start = truth + Vector3::new(0.01, 0.02, -0.01);
        let (count, solution) = allocations(|| model.solve(&lengths, &start));
        assert_eq!(count, 0, "sag solve, {n} cables");
        assert!((solution.unwrap().position - truth).norm() < 1e-10);
        let (count, solution) = allocations(|| model.solve_checked(&lengths, &start, 0.2));
        assert_eq!(count, 0, "sag multi-start, {n} cables");
        assert!(solution.unwrap().converged);
        let (count, solution) = allocations(|| model.solve_from(&lengths, &start, &forces));
        assert_eq!(count, 0, "sag warm solve, {n} cables");
        assert!(solution.unwrap().converged);
        // A failure is a value built without the heap too.
        let (count, result) = allocations(|| model.solve(&lengths[1..], &start));
        assert!(result.is_err());
        assert_eq!(count, 0, "sag failing, {n} cables");
    }
    let cable = ElasticCatenary::new(0.15, 200e3).unwrap();
    let span = Span {
        horizontal: 3.0,
        height: 4.0,
    };
    let (count, solved) = allocations(|| cable.end_forces(span, 5.001));
    assert_eq!(count, 0);
    assert!(solved.is_ok());
    let (count, hung) = allocations(|| cable.hang_with_horizontal_force(span, 30.0));
    assert_eq!(count, 0);
    assert!(hung.is_ok());
}

/// The sag inverse kinematics and the `sag` forward-kinematics method (its straight-cable
/// start, the multi-start check and the diagnostics), cold and warm, allocate nothing.
#[test]
fn the_sag_method_and_inverse_kinematics_allocate_nothing() {
    use dscr::fk::ForwardKinematics;
    use dscr::sag::SagModel;
    use dscr::{Cable, CableMaterial, Platform};
    let steel = CableMaterial::default()
        .with_ea(200e3)
        .unwrap()
        .with_mass_per_length(0.015)
        .unwrap();
    let truth = Vector3::new(0.3, -0.4, -3.0);
    for n in 3..=8 {
        let cables: Vec<Cable> = robot(n, 0.4)
            .cables()
            .iter()
            .map(|c| {
                Cable::clone(c)
                    .with_material(steel)
                    .with_length_offset(0.01)
            })
            .collect();
        let robot = Robot::new("steel circle", cables)
            .unwrap()
            .with_platform(Platform::new(2.0).unwrap());
        let model = SagModel::for_robot(&robot).unwrap().unwrap();
        let (count, pose) = allocations(|| model.inverse_kinematics(&truth));
        assert_eq!(count, 0, "sag inverse kinematics, {n} cables");
        let pose = pose.unwrap();
        let solver = Method::Sag
            .solver(&robot, FkOptions::for_robot(&robot))
            .unwrap();
        let (count, solution) = allocations(|| solver.solve(pose.readings()));
        assert_eq!(count, 0, "sag method, {n} cables");
        assert!((solution.unwrap().position - truth).norm() < 1e-9);
        let start = truth + Vector3::new(0.01, 0.02, -0.01);
        let (count, solution) = allocations(|| solver.solve_near(pose.readings(), &start));
        assert_eq!(count, 0, "sag method warm, {n} cables");
        assert!((solution.unwrap().position - truth).norm() < 1e-9);
        let (count, result) = allocations(|| solver.solve(&pose.readings()[1..]));
        assert!(result.is_err());
        assert_eq!(count, 0, "sag method failing, {n} cables");
    }
}

#[test]
fn a_tension_distribution_allocates_nothing() {
    for (n, step) in (3..=8).flat_map(|n| [(n, 0.0), (n, 0.4)]) {
        let robot = robot(n, step).with_platform(dscr::Platform::new(2.0).unwrap());
        // Under the centre (feasible), and beyond the anchors (infeasible: a cable slack).
        for (p, feasible) in [
            (Vector3::new(0.3, -0.4, -3.0), true),
            (Vector3::new(7.0, 0.0, -3.0), false),
        ] {
            let (count, result) = allocations(|| robot.tension_distribution(&p));
            assert_eq!(result.unwrap().feasible(), feasible, "{n} cables at {p:?}");
            assert_eq!(count, 0, "{n} cables at {p:?}");
        }
    }
}
