//! Robots with pulleys and spools through the real binary: the robot file of
//! docs/robot-file.md loads, its bad values stop at load naming the cable and the key, `ik`
//! adds motor angles that `fk` and `track` read back to the positions, and the mistakes a user
//! can make with motor angles are said.

mod common;

use std::path::{Path, PathBuf};

use common::{column, dscr, run, run_command, stderr, stdout, table, value};

/// The robot file example of docs/robot-file.md's "Pulleys and spools": pulleys on cables 1
/// and 2, spools on all four.
fn example_robot_file() -> String {
    let doc = include_str!("../../../docs/robot-file.md");
    let section = doc
        .split("## Pulleys and spools")
        .nth(1)
        .expect("the section");
    let start = section.find("```toml\n").expect("a TOML block") + "```toml\n".len();
    let end = start + section[start..].find("```").expect("its end");
    section[start..end].to_owned()
}

/// `text` written to `name` in `dir`.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("written");
    path
}

/// Positions in the example robot's default workspace (m), as CSV rows `x,y,z`.
const POSITIONS: &str = "x,y,z\n0,0,-2\n1,-0.5,-2.5\n-2.1,1.3,-1.2\n2.4,2.2,-3.1\n0.3,-1.9,-0.9\n";

/// `dscr --robot robot args` with `stdin`.
fn on(robot: &Path, args: &[&str], stdin: &str) -> std::process::Output {
    run_command(
        dscr().arg("--robot").arg(robot).args(args),
        stdin.as_bytes(),
    )
}

/// The `(x, y, z)` of every row of the CSV `text`.
fn positions(text: &str) -> Vec<[f64; 3]> {
    let (header, rows) = table(text);
    rows.iter()
        .map(|row| ["x", "y", "z"].map(|c| value(&header, row, c)))
        .collect()
}

/// The CSV of the columns `names` of the CSV `text`.
fn select(text: &str, names: &[&str]) -> String {
    let (header, rows) = table(text);
    let mut out = names.join(",") + "\n";
    for row in &rows {
        let fields: Vec<&str> = names
            .iter()
            .map(|n| row[column(&header, n)].as_str())
            .collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

#[test]
fn the_example_robot_file_loads_with_its_pulleys_and_spools() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    let out = on(&robot, &["robot"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    let printed = stdout(&out);
    assert_eq!(printed.matches("[cables.pulley]").count(), 2, "{printed}");
    assert_eq!(printed.matches("[cables.spool]").count(), 4, "{printed}");
    // What it prints reads back as the same robot.
    let again = write(dir.path(), "again.toml", &printed);
    let out = on(&again, &["robot"], "");
    assert_eq!(stdout(&out), printed);
}

#[test]
fn bad_winch_values_stop_at_load_naming_the_cable_and_the_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let good = example_robot_file();
    let cases = [
        // Cable 1's pulley radius.
        (
            "radius = 0.03                    # r: groove",
            "radius = -0.03                   # r: groove",
            "cable 1: pulley.radius = -0.03 is not a radius > 0 m",
        ),
        (
            "axis = [1.0, 0.0, 0.0]",
            "axis = [0.0, 0.0, 0.0]",
            "cable 2: pulley.axis = [0, 0, 0] is not a direction: it must be three finite numbers, not all zero",
        ),
        (
            "gear_ratio = 5.0",
            "gear_ratio = 0.0",
            "cable 1: spool.gear_ratio = 0 is not a finite, non-zero ratio",
        ),
        (
            "buildup = 1.25e-5",
            "buildup = 0.01",
            "cable 1: spool.buildup = 0.01 m: winding in to the shortest length the workspace needs",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(good.contains(from), "{from}");
        let robot = write(dir.path(), "bad.toml", &good.replacen(from, to, 1));
        let out = on(&robot, &["robot"], "");
        assert_eq!(out.status.code(), Some(2), "{to}");
        let message = stderr(&out);
        assert!(message.contains(expected), "{to}: {message}");
        // Said once, not again as the cause of the cable's error.
        let key = expected
            .split(": ")
            .nth(1)
            .and_then(|rest| rest.split(" = ").next())
            .expect("a key");
        let said = format!("{key} = ");
        assert_eq!(message.matches(&said).count(), 1, "{said} in {message}");
        assert!(message.contains("line "), "{to}: no line in {message}");
    }
}

#[test]
fn ik_adds_motor_angles_that_fk_and_track_read_back_to_the_positions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    let ik = on(&robot, &["ik"], POSITIONS);
    assert!(ik.status.success(), "{}", stderr(&ik));
    let ik_text = stdout(&ik);
    let (header, _) = table(&ik_text);
    assert_eq!(
        header,
        [
            "x", "y", "z", "l1", "l2", "l3", "l4", "m1", "m2", "m3", "m4", "error"
        ]
    );
    let truth = positions(POSITIONS);
    let angles = select(&ik_text, &["m1", "m2", "m3", "m4"]);
    let lengths = select(&ik_text, &["l1", "l2", "l3", "l4"]);
    for (what, args, input) in [
        (
            "fk on angles",
            &["fk", "--method", "nonlinear"][..],
            &angles,
        ),
        (
            "fk on lengths",
            &["fk", "--method", "nonlinear"][..],
            &lengths,
        ),
        ("track on angles", &["track"][..], &angles),
    ] {
        let out = on(&robot, args, input);
        assert!(out.status.success(), "{what}: {}", stderr(&out));
        let found = positions(&stdout(&out));
        assert_eq!(found.len(), truth.len(), "{what}");
        for (f, t) in found.iter().zip(&truth) {
            let error = (0..3).map(|k| (f[k] - t[k]).powi(2)).sum::<f64>().sqrt();
            assert!(error < 1e-9, "{what}: {f:?} vs {t:?}, {error:e} m");
        }
    }
    // JSON lines with motor angles too.
    let (header, rows) = table(&angles);
    let json: String = rows
        .iter()
        .map(|row| {
            let members: Vec<String> = header
                .iter()
                .zip(row)
                .map(|(n, v)| format!("\"{n}\":{v}"))
                .collect();
            format!("{{{}}}\n", members.join(","))
        })
        .collect();
    let out = on(&robot, &["track", "--format", "jsonl"], &json);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stdout(&out).lines().count(), truth.len());
}

#[test]
fn motor_angle_mistakes_are_said() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    for command in ["fk", "track"] {
        let out = on(&robot, &[command], "l1,m2,l3,m4\n5,0,5,0\n");
        assert_eq!(out.status.code(), Some(2), "{command}");
        assert!(
            stderr(&out).contains(
                "the input has both length columns (l1, l3) and motor-angle columns (m2, m4)"
            ),
            "{command}: {}",
            stderr(&out)
        );
        // The built-in robot has no spools.
        let out = run(&[command], "m1,m2,m3,m4\n0,0,0,0\n");
        assert_eq!(out.status.code(), Some(2), "{command}");
        assert!(
            stderr(&out).contains(
                "the input has motor-angle columns (m1, m2, m3, m4), but cable 1 has no \
                 [cables.spool] table"
            ),
            "{command}: {}",
            stderr(&out)
        );
    }
    let out = on(
        &robot,
        &["track", "--format", "jsonl"],
        "{\"l1\":5,\"m2\":0,\"l3\":5,\"m4\":0}\n",
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(stdout(&out).contains("both length columns (l1, l3)"));
    let out = on(
        &robot,
        &["track", "--format", "jsonl"],
        "{\"lengths\":[5,5,5,5],\"m1\":0}\n",
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stdout(&out).contains("the object has both lengths and motor angles"),
        "{}",
        stdout(&out)
    );
    // An angle that winds a spool below its core is that row's error.
    let out = on(&robot, &["fk"], "m1,m2,m3,m4\n0,0,0,0\n-1e9,0,0,0\n");
    assert_eq!(out.status.code(), Some(1));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), 2);
    assert!(rows[0][column(&header, "error")].is_empty());
    assert!(
        rows[1][column(&header, "error")].starts_with("cable 1: motor angle -1000000000 degrees"),
        "{:?}",
        rows[1]
    );
}

