//! `dscr`: kinematics of deployable suspended cable robots from the command line.
//!
//! Exit status: 0 on success, 1 when some input rows could not be solved (every row is still
//! written), 2 when the command could not run at all (bad arguments, file or robot).

use std::process::ExitCode;

use clap::Parser;
use dscr_cli::{Outcome, args, commands, is_broken_pipe};

fn main() -> ExitCode {
    let args = args::Args::parse();
    dscr_cli::output::handle_signals();
    match commands::run(args) {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::RowsFailed(count)) => {
            eprintln!(
                "dscr: {} could not be solved; see `error` in the output",
                dscr_cli::number::count(count, "row")
            );
            ExitCode::from(1)
        }
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("dscr: error: {}", dscr_cli::report(&error));
            ExitCode::from(2)
        }
    }
}
