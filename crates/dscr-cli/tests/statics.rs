//! The statics commands run as the real binary: `ik --tensions` and `workspace`, their columns,
//! files, summary, the error of a robot without a mass, and the exit status.

mod common;

use std::path::Path;

use common::{column, run, stderr, stdout, table, value};

/// ARAS-CAM with a 2 kg platform, a box reaching 0.5 m beyond its anchors in x and y.
const CAMERA: &str = r#"name = "ARAS-CAM"
[[cables]]
anchor = [-4.0, -3.0, 0.0]
[[cables]]
anchor = [-4.0, 3.0, 0.0]
[[cables]]
anchor = [4.0, 3.0, 0.0]
[[cables]]
anchor = [4.0, -3.0, 0.0]
[platform]
mass = 2.0
[workspace]
min = [-4.5, -3.5, -3.5]
max = [4.5, 3.5, -0.5]
"#;

fn robot_file(dir: &Path, text: &str) -> String {
    let path = dir.join("robot.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn ik_tensions_adds_t1_to_tn_and_feasible() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), CAMERA);
    let out = run(
        &["--robot", &robot, "ik", "--tensions"],
        "x,y,z,label\n0,0,-2,centre\n4.5,0,-2,east\n",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(
        header,
        [
            "x", "y", "z", "label", "l1", "l2", "l3", "l4", "t1", "t2", "t3", "t4", "feasible",
            "error"
        ]
    );
    // Under the centre each cable carries a quarter of the weight along sqrt(29) m of cable
    // rising 2 m.
    let expected = 2.0 * 9.81 / 4.0 * 29f64.sqrt() / 2.0;
    for t in ["t1", "t2", "t3", "t4"] {
        assert!(
            (value(&header, &rows[0], t) - expected).abs() < 1e-12,
            "{t}"
        );
    }
    assert_eq!(rows[0][column(&header, "feasible")], "true");
    // East of the anchors the west cables would have to push: the row stays, infeasible.
    assert_eq!(rows[1][column(&header, "label")], "east");
    assert_eq!(rows[1][column(&header, "feasible")], "false");
    assert!(value(&header, &rows[1], "t1") < 0.0);
    assert!(value(&header, &rows[1], "l1") > 0.0);
    assert_eq!(rows[1][column(&header, "error")], "");
}

#[test]
fn without_a_mass_the_statics_say_which_key_to_add() {
    let message = "dscr: error: the robot has no platform mass, which the statics need: add `[platform]` with `mass = ...` (kg) to the robot file\n";
    let out = run(&["ik", "--tensions"], "x,y,z\n0,0,-2\n");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out), message);
    assert_eq!(stdout(&out), "");
    let out = run(&["workspace", "--step", "0.5"], "");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out), message);
    // Without --tensions ik is as before.
    let out = run(&["ik"], "x,y,z\n0,0,-2\n");
    assert!(out.status.success());
    assert!(!stdout(&out).contains("t1"));
}

#[test]
fn workspace_writes_the_grid_with_margins_and_slack_cables() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), CAMERA);
    let csv = dir.path().join("ws.csv");
    let out = run(
        &[
            "--robot",
            &robot,
            "workspace",
            "--step",
            "0.5",
            "--output",
            csv.to_str().unwrap(),
        ],
        "",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&std::fs::read_to_string(&csv).unwrap());
    assert_eq!(
        header,
        [
            "x", "y", "z", "feasible", "margin", "t1", "t2", "t3", "t4", "slack", "over", "error"
        ]
    );
    // 19 x 15 x 7 points, x fastest.
    assert_eq!(rows.len(), 19 * 15 * 7);
    assert_eq!(&rows[1][..3], ["-4", "-3.5", "-3.5"]);
    let feasible = rows.iter().filter(|r| r[3] == "true").count();
    // Inside the anchors' footprint (|x| < 4, |y| < 3) every point holds the platform with
    // the default 1 N minimum; beyond it a cable would have to push.
    let inside = rows
        .iter()
        .filter(|r| {
            let (x, y): (f64, f64) = (r[0].parse().unwrap(), r[1].parse().unwrap());
            x.abs() < 4.0 && y.abs() < 3.0
        })
        .count();
    assert_eq!(feasible, inside);
    for row in &rows {
        let margin = value(&header, row, "margin");
        let tensions: Vec<f64> = (1..=4)
            .map(|i| value(&header, row, &format!("t{i}")))
            .collect();
        let expected = tensions
            .iter()
            .map(|t| t - 1.0)
            .fold(f64::INFINITY, f64::min);
        assert!((margin - expected).abs() < 1e-12, "{row:?}");
        let slack: Vec<String> = (1..=4)
            .filter(|i| tensions[i - 1] < 1.0 - 1e-6)
            .map(|i| i.to_string())
            .collect();
        assert_eq!(row[column(&header, "slack")], slack.join(";"), "{row:?}");
        assert_eq!(row[3] == "true", slack.is_empty(), "{row:?}");
    }
    let summary = stderr(&out);
    assert_eq!(
        summary,
        format!(
            "wrench-feasible: {feasible} of 1995 grid points ({:.1} %) hold the 2 kg platform (19.62 N) within the tension limits; smallest margin there 0 N\n",
            100.0 * feasible as f64 / 1995.0
        )
    );
}

