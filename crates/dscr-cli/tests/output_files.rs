//! Output files are never lost: an output that is the input is refused before anything is
//! written, a run that stops leaves an existing output as it was and no temporary behind
//! (also when it is killed by SIGINT or SIGTERM), and `--out DIR` is checked before the work.

#![cfg(unix)]

mod common;

use std::fs;
use std::io::Write;
use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use common::{dscr, spawn_piped, stderr, stdout, table};

const OLD: &str = "an old output the user cares about\n";

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn assert_no_temporary(dir: &Path) {
    let names = names(dir);
    assert!(
        !names.iter().any(|n| n.contains("dscr-tmp")),
        "a temporary is left: {names:?}"
    );
}

/// `dscr args` with `stdin` as standard input, in `dir`.
fn run_in(dir: &Path, args: &[&str], stdin: &[u8]) -> std::process::Output {
    common::run_command(dscr().current_dir(dir).args(args), stdin)
}

/// The commands that read `--input` and write `--output`, each with an input it can read.
const COMMANDS: [(&str, &str); 4] = [
    ("ik", "x,y,z\n0,0,-2\n"),
    ("fk", "l1,l2,l3,l4\n5,5,5,5\n"),
    ("sensitivity", "x,y,z\n0,0,-2\n"),
    ("track", "l1,l2,l3,l4\n5,5,5,5\n"),
];

#[test]
fn an_output_that_is_the_input_is_refused_and_the_input_kept() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    for (command, input) in COMMANDS {
        fs::write(d.join("f.csv"), input).expect("write input");
        let _ = fs::remove_file(d.join("link.csv"));
        let _ = fs::remove_file(d.join("hard.csv"));
        std::os::unix::fs::symlink(d.join("f.csv"), d.join("link.csv")).expect("symlink");
        fs::hard_link(d.join("f.csv"), d.join("hard.csv")).expect("hard link");
        for output in ["f.csv", "./f.csv", "link.csv", "hard.csv"] {
            let out = run_in(d, &[command, "--input", "f.csv", "--output", output], b"");
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{command} -o {output}: {err}");
            assert!(
                err.contains("are the same file")
                    && err.contains("--input f.csv")
                    && err.contains(&format!("--output {output}")),
                "{command} -o {output}: {err}"
            );
            assert_eq!(
                fs::read_to_string(d.join("f.csv")).expect("read"),
                input,
                "{command} -o {output}"
            );
            assert_no_temporary(d);
        }
        // Standard input redirected from the output file: the same.
        let file = fs::File::open(d.join("f.csv")).expect("open");
        let out = dscr()
            .current_dir(d)
            .args([command, "--output", "f.csv"])
            .stdin(file)
            .output()
            .expect("dscr runs");
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{command} < f.csv: {err}");
        assert!(
            err.contains("standard input and --output f.csv are the same file"),
            "{err}"
        );
        assert_eq!(fs::read_to_string(d.join("f.csv")).expect("read"), input);
    }
}

#[test]
fn a_run_that_stops_leaves_an_existing_output_as_it_was() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    for (command, _) in COMMANDS {
        fs::write(d.join("out.csv"), OLD).expect("write");
        // A header without the columns the command needs: it stops (2) after opening its
        // output.
        let out = run_in(d, &[command, "--output", "out.csv"], b"a,b\n1,2\n");
        assert_eq!(out.status.code(), Some(2), "{command}: {}", stderr(&out));
        assert!(stderr(&out).contains("has no column"), "{}", stderr(&out));
        assert_eq!(
            fs::read(d.join("out.csv")).expect("read"),
            OLD.as_bytes(),
            "{command}"
        );
        assert_no_temporary(d);
    }
    // A picture whose drawing fails (lengths no position has) leaves the old one.
    fs::write(d.join("region.png"), OLD).expect("write");
    let out = run_in(
        d,
        &[
            "geometric-plot",
            "--lengths",
            "1,1,1,1",
            "--out",
            "region.png",
        ],
        b"",
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        fs::read(d.join("region.png")).expect("read"),
        OLD.as_bytes()
    );
    assert_no_temporary(d);
}

/// Rows that fail still give a complete output file (exit 1), renamed into place.
#[test]
fn failed_rows_still_replace_the_output() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    fs::write(d.join("out.csv"), OLD).expect("write");
    let out = run_in(
        d,
        &["ik", "--output", "out.csv"],
        b"x,y,z\n0,0,-2\n0,0,nope\n",
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let (h, rows) = table(&fs::read_to_string(d.join("out.csv")).expect("read"));
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][common::column(&h, "l1")], "5.385164807134504");
    assert!(rows[1][common::column(&h, "error")].contains("not a number"));
    assert_no_temporary(d);
}

/// Sends `signal` (`INT`, `TERM`) to `child`.
fn kill(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .expect("kill runs");
    assert!(status.success());
}

