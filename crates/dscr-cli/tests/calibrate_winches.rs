//! `dscr calibrate` with the winch models: pulley radii estimated from a log of lengths, spool
//! radii from a log of motor angles, and the bad inputs of both.

mod common;

use common::{run, stderr, stdout};
use dscr::Robot;
use dscr::calibration::{CalibrationOptions, plan_calibration_for};
use dscr::winch::{Pulley, Spool};
use nalgebra::Vector3;

/// The built-in robot with a 30 mm pulley (axis up) on every cable, and with a spool of 30 mm
/// (reference length the length at the workspace's centre) when `spools`; its anchors moved
/// by `moved` (m), its pulley radii `pulley` (m) and spool radii `spool` (m).
fn winches(spools: bool, moved: f64, pulley: f64, spool: f64) -> Robot {
    let base = dscr::robots::aras_cam();
    let centre = base.workspace_or_default().centre();
    let cables = base
        .cables()
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut cable = c.clone();
            cable.anchor += Vector3::new(moved, -moved, 0.5 * moved) * (i as f64 - 1.5);
            let p = Pulley::new(pulley, [0.0, 0.0, 1.0]).expect("valid");
            let cable = cable.with_pulley(p);
            if !spools {
                return cable;
            }
            // The nominal cable's length at the centre, whatever the installed robot.
            let at_centre = Pulley::new(0.03, [0.0, 0.0, 1.0])
                .expect("valid")
                .path(&(centre - c.anchor))
                .expect("a path")
                .length;
            let s = Spool::new(spool, at_centre)
                .and_then(|s| s.with_buildup(1.25e-5))
                .expect("valid");
            cable.with_spool(s)
        })
        .collect();
    Robot::new("winches", cables)
        .expect("valid")
        .with_workspace(base.workspace_or_default())
        .expect("below the anchors")
}

/// A log with columns `prefix1..prefix4` from `read` at each pose, x,y,z on the first three.
fn log(poses: &[Vector3<f64>], prefix: &str, read: impl Fn(&Vector3<f64>) -> Vec<f64>) -> String {
    let mut text = format!("{prefix}1,{prefix}2,{prefix}3,{prefix}4,x,y,z\n");
    for (k, p) in poses.iter().enumerate() {
        let values: Vec<String> = read(p).iter().map(|v| format!("{v:.12}")).collect();
        let known = if k < 3 {
            format!("{},{},{}", p.x, p.y, p.z)
        } else {
            ",,".to_owned()
        };
        text += &format!("{},{known}\n", values.join(","));
    }
    text
}

