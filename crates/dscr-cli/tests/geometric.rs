//! `dscr fk --method geometric` and `dscr geometric-plot`, run as a user runs them.

mod common;

use common::{run, table, value};

use nalgebra::Vector3;

/// The nominal ARAS-CAM with a home pose whose lengths were read with the true anchors below.
fn robot_file(home: Option<(&Vector3<f64>, &[f64])>) -> String {
    let mut text = dscr::robots::aras_cam().to_toml_string();
    if let Some((p, lengths)) = home {
        let lengths: Vec<String> = lengths.iter().map(|l| l.to_string()).collect();
        text += &format!(
            "\n[home]\nposition = [{}, {}, {}]\nlengths = [{}]\n",
            p.x,
            p.y,
            p.z,
            lengths.join(", ")
        );
    }
    text
}

/// Anchors off their nominal place by up to 0.14 m per coordinate (within R = 0.25 m).
fn true_robot() -> dscr::Robot {
    let offsets = [
        [0.12, -0.08, 0.05],
        [-0.1, 0.14, -0.03],
        [0.07, 0.09, 0.11],
        [-0.13, -0.05, -0.09],
    ];
    let anchors: Vec<[f64; 3]> = dscr::robots::aras_cam()
        .anchors()
        .zip(offsets)
        .map(|(a, d)| [a.x + d[0], a.y + d[1], a.z + d[2]])
        .collect();
    dscr::Robot::from_anchors("true", &anchors).expect("valid robot")
}

#[test]
fn the_bounding_box_holds_the_truth_and_home_mapping_returns_home() {
    let truth_robot = true_robot();
    let poses = [
        Vector3::new(0.0, 0.0, -2.0),
        Vector3::new(2.5, -1.5, -1.0),
        Vector3::new(-3.0, 2.0, -3.2),
    ];
    let home = poses[0];
    let home_lengths = truth_robot.inverse_kinematics(&home).expect("ik");
    let dir = tempfile::tempdir().expect("temp dir");
    let with_home = dir.path().join("home.toml");
    std::fs::write(&with_home, robot_file(Some((&home, &home_lengths)))).expect("write");
    let mut input = String::from("l1,l2,l3,l4\n");
    for p in &poses {
        let l = truth_robot.inverse_kinematics(p).expect("ik");
        input += &format!("{},{},{},{}\n", l[0], l[1], l[2], l[3]);
    }
    let file = with_home.to_str().expect("utf-8");
    let corrected = run(&["fk", "--robot", file, "--method", "geometric"], &input);
    assert!(
        corrected.status.success(),
        "{}",
        String::from_utf8_lossy(&corrected.stderr)
    );
    let raw = run(
        &[
            "fk",
            "--robot",
            file,
            "--method",
            "geometric",
            "--no-home-correction",
        ],
        &input,
    );
    let (h, rows) = table(&String::from_utf8_lossy(&corrected.stdout));
    let (hr, raw_rows) = table(&String::from_utf8_lossy(&raw.stdout));
    for ((row, raw_row), truth) in rows.iter().zip(&raw_rows).zip(&poses) {
        // The raw region holds the truth: the true anchors are within R.
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let lo = value(&hr, raw_row, &format!("{axis}min"));
            let hi = value(&hr, raw_row, &format!("{axis}max"));
            assert!(
                lo <= truth[k] && truth[k] <= hi,
                "{axis}: {lo} <= {} <= {hi}",
                truth[k]
            );
        }
        let raw_p = Vector3::new(
            value(&hr, raw_row, "x"),
            value(&hr, raw_row, "y"),
            value(&hr, raw_row, "z"),
        );
        assert!((raw_p - truth).norm() <= value(&hr, raw_row, "max_error"));
        assert!(value(&hr, raw_row, "volume") > 0.0);
        // The corrected estimate is the raw one moved by the home offset.
        let p = Vector3::new(
            value(&h, row, "x"),
            value(&h, row, "y"),
            value(&h, row, "z"),
        );
        assert!((p - raw_p).norm() > 0.0);
    }
    // At the home lengths the corrected estimate is the home position itself.
    let at_home = Vector3::new(
        value(&h, &rows[0], "x"),
        value(&h, &rows[0], "y"),
        value(&h, &rows[0], "z"),
    );
    assert!((at_home - home).norm() < 1e-12, "{at_home}");
}

#[test]
fn impossible_lengths_and_a_zero_radius_are_errors() {
    let out = run(&["fk", "-m", "geometric"], "l1,l2,l3,l4\n1,1,1,1\n");
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("larger anchor radius"), "{text}");
    let out = run(
        &["fk", "-m", "geometric", "--anchor-radius", "0"],
        "l1,l2,l3,l4\n5,5,5,5\n",
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--anchor-radius must be above 0 for the geometric method")
            && err.contains("(got 0)"),
        "{err}"
    );
}