/// Waits until `done` holds, for at most 20 s.
fn wait_for(what: &str, done: impl Fn() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "waited for {what}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// `dscr fk --output out.csv` reading a pipe that stays open, killed while it works: the
/// old file stays, the temporary goes, the status is 128 + the signal.
#[test]
fn a_killed_run_leaves_the_old_file_and_no_temporary() {
    for (signal, status) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        fs::write(d.join("out.csv"), OLD).expect("write");
        let (child, mut stdin) =
            spawn_piped(dscr().current_dir(d).args(["fk", "--output", "out.csv"]));
        stdin.write_all(b"l1,l2,l3,l4\n").expect("write");
        for _ in 0..1000 {
            stdin.write_all(b"5,5,5,5\n").expect("write");
        }
        stdin.flush().expect("flush");
        let temp = d.join(format!(".out.csv.dscr-tmp-{}", child.id()));
        wait_for("the temporary", || temp.exists());
        kill(&child, signal);
        let out = child.wait_with_output().expect("dscr ends");
        drop(stdin);
        assert_eq!(out.status.code(), Some(status), "{}", stderr(&out));
        assert_eq!(fs::read(d.join("out.csv")).expect("read"), OLD.as_bytes());
        assert_eq!(names(d), ["out.csv"]);
    }
}

/// `track --output F` streams into F itself (a live reader sees each line when it is
/// answered): a bad header leaves F as it was; killed mid-stream, F holds the lines
/// answered so far, whole, and no temporary.
#[test]
fn track_streams_into_its_output_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    fs::write(d.join("live.csv"), OLD).expect("write");
    let (child, mut stdin) = spawn_piped(
        dscr()
            .current_dir(d)
            .args(["track", "--output", "live.csv"]),
    );
    // Nothing written yet: the old file stands until the header has been read.
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(fs::read(d.join("live.csv")).expect("read"), OLD.as_bytes());
    stdin
        .write_all(b"t,l1,l2,l3,l4\n1,5,5,5,5\n2,5,5,5,5.01\n")
        .expect("write");
    stdin.flush().expect("flush");
    let lines = || {
        fs::read_to_string(d.join("live.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0)
    };
    wait_for("three lines in the live file", || {
        fs::read_to_string(d.join("live.csv")).is_ok_and(|t| t.ends_with('\n')) && lines() == 3
    });
    kill(&child, "INT");
    let out = child.wait_with_output().expect("dscr ends");
    drop(stdin);
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    let (h, rows) = table(&fs::read_to_string(d.join("live.csv")).expect("read"));
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1][common::column(&h, "t")], "2");
    assert_eq!(names(d), ["live.csv"]);
}

/// A place no file can be written: a folder under a regular file (even root cannot), and a
/// read-only folder where permissions are enforced (not for root).
fn unwritable_places(d: &Path) -> Vec<String> {
    fs::write(d.join("plain-file"), "x").expect("write");
    let mut places = vec![d.join("plain-file").join("out").display().to_string()];
    let locked = d.join("locked");
    fs::create_dir(&locked).expect("mkdir");
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(&locked, fs::Permissions::from_mode(0o555)).expect("chmod");
    if fs::write(locked.join("probe"), "x").is_err() {
        places.push(locked.display().to_string());
    } else {
        // Root: permissions are not enforced, so this place proves nothing.
        let _ = fs::remove_file(locked.join("probe"));
    }
    places
}

#[test]
fn an_output_folder_that_cannot_be_written_stops_before_the_work() {
    let dir = tempfile::tempdir().expect("temp dir");
    for place in unwritable_places(dir.path()) {
        for args in [
            vec!["simulate", "--points", "10", "--out", &place],
            vec!["sensitivity", "--map", "--step", "1", "--out", &place],
        ] {
            let out = dscr().args(&args).output().expect("dscr runs");
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.starts_with(&format!("dscr: error: --out {place}: cannot")),
                "{args:?}: {err}"
            );
            // Nothing printed: not the report, not the map's summary.
            assert_eq!(stdout(&out), "", "{args:?}");
        }
    }
}

/// `simulate --path F --out DIR` where F is DIR/path.csv: refused, F kept.
#[test]
fn simulate_does_not_write_over_its_path_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let path = "x,y,z\n0,0,-2\n1,0,-2\n";
    fs::write(d.join("path.csv"), path).expect("write");
    let out = run_in(d, &["simulate", "--path", "path.csv", "--out", "."], b"");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--path path.csv and --out ./path.csv are the same file"),
        "{err}"
    );
    assert_eq!(fs::read_to_string(d.join("path.csv")).expect("read"), path);
    assert_eq!(stdout(&out), "");
}

/// calibrate --output: a log that is the output is refused; a calibration that fails leaves
/// an existing robot file as it was.
#[test]
fn calibrate_keeps_its_log_and_an_old_robot_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let log = "l1,l2,l3,l4\n5,5,5,5\n";
    fs::write(d.join("log.csv"), log).expect("write");
    let out = run_in(
        d,
        &["calibrate", "--input", "log.csv", "--output", "log.csv"],
        b"",
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("are the same file"),
        "{}",
        stderr(&out)
    );
    assert_eq!(fs::read_to_string(d.join("log.csv")).expect("read"), log);

    fs::write(d.join("robot.toml"), OLD).expect("write");
    // One pose cannot calibrate anything.
    let out = run_in(
        d,
        &["calibrate", "--input", "log.csv", "--output", "robot.toml"],
        b"",
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        fs::read(d.join("robot.toml")).expect("read"),
        OLD.as_bytes()
    );
    assert_no_temporary(d);
}