/// Runs `dscr calibrate` on the robot `robot` and the log `text`, with `extra` arguments.
fn calibrate(robot: &Robot, text: &str, extra: &[&str]) -> std::process::Output {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot_file = dir.path().join("robot.toml");
    std::fs::write(&robot_file, robot.to_toml_string()).expect("write robot");
    let log_file = dir.path().join("log.csv");
    std::fs::write(&log_file, text).expect("write log");
    let mut args = vec![
        "calibrate",
        "--robot",
        robot_file.to_str().expect("utf-8"),
        "--input",
        log_file.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    run(&args, "")
}

fn planned(robot: &Robot, options: &CalibrationOptions) -> Vec<Vector3<f64>> {
    plan_calibration_for(robot, 30, 3, options)
        .expect("a plan")
        .poses
}

#[test]
fn pulley_radii_from_a_log_of_lengths() {
    let nominal = winches(false, 0.0, 0.03, 0.03);
    let truth = winches(false, 0.02, 0.036, 0.03);
    let poses = planned(
        &nominal,
        &CalibrationOptions::default().with_estimate_pulley_radius(true),
    );
    let text = log(&poses, "l", |p| {
        truth.inverse_kinematics(p).expect("reachable")
    });
    let out = calibrate(
        &nominal,
        &text,
        &[
            "--estimate",
            "pulley-radius",
            "--length-noise",
            "1e-6",
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    for (r, s) in v["pulley_radii"]
        .as_array()
        .expect("radii")
        .iter()
        .zip(v["pulley_radius_std"].as_array().expect("std"))
    {
        let r = r.as_f64().expect("a radius");
        assert!((r - 0.036).abs() < 1e-5, "radius {r}");
        assert!(s.as_f64().is_some_and(|s| s > 0.0));
    }
    assert_eq!(
        v["spool_radii"],
        serde_json::json!([null, null, null, null])
    );
    let text_out = calibrate(
        &nominal,
        &text,
        &["--estimate", "pulley-radius", "--length-noise", "1e-6"],
    );
    let report = stdout(&text_out);
    assert!(report.contains("pulley radius 4: 36.0000 mm"), "{report}");
}

#[test]
fn spool_radii_and_reference_lengths_from_a_log_of_motor_angles() {
    let nominal = winches(true, 0.0, 0.03, 0.03);
    let truth = winches(true, 0.02, 0.03, 0.0303);
    let options = CalibrationOptions::default()
        .with_estimate_spool_radius(true)
        .with_estimate_offsets(true)
        .with_motor_angles(true);
    let poses = planned(&nominal, &options);
    let text = log(&poses, "m", |p| truth.motor_angles(p).expect("reachable"));
    let dir = tempfile::tempdir().expect("temp dir");
    let calibrated = dir.path().join("calibrated.toml");
    let out = calibrate(
        &nominal,
        &text,
        &[
            "--estimate",
            "spool-radius,offsets",
            "--length-noise",
            "1e-6",
            "--json",
            "--output",
            calibrated.to_str().expect("utf-8"),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    for r in v["spool_radii"].as_array().expect("radii") {
        let r = r.as_f64().expect("a radius");
        assert!((r - 0.0303).abs() < 1e-7, "radius {r}");
    }
    let written = std::fs::read_to_string(&calibrated).expect("written");
    assert!(
        written.contains("[cables.spool]") && written.contains("[cables.pulley]"),
        "{written}"
    );
}

#[test]
fn bad_winch_inputs_are_errors_naming_what_is_wrong() {
    let nominal = winches(true, 0.0, 0.03, 0.03);
    let poses = planned(&nominal, &CalibrationOptions::default());
    let lengths = log(&poses, "l", |p| {
        nominal.inverse_kinematics(p).expect("reachable")
    });
    // A mix of lengths and motor angles.
    let mixed = lengths.replacen("l3,l4", "m3,m4", 1);
    let out = calibrate(&nominal, &mixed, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("has both length columns (l1, l2) and motor-angle columns (m3, m4)"),
        "{}",
        stderr(&out)
    );
    // Spool radii from lengths.
    let out = calibrate(&nominal, &lengths, &["--estimate", "spool-radius"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("cannot estimate the spool radii: the readings are lengths"),
        "{}",
        stderr(&out)
    );
    // Pulley radii on a robot without pulleys.
    let straight = dscr::robots::aras_cam();
    let out = calibrate(&straight, &lengths, &["--estimate", "pulley-radius"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("cannot estimate the pulley radii: no cable has a pulley"),
        "{}",
        stderr(&out)
    );
    // Motor angles on a robot without spools.
    let angles = lengths.replace("l1,l2,l3,l4", "m1,m2,m3,m4");
    let out = calibrate(&straight, &angles, &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("cable 1 has no [cables.spool] table"),
        "{}",
        stderr(&out)
    );
    // An unknown parameter.
    let out = calibrate(&nominal, &lengths, &["--estimate", "offsets,stretch"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("stretch"), "{}", stderr(&out));
    // A motor angle the spool cannot wind, named by row and line.
    let bad: Vec<String> = angles
        .lines()
        .enumerate()
        .map(|(k, line)| {
            if k == 5 {
                let mut fields: Vec<&str> = line.split(',').collect();
                fields[1] = "-1e7";
                fields.join(",")
            } else {
                line.to_owned()
            }
        })
        .collect();
    let out = calibrate(&nominal, &(bad.join("\n") + "\n"), &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("row 5 (line 6): cable 2: motor angle -10000000 degrees"),
        "{}",
        stderr(&out)
    );
    // --plan plans for the parameters of --estimate, and refuses those the robot lacks.
    let dir = tempfile::tempdir().expect("temp dir");
    let robot_file = dir.path().join("winches.toml");
    std::fs::write(&robot_file, nominal.to_toml_string()).expect("write robot");
    let robot = robot_file.to_str().expect("utf-8");
    let plan = run(
        &[
            "calibrate",
            "--robot",
            robot,
            "--plan",
            "20",
            "--estimate",
            "spool-radius,offsets,pulley-radius",
        ],
        "",
    );
    assert!(plan.status.success(), "{}", stderr(&plan));
    assert_eq!(stdout(&plan).lines().count(), 21, "{}", stdout(&plan));
    let plan = run(
        &["calibrate", "--plan", "20", "--estimate", "pulley-radius"],
        "",
    );
    assert_eq!(plan.status.code(), Some(2));
    assert!(
        stderr(&plan).contains("cannot estimate the pulley radii"),
        "{}",
        stderr(&plan)
    );
    // --help documents the list and the motor-angle log.
    let help = stdout(&run(&["calibrate", "--help"], ""));
    for word in [
        "--estimate <LIST>",
        "pulley-radius",
        "spool-radius",
        "m1..mn",
    ] {
        assert!(help.contains(word), "{word}: {help}");
    }
}