#[test]
fn a_position_without_a_pulley_path_is_its_rows_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    // Straight below cable 1's anchor: on its pulley's swivel axis; 1 cm below the centre of
    // its 30 mm pulley: within its circle.
    let input = "id,x,y,z\na,0,0,-2\nb,-4,-3,-2\nc,1,1,-2\nd,-3.97,-3,-0.01\n";
    let out = on(&robot, &["ik"], input);
    assert_eq!(out.status.code(), Some(1));
    let (header, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), 4);
    assert_eq!(
        rows[3][column(&header, "error")],
        "cable 1: position [-3.97, -3.0, -0.01] lies within the pulley's circle, where no cable \
         reaches"
    );
    let error = column(&header, "error");
    assert!(rows[0][error].is_empty() && rows[2][error].is_empty());
    assert_eq!(
        rows[1][error],
        "cable 1: position [-4.0, -3.0, -2.0] lies on the pulley's swivel axis, where the \
         pulley's plane is undefined"
    );
    assert!(rows[1][column(&header, "l1")].is_empty());
    assert!(stderr(&out).contains("row 2 (line 3)"), "{}", stderr(&out));
}

#[test]
fn geometric_with_pulleys_warns_straight_cable_model() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    let lengths = select(
        &stdout(&on(&robot, &["ik"], POSITIONS)),
        &["l1", "l2", "l3", "l4"],
    );
    let out = on(&robot, &["fk", "--method", "geometric"], &lengths);
    let (header, rows) = table(&stdout(&out));
    let warning = column(&header, "warning");
    let model = dscr::Robot::from_toml_str(&example_robot_file()).expect("the example loads");
    for row in &rows {
        assert!(row[warning].contains("straight-cable-model"), "{row:?}");
        // model_error bounds how much any cable's pulley correction (model length minus
        // straight distance, from the library's ik) varies over the box: checked on a grid.
        let bound = value(&header, row, "model_error");
        let [lo, hi] = [["xmin", "ymin", "zmin"], ["xmax", "ymax", "zmax"]]
            .map(|names| nalgebra::Vector3::from(names.map(|c| value(&header, row, c))));
        let steps = 6;
        let mut variation: f64 = 0.0;
        for (i, anchor) in model.anchors().enumerate() {
            let (mut least, mut most) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..steps * steps * steps {
                let t = nalgebra::Vector3::new(k % steps, k / steps % steps, k / steps / steps)
                    .map(|c| c as f64 / (steps - 1) as f64);
                let p = lo + (hi - lo).component_mul(&t);
                let Ok(path) = model.cable_path(i, &p) else {
                    continue;
                };
                let correction = path.length - (p - anchor).norm();
                least = least.min(correction);
                most = most.max(correction);
            }
            variation = variation.max(most - least);
        }
        assert!(
            variation > 0.0 && variation <= bound,
            "{variation} > {bound}: {row:?}"
        );
    }
    // Without pulleys the shells are the model's own.
    let straight = select(&stdout(&run(&["ik"], POSITIONS)), &["l1", "l2", "l3", "l4"]);
    let out = run(&["fk", "--method", "geometric"], &straight);
    let (header, rows) = table(&stdout(&out));
    for row in &rows {
        assert_eq!(value(&header, row, "model_error"), 0.0, "{row:?}");
    }
    let help = stdout(&run(&["fk", "--help"], ""));
    assert!(help.contains("straight-cable-model"), "{help}");
}

