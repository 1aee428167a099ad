//! `dscr simulate`, run as a user runs it.

mod common;

use std::process::Output;

use dscr::sim::{AnchorError, Estimator, SimConfig, simulate, simulate_trials, spiral_path};

fn dscr(args: &[&str]) -> Output {
    common::dscr().args(args).output().expect("dscr runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = dscr(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn json_summary_equals_the_library_run() {
    let v = json(&["simulate", "--points", "30", "--json", "--seed", "7"]);
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 30);
    let config = SimConfig::default()
        .with_anchor_error(AnchorError::Fraction(0.05))
        .expect("a valid model")
        .with_seed(7);
    let run = simulate(&robot, &path, &config, 0).expect("simulate");
    let methods = v["methods"].as_object().expect("methods map");
    assert_eq!(methods.len(), Estimator::ALL.len());
    for m in &run.methods {
        let s = m.stats();
        let j = &methods[m.name()];
        assert_eq!(j["mean"].as_f64(), Some(s.mean), "{}", m.name());
        assert_eq!(j["rms"].as_f64(), Some(s.rms));
        assert_eq!(j["max"].as_f64(), Some(s.max));
    }
    assert!(v.get("trials").is_none());
}

/// The home of geometric+home: the workspace centre by default, `--home` when given, and
/// both say so in the report and the JSON; the home correction is exact at the home pose, so a
/// home at the first path point has no error there.
#[test]
fn the_home_pose_is_reported_and_can_be_chosen() {
    let v = json(&["simulate", "--points", "20", "--json"]);
    assert_eq!(v["home"], serde_json::json!([0.0, 0.0, -1.9]));
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 20);
    let first = path[0];
    let home = format!("{},{},{}", first.x, first.y, first.z);
    let v = json(&["simulate", "--points", "20", "--json", "--home", &home]);
    assert_eq!(v["home"], serde_json::json!([first.x, first.y, first.z]));
    let config = SimConfig::default()
        .with_home(first)
        .expect("a finite home");
    let run = simulate(&robot, &path, &config, 0).expect("simulate");
    assert!(run.methods[4].errors[0] < 1e-12);
    assert_eq!(
        v["methods"]["geometric+home"]["mean"].as_f64(),
        Some(run.methods[4].stats().mean)
    );
    let text = String::from_utf8_lossy(&dscr(&["simulate", "--points", "20"]).stdout).to_string();
    assert!(
        text.contains(
            "geometric+home: home pose (0.0000, 0.0000, -1.9000) m (the centre of the workspace)"
        ),
        "{text}"
    );
    let out = dscr(&["simulate", "--home", "1,2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--home needs three finite values"));
}

#[test]
fn trials_report_their_distribution() {
    let v = json(&["simulate", "--points", "20", "--trials", "4", "--json"]);
    let robot = dscr::robots::aras_cam();
    let path = spiral_path(&robot.workspace_or_default(), 20);
    let summary =
        simulate_trials(&robot, &path, &SimConfig::default(), 4, &|_| {}).expect("trials");
    let t = v["trials"]["methods"].as_object().expect("trials.methods");
    for (name, s) in &summary.methods {
        let j = &t[name.name()];
        for (key, value) in [
            ("mean", s.mean),
            ("median", s.median),
            ("p95", s.p95),
            ("max", s.max),
        ] {
            assert_eq!(j[key].as_f64(), Some(value), "{name} {key}");
        }
        let beats = j["beats_conventional"].as_f64().expect("fraction");
        assert!((0.0..=1.0).contains(&beats));
        assert_eq!(beats, s.beats_conventional);
    }
}

