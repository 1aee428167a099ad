//! Tests that run the real `dscr` binary in a scratch folder.

mod common;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use common::{column, dscr, run, spawn_piped, stderr, stdout, table};

use nalgebra::Vector3;

fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write file");
    path
}

/// A five-cable robot, anchors at different heights, off the origin, with offsets.
const FIVE_CABLES: &str = r#"
name = "test rig"
[[cables]]
anchor = [10.0, 20.0, 3.0]
length_offset = 0.01
[[cables]]
anchor = [10.0, 27.0, 3.4]
[[cables]]
anchor = [18.0, 28.0, 2.9]
length_offset = -0.02
[[cables]]
anchor = [19.0, 21.0, 3.2]
[[cables]]
anchor = [14.0, 18.0, 3.6]
[uncertainty]
anchor_radius = 0.1
[workspace]
min = [11.0, 20.0, -1.0]
max = [17.0, 26.0, 2.0]
"#;

#[test]
fn robot_prints_toml_that_round_trips() {
    let dir = scratch();
    let first = dscr().arg("robot").output().expect("runs");
    assert!(first.status.success());
    let text = stdout(&first);
    assert!(text.contains("anchor = [-4.0, -3.0, 0.0]"), "{text}");
    assert!(text.contains("anchor_radius = 0.25"));
    let file = write(dir.path(), "robot.toml", &text);
    // --robot after the subcommand as well as before it.
    let again = dscr()
        .args(["robot", "--robot"])
        .arg(&file)
        .output()
        .expect("runs");
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(stdout(&again), text);

    let custom = write(dir.path(), "five.toml", FIVE_CABLES);
    let printed = dscr()
        .arg("--robot")
        .arg(&custom)
        .arg("robot")
        .output()
        .expect("runs");
    let reread = write(dir.path(), "five-again.toml", &stdout(&printed));
    assert_eq!(
        dscr::Robot::from_toml_str(FIVE_CABLES),
        dscr::Robot::from_toml_str(&std::fs::read_to_string(reread).expect("read"))
    );
}

#[test]
fn ik_then_fk_recovers_every_position_with_every_method() {
    let dir = scratch();
    let robot_file = write(dir.path(), "five.toml", FIVE_CABLES);
    let robot = dscr::Robot::from_toml_str(FIVE_CABLES).expect("valid robot");
    let truths = [
        Vector3::new(14.0, 23.0, 0.0),
        Vector3::new(12.5, 21.0, -1.0),
        Vector3::new(16.2, 25.1, 1.5),
    ];
    let mut input = String::from("id,x,y,z,stamp\n");
    for (k, p) in truths.iter().enumerate() {
        input += &format!("p{k},{},{},{},t{k}\n", p.x, p.y, p.z);
    }
    let positions = write(dir.path(), "positions.csv", &input);
    let lengths = dir.path().join("lengths.csv");
    let ik = dscr()
        .arg("--robot")
        .arg(&robot_file)
        .args(["ik", "--input"])
        .arg(&positions)
        .arg("--output")
        .arg(&lengths)
        .output()
        .expect("runs");
    assert!(ik.status.success(), "{}", stderr(&ik));
    let (header, rows) = table(&std::fs::read_to_string(&lengths).expect("ik output"));
    assert_eq!(&header[..5], ["id", "x", "y", "z", "stamp"]);
    for (row, truth) in rows.iter().zip(&truths) {
        // Full precision: the printed readings are exactly the library's.
        let expected = robot.inverse_kinematics(truth).expect("ik");
        for (i, e) in expected.iter().enumerate() {
            let printed: f64 = row[column(&header, &format!("l{}", i + 1))]
                .parse()
                .expect("f64");
            assert_eq!(printed, *e);
        }
    }
    // Only the lengths and an id go to fk, so the positions come from the lengths alone.
    let mut only_lengths = String::from("id,l1,l2,l3,l4,l5\n");
    for row in &rows {
        let l: Vec<&str> = (1..=5)
            .map(|i| row[column(&header, &format!("l{i}"))].as_str())
            .collect();
        only_lengths += &format!("{},{}\n", row[0], l.join(","));
    }
    for method in ["conventional", "least-squares", "nonlinear"] {
        let out = run(
            &[
                "fk",
                "--robot",
                robot_file.to_str().expect("utf-8"),
                "--method",
                method,
            ],
            &only_lengths,
        );
        assert!(out.status.success(), "{method}: {}", stderr(&out));
        let (h, solved) = table(&stdout(&out));
        assert_eq!(solved.len(), truths.len());
        for (k, (row, truth)) in solved.iter().zip(&truths).enumerate() {
            assert_eq!(row[0], format!("p{k}"), "rows stay in order");
            let p = Vector3::new(
                row[column(&h, "x")].parse::<f64>().expect("x"),
                row[column(&h, "y")].parse::<f64>().expect("y"),
                row[column(&h, "z")].parse::<f64>().expect("z"),
            );
            assert!((p - truth).norm() < 1e-9, "{method}: {p} vs {truth}");
            assert_eq!(row[column(&h, "error")], "");
            let residual: f64 = row[column(&h, "residual_rms")].parse().expect("residual");
            assert!(residual < 1e-9);
        }
    }
}

