//! The sag forward kinematics run as the real binary: `ik` then `fk --method sag` on a robot
//! whose cables sag and stretch comes back to the positions, the straight-cable method on the
//! same readings says it ignores the sag, a robot without materials stops naming the missing
//! keys, and `track --method sag` follows a stream.

mod common;

use std::path::Path;

use common::{column, run, stderr, stdout, table, value};

/// docs/examples/aras-cam-2kg-steel.toml: the built-in ARAS-CAM with a 2 kg camera on 2 mm
/// steel cable.
const STEEL: &str = r#"# The built-in ARAS-CAM with a 2 kg camera on 2 mm steel cable: the cables sag and stretch, and
# `dscr ik` gives the unstrained lengths the encoders read, `dscr fk --method sag` the pose from
# them (docs/robot-file.md, "Cables that sag and stretch").
name = "ARAS-CAM, 2 kg on steel"

[platform]
mass = 2.0

[[cables]]
anchor = [-4.0, -3.0, 0.0]
ea = 2e5
mass_per_length = 0.015

[[cables]]
anchor = [-4.0, 3.0, 0.0]
ea = 2e5
mass_per_length = 0.015

[[cables]]
anchor = [4.0, 3.0, 0.0]
ea = 2e5
mass_per_length = 0.015

[[cables]]
anchor = [4.0, -3.0, 0.0]
ea = 2e5
mass_per_length = 0.015

[uncertainty]
anchor_radius = 0.25

[workspace]
min = [-3.5, -2.5, -3.5]
max = [3.5, 2.5, -0.3]
"#;

/// Positions inside the workspace, the last near its low-tension edge.
const POSITIONS: [[f64; 3]; 4] = [
    [0.0, 0.0, -2.0],
    [0.5, 1.0, -2.5],
    [-2.0, 1.5, -3.0],
    [3.0, -2.0, -0.8],
];

fn robot_file(dir: &Path, text: &str) -> String {
    let path = dir.join("robot.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

/// The lengths columns of `ik` on `POSITIONS` for the robot file `robot`, as a CSV for `fk`.
fn readings(robot: &str) -> String {
    let input: String = std::iter::once("x,y,z\n".to_owned())
        .chain(
            POSITIONS
                .iter()
                .map(|p| format!("{},{},{}\n", p[0], p[1], p[2])),
        )
        .collect();
    let out = run(&["--robot", robot, "ik"], &input);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    let mut csv = "l1,l2,l3,l4\n".to_owned();
    for row in &rows {
        let cells: Vec<&str> = ["l1", "l2", "l3", "l4"]
            .iter()
            .map(|l| row[column(&header, l)].as_str())
            .collect();
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    csv
}

#[test]
fn the_example_robot_file_is_the_one_tested() {
    let docs =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/aras-cam-2kg-steel.toml");
    assert_eq!(std::fs::read_to_string(docs).unwrap(), STEEL);
}

#[test]
fn ik_then_fk_method_sag_comes_back_to_the_positions() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), STEEL);
    let csv = readings(&robot);
    let out = run(&["--robot", &robot, "fk", "--method", "sag"], &csv);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), POSITIONS.len());
    for (row, p) in rows.iter().zip(POSITIONS) {
        for (axis, truth) in ["x", "y", "z"].iter().zip(p) {
            let found = value(&header, row, axis);
            assert!((found - truth).abs() < 1e-9, "{axis}: {found} vs {truth}");
        }
        assert!(value(&header, row, "residual_rms") < 1e-12, "{row:?}");
        assert!(value(&header, row, "residual_max") < 1e-12, "{row:?}");
        assert_eq!(row[column(&header, "converged")], "true");
        assert_eq!(row[column(&header, "warning")], "", "{row:?}");
        assert_eq!(row[column(&header, "error")], "");
    }
    // The check for other equilibria finds none there, and counts its extra starts' steps.
    let out = run(
        &[
            "--robot",
            &robot,
            "fk",
            "--method",
            "sag",
            "--check-equilibria",
        ],
        &csv,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (checked_header, checked) = table(&stdout(&out));
    for (row, plain) in checked.iter().zip(&rows) {
        assert_eq!(row[column(&checked_header, "warning")], "", "{row:?}");
        assert_eq!(
            row[column(&checked_header, "x")],
            plain[column(&header, "x")]
        );
        assert!(
            value(&checked_header, row, "iterations") > value(&header, plain, "iterations"),
            "{row:?}"
        );
    }
    // The straight cables on the same readings miss by millimetres and say why.
    let out = run(&["--robot", &robot, "fk", "--method", "nonlinear"], &csv);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    for (row, p) in rows.iter().zip(POSITIONS) {
        let off = ["x", "y", "z"]
            .iter()
            .zip(p)
            .map(|(axis, truth)| (value(&header, row, axis) - truth).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(off > 1e-4, "{off} m");
        assert!(
            row[column(&header, "warning")].contains("straight-cable-model"),
            "{row:?}"
        );
    }
}

#[test]
fn a_row_sag_cannot_solve_is_a_row_error() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), STEEL);
    let out = run(
        &["--robot", &robot, "fk", "--method", "sag"],
        "l1,l2,l3,l4\n5,5,5,5\n5,5,nan,5\n",
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows[0][column(&header, "error")], "");
    assert!(
        rows[1][column(&header, "error")].contains("cable 3"),
        "{:?}",
        rows[1]
    );
    assert_eq!(rows[1][column(&header, "x")], "");
}

