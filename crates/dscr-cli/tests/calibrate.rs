//! `dscr calibrate`, run as a user runs it: plan poses, log readings, calibrate, use the file.

mod common;

use common::{run, stderr, stdout, table, value};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

#[test]
fn plan_log_calibrate_and_use_the_calibrated_robot() {
    let dir = tempfile::tempdir().expect("temp dir");
    let plan = run(&["calibrate", "--plan", "30"], "");
    assert!(plan.status.success(), "{}", stderr(&plan));
    let (h, rows) = table(&stdout(&plan));
    assert_eq!(rows.len(), 30);
    let poses: Vec<Vector3<f64>> = rows
        .iter()
        .map(|r| Vector3::new(value(&h, r, "x"), value(&h, r, "y"), value(&h, r, "z")))
        .collect();
    let marks: Vec<usize> = (0..rows.len())
        .filter(|&k| value(&h, &rows[k], "reference") == 1.0)
        .collect();
    assert_eq!(marks.len(), 3, "the default plan has 3 reference marks");
    assert!(stderr(&plan).contains("3 of them reference marks"));

    let nominal = dscr::robots::aras_cam();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let truth = dscr::sim::AnchorError::Fraction(0.05)
        .draw(&nominal, &mut rng)
        .expect("true robot");
    let noise = Normal::new(0.0, 0.5e-3).expect("normal");
    let mut log = String::from("id,x,y,z,l1,l2,l3,l4\n");
    for (k, p) in poses.iter().enumerate() {
        let l = truth.inverse_kinematics(p).expect("ik");
        let l: Vec<String> = l
            .iter()
            .map(|v| (v + noise.sample(&mut rng)).to_string())
            .collect();
        let known = if marks.contains(&k) {
            format!("{},{},{}", p.x, p.y, p.z)
        } else {
            ",,".to_owned()
        };
        log += &format!("{k},{known},{}\n", l.join(","));
    }
    let log_file = dir.path().join("log.csv");
    std::fs::write(&log_file, log).expect("write log");
    let calibrated = dir.path().join("calibrated.toml");
    let args = [
        "calibrate",
        "--input",
        log_file.to_str().expect("utf-8"),
        "--output",
        calibrated.to_str().expect("utf-8"),
        "--json",
    ];
    let out = run(&args, "");
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["converged"], true);
    assert!(v["residual_rms"].as_f64().is_some_and(|r| r < 1e-3));
    let anchors = v["anchors"].as_array().expect("anchors");
    for (a, t) in anchors.iter().zip(truth.anchors()) {
        let a = Vector3::new(
            a[0].as_f64().unwrap_or(f64::NAN),
            a[1].as_f64().unwrap_or(f64::NAN),
            a[2].as_f64().unwrap_or(f64::NAN),
        );
        assert!((a - t).norm() < 0.01, "{a} vs {t}");
    }
    assert_eq!(v["anchor_std"].as_array().map(Vec::len), Some(4));
    assert!(v["iterations"].as_u64().is_some());

    // The calibrated robot file works with fk: positions within a few mm, where the nominal
    // robot is off by decimetres.
    let probe = Vector3::new(0.5, -0.7, -2.2);
    let l = truth.inverse_kinematics(&probe).expect("ik");
    let input = format!("l1,l2,l3,l4\n{},{},{},{}\n", l[0], l[1], l[2], l[3]);
    let fk = run(
        &["fk", "--robot", calibrated.to_str().expect("utf-8")],
        &input,
    );
    assert!(fk.status.success(), "{}", stderr(&fk));
    let (h, rows) = table(&stdout(&fk));
    let p = Vector3::new(
        value(&h, &rows[0], "x"),
        value(&h, &rows[0], "y"),
        value(&h, &rows[0], "z"),
    );
    assert!((p - probe).norm() < 0.01, "{p}");
}

#[test]
fn a_log_with_too_little_in_it_is_an_error_that_says_what_is_missing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let log = dir.path().join("log.csv");
    std::fs::write(&log, "l1,l2,l3,l4\n5,5,5,5\n5.1,5,5,5\n").expect("write");
    let out = run(&["calibrate", "--input", log.to_str().expect("utf-8")], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("more poses"), "{}", stderr(&out));
    std::fs::write(&log, "l1,l2,l3\n5,5,5\n").expect("write");
    let out = run(&["calibrate", "--input", log.to_str().expect("utf-8")], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no column `l4`"), "{}", stderr(&out));
}

#[test]
fn a_plan_has_the_marks_asked_for_and_refuses_more_marks_than_poses() {
    for marks in ["0", "1", "5"] {
        let plan = run(
            &[
                "calibrate",
                "--plan",
                "12",
                "--marks",
                marks,
                "--estimate-offsets",
            ],
            "",
        );
        assert!(plan.status.success(), "{}", stderr(&plan));
        let (h, rows) = table(&stdout(&plan));
        assert_eq!(rows.len(), 12);
        let count = rows
            .iter()
            .filter(|r| value(&h, r, "reference") == 1.0)
            .count();
        assert_eq!(count.to_string(), marks);
        // Every reference mark is a different pose: marks at one point fix no frame.
        let mut places: Vec<String> = rows
            .iter()
            .filter(|r| value(&h, r, "reference") == 1.0)
            .map(|r| {
                format!(
                    "{},{},{}",
                    value(&h, r, "x"),
                    value(&h, r, "y"),
                    value(&h, r, "z")
                )
            })
            .collect();
        places.sort();
        places.dedup();
        assert_eq!(places.len(), count);
    }
    let out = run(&["calibrate", "--plan", "2", "--marks", "3"], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out)
            .contains("--marks must be at most --plan 2: the marks are some of the poses (got 3)"),
        "{}",
        stderr(&out)
    );
    let out = run(&["calibrate", "--marks", "3", "--input", "log.csv"], "");
    assert_eq!(out.status.code(), Some(2), "--marks needs --plan");
}
