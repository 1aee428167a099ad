//! Tracking a stream of readings: each sample solved from where the previous ones point.

use nalgebra::Vector3;

use crate::error::Result;
use crate::fk::method::{ForwardKinematics, Method};
use crate::fk::options::FkOptions;
use crate::fk::solution::FkSolution;
use crate::robot::Robot;

/// Forward kinematics on a stream of cable-length readings (m), one sample at a time, each
/// solve warm-started from the pose the previous solutions point to: the constant-velocity
/// extrapolation `2 P_k - P_(k-1)` of the last two (m) when both were solved in a row, the
/// last pose when only it was, a cold start otherwise. On a smooth feed (a controller's
/// loop, an encoder log) the extrapolation is much nearer the answer than the last pose,
/// and an iterative method needs fewer steps; the closed forms ignore the start. The solver
/// itself falls back to a cold start when a warm start fails.
///
/// A sample that fails (bad readings, no position, no convergence:
/// [`FkSolution::check_converged`]) returns its error and clears the history, so that no
/// estimate it did not confirm steers the next solve: the next good sample is solved cold,
/// as the first one is. An update allocates nothing beyond what the solver's `solve_near`
/// does (nothing, for this crate's methods).
///
/// # Example
///
/// ```
/// use dscr::fk::{FkOptions, Method, Tracker};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let mut tracker = Tracker::for_method(Method::Nonlinear, &robot, FkOptions::for_robot(&robot))?;
/// for k in 0..100 {
///     let t = 0.01 * k as f64;
///     let truth = Vector3::new(t.cos(), t.sin(), -2.0 + 0.5 * t); // m
///     let solution = tracker.update(&robot.inverse_kinematics(&truth)?)?;
///     assert!((solution.position - truth).norm() < 1e-9);
/// }
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Tracker<S = Box<dyn ForwardKinematics>> {
    solver: S,
    /// The last solution's position (m), when the last sample was solved.
    previous: Option<Vector3<f64>>,
    /// The position before `previous` (m), when both were solved in a row.
    before: Option<Vector3<f64>>,
}

impl Tracker {
    /// A tracker with a solver of `method` for `robot` with `options`
    /// ([`Method::solver`]).
    pub fn for_method(method: Method, robot: &Robot, options: FkOptions) -> Result<Self> {
        method.solver(robot, options).map(Tracker::new)
    }
}

impl<S: ForwardKinematics> Tracker<S> {
    /// A tracker that solves with `solver` (a method's type, a reference to one, or a
    /// `Box<dyn ForwardKinematics>`), with no history.
    pub fn new(solver: S) -> Self {
        Self {
            solver,
            previous: None,
            before: None,
        }
    }

    /// The solution for the next sample's `readings` (m, one per cable, as the encoders read
    /// them), warm-started from [`Tracker::start`]; a solution that did not converge is an
    /// error ([`FkSolution::check_converged`]). A failure clears the history.
    pub fn update(&mut self, readings: &[f64]) -> Result<FkSolution> {
        let solution = match self.start() {
            Some(start) => self.solver.solve_near(readings, &start),
            None => self.solver.solve(readings),
        }
        .and_then(|s| s.check_converged().map(|()| s));
        let position = solution.as_ref().ok().map(|s| s.position);
        self.before = position.and(self.previous);
        self.previous = position;
        solution
    }

    /// Where the next solve starts (m): the extrapolation of the last two positions, the
    /// last one alone, or `None` for a cold start.
    pub fn start(&self) -> Option<Vector3<f64>> {
        match (self.previous, self.before) {
            (Some(p), Some(q)) => Some(2.0 * p - q),
            (p, _) => p,
        }
    }

    /// Forgets the history: the next sample is solved cold (after a jump in the feed, or
    /// when the stream restarts).
    pub fn reset(&mut self) {
        self.previous = None;
        self.before = None;
    }

    /// The solver.
    pub fn solver(&self) -> &S {
        &self.solver
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::{LeastSquares, Nonlinear};

    fn path(k: usize) -> Vector3<f64> {
        let a = 0.01 * k as f64;
        Vector3::new(2.8 * a.cos(), 2.0 * a.sin(), -2.0 + 1.0 * (0.37 * a).sin())
    }

    /// A smooth path tracked from exact readings stays within 1e-9 m of the truth.
    #[test]
    fn a_smooth_path_is_tracked_to_1e_9_m() {
        let robot = crate::robots::aras_cam();
        let mut tracker = Tracker::new(Nonlinear::new(&robot).unwrap());
        for k in 0..2000 {
            let truth = path(k);
            let lengths = robot.inverse_kinematics(&truth).unwrap();
            let solution = tracker.update(&lengths).unwrap();
            assert!((solution.position - truth).norm() < 1e-9, "sample {k}");
        }
    }

    /// A bad sample clears the history and nothing else: the next good one is solved as a
    /// cold start solves it, and tracking goes on as before.
    #[test]
    fn a_bad_sample_does_not_corrupt_the_state() {
        let robot = crate::robots::aras_cam();
        let solver = Nonlinear::new(&robot).unwrap();
        let mut tracker = Tracker::new(&solver);
        for k in 0..10 {
            tracker
                .update(&robot.inverse_kinematics(&path(k)).unwrap())
                .unwrap();
        }
        assert!(tracker.start().is_some());
        for bad in [vec![f64::NAN, 5.0, 5.0, 5.0], vec![5.0, 5.0], vec![-1.0; 4]] {
            assert!(tracker.update(&bad).is_err(), "{bad:?}");
            assert_eq!(tracker.start(), None);
        }
        let lengths = robot.inverse_kinematics(&path(10)).unwrap();
        assert_eq!(tracker.update(&lengths), solver.solve(&lengths));
        for k in 11..20 {
            let truth = path(k);
            let solution = tracker
                .update(&robot.inverse_kinematics(&truth).unwrap())
                .unwrap();
            assert!((solution.position - truth).norm() < 1e-9, "sample {k}");
        }
        tracker.reset();
        assert_eq!(tracker.start(), None);
    }

    /// A closed form ignores the start: tracking gives what solving each sample gives.
    #[test]
    fn a_closed_form_tracks_as_it_solves() {
        let robot = crate::robots::aras_cam();
        let solver = LeastSquares::new(&robot).unwrap();
        let mut tracker =
            Tracker::for_method(Method::LeastSquares, &robot, FkOptions::for_robot(&robot))
                .unwrap();
        for k in 0..50 {
            let lengths = robot.inverse_kinematics(&path(k)).unwrap();
            assert_eq!(tracker.update(&lengths), solver.solve(&lengths));
        }
    }
}