#[test]
fn workspace_map_writes_the_csv_and_a_png_per_height() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), CAMERA);
    let maps = dir.path().join("maps");
    let out = run(
        &[
            "--robot",
            &robot,
            "workspace",
            "--step",
            "0.25",
            "--heights",
            "-0.5,-2",
            "--map",
            "--out",
            maps.to_str().unwrap(),
        ],
        "",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("wrench-feasible: "), "{text}");
    for file in ["workspace.csv", "margin-z-0.50.png", "margin-z-2.00.png"] {
        let path = maps.join(file);
        assert!(path.exists(), "{file}");
        assert!(
            text.contains(&format!("wrote {}", path.display())),
            "{text}"
        );
    }
    let png = std::fs::read(maps.join("margin-z-2.00.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let (_, rows) = table(&std::fs::read_to_string(maps.join("workspace.csv")).unwrap());
    assert_eq!(rows.len(), 37 * 29 * 2);
}

#[test]
fn workspace_arguments_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), CAMERA);
    let out = run(&["--robot", &robot, "workspace", "--step", "-1"], "");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "dscr: error: --step must be a finite step > 0 (got -1)\n"
    );
    let maps = dir.path().join("maps");
    let out = run(
        &[
            "--robot",
            &robot,
            "workspace",
            "--step",
            "0.02",
            "--map",
            "--out",
            maps.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains(
            "--map draws one picture per height, at most 64, but the grid has 151 heights"
        ),
        "{}",
        stderr(&out)
    );
    // --map needs --out; --out needs --map.
    let out = run(&["--robot", &robot, "workspace", "--map"], "");
    assert_eq!(out.status.code(), Some(2));
    let help = stdout(&run(&["workspace", "--help"], ""));
    for words in ["[platform] mass", "min_tension", "slack", "margin-z"] {
        assert!(help.contains(words), "{words} not in\n{help}");
    }
}

/// A bad platform mass or cable value stops at load, naming the file, line, cable and key.
#[test]
fn bad_physics_stop_at_load() {
    let dir = tempfile::tempdir().unwrap();
    for (good, bad, expected) in [
        (
            "mass = 2.0",
            "mass = -2.0",
            "line 11, column 8: platform.mass = -2 must be a finite number >= 0 (kg)",
        ),
        (
            "anchor = [-4.0, 3.0, 0.0]",
            "anchor = [-4.0, 3.0, 0.0]\nea = 0",
            "line 6, column 6: cable 2: ea = 0 must be a finite number > 0 (N)",
        ),
        (
            "anchor = [4.0, 3.0, 0.0]",
            "anchor = [4.0, 3.0, 0.0]\nmin_tension = 5\nmax_tension = 4",
            "line 8, column 15: cable 3: min_tension = 5 N is above max_tension = 4 N",
        ),
        (
            "anchor = [4.0, -3.0, 0.0]",
            "anchor = [4.0, -3.0, 0.0]\nweight = 0.1\nmass_per_length = 0.01",
            "line 11, column 19: cable 4: give weight (N per metre) or mass_per_length (kg per metre), not both",
        ),
    ] {
        let robot = robot_file(dir.path(), &CAMERA.replace(good, bad));
        let out = run(&["--robot", &robot, "robot"], "");
        assert_eq!(out.status.code(), Some(2));
        assert_eq!(
            stderr(&out),
            format!("dscr: error: robot file {robot}: {expected}\n")
        );
    }
}

/// The finding of docs/findings.md ("Statics on the built-in ARAS-CAM"): with a 2 kg platform
/// and the default limits the whole box is wrench-feasible.
#[test]
fn the_example_robot_holds_its_platform_in_the_whole_box() {
    let robot = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/examples/aras-cam-2kg.toml"
    );
    let out = run(&["--robot", robot, "workspace", "--step", "0.1"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        "wrench-feasible: 119493 of 119493 grid points (100.0 %) hold the 2 kg platform (19.62 N) within the tension limits; smallest margin there 0 N\n"
    );
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), 71 * 51 * 33);
    let largest = rows
        .iter()
        .flat_map(|r| {
            (1..=4)
                .map(|i| value(&header, r, &format!("t{i}")))
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    assert!((largest - 123.175).abs() < 1e-3, "{largest}");
}

/// The robot file example of docs/robot-file.md's "Platform mass, tension limits and cable
/// material".
fn documented_robot_file() -> String {
    let doc = include_str!("../../../docs/robot-file.md");
    let section = doc
        .split("## Platform mass, tension limits and cable material")
        .nth(1)
        .expect("the section");
    let start = section.find("```toml\n").expect("a TOML block") + "```toml\n".len();
    let end = start + section[start..].find("```").expect("its end");
    section[start..end].to_owned()
}

/// The documented example loads, holds its camera under the centre, and its documented bad
/// values give the documented messages.
#[test]
fn the_documented_robot_file_and_its_errors() {
    let dir = tempfile::tempdir().unwrap();
    let robot = robot_file(dir.path(), &documented_robot_file());
    let out = run(&["--robot", &robot, "ik", "--tensions"], "x,y,z\n0,0,-2\n");
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows[0][column(&header, "feasible")], "true");
    let doc = include_str!("../../../docs/robot-file.md");
    for (good, bad) in [
        ("ea = 2e5", "ea = 0.0"),
        ("max_tension = 300.0", "max_tension = 0.5"),
    ] {
        let text = documented_robot_file().replace(good, bad);
        let robot = robot_file(dir.path(), &text);
        let out = run(&["--robot", &robot, "robot"], "");
        assert_eq!(out.status.code(), Some(2));
        let message = stderr(&out).replace(&robot, "bad.toml");
        assert!(
            doc.contains(&format!("    {}", message.trim_end())),
            "docs/robot-file.md does not show\n{message}"
        );
    }
}