#[test]
fn bad_rows_keep_their_place_and_say_why() {
    let input = "id,l1,l2,l3,l4\n\
                 ok,5.385164807134504,5.385164807134504,5.385164807134504,5.385164807134504\n\
                 nan,NaN,5,5,5\n\
                 negative,5,-1,5,5\n\
                 empty,5,5,,5\n\
                 text,5,5,5,five\n\
                 impossible,1,1,1,1\n\
                 short,5,5\n";
    for method in ["conventional", "least-squares", "nonlinear"] {
        let out = run(&["fk", "-m", method], input);
        assert_eq!(out.status.code(), Some(1), "{method}");
        let (h, rows) = table(&stdout(&out));
        assert_eq!(
            rows.len(),
            7,
            "{method}: every input row gives one output row"
        );
        let ids: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
        assert_eq!(
            ids,
            [
                "ok",
                "nan",
                "negative",
                "empty",
                "text",
                "impossible",
                "short"
            ]
        );
        let error = column(&h, "error");
        let z: f64 = rows[0][column(&h, "z")].parse().expect("z");
        assert!((z + 2.0).abs() < 1e-12, "{method}: {z}");
        assert_eq!(rows[0][error], "");
        for row in &rows[1..] {
            assert!(!row[error].is_empty(), "{method}: {row:?}");
            for name in ["x", "y", "z"] {
                assert_eq!(row[column(&h, name)], "", "{method}: numbers stay empty");
            }
        }
        assert!(rows[1][error].contains("cable 1"), "{}", rows[1][error]);
        assert!(rows[2][error].contains("cable 2"), "{}", rows[2][error]);
        assert!(rows[3][error].contains("l3 is empty"), "{}", rows[3][error]);
        assert!(
            rows[4][error].contains("\"five\" is not a number"),
            "{}",
            rows[4][error]
        );
        assert!(rows[6][error].contains("3 fields"), "{}", rows[6][error]);
        let err = stderr(&out);
        for (row, line) in [(2, 3), (3, 4), (4, 5), (5, 6), (6, 7), (7, 8)] {
            assert!(
                err.contains(&format!("row {row} (line {line})")),
                "{method}: {err}"
            );
        }
    }
}

#[test]
fn ik_rejects_bad_positions_row_by_row() {
    let out = run(&["ik"], "x,y,z\n0,0,-2\ninf,0,-2\n,1,2\n");
    assert_eq!(out.status.code(), Some(1));
    let (h, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), 3);
    let l1: f64 = rows[0][column(&h, "l1")].parse().expect("l1");
    assert!((l1 - 29f64.sqrt()).abs() < 1e-15);
    assert!(rows[1][column(&h, "error")].contains("not finite"));
    assert!(rows[2][column(&h, "error")].contains("x is empty"));
}

