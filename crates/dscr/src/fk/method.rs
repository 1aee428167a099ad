//! The interface every forward-kinematics method implements, and the methods by name.

use std::fmt;
use std::str::FromStr;

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::fk::options::FkOptions;
use crate::fk::solution::FkSolution;
use crate::fk::{Conventional, Geometric, LeastSquares, Nonlinear, Sag};
use crate::robot::Robot;

/// Forward kinematics: end-effector position from cable-length readings.
///
/// A solver is built once per robot (it precomputes what depends only on the anchors) and then
/// solves many times; `solve` allocates nothing for the methods of this crate.
pub trait ForwardKinematics: Send + Sync {
    /// Which method this is.
    fn method(&self) -> Method;

    /// The position for `readings` (m, one per cable, cable 1 first, as the encoders read
    /// them: each cable's `length_offset` is subtracted before solving).
    ///
    /// Fails on a wrong count, a NaN, infinite or negative length, or lengths the method can
    /// prove no position has.
    fn solve(&self, readings: &[f64]) -> Result<FkSolution>;

    /// The position alone (m), for the hottest loops: the same position and the same errors
    /// as [`ForwardKinematics::solve`], without the diagnostics that say whether to trust it
    /// (residuals, conditioning, warnings). The closed forms skip computing them, which makes
    /// this about 4 times cheaper for them; the iterative methods need the residuals anyway
    /// and cost the same. Use `solve` wherever the geometry may be near-singular or the
    /// lengths inconsistent.
    ///
    /// ```
    /// use dscr::fk::{ForwardKinematics, LeastSquares};
    /// use nalgebra::Vector3;
    ///
    /// let robot = dscr::robots::aras_cam();
    /// let truth = Vector3::new(0.5, 1.0, -2.0);
    /// let solver = LeastSquares::new(&robot)?;
    /// let lengths = robot.inverse_kinematics(&truth)?;
    /// assert_eq!(solver.solve_position(&lengths)?, solver.solve(&lengths)?.position);
    /// # Ok::<(), dscr::Error>(())
    /// ```
    fn solve_position(&self, readings: &[f64]) -> Result<Vector3<f64>> {
        self.solve(readings).map(|s| s.position)
    }

    /// As [`ForwardKinematics::solve`], starting from `previous` (m) where the method can use
    /// a starting point (tracking a stream); closed forms ignore it.
    fn solve_near(&self, readings: &[f64], previous: &Vector3<f64>) -> Result<FkSolution> {
        let _ = previous;
        self.solve(readings)
    }

    /// Solves many poses in parallel; `readings` (m) holds `cable_count` values per pose, pose
    /// after pose. One result per pose, in order; a trailing partial pose fails with
    /// [`Error::CableCount`].
    ///
    /// ```
    /// use dscr::fk::{ForwardKinematics, LeastSquares};
    /// use nalgebra::Vector3;
    ///
    /// let robot = dscr::robots::aras_cam();
    /// let mut readings = robot.inverse_kinematics(&Vector3::new(0.5, 1.0, -2.0))?;
    /// readings.extend(robot.inverse_kinematics(&Vector3::new(-1.0, 0.0, -3.0))?);
    /// let solutions = LeastSquares::new(&robot)?.solve_batch(&readings, robot.cable_count());
    /// assert_eq!(solutions.len(), 2);
    /// assert!((solutions[1].clone()?.position.x + 1.0).abs() < 1e-12);
    /// # Ok::<(), dscr::Error>(())
    /// ```
    fn solve_batch(&self, readings: &[f64], cable_count: usize) -> Vec<Result<FkSolution>> {
        readings
            .par_chunks(cable_count.max(1))
            .map(|pose| self.solve(pose))
            .collect()
    }
}

/// `ForwardKinematics` for a pointer to a solver: it solves as the solver does.
macro_rules! forward_through_pointer {
    ($($pointer:ty => $doc:literal),*) => {$(
        #[doc = $doc]
        impl<T: ForwardKinematics + ?Sized> ForwardKinematics for $pointer {
            fn method(&self) -> Method {
                (**self).method()
            }
            fn solve(&self, readings: &[f64]) -> Result<FkSolution> {
                (**self).solve(readings)
            }
            fn solve_position(&self, readings: &[f64]) -> Result<Vector3<f64>> {
                (**self).solve_position(readings)
            }
            fn solve_near(&self, readings: &[f64], previous: &Vector3<f64>) -> Result<FkSolution> {
                (**self).solve_near(readings, previous)
            }
            fn solve_batch(&self, readings: &[f64], cable_count: usize) -> Vec<Result<FkSolution>> {
                (**self).solve_batch(readings, cable_count)
            }
        }
    )*};
}

