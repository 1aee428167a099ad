//! What the tests that run the real `dscr` binary share.

#![allow(
    dead_code,
    reason = "each test file uses its own part of these helpers"
)]

use std::io::Write;
use std::process::{Command, Output, Stdio};

/// The `dscr` binary built for these tests.
pub fn dscr() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dscr"))
}

/// Starts `command` with piped standard streams, and takes its standard input: for tests
/// that feed a running `dscr` (a live stream, a signal while it works).
pub fn spawn_piped(command: &mut Command) -> (std::process::Child, std::process::ChildStdin) {
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dscr starts");
    let stdin = child.stdin.take().expect("stdin");
    (child, stdin)
}

/// Runs `dscr args` with `stdin` as standard input.
pub fn run(args: &[&str], stdin: &str) -> Output {
    run_command(dscr().args(args), stdin.as_bytes())
}

/// Runs `command` with the bytes `stdin` as standard input.
pub fn run_command(command: &mut Command, stdin: &[u8]) -> Output {
    let (child, mut input) = spawn_piped(command);
    // dscr may stop before reading its input (a bad argument): then the pipe is closed.
    let _ = input.write_all(stdin);
    drop(input);
    child.wait_with_output().expect("dscr runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Parses CSV text into its header and rows.
pub fn table(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader
        .headers()
        .expect("header")
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.expect("row").iter().map(str::to_owned).collect())
        .collect();
    (header, rows)
}

/// The index of column `name`.
pub fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// The number in column `name` of `row`.
pub fn value(header: &[String], row: &[String], name: &str) -> f64 {
    let k = column(header, name);
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{name} = {:?}", row[k]))
}