#[test]
fn fatal_input_problems_stop_with_status_2() {
    let dir = scratch();
    let cases: Vec<(Vec<String>, &str, &str)> = vec![
        (vec!["fk".into()], "a,b\n1,2\n", "no column `l1`"),
        (vec!["fk".into()], "", "is empty"),
        (vec!["ik".into()], "x,y\n1,2\n", "no column `z`"),
        (
            vec!["fk".into(), "--input".into(), "/no/such/file.csv".into()],
            "",
            "cannot open input file /no/such/file.csv",
        ),
        (
            vec!["fk".into(), "--robot".into(), "/no/such/robot.toml".into()],
            "l1,l2,l3,l4\n",
            "cannot read robot file",
        ),
    ];
    for (args, input, message) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = run(&args, input);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(message), "{args:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"));
    }
    let bad = write(
        dir.path(),
        "bad.toml",
        "name = \"x\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\nanchr = 1\n",
    );
    let out = run(&["robot", "--robot", bad.to_str().expect("utf-8")], "");
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("bad.toml") && err.contains("line 4") && err.contains("anchr"),
        "{err}"
    );
}

#[test]
fn columns_already_in_the_input_are_replaced_not_duplicated() {
    let ik = run(&["ik"], "x,y,z\n1,-1,-2\n");
    let round = run(&["fk"], &stdout(&ik));
    assert!(round.status.success(), "{}", stderr(&round));
    let (h, rows) = table(&stdout(&round));
    assert_eq!(h.iter().filter(|c| *c == "x").count(), 1);
    let x: f64 = rows[0][column(&h, "x")].parse().expect("x");
    assert!((x - 1.0).abs() < 1e-12);
}

#[test]
fn bench_json_reports_every_task() {
    let out = run(
        &["bench", "--json", "--poses", "50", "--seconds", "0.01"],
        "",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let lines: Vec<serde_json::Value> = stdout(&out)
        .lines()
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    let tasks: Vec<(String, String)> = lines
        .iter()
        .map(|v| {
            (
                v["task"].as_str().unwrap_or("").into(),
                v["method"].as_str().unwrap_or("").into(),
            )
        })
        .collect();
    let expected: Vec<(String, String)> = [
        ("ik", "ik"),
        ("fk", "conventional"),
        ("fk-position", "conventional"),
        ("fk", "least-squares"),
        ("fk-position", "least-squares"),
        ("fk", "nonlinear"),
        ("fk", "geometric"),
        ("fk", "geometric-matched"),
        ("fk", "monte-carlo"),
        ("sensitivity", "zonotope"),
        ("sensitivity", "brute-force"),
        ("sensitivity-map", "zonotope"),
        ("calibrate", "schur"),
        ("calibrate", "schur"),
        ("track", "nonlinear"),
        ("statics", "min-2-norm"),
        ("sag-ik", "tension-criterion"),
        ("sag-fk", "sag"),
        ("sag-fk-checked", "sag"),
    ]
    .iter()
    .map(|(t, m)| (t.to_string(), m.to_string()))
    .collect();
    assert_eq!(tasks, expected);
    for v in &lines[..12] {
        assert_eq!(v["n"], 4);
        assert!(v["ns_per_solve"].as_f64().is_some_and(|ns| ns > 0.0));
        assert_eq!(v["failures"], 0);
    }
    // Calibrations from 30 and 3000 poses find the anchors to millimetres.
    assert_eq!(lines[12]["n"], 30);
    assert_eq!(lines[13]["n"], 3000);
    for v in &lines[12..14] {
        assert_eq!(v["failures"], 0);
        assert!(v["max_error_m"].as_f64().is_some_and(|e| e < 0.01), "{v}");
    }
    // The stream loop recovers every pose of its recorded path to round-off.
    // The built-in robot holds a 2 kg platform at every pose of its workspace.
    assert_eq!(lines[15]["n"], 4);
    assert_eq!(lines[15]["failures"], 0);
    // On steel cable too every pose has sag readings, and the sag method recovers it.
    for v in &lines[16..19] {
        assert_eq!(v["n"], 4);
        assert_eq!(v["failures"], 0, "{v}");
        assert!(v["max_error_m"].as_f64().is_some_and(|e| e < 1e-9), "{v}");
    }
    let track = &lines[14];
    assert_eq!(track["failures"], 0);
    assert!(
        track["max_error_m"].as_f64().is_some_and(|e| e < 1e-9),
        "{track}"
    );
    assert!(
        track["samples_per_second"]
            .as_f64()
            .is_some_and(|r| r > 0.0),
        "{track}"
    );
    // The exact methods, and the closed forms' positions alone, recover every pose to
    // round-off.
    for v in &lines[..6] {
        assert!(v["max_error_m"].as_f64().is_some_and(|e| e < 1e-9), "{v}");
    }
    // The geometric estimate stays within the region's size (R = 0.25 m) of the truth.
    assert!(lines[6]["max_error_m"].as_f64().is_some_and(|e| e < 0.5));
    // Monte Carlo and the geometric method agree to a few standard errors.
    let accuracy = lines[8]["accuracy_m"].as_f64().unwrap_or(f64::NAN);
    assert!(
        lines[8]["max_error_m"]
            .as_f64()
            .is_some_and(|e| e < 6.0 * accuracy)
    );
    // The exact index agrees with corner enumeration.
    assert!(
        lines[9]["max_relative_deviation"]
            .as_f64()
            .is_some_and(|d| d < 1e-12)
    );
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let mut input = String::from("x,y,z\n");
    for k in 0..200_000 {
        input += &format!("{},0.5,-2\n", (k % 100) as f64 * 0.01);
    }
    let (mut child, mut stdin) = spawn_piped(dscr().arg("ik"));
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(input.as_bytes());
    });
    let mut first = [0u8; 16];
    child
        .stdout
        .take()
        .expect("stdout")
        .read_exact(&mut first)
        .expect("some output");
    // stdout is dropped here: the pipe is closed while dscr still writes.
    let out = child.wait_with_output().expect("ends");
    let _ = writer.join();
    assert!(stderr(&out).is_empty(), "{}", stderr(&out));
    assert!(out.status.success());
}