#[test]
fn the_same_seed_gives_the_same_report() {
    let a = dscr(&["simulate", "--points", "25", "--seed", "3"]);
    let b = dscr(&["simulate", "--points", "25", "--seed", "3"]);
    let c = dscr(&["simulate", "--points", "25", "--seed", "4"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    let text = String::from_utf8_lossy(&a.stdout);
    assert!(text.contains("Table I"), "{text}");
    assert!(text.contains("paper's claim"), "{text}");
    for name in Estimator::ALL.map(Estimator::name) {
        assert!(text.contains(name), "{name}");
    }
}

#[test]
fn out_writes_the_tables_pictures_and_report() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path().to_str().expect("utf-8");
    let out = dscr(&["simulate", "--points", "15", "--trials", "2", "--out", d]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = std::fs::read_to_string(dir.path().join("path.csv")).expect("path.csv");
    assert_eq!(path.lines().count(), 1 + 15);
    assert!(
        path.lines()
            .next()
            .is_some_and(|h| h.contains("geometric+home_error"))
    );
    let summary = std::fs::read_to_string(dir.path().join("summary.csv")).expect("summary");
    assert_eq!(summary.lines().count(), 1 + Estimator::ALL.len());
    for png in ["path.png", "errors.png", "histogram.png"] {
        let bytes = std::fs::read(dir.path().join(png)).expect(png);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}");
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).expect("report");
    assert!(report.contains("![path](path.png)") && report.contains("Table I"));
}

#[test]
fn bad_settings_stop_with_a_message() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bad_path = dir.path().join("path.csv");
    std::fs::write(&bad_path, "x,y,z\n0,0,-1\n0,zero,-2\n").expect("write");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--anchor-error".into(), "five".into()],
            "--anchor-error",
        ),
        (
            vec!["--path".into(), "/no/such.csv".into()],
            "cannot open path file",
        ),
        (
            vec!["--path".into(), bad_path.display().to_string()],
            "row 2 (line 3)",
        ),
        (
            vec!["--length-offset".into(), "0.1,0.2".into()],
            "one per cable",
        ),
        (vec!["--length-noise".into(), "-1".into()], "--length-noise"),
        (vec!["--trials".into(), "0".into()], "trials"),
    ];
    for (args, message) in cases {
        let mut all = vec!["simulate".to_owned(), "--points".into(), "10".into()];
        all.extend(args);
        let refs: Vec<&str> = all.iter().map(String::as_str).collect();
        let out = dscr(&refs);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{all:?}: {err}");
    }
}

/// A path file with points outside the workspace is simulated, every point, with a warning
/// that counts them and names the first row.
#[test]
fn path_points_outside_the_workspace_are_simulated_with_a_warning() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("path.csv");
    // The built-in workspace is [-3.5, 3.5] x [-2.5, 2.5] x [-3.5, -0.3] m.
    std::fs::write(&file, "x,y,z\n0,0,-2\n1,1,-5\n0,3,-1\n0.5,0,-1\n").expect("write");
    let file = file.to_str().expect("utf-8");
    let out = dscr(&["simulate", "--path", file, "--json"]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("2 of the 4 points") && stderr.contains("first on row 2"),
        "{stderr}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["points"], 4);
    let inside = dir.path().join("inside.csv");
    std::fs::write(&inside, "x,y,z\n0,0,-2\n").expect("write");
    let out = dscr(&["simulate", "--path", inside.to_str().expect("utf-8")]);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

/// `--anchor-error 5` is 500 %, not 5 %: it runs as asked (the same as `500%`), with a
/// warning; `5%` and fractions up to 1 get none.
#[test]
fn an_anchor_error_above_one_warns_that_it_is_a_fraction() {
    let args = |e: &'static str| ["simulate", "--points", "5", "--json", "--anchor-error", e];
    let out = dscr(&args("5"));
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("dscr: warning: --anchor-error 5 is read as a fraction, 500 %")
            && err.contains("write 5% for 5 %"),
        "{err}"
    );
    assert_eq!(out.stdout, dscr(&args("500%")).stdout);
    for quiet in ["5%", "0.05", "1", "0.2m"] {
        let out = dscr(&args(quiet));
        assert!(out.status.success());
        assert!(
            out.stderr.is_empty(),
            "{quiet}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
