//! Inverse kinematics (THEORY.md eqs. 1-3): the cable lengths for an end-effector position,
//! `l_i = |P - A_i|` for a straight cable, or over the cable's pulley ([`crate::winch`]), and
//! the motor angles of cables with spools.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::robot::Robot;

impl Robot {
    /// Cable-length readings at `position` (m): `|P - A_i|` (eq. 3) plus the cable's
    /// `length_offset`, so that the readings are what the encoders show and forward kinematics
    /// of them returns `position`.
    ///
    /// Writes into `readings`, one per cable, without allocating. Fails when `position` is not
    /// finite or `readings` has the wrong length.
    ///
    /// # Example
    ///
    /// ```
    /// use nalgebra::Vector3;
    ///
    /// let robot = dscr::robots::aras_cam();
    /// let mut lengths = [0.0; 4];
    /// robot.inverse_kinematics_into(&Vector3::new(0.0, 0.0, -2.0), &mut lengths)?;
    /// // Every anchor is 5 m from the centre line, so each cable is sqrt(25 + 4) m long.
    /// assert!((lengths[0] - 29f64.sqrt()).abs() < 1e-15);
    /// # Ok::<(), dscr::Error>(())
    /// ```
    #[inline]
    pub fn inverse_kinematics_into(
        &self,
        position: &Vector3<f64>,
        readings: &mut [f64],
    ) -> Result<()> {
        check_position(position)?;
        if readings.len() != self.cable_count() {
            return Err(Error::CableCount {
                expected: self.cable_count(),
                found: readings.len(),
            });
        }
        for (i, (out, cable)) in readings.iter_mut().zip(self.cables()).enumerate() {
            let length = cable
                .length_to(position)
                .map_err(crate::robot::no_path(i, position))?;
            *out = length + cable.length_offset;
        }
        Ok(())
    }

    /// The readings (m) at `position` (m) through the robot's whole model, written into
    /// `readings` (one per cable): for a robot whose cables sag and stretch, `sag` is its
    /// model ([`SagModel::for_robot`](crate::sag::SagModel::for_robot)) and the readings are
    /// the unstrained lengths of its inverse kinematics, whose state is returned; otherwise
    /// (`sag` `None`) they are [`Robot::inverse_kinematics_into`]'s. What `dscr ik` and the
    /// Python module's `Robot.ik` give.
    #[inline]
    pub fn model_readings_into(
        &self,
        sag: Option<&crate::sag::SagModel>,
        position: &Vector3<f64>,
        readings: &mut [f64],
    ) -> Result<Option<crate::sag::SagPose>> {
        let Some(model) = sag else {
            self.inverse_kinematics_into(position, readings)?;
            return Ok(None);
        };
        if readings.len() != self.cable_count() {
            return Err(Error::CableCount {
                expected: self.cable_count(),
                found: readings.len(),
            });
        }
        let pose = model.inverse_kinematics(position)?;
        readings.copy_from_slice(pose.readings());
        Ok(Some(pose))
    }

    /// The cable tensions (N) that hold the platform at `position` (m), written into
    /// `tensions` (one per cable), and whether every one is within its cable's limits: with
    /// `sag` the robot's sag model ([`SagModel::for_robot`](crate::sag::SagModel::for_robot)),
    /// the tensions at the end effector of its inverse kinematics; otherwise the minimum 2-norm
    /// distribution ([`Robot::tension_distribution`]), whose infeasible answer is no error.
    /// What `dscr ik --tensions` and the Python module's `Robot.tensions` give.
    pub fn model_tensions_into(
        &self,
        sag: Option<&crate::sag::SagModel>,
        position: &Vector3<f64>,
        tensions: &mut [f64],
    ) -> Result<bool> {
        if tensions.len() != self.cable_count() {
            return Err(Error::CableCount {
                expected: self.cable_count(),
                found: tensions.len(),
            });
        }
        match sag {
            Some(model) => {
                let pose = model.inverse_kinematics(position)?;
                tensions.copy_from_slice(pose.tensions());
                Ok(pose.within_limits())
            }
            None => {
                let distribution = self.tension_distribution(position)?;
                tensions.copy_from_slice(distribution.tensions());
                Ok(distribution.feasible())
            }
        }
    }

    /// Motor angles (degrees) at `position` (m), one per cable, through each cable's pulley
    /// and spool model ([`crate::winch`]): the angles whose
    /// [`Robot::readings_from_motor_angles`] are the readings of
    /// [`Robot::inverse_kinematics`]. Fails naming a cable without a spool, or one whose
    /// spool cannot reach the length.
    pub fn motor_angles_into(&self, position: &Vector3<f64>, angles: &mut [f64]) -> Result<()> {
        check_position(position)?;
        if angles.len() != self.cable_count() {
            return Err(Error::CableCount {
                expected: self.cable_count(),
                found: angles.len(),
            });
        }
        for (i, (out, cable)) in angles.iter_mut().zip(self.cables()).enumerate() {
            let spool = cable
                .spool
                .as_ref()
                .ok_or(Error::NoSpool { cable: i + 1 })?;
            let length = self.cable_path(i, position)?.length;
            *out = spool.motor_angle(length).map_err(Error::of_cable(i + 1))?;
        }
        Ok(())
    }

    /// [`Robot::motor_angles_into`] into a new vector.
    pub fn motor_angles(&self, position: &Vector3<f64>) -> Result<Vec<f64>> {
        let mut angles = vec![0.0; self.cable_count()];
        self.motor_angles_into(position, &mut angles)?;
        Ok(angles)
    }

    /// Cable-length readings at `position` (m), as a new vector: `|P - A_i|` (eq. 3) plus
    /// each cable's `length_offset`; see [`Robot::inverse_kinematics_into`], which writes
    /// into a buffer instead.
    ///
    /// Fails when `position` is not finite, or beyond [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE).
    ///
    /// # Example
    ///
    /// ```
    /// use dscr::{Cable, Robot};
    /// use nalgebra::Vector3;
    ///
    /// let robot = Robot::new(
    ///     "lab",
    ///     vec![
    ///         Cable::new([0.0, 0.0, 3.0]),
    ///         Cable::new([4.0, 0.0, 3.0]).with_length_offset(0.1), // reads 10 cm long
    ///         Cable::new([0.0, 3.0, 3.0]),
    ///     ],
    /// )?;
    /// let lengths = robot.inverse_kinematics(&Vector3::new(0.0, 0.0, 0.0))?;
    /// assert_eq!(lengths, vec![3.0, 5.1, 18f64.sqrt()]);
    /// assert!(robot.inverse_kinematics(&Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    /// # Ok::<(), dscr::Error>(())
    /// ```
    pub fn inverse_kinematics(&self, position: &Vector3<f64>) -> Result<Vec<f64>> {
        let mut readings = vec![0.0; self.cable_count()];
        self.inverse_kinematics_into(position, &mut readings)?;
        Ok(readings)
    }

    /// Cable-length readings (m) for many positions (m), in parallel, one result per position
    /// in order: a bad position fails alone.
    pub fn inverse_kinematics_batch(&self, positions: &[Vector3<f64>]) -> Vec<Result<Vec<f64>>> {
        positions
            .par_iter()
            .map(|p| self.inverse_kinematics(p))
            .collect()
    }
}

fn check_position(position: &Vector3<f64>) -> Result<()> {
    crate::robot::check_position("position", position)
}