/// The README's synopsis lists every option that `dscr COMMAND --help` lists, and no other.
#[test]
fn the_readme_synopsis_lists_every_option_of_the_help() {
    use std::collections::{BTreeMap, BTreeSet};
    let readme = include_str!("../../../README.md");
    let start = readme
        .find("## The `dscr` command")
        .expect("the synopsis section");
    let block: Vec<&str> = readme[start..]
        .lines()
        .skip_while(|l| !l.starts_with("    dscr"))
        .take_while(|l| l.starts_with("    "))
        .collect();
    let options = |text: &str| -> BTreeSet<String> {
        text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .filter(|w| w.starts_with("--") && w.len() > 2)
            .map(str::to_owned)
            .collect()
    };
    let mut synopsis: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut command = String::new();
    for line in &block {
        if let Some(rest) = line.trim_start().strip_prefix("dscr [--robot FILE] ") {
            command = rest
                .split_whitespace()
                .next()
                .expect("a command")
                .to_owned();
        } else if line.trim_start().starts_with("dscr ") {
            continue;
        }
        synopsis
            .entry(command.clone())
            .or_default()
            .extend(options(line));
    }
    let help = stdout(&run(&["--help"], ""));
    let commands: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_owned)
        .collect();
    assert!(commands.len() >= 9, "{commands:?}");
    for command in commands {
        let help = stdout(&run(&[&command, "--help"], ""));
        let listed: BTreeSet<String> = help
            .lines()
            .filter(|l| l.trim_start().starts_with('-'))
            .flat_map(|l| options(l.split("  ").find(|p| !p.is_empty()).unwrap_or(l)))
            .filter(|o| o != "--help" && o != "--version")
            .collect();
        let written = synopsis.get(&command).cloned().unwrap_or_default();
        assert_eq!(written, listed, "the README synopsis of `dscr {command}`");
    }
}
