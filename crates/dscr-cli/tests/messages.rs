//! What the commands say: a robot without a name leaves no gap, counts agree with their
//! nouns, geometric-plot's limits are said in its own terms.

mod common;

use std::fs;
use std::path::Path;

use common::{dscr, stderr, stdout};

/// The built-in robot without its `name`, written to `dir`.
fn unnamed_robot(dir: &Path) -> String {
    let text = dscr::robots::aras_cam()
        .to_toml_string()
        .replace("name = \"ARAS-CAM\"", "");
    assert!(!text.contains("name ="));
    let path = dir.join("unnamed.toml");
    fs::write(&path, text).expect("write");
    path.display().to_string()
}

/// No ", " before a missing name, no double space, no ", :" anywhere.
fn assert_no_gap(text: &str) {
    for gap in [",  ", "  from", ", :", ": ,", ", \n", ",\n"] {
        assert!(!text.contains(gap), "{gap:?} in {text}");
    }
}

#[test]
fn a_robot_without_a_name_leaves_no_gap() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = unnamed_robot(dir.path());
    let path = dir.path().join("one.csv");
    fs::write(&path, "x,y,z\n0,0,-2\n").expect("write");
    let out = dscr()
        .args(["--robot", &robot, "simulate", "--path"])
        .arg(&path)
        .output()
        .expect("dscr runs");
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    let first = report.lines().next().expect("a first line");
    assert!(
        first.starts_with("dscr simulate: 1 path point, each anchor coordinate"),
        "{first}"
    );
    assert_no_gap(&report);

    // A calibration of the unnamed robot from its own exact readings at planned poses.
    let plan = dir.path().join("plan.csv");
    let log = dir.path().join("log.csv");
    let status = dscr()
        .args(["--robot", &robot, "calibrate", "--plan", "12", "--output"])
        .arg(&plan)
        .output()
        .expect("dscr runs");
    assert!(status.status.success(), "{}", stderr(&status));
    let status = dscr()
        .args(["--robot", &robot, "ik", "--input"])
        .arg(&plan)
        .arg("--output")
        .arg(&log)
        .output()
        .expect("dscr runs");
    assert!(status.status.success(), "{}", stderr(&status));
    let out = dscr()
        .args(["--robot", &robot, "calibrate", "--input"])
        .arg(&log)
        .output()
        .expect("dscr runs");
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    assert!(
        report.starts_with(&format!(
            "calibrated the robot from 12 poses of {}\n",
            log.display()
        )),
        "{report}"
    );
    // (The anchor table below it aligns its columns with spaces.)
    assert_no_gap(report.lines().next().unwrap_or_default());
}

#[test]
fn one_failed_row_is_one_row() {
    let out = common::run(&["ik"], "x,y,z\n0,0,nope\n");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).ends_with("dscr: 1 row could not be solved; see `error` in the output\n"),
        "{}",
        stderr(&out)
    );
}

/// A ring of `n` anchors of radius 5 m at z = 0 and the lengths of (0, 0, -2) for it.
fn ring(dir: &Path, n: usize) -> (String, String) {
    let mut text = String::from("name = \"ring\"\n");
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        text += &format!(
            "[[cables]]\nanchor = [{:?}, {:?}, 0.0]\n",
            5.0 * a.cos(),
            5.0 * a.sin()
        );
    }
    text += "[uncertainty]\nanchor_radius = 0.1\n";
    let path = dir.join(format!("ring-{n}.toml"));
    fs::write(&path, text).expect("write");
    let lengths = vec![29f64.sqrt().to_string(); n].join(",");
    (path.display().to_string(), lengths)
}

#[test]
fn geometric_plot_says_its_limit_in_cables() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("region.png");
    let plot = |cables: usize| {
        let (robot, lengths) = ring(dir.path(), cables);
        dscr()
            .args([
                "--robot",
                &robot,
                "geometric-plot",
                "--lengths",
                &lengths,
                "--out",
            ])
            .arg(&png)
            .output()
            .expect("dscr runs")
    };
    let out = plot(401);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "dscr: error: geometric-plot draws at most 400 cables (its legend has one entry per \
         cable); this robot has 401\n"
    );
    assert!(!png.exists());
    // At the limit the picture is drawn.
    let out = plot(400);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(fs::read(&png).expect("png").starts_with(b"\x89PNG"));
}

#[test]
fn geometric_plot_writes_png_under_a_png_name_only() {
    let dir = tempfile::tempdir().expect("temp dir");
    for name in ["region.svg", "region", "region.png.txt"] {
        let path = dir.path().join(name);
        let out = dscr()
            .args(["geometric-plot", "--lengths", "5.4,5.3,5.5,5.2", "--out"])
            .arg(&path)
            .output()
            .expect("dscr runs");
        assert_eq!(out.status.code(), Some(2), "{name}");
        assert!(
            stderr(&out).contains("geometric-plot writes PNG pictures; name the file *.png"),
            "{}",
            stderr(&out)
        );
        assert!(!path.exists(), "{name}");
    }
    let path = dir.path().join("REGION.PNG");
    let out = dscr()
        .args(["geometric-plot", "--lengths", "5.4,5.3,5.5,5.2", "--out"])
        .arg(&path)
        .output()
        .expect("dscr runs");
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(fs::read(&path).expect("png").starts_with(b"\x89PNG"));
}
