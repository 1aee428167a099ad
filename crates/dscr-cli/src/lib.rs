//! The `dscr` command's implementation, as a library so that its readers can be fuzzed and
//! its pieces tested; the binary (`src/main.rs`) only parses the arguments and maps the
//! outcome to an exit status. Not a stable API: use the `dscr` crate.

// Checks are written `!(x > limit)` on purpose: they also reject NaN, which `x <= limit` lets by.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod args;
pub mod commands;
pub mod csv_line;
pub mod csv_table;
pub mod json_line;
pub mod number;
pub mod output;
pub mod plot;
pub mod readings;
pub mod robot_io;

use std::io::ErrorKind;

/// How a command ended when it did not fail outright.
pub enum Outcome {
    /// Everything worked.
    Success,
    /// The command ran to the end, but this many rows failed (and were reported).
    RowsFailed(usize),
}

/// A closed output pipe (`dscr ... | head`) ends the command quietly, as in ripgrep.
pub fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == ErrorKind::BrokenPipe)
            || cause
                .downcast_ref::<csv::Error>()
                .is_some_and(|e| matches!(e.kind(), csv::ErrorKind::Io(io) if io.kind() == ErrorKind::BrokenPipe))
    })
}