#[test]
fn fk_method_sag_without_materials_names_the_missing_keys() {
    let out = run(&["fk", "--method", "sag"], "l1,l2,l3,l4\n5,5,5,5\n");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "dscr: error: method sag cannot be used on this robot: method sag needs `[platform] \
         mass` (kg) and the cables' `ea` (N) and `mass_per_length` (kg/m) or `weight` (N/m) in \
         the robot file (the sag model is the platform's weight held by cables that sag and \
         stretch)\n"
    );
    assert_eq!(stdout(&out), "");
    // With a platform but no materials only the cables' keys are missing.
    let dir = tempfile::tempdir().unwrap();
    let camera = STEEL
        .lines()
        .filter(|l| !l.starts_with("ea") && !l.starts_with("mass_per_length"))
        .collect::<Vec<_>>()
        .join("\n");
    let robot = robot_file(dir.path(), &camera);
    let out = run(
        &["--robot", &robot, "track", "--method", "sag"],
        "l1,l2,l3,l4\n",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains(
            "method sag needs the cables' `ea` (N) and `mass_per_length` (kg/m) or `weight` (N/m) in the robot file"
        ),
        "{}",
        stderr(&out)
    );
}

#[test]
fn track_method_sag_follows_a_stream() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), STEEL);
    // A smooth path, its readings from ik.
    let path: Vec<[f64; 3]> = (0..50)
        .map(|k| {
            let t = 0.05 * k as f64;
            [1.5 * t.cos(), 1.0 * t.sin(), -2.0 - 0.3 * t]
        })
        .collect();
    let input: String = std::iter::once("x,y,z\n".to_owned())
        .chain(path.iter().map(|p| format!("{},{},{}\n", p[0], p[1], p[2])))
        .collect();
    let out = run(&["--robot", &robot, "ik"], &input);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    let mut stream = "t,l1,l2,l3,l4\n".to_owned();
    for (k, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = ["l1", "l2", "l3", "l4"]
            .iter()
            .map(|l| row[column(&header, l)].as_str())
            .collect();
        stream.push_str(&format!("{k},{}\n", cells.join(",")));
    }
    let out = run(&["--robot", &robot, "track", "--method", "sag"], &stream);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), path.len());
    for (row, p) in rows.iter().zip(&path) {
        for (axis, truth) in ["x", "y", "z"].iter().zip(p) {
            let found = value(&header, row, axis);
            assert!((found - truth).abs() < 1e-9, "{axis}: {found} vs {truth}");
        }
        assert_eq!(row[column(&header, "warning")], "", "{row:?}");
    }
    // JSON lines too.
    let line = format!(
        "{{\"lengths\": [{}]}}\n",
        &stream.lines().nth(1).unwrap()[2..]
    );
    let out = run(
        &[
            "--robot", &robot, "track", "--method", "sag", "--format", "jsonl",
        ],
        &line,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(stdout(&out).trim()).unwrap();
    assert!(
        (json["x"].as_f64().unwrap() - path[0][0]).abs() < 1e-9,
        "{json}"
    );
    assert_eq!(json["warnings"], serde_json::json!([]));
}
