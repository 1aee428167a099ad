//! `dscr ik`: positions to cable-length readings, through each cable's model (pulley and
//! spool, or the sag model of cables that sag and stretch), to motor angles when every cable
//! has a spool, and with `--tensions` to the cable tensions that hold the platform there.

use anyhow::Result;
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::Io;
use crate::csv_table;
use crate::number;
use crate::readings::Kind;
use dscr::sag::SagModel;

/// Adds `l1..ln` (m) to each row of positions, `m1..mn` (degrees) after them for a robot
/// whose cables all have spools, and with `tensions` `t1..tn` (N) and `feasible`; a position
/// the model has no path to is that row's error, a position where no tensions within the
/// limits exist is not (its row says `feasible` false). For a robot whose cables sag or
/// stretch (a `[platform]` and cable materials: [`SagModel::for_robot`]) the readings are the
/// unstrained lengths of the sag model's inverse kinematics and the tensions its own; there a
/// position the tensions cannot hold has no readings, and is that row's error.
pub fn run(robot: &dscr::Robot, io: &Io, tensions: bool) -> Result<Outcome> {
    if tensions {
        // Before any row: a robot without a mass has no tensions anywhere.
        robot.gravity_force()?;
    }
    let sag = SagModel::for_robot(robot)?;
    let needed = ["x", "y", "z"].map(str::to_owned);
    let n = robot.cable_count();
    let mut added = Kind::Lengths.names(n);
    if robot.has_spools() {
        added.extend(Kind::MotorAngles.names(n));
    }
    if tensions {
        added.extend(tension_columns(n));
        added.push("feasible".to_owned());
    }
    let added: Vec<&str> = added.iter().map(String::as_str).collect();
    let mut lengths = vec![0.0; n];
    let mut angles = vec![0.0; n];
    let mut forces = vec![0.0; n];
    csv_table::process(io, &needed, &added, |xyz| {
        let position = Vector3::from_column_slice(xyz);
        let pose = robot
            .model_readings_into(sag.as_ref(), &position, &mut lengths)
            .map_err(|e| e.to_string())?;
        let mut cells: Vec<String> = lengths.iter().map(|&l| number::format(l)).collect();
        if robot.has_spools() {
            match &pose {
                Some(_) => robot.motor_angles_from_readings_into(&lengths, &mut angles),
                None => robot.motor_angles_into(&position, &mut angles),
            }
            .map_err(|e| e.to_string())?;
            cells.extend(angles.iter().map(|&m| number::format(m)));
        }
        if tensions {
            // The sag model's state is at hand: its tensions, without solving it again.
            let feasible = match &pose {
                Some(pose) => {
                    forces.copy_from_slice(pose.tensions());
                    pose.within_limits()
                }
                None => robot
                    .model_tensions_into(None, &position, &mut forces)
                    .map_err(|e| e.to_string())?,
            };
            cells.extend(forces.iter().map(|&t| number::format(t)));
            cells.push(feasible.to_string());
        }
        Ok(cells)
    })
}

/// The names `t1..tn` of the tension columns.
pub fn tension_columns(cable_count: usize) -> Vec<String> {
    (1..=cable_count).map(|i| format!("t{i}")).collect()
}