#[test]
fn sensitivity_of_the_pulley_radii() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    let args = [
        "sensitivity",
        "--params",
        "pulley-radius,lengths",
        "--anchor-bound",
        "0.01",
        "--length-bound",
        "0.001",
    ];
    let out = on(&robot, &args, "x,y,z\n0,0,-2\n");
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let (header, rows) = table(&text);
    let sigma = value(&header, &rows[0], "sigma_pulley-radius");
    let bound = value(&header, &rows[0], "error_bound_pulley-radius");
    assert!(sigma > 0.0, "{text}");
    // The default bound on each radius is half a millimetre.
    assert!((bound - 0.0005 * sigma).abs() <= 1e-12 * sigma, "{text}");
    let out = on(
        &robot,
        &[&args[..], &["--pulley-radius-bound", "0.002"]].concat(),
        "x,y,z\n0,0,-2\n",
    );
    let (header, rows) = table(&stdout(&out));
    let bound = value(&header, &rows[0], "error_bound_pulley-radius");
    assert!((bound - 0.002 * sigma).abs() <= 1e-12 * sigma);
    // The built-in robot has no pulleys.
    let out = run(
        &["sensitivity", "--params", "pulley-radius"],
        "x,y,z\n0,0,-2\n",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains(
            "--params: parameter set pulley-radius: the robot has no pulleys (no cable has a \
             [cables.pulley] table)"
        ),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_sensitivity_map_of_a_robot_with_pulleys_includes_the_pulley_radii() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    let maps = dir.path().join("maps");
    let maps_arg = maps.to_str().expect("a UTF-8 path");
    let out = on(
        &robot,
        &[
            "sensitivity",
            "--map",
            "--out",
            maps_arg,
            "--step",
            "0.5",
            "--heights",
            "-2",
        ],
        "",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = table(&std::fs::read_to_string(maps.join("map.csv")).expect("map.csv"));
    let set = column(&header, "set");
    let mut sets: Vec<&str> = rows.iter().map(|r| r[set].as_str()).collect();
    sets.dedup();
    assert_eq!(
        sets,
        [
            "lengths",
            "anchor-x",
            "anchor-y",
            "anchor-z",
            "all",
            "pulley-radius"
        ]
    );
    assert!(maps.join("sensitivity-pulley-radius.png").is_file());
    // Its values are those of the point query.
    let sigma = column(&header, "sigma");
    let row = rows
        .iter()
        .find(|r| r[set] == "pulley-radius")
        .expect("a pulley-radius row");
    let query = format!("x,y,z\n{},{},{}\n", row[2], row[3], row[4]);
    let point = on(
        &robot,
        &["sensitivity", "--params", "pulley-radius"],
        &query,
    );
    let (ph, pr) = table(&stdout(&point));
    let expected = value(&ph, &pr[0], "sigma");
    let got: f64 = row[sigma].parse().expect("a number");
    assert!(
        (got - expected).abs() <= 1e-12 * expected,
        "{got} vs {expected}"
    );
}

#[test]
fn bench_runs_on_a_robot_with_pulleys_without_the_sag_lines() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = write(dir.path(), "winches.toml", &example_robot_file());
    let out = on(&robot, &["bench", "--json", "--seconds", "0.01"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let tasks: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert!(tasks.iter().any(|t| t["method"] == "nonlinear"), "{text}");
    // The sag model takes no pulleys: no sag lines, and no failure for it.
    assert!(
        tasks
            .iter()
            .all(|t| !t["task"].as_str().unwrap_or("").starts_with("sag")),
        "{text}"
    );
}
