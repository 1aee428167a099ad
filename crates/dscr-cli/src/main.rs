//! `dscr`: kinematics of deployable suspended cable robots from the command line.
//!
//! Exit status: 0 on success, 1 when some input rows could not be solved (every row is still
//! written), 2 when the command could not run at all (bad arguments, file or robot).

// Checks are written `!(x > limit)` on purpose: they also reject NaN, which `x <= limit` lets by.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod args;
mod commands;
mod csv_table;
mod number;
mod plot;
mod robot_io;

use std::io::ErrorKind;
use std::process::ExitCode;

use clap::Parser;

/// How a command ended when it did not fail outright.
pub enum Outcome {
    /// Everything worked.
    Success,
    /// The command ran to the end, but this many rows failed (and were reported).
    RowsFailed(usize),
}

fn main() -> ExitCode {
    let args = args::Args::parse();
    match commands::run(args) {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::RowsFailed(count)) => {
            eprintln!("dscr: {count} row(s) could not be solved; see the error column");
            ExitCode::from(1)
        }
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("dscr: error: {error:#}");
            ExitCode::from(2)
        }
    }
}

/// A closed output pipe (`dscr ... | head`) ends the command quietly, as in ripgrep.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == ErrorKind::BrokenPipe)
            || cause
                .downcast_ref::<csv::Error>()
                .is_some_and(|e| matches!(e.kind(), csv::ErrorKind::Io(io) if io.kind() == ErrorKind::BrokenPipe))
    })
}
