//! `dscr ik`: positions to cable-length readings, through each cable's model (pulley and
//! spool), and to motor angles when every cable has a spool.

use anyhow::Result;
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::Io;
use crate::csv_table;
use crate::number;
use crate::readings::Kind;

/// Adds `l1..ln` (m) to each row of positions, and `m1..mn` (degrees) after them for a robot
/// whose cables all have spools; a position the model has no path to is that row's error.
pub fn run(robot: &dscr::Robot, io: &Io) -> Result<Outcome> {
    let needed = ["x", "y", "z"].map(str::to_owned);
    let n = robot.cable_count();
    let mut added = Kind::Lengths.names(n);
    if robot.has_spools() {
        added.extend(Kind::MotorAngles.names(n));
    }
    let added: Vec<&str> = added.iter().map(String::as_str).collect();
    let mut lengths = vec![0.0; n];
    let mut angles = vec![0.0; n];
    csv_table::process(io, &needed, &added, |xyz| {
        let position = Vector3::from_column_slice(xyz);
        robot
            .inverse_kinematics_into(&position, &mut lengths)
            .map_err(|e| e.to_string())?;
        let mut cells: Vec<String> = lengths.iter().map(|&l| number::format(l)).collect();
        if robot.has_spools() {
            robot
                .motor_angles_into(&position, &mut angles)
                .map_err(|e| e.to_string())?;
            cells.extend(angles.iter().map(|&m| number::format(m)));
        }
        Ok(cells)
    })
}
