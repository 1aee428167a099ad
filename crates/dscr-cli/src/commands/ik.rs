//! `dscr ik`: positions to cable-length readings.

use anyhow::Result;
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::Io;
use crate::csv_table;
use crate::number;

pub fn run(robot: &dscr::Robot, io: &Io) -> Result<Outcome> {
    let needed = ["x", "y", "z"].map(str::to_owned);
    let added = super::length_columns(robot.cable_count());
    let added: Vec<&str> = added.iter().map(String::as_str).collect();
    let mut lengths = vec![0.0; robot.cable_count()];
    csv_table::process(io, &needed, &added, |xyz| {
        let position = Vector3::from_column_slice(xyz);
        robot
            .inverse_kinematics_into(&position, &mut lengths)
            .map_err(|e| e.to_string())?;
        Ok(lengths.iter().map(|&l| number::format(l)).collect())
    })
}
