//! `dscr calibrate`, run as a user runs it: plan poses, log readings, calibrate, use the file.

mod common;

use common::{run, stderr, stdout, table, value};
use dscr::testing::{self, random_poses};
use nalgebra::Vector3;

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

    let truth = installed(11);
    let log = log_text(
        &truth,
        &poses,
        &marks,
        testing::READING_NOISE,
        11,
        |_, _, l| l,
        None,
    );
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

/// A calibration log of `truth`'s readings at `poses` with Gaussian noise `noise` (m,
/// seeded by `seed`: [`testing::measure`]), `x,y,z` filled on the rows (from 0) in `known`,
/// every reading `l` of cable `i` at pose `k` replaced by `change(k, i, l)`, and a blank line
/// before pose `blank`.
fn log_text(
    truth: &dscr::Robot,
    poses: &[Vector3<f64>],
    known: &[usize],
    noise: f64,
    seed: u64,
    change: impl Fn(usize, usize, f64) -> f64,
    blank: Option<usize>,
) -> String {
    let measurements = testing::measure(truth, poses, 0, noise, seed).expect("finite poses");
    let n = truth.cable_count();
    let names: Vec<String> = (1..=n).map(|i| format!("l{i}")).collect();
    let mut text = format!("x,y,z,{}\n", names.join(","));
    for (k, (p, m)) in poses.iter().zip(&measurements).enumerate() {
        let readings: Vec<String> = m
            .readings
            .iter()
            .enumerate()
            .map(|(i, l)| change(k, i, *l).to_string())
            .collect();
        let position = if known.contains(&k) {
            format!("{},{},{}", p.x, p.y, p.z)
        } else {
            ",,".to_owned()
        };
        if blank == Some(k) {
            text.push('\n');
        }
        text += &format!("{position},{}\n", readings.join(","));
    }
    text
}

/// The true robot of trial `seed`: ARAS-CAM installed with the paper's 5 % error.
fn installed(seed: u64) -> dscr::Robot {
    testing::true_robot(&dscr::robots::aras_cam(), seed).expect("true robot")
}

/// Runs `dscr calibrate --input LOG` with `extra` arguments on the log text `log`.
fn calibrate(dir: &std::path::Path, log: &str, extra: &[&str]) -> std::process::Output {
    let path = dir.join("log.csv");
    std::fs::write(&path, log).expect("write log");
    let mut args = vec!["calibrate", "--input", path.to_str().expect("utf-8")];
    args.extend_from_slice(extra);
    run(&args, "")
}