#[test]
fn geometric_plot_draws_and_reports_the_region() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = dir.path().join("region.png");
    let truth = Vector3::new(0.3, -0.2, -2.0);
    let l = true_robot().inverse_kinematics(&truth).expect("ik");
    let lengths = format!("{},{},{},{}", l[0], l[1], l[2], l[3]);
    let out = run(
        &[
            "geometric-plot",
            "--lengths",
            &lengths,
            "--truth",
            "0.3,-0.2,-2",
            "--out",
            png.to_str().expect("utf-8"),
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).expect("png");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("centroid") && text.contains("max_error"),
        "{text}"
    );
    let out = run(
        &["geometric-plot", "--lengths", "1,2", "--out", "x.png"],
        "",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected 4 cable lengths"));
}

/// A [home] whose lengths no position has stops `fk` with the robot file's key named, unless
/// `--no-home-correction` turns the mapping off: then the rows are solved as without a home.
#[test]
fn a_bad_home_stops_fk_unless_the_correction_is_off() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = dir.path().join("bad-home.toml");
    let home = Vector3::new(0.0, 0.0, -2.0);
    // Each reading within R + length tolerance (0.26 m) of the home position's distances, so
    // the file loads, but 0.255 m long and short in turn: no point is within R = 0.25 m of all.
    let distances = dscr::robots::aras_cam()
        .inverse_kinematics(&home)
        .expect("ik");
    let readings: Vec<f64> = distances
        .iter()
        .zip([1.0, -1.0, 1.0, -1.0])
        .map(|(d, s)| d + 0.255 * s)
        .collect();
    std::fs::write(&bad, robot_file(Some((&home, &readings)))).expect("write");
    let plain = dir.path().join("plain.toml");
    std::fs::write(&plain, robot_file(None)).expect("write");
    let l = true_robot()
        .inverse_kinematics(&Vector3::new(0.5, -0.5, -2.0))
        .expect("ik");
    let input = format!("l1,l2,l3,l4\n{},{},{},{}\n", l[0], l[1], l[2], l[3]);
    let fk = |file: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "fk",
            "--robot",
            file.to_str().expect("utf-8"),
            "--method",
            "geometric",
        ];
        args.extend(extra);
        run(&args, &input)
    };
    let out = fk(&bad, &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("check home.lengths") && err.contains("--no-home-correction"),
        "{err}"
    );
    let off = fk(&bad, &["--no-home-correction"]);
    assert!(
        off.status.success(),
        "{}",
        String::from_utf8_lossy(&off.stderr)
    );
    let without = fk(&plain, &[]);
    assert!(without.status.success());
    assert_eq!(off.stdout, without.stdout);

    // Readings 4.4 m from what the home position gives: the robot file itself is refused, at
    // load, naming the home pose, correction or not.
    let wrong = dir.path().join("wrong-home.toml");
    std::fs::write(&wrong, robot_file(Some((&home, &[1.0; 4])))).expect("write");
    for extra in [&[][..], &["--no-home-correction"][..]] {
        let out = fk(&wrong, extra);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("wrong-home.toml")
                && err.contains("home: cable 1's reading gives 1 m")
                && err.contains("fix home.position or home.lengths"),
            "{err}"
        );
    }
}

/// The tolerance's floor is 1e-6 R; below it the command stops at once and names it, and a
/// tolerance near it is met (0.25 um with the built-in robot's R = 0.25 m).
#[test]
fn tolerances_down_to_the_floor_work_and_below_it_are_refused() {
    let l = true_robot()
        .inverse_kinematics(&Vector3::new(1.0, 0.5, -1.5))
        .expect("ik");
    let input = format!("l1,l2,l3,l4\n{},{},{},{}\n", l[0], l[1], l[2], l[3]);
    let out = run(&["fk", "-m", "geometric", "--tolerance", "1e-7"], &input);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "--tolerance must be at least {:e} m with anchor radius 0.25 m (1e-6 R, the smallest \
             the geometric method supports",
            1e-6 * 0.25
        )) && err.contains("(got 1e-7)"),
        "{err}"
    );
    let fine = run(&["fk", "-m", "geometric", "--tolerance", "1e-6"], &input);
    assert!(
        fine.status.success(),
        "{}",
        String::from_utf8_lossy(&fine.stdout)
    );
    let default = run(&["fk", "-m", "geometric"], &input);
    let (h, rows) = table(&String::from_utf8_lossy(&default.stdout));
    let (hf, fine_rows) = table(&String::from_utf8_lossy(&fine.stdout));
    let position = |h: &[String], row: &[String]| {
        Vector3::new(value(h, row, "x"), value(h, row, "y"), value(h, row, "z"))
    };
    let gap = (position(&h, &rows[0]) - position(&hf, &fine_rows[0])).norm();
    assert!(gap <= 1e-4, "{gap:e} m");
    assert!(value(&hf, &fine_rows[0], "max_error") > 0.0);
}