forward_through_pointer!(
    &T => "A reference to a solver solves as the solver does (a [`Tracker`](crate::fk::Tracker) can borrow one).",
    Box<T> => "A boxed solver, as [`Method::solver`] makes it, solves as the solver does."
);

/// The forward-kinematics methods, by the names the CLI uses; serialises as its
/// [`Method::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// [`Conventional`]: closed form from cables 1-3 (eq. 4).
    Conventional,
    /// [`LeastSquares`]: linear least squares on the cyclic differences (eqs. 13-19).
    LeastSquares,
    /// [`Nonlinear`]: Levenberg-Marquardt on all length residuals.
    Nonlinear,
    /// [`Geometric`]: centroid of the intersection of the cables' shells (Section IV-B).
    Geometric,
    /// [`Sag`]: cables that sag and stretch (the elastic catenary), for a robot with a
    /// platform and cable materials.
    Sag,
}

impl Method {
    /// Every method, in the order of the paper and the CLI's help.
    pub const ALL: [Method; 5] = [
        Method::Conventional,
        Method::LeastSquares,
        Method::Nonlinear,
        Method::Geometric,
        Method::Sag,
    ];

    /// The methods of the straight-cable model (the paper's), which every robot allows:
    /// [`Method::ALL`] without [`Method::Sag`], which needs a platform and cable materials.
    pub const STRAIGHT_CABLE: [Method; 4] = [
        Method::Conventional,
        Method::LeastSquares,
        Method::Nonlinear,
        Method::Geometric,
    ];

    const NAMES: &'static str = "conventional, least-squares, nonlinear, geometric, sag";

    /// The method's name in the CLI and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Conventional => "conventional",
            Method::LeastSquares => "least-squares",
            Method::Nonlinear => "nonlinear",
            Method::Geometric => "geometric",
            Method::Sag => "sag",
        }
    }

    /// A solver of this method for `robot`: the only place a solver is made from a
    /// [`Method`]. The geometric method takes its tolerance and home correction from
    /// `options`, and a home pose it cannot map fails here
    /// ([`Error::EmptyHomeIntersection`]) rather than at every solve. The sag method needs
    /// a robot with a platform and cable materials ([`Error::SagModelMissing`]); on such a
    /// robot the straight-cable methods' solutions carry
    /// [`Warning::StraightCableModel`](crate::fk::Warning::StraightCableModel).
    ///
    /// # Example
    ///
    /// ```
    /// use dscr::fk::{FkOptions, Method};
    ///
    /// let robot = dscr::robots::aras_cam();
    /// let method: Method = "least-squares".parse()?;
    /// let solver = method.solver(&robot, FkOptions::for_robot(&robot))?;
    /// let solution = solver.solve(&[5.0, 5.0, 5.0, 5.0])?;
    /// assert!(solution.position.norm() < 1e-12); // 5 m to every corner: the centre of the anchor plane
    /// # Ok::<(), dscr::Error>(())
    /// ```
    pub fn solver(self, robot: &Robot, options: FkOptions) -> Result<Box<dyn ForwardKinematics>> {
        Ok(match self {
            Method::Conventional => Box::new(Conventional::with_options(robot, options)?),
            Method::LeastSquares => Box::new(LeastSquares::with_options(robot, options)?),
            Method::Nonlinear => Box::new(Nonlinear::with_options(robot, options)?),
            Method::Geometric => {
                let solver = Geometric::with_options(robot, options)?;
                solver.home_offset()?;
                Box::new(solver)
            }
            Method::Sag => Box::new(Sag::with_options(robot, options)?),
        })
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| Error::UnknownMethod {
                name: s.to_owned(),
                expected: Method::NAMES,
            })
    }
}

impl serde::Serialize for Method {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}
