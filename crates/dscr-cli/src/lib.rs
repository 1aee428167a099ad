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

/// The message of `error` with its causes, as `{:#}` prints it (joined by `: `), but without
/// a cause whose message the one before it already ends with: a library error that names a
/// cable (`cable 2: spool.gear_ratio = 0 ...`) says its cause in its own message too.
pub fn report(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let message = cause.to_string();
        if text.is_empty() {
            text = message;
        } else if !text.ends_with(&message) {
            text.push_str(": ");
            text.push_str(&message);
        }
    }
    text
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

#[cfg(test)]
mod tests {
    #[test]
    fn a_cause_said_already_is_not_said_again() {
        let winch = dscr::Error::InvalidWinch {
            key: "spool.gear_ratio",
            value: 0.0,
            requirement: "a finite, non-zero ratio",
        };
        let cable = dscr::Error::Cable {
            cable: 1,
            source: Box::new(winch),
        };
        let error = anyhow::Error::new(cable).context("robot file r.toml");
        assert_eq!(
            super::report(&error),
            "robot file r.toml: cable 1: spool.gear_ratio = 0 is not a finite, non-zero ratio"
        );
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(super::report(&plain), "outer: inner");
    }
}