/// Issue 11, section 5: a fit far above its degrees of freedom passed without a word. Cable
/// stretch the model lacks (`4e-5 l^2`, 1 to 2 mm) on the planned run: the binary warns on
/// stderr that the model does not fit, and `--json` carries `model_fit` with the verdict
/// `poor`, the p-value and the factor that widened the standard deviations. The same run
/// without the stretch fits well and warns of nothing.
#[test]
fn a_poor_fit_is_a_warning_and_a_model_fit_field() {
    let dir = tempfile::tempdir().expect("temp dir");
    let nominal = dscr::robots::aras_cam();
    let plan = dscr::calibration::plan_calibration(&nominal, 30, 3, false).expect("plan");
    let truth = installed(3);
    let exact = |_: usize, _: usize, l: f64| l;
    let stretched = |_: usize, _: usize, l: f64| l + 4e-5 * l * l;
    let good = calibrate(
        dir.path(),
        &log_text(&truth, &plan.poses, &plan.marks, 0.5e-3, 3, exact, None),
        &["--json"],
    );
    assert!(good.status.success(), "{}", stderr(&good));
    assert!(!stderr(&good).contains("warning"), "{}", stderr(&good));
    let v: serde_json::Value = serde_json::from_slice(&good.stdout).expect("json");
    assert_eq!(v["model_fit"]["verdict"], "good");
    assert_eq!(v["model_fit"]["std_scale"], 1.0);

    let log = log_text(&truth, &plan.poses, &plan.marks, 0.5e-3, 3, stretched, None);
    let poor = calibrate(dir.path(), &log, &["--json"]);
    assert!(poor.status.success(), "{}", stderr(&poor));
    let err = stderr(&poor);
    assert!(
        err.starts_with("dscr: warning:") && err.contains("the model does not fit the readings"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&poor.stdout).expect("json");
    let fit = &v["model_fit"];
    assert_eq!(fit["verdict"], "poor");
    let per_dof = fit["chi_square_per_dof"].as_f64().expect("finite");
    assert!(per_dof > 1.8 && per_dof < 3.0, "{per_dof}");
    let dof = fit["degrees_of_freedom"].as_f64().expect("dof");
    assert!((fit["chi_square"].as_f64().expect("finite") / dof - per_dof).abs() < 1e-12);
    assert!(fit["p_value"].as_f64().is_some_and(|p| p < 1e-3), "{fit}");
    let scale = fit["std_scale"].as_f64().expect("finite");
    assert!((scale - per_dof.sqrt()).abs() < 1e-12, "{scale}");
    assert!(err.contains(&format!("widened by {scale:.2}")), "{err}");

    let text = calibrate(dir.path(), &log, &[]);
    assert!(
        stdout(&text).contains("model fit: poor"),
        "{}",
        stdout(&text)
    );
    assert!(stdout(&text).contains("the standard deviations are widened by"));
}

/// Issue 11, section 5: `--huber 1` to `--huber 10` printed "chi-square per degree of freedom
/// is inf", and a failed Huber fit advised "or use a Huber loss". One slipped cable at row 11
/// (line 13: a blank line comes before row 3): every threshold calibrates, with finite
/// numbers and the outlier named by row and line; with the noise stated 5 times too small
/// every threshold fails with a finite chi-square and no advice to use the loss it used.
#[test]
fn huber_thresholds_1_to_10_give_finite_numbers_and_fitting_advice() {
    let dir = tempfile::tempdir().expect("temp dir");
    let truth = installed(3);
    let mut poses = vec![
        Vector3::new(-3.5, -2.5, -1.9),
        Vector3::new(3.5, -2.5, -0.3),
        Vector3::new(0.0, 2.5, -3.5),
    ];
    poses.extend(random_poses(&truth, 27, 3));
    let slipped = |k: usize, i: usize, l: f64| if (k, i) == (10, 1) { l + 0.05 } else { l };
    let log = log_text(&truth, &poses, &[0, 1, 2], 0.5e-3, 3, slipped, Some(2));
    for k in 1..=10 {
        let threshold = k.to_string();
        let out = calibrate(dir.path(), &log, &["--huber", &threshold, "--json"]);
        assert!(out.status.success(), "--huber {k}: {}", stderr(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        // serde_json writes NaN and infinity as null: every number must be one.
        for key in ["chi_square", "chi_square_per_dof", "p_value", "std_scale"] {
            assert!(
                v["model_fit"][key].as_f64().is_some(),
                "--huber {k}: {key} in {v}"
            );
        }
        assert_eq!(v["outliers"], serde_json::json!([11]), "--huber {k}");
        assert_eq!(v["outlier_lines"], serde_json::json!([13]), "--huber {k}");
        let text = calibrate(dir.path(), &log, &["--huber", &threshold]);
        let report = stdout(&text);
        assert!(
            report.contains("outlier poses: row 11 (line 13)"),
            "{report}"
        );
        assert!(report.contains("Huber, outlier poses left out"), "{report}");
        assert!(
            !report.contains("inf") && !report.contains("NaN"),
            "{report}"
        );

        let understated = calibrate(
            dir.path(),
            &log,
            &["--huber", &threshold, "--length-noise", "0.0001"],
        );
        assert_eq!(understated.status.code(), Some(2), "--huber {k}");
        let err = stderr(&understated);
        assert!(err.contains("calibration failed"), "{err}");
        assert!(
            !err.contains("inf") && !err.contains("NaN"),
            "--huber {k}: {err}"
        );
        assert!(!err.contains("Huber loss"), "--huber {k}: {err}");
        assert!(err.contains("outlier poses: row"), "--huber {k}: {err}");
    }
    // Least squares on the same log fails, and there a Huber loss is the advice.
    let squared = calibrate(dir.path(), &log, &[]);
    assert_eq!(squared.status.code(), Some(2));
    let err = stderr(&squared);
    assert!(err.contains("or use a Huber loss"), "{err}");
    assert!(err.contains("outlier poses: row 11 (line 13)"), "{err}");
}

/// Issue 11, section 5: with 1 or 2 known poses the report said `frame_from_prior: false`.
/// The report and `--json` say which degrees of freedom of the frame the nominal anchors
/// fixed, naming the known poses by row and line.
#[test]
fn the_report_says_which_degrees_of_freedom_of_the_frame_the_prior_fixed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let truth = installed(600);
    let poses = random_poses(&truth, 30, 600);
    let exact = |_: usize, _: usize, l: f64| l;
    for (known, dof, rows, says) in [
        (
            &[][..],
            6,
            &[][..],
            "no pose has a known position: the whole frame (3 translations and 3 rotations)",
        ),
        (
            &[0][..],
            3,
            &[1][..],
            "one known position (row 1 (line 2)): the 3 rotations about it come from the nominal anchors",
        ),
        (
            &[0, 1][..],
            1,
            &[1, 2][..],
            "the known positions lie on one line (through row 1 (line 2) and row 2 (line 3)): the rotation about it (1 degree of freedom)",
        ),
        (
            &[0, 1, 2][..],
            0,
            &[][..],
            "the known positions fix the frame",
        ),
    ] {
        let log = log_text(&truth, &poses, known, 0.5e-3, 1, exact, None);
        let out = calibrate(dir.path(), &log, &["--json"]);
        assert!(out.status.success(), "{}", stderr(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let frame = &v["frame_prior"];
        assert_eq!(frame["degrees_of_freedom"], dof, "{frame}");
        assert_eq!(
            frame["translations"],
            if dof == 6 { 3 } else { 0 },
            "{frame}"
        );
        assert_eq!(frame["known_rows"], serde_json::json!(rows), "{frame}");
        assert_eq!(v["frame_from_prior"], dof > 0);
        assert!(
            frame["description"]
                .as_str()
                .is_some_and(|d| d.contains(says)),
            "{frame}"
        );
        let text = calibrate(dir.path(), &log, &[]);
        assert!(
            stdout(&text).contains(&format!("frame: {says}")),
            "{}",
            stdout(&text)
        );
    }
}

/// Issue 11, section 5: three coplanar anchors with poses in their plane gave heights with
/// standard deviations of 15 to 90 mm that the observability line did not flag. A
/// printer-style robot (three anchors low, one high), every pose in the plane of the low
/// three: the report names their heights as weakly determined, and `--json` lists them.
#[test]
fn weakly_determined_heights_are_named_in_the_report() {
    let dir = tempfile::tempdir().expect("temp dir");
    let corners = [
        [0.0, -0.9, 0.0],
        [0.8, 0.45, 0.0],
        [-0.8, 0.45, 0.0],
        [0.0, 0.0, 2.0],
    ];
    let nominal = dscr::Robot::from_anchors("printer", &corners)
        .expect("valid")
        .with_anchor_radius(0.05)
        .expect("valid");
    let robot_file = dir.path().join("printer.toml");
    std::fs::write(&robot_file, nominal.to_toml_string()).expect("write robot");
    let shifted = [
        [0.012, -0.9, 0.015],
        [0.8, 0.44, -0.018],
        [-0.79, 0.45, 0.01],
        [0.01, 0.0, 2.01],
    ];
    let truth = dscr::Robot::from_anchors("installed", &shifted).expect("valid");
    let low: Vec<Vector3<f64>> = truth.anchors().take(3).collect();
    let normal = (low[1] - low[0]).cross(&(low[2] - low[0])).normalize();
    let poses: Vec<Vector3<f64>> = (0..40)
        .map(|k| {
            let t = k as f64;
            let p = Vector3::new(0.3 * (0.7 * t).sin(), 0.3 * (1.3 * t).cos(), 0.0);
            p - normal * (p - low[0]).dot(&normal)
        })
        .collect();
    let exact = |_: usize, _: usize, l: f64| l;
    let log = log_text(&truth, &poses, &[0, 1, 2], 1e-4, 5, exact, None);
    let robot = robot_file.to_str().expect("utf-8");
    let out = calibrate(
        dir.path(),
        &log,
        &["--robot", robot, "--length-noise", "0.0001"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    assert!(
        report.contains("uncertain beyond 10 times the reading noise:"),
        "{report}"
    );
    for cable in 1..=3 {
        assert!(
            report.contains(&format!("anchor {cable} z")) || report.contains("anchors 1-3 z"),
            "anchor {cable} z: {report}"
        );
    }
    let json = calibrate(
        dir.path(),
        &log,
        &["--robot", robot, "--length-noise", "0.0001", "--json"],
    );
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).expect("json");
    let weak = v["weak_directions"].as_array().expect("weak directions");
    assert!(!weak.is_empty());
    for w in weak {
        assert!(w["std"].as_f64().is_some_and(|s| s > 1e-3), "{w}");
        assert!(
            w["parameters"].as_array().is_some_and(|p| !p.is_empty()),
            "{w}"
        );
        assert!(w["description"].as_str().is_some(), "{w}");
    }
}
