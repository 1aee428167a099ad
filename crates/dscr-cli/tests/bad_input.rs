//! Every row of the README's table of bad input, as a case: what the user feeds in, and the
//! exit status and message the real binary gives. No case may panic (a panic exits with 101).

mod common;

use std::path::Path;

use common::{column, dscr, stderr, stdout, table};

/// One row of the README table.
struct Case {
    /// The row's name in the README table.
    name: &'static str,
    /// Robot file text written to `robot.toml` and passed with --robot, if any.
    robot: Option<&'static str>,
    args: &'static [&'static str],
    stdin: &'static [u8],
    /// Expected exit status.
    status: i32,
    /// Text that must appear in stderr (for fatal errors) or in the output's `error` column
    /// (for row errors), or in the `warning` column when `warning` is set.
    says: &'static str,
    /// The text is a warning of a solved row, not an error.
    warning: bool,
}

fn check(case: &Case, dir: &Path) {
    let mut command = dscr();
    if let Some(text) = case.robot {
        let path = dir.join(format!("{}.toml", case.name.replace(' ', "-")));
        std::fs::write(&path, text).expect("write robot file");
        command.arg("--robot").arg(path);
    }
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| a.replace("{dir}", &dir.display().to_string()))
        .collect();
    let out = common::run_command(command.args(&args), case.stdin);
    let code = out.status.code();
    assert_ne!(code, Some(101), "{}: panicked: {}", case.name, stderr(&out));
    assert_eq!(code, Some(case.status), "{}: {}", case.name, stderr(&out));
    let err = stderr(&out);
    if case.status == 2 {
        assert!(
            err.contains(case.says),
            "{}: stderr {err:?} lacks {:?}",
            case.name,
            case.says
        );
        assert!(err.starts_with("dscr: error:"), "{}: {err}", case.name);
        return;
    }
    let (h, rows) = table(&stdout(&out));
    assert!(!rows.is_empty(), "{}: no output rows", case.name);
    let name = if case.warning { "warning" } else { "error" };
    let cell = &rows[0][column(&h, name)];
    assert!(
        cell.contains(case.says),
        "{}: {name} {cell:?} lacks {:?}",
        case.name,
        case.says
    );
    if !case.warning {
        assert!(
            err.contains(case.says) || err.contains("row 1"),
            "{}: stderr {err:?}",
            case.name
        );
    }
}

#[test]
fn every_kind_of_bad_input_gets_its_answer() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases = [
        // Files.
        Case {
            name: "robot file missing",
            robot: None,
            args: &["--robot", "{dir}/nowhere.toml", "robot"],
            stdin: b"",
            status: 2,
            says: "nowhere.toml",
            warning: false,
        },
        Case {
            name: "robot file syntax",
            robot: Some("name = \"t\"\n[[cables]\nanchor = [1, 2, 3]\n"),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "line 2",
            warning: false,
        },
        Case {
            name: "robot file unknown key",
            robot: Some(
                "name = \"t\"\n[[cables]]\nancor = [-4.0, -3.0, 0.0]\n[[cables]]\nanchor = [-4.0, 3.0, 0.0]\n[[cables]]\nanchor = [4.0, 3.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "ancor",
            warning: false,
        },
        Case {
            name: "robot file two cables",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [1.0, 0.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "3",
            warning: false,
        },
        Case {
            name: "robot file anchor lacks a coordinate",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0]\n[[cables]]\nanchor = [1.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 1.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "anchor",
            warning: false,
        },
        Case {
            name: "robot file anchor not finite",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [nan, 0.0, 0.0]\n[[cables]]\nanchor = [1.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 1.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "cable 1",
            warning: false,
        },
        Case {
            name: "robot file anchor too large",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [1e300, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 1e300, 0.0]\n[[cables]]\nanchor = [-1e300, 0.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "too large",
            warning: false,
        },
        Case {
            name: "robot file duplicate anchors",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 1.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "same anchor",
            warning: false,
        },
        Case {
            name: "robot file anchors on a line",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [1.0, 0.0, 0.0]\n[[cables]]\nanchor = [2.0, 0.0, 0.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "line",
            warning: false,
        },
        Case {
            name: "robot file negative radius",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [1.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 1.0, 0.0]\n[uncertainty]\nanchor_radius = -0.1\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "anchor_radius",
            warning: false,
        },
        Case {
            name: "robot file home length count",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [1.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 1.0, 0.0]\n[home]\nposition = [0.3, 0.3, -1.0]\nlengths = [1.0, 1.0]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "lengths",
            warning: false,
        },
        Case {
            name: "input file missing",
            robot: None,
            args: &["fk", "--input", "{dir}/missing.csv"],
            stdin: b"",
            status: 2,
            says: "missing.csv",
            warning: false,
        },
        Case {
            name: "empty input",
            robot: None,
            args: &["fk"],
            stdin: b"",
            status: 2,
            says: "empty",
            warning: false,
        },
        Case {
            name: "missing column",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3\n1,2,3\n",
            status: 2,
            says: "no column `l4`",
            warning: false,
        },
        Case {
            name: "duplicate column",
            robot: None,
            args: &["ik"],
            stdin: b"x,y,z,x\n0,0,-2,1\n",
            status: 2,
            says: "more than once",
            warning: false,
        },
        // Rows.
        Case {
            name: "empty field",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n,5,5,5\n",
            status: 1,
            says: "l1 is empty",
            warning: false,
        },
        Case {
            name: "not a number",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n5,five,5,5\n",
            status: 1,
            says: "l2 = \"five\" is not a number",
            warning: false,
        },
        Case {
            name: "NaN length",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n5,5,NaN,5\n",
            status: 1,
            says: "cable 3",
            warning: false,
        },
        Case {
            name: "negative length",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n5,5,5,-1\n",
            status: 1,
            says: "cable 4",
            warning: false,
        },
        Case {
            name: "number beyond f64",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n1e400,5,5,5\n",
            status: 1,
            says: "cable 1",
            warning: false,
        },
        Case {
            name: "wrong field count",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n5,5,5\n",
            status: 1,
            says: "3 fields but the header has 4",
            warning: false,
        },
        Case {
            name: "invalid UTF-8",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n5,\xff\xfe,5,5\n",
            status: 1,
            says: "UTF-8",
            warning: false,
        },
        Case {
            name: "position not a number",
            robot: None,
            args: &["ik"],
            stdin: b"x,y,z\n0,inf,-2\n",
            status: 1,
            says: "not finite",
            warning: false,
        },
        // Geometry and values.
        Case {
            name: "lengths no position has closed form",
            robot: None,
            args: &["fk", "--method", "least-squares"],
            stdin: b"l1,l2,l3,l4\n1,1,1,1\n",
            status: 1,
            says: "do not meet",
            warning: false,
        },
        Case {
            name: "lengths no position has nonlinear",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n1,1,1,1\n",
            status: 1,
            says: "inconsistent",
            warning: false,
        },
        Case {
            name: "slack cable",
            robot: None,
            args: &["fk"],
            // Cable 4 reads 1.5 m more than the pose (0, 0, -2) needs: it hangs slack, far
            // beyond what the anchor radius (0.25 m) explains.
            stdin: b"l1,l2,l3,l4\n5.385164807134504,5.385164807134504,5.385164807134504,6.885164807134504\n",
            status: 1,
            says: "inconsistent",
            warning: false,
        },
        Case {
            name: "slack cable calibrated robot",
            robot: Some(
                "name = \"calibrated\"\n[[cables]]\nanchor = [-4.0, -3.0, 0.0]\n[[cables]]\nanchor = [-4.0, 3.0, 0.0]\n[[cables]]\nanchor = [4.0, 3.0, 0.0]\n[[cables]]\nanchor = [4.0, -3.0, 0.0]\n[uncertainty]\nanchor_radius = 0.001\n",
            ),
            args: &["fk", "--method", "least-squares"],
            // 5 cm slack on cable 4 with anchors known to 1 mm: flagged.
            stdin: b"l1,l2,l3,l4\n5.385164807134504,5.385164807134504,5.385164807134504,5.435164807134504\n",
            status: 0,
            says: "inconsistent-lengths",
            warning: true,
        },
        Case {
            name: "pose near the anchor plane",
            robot: None,
            args: &["fk"],
            // (0, 0, -0.001): 1 mm below the anchors.
            stdin: b"l1,l2,l3,l4\n5.0000001,5.0000001,5.0000001,5.0000001\n",
            status: 0,
            says: "near-singular",
            warning: true,
        },
        Case {
            name: "nearly collinear anchors",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [5.0, 0.0, 0.0]\n[[cables]]\nanchor = [10.0, 0.0001, 0.0]\n[[cables]]\nanchor = [15.0, 0.0, 0.0]\n",
            ),
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n7.297259759663212,2.8722813232690143,3.640041209931558,8.261355820929152\n",
            status: 0,
            says: "near-singular",
            warning: true,
        },
        Case {
            name: "position above the anchors",
            robot: None,
            args: &["sensitivity"],
            stdin: b"x,y,z\n0,0,1\n",
            status: 1,
            says: "not below the anchors",
            warning: false,
        },
        Case {
            name: "position at an anchor",
            robot: None,
            args: &["sensitivity"],
            stdin: b"x,y,z\n-4,-3,0\n",
            status: 1,
            says: "at the anchor of cable 1",
            warning: false,
        },
        // Numbers at the edge of f64.
        Case {
            name: "subnormal lengths",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n5e-324,5e-324,5e-324,5e-324\n",
            status: 1,
            says: "inconsistent",
            warning: false,
        },
        Case {
            name: "huge lengths",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n1e300,1e300,1e300,1e300\n",
            status: 1,
            says: "too large",
            warning: false,
        },
        Case {
            name: "huge position",
            robot: None,
            args: &["ik"],
            stdin: b"x,y,z\n1e300,0,-1\n",
            status: 1,
            says: "too large",
            warning: false,
        },
        Case {
            name: "huge position sensitivity",
            robot: None,
            args: &["sensitivity"],
            stdin: b"x,y,z\n1e300,0,-1\n",
            status: 1,
            says: "too large",
            warning: false,
        },
    ];
    let mut failures = Vec::new();
    for case in &cases {
        if let Err(e) = std::panic::catch_unwind(|| check(case, dir.path())) {
            let message = e
                .downcast_ref::<String>()
                .cloned()
                .unwrap_or_else(|| "panic".to_owned());
            failures.push(message);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Subnormal positions are positions: ik computes their lengths.
#[test]
fn subnormal_positions_are_computed() {
    let out = common::run(&["ik"], "x,y,z\n1e-320,0,-2\n");
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = table(&stdout(&out));
    let l1: f64 = rows[0][column(&h, "l1")].parse().unwrap();
    assert!((l1 - 29f64.sqrt()).abs() < 1e-12, "{l1}");
}

/// The rows of the README table for `dscr calibrate`: logs written to the scratch folder,
/// each a case run against the real binary like the others.
#[test]
fn every_kind_of_bad_calibration_log_gets_its_answer() {
    let dir = tempfile::tempdir().expect("temp dir");
    let nominal = dscr::robots::aras_cam();
    let readings = |p: [f64; 3]| {
        let l = nominal.inverse_kinematics(&p.into()).expect("ik");
        format!("{},{},{},{}", l[0], l[1], l[2], l[3])
    };
    let point = readings([0.3, -0.2, -2.0]);
    let one_point: String = std::iter::once("l1,l2,l3,l4\n".to_owned())
        .chain((0..30).map(|_| format!("{point}\n")))
        .collect();
    // The built-in plan's poses, exact readings of the nominal robot but for a cable that
    // slipped 5 cm at row 11: least squares cannot explain it.
    let plan = dscr::calibration::plan_calibration(&nominal, 30, 3, false).expect("plan");
    let planned: String = std::iter::once("x,y,z,l1,l2,l3,l4\n".to_owned())
        .chain(plan.poses.iter().enumerate().map(|(k, p)| {
            let known = if plan.marks.contains(&k) {
                format!("{},{},{}", p.x, p.y, p.z)
            } else {
                ",,".to_owned()
            };
            let slipped = if k == 10 { 0.05 } else { 0.0 };
            let l = nominal.inverse_kinematics(p).expect("ik");
            format!("{known},{},{},{},{}\n", l[0], l[1] + slipped, l[2], l[3])
        }))
        .collect();
    let files: [(&str, String); 5] = [
        ("nan.csv", "l1,l2,l3,l4\n5,5,5,5\n\n5,5,NaN,5\n".to_owned()),
        (
            "far.csv",
            "x,y,z,l1,l2,l3,l4\n,,,5,5,5,5\n1e300,0,-1,5,5,5,5\n".to_owned(),
        ),
        ("two.csv", "l1,l2,l3,l4\n5,5,5,5\n5.1,5,5,5\n".to_owned()),
        ("point.csv", one_point),
        ("planned.csv", planned),
    ];
    for (name, text) in &files {
        std::fs::write(dir.path().join(name), text).expect("write log");
    }
    let cases = [
        Case {
            name: "calibration reading not finite",
            robot: None,
            args: &["calibrate", "--input", "{dir}/nan.csv"],
            stdin: b"",
            status: 2,
            says: "row 2 (line 4): cable 3 reading NaN is not finite",
            warning: false,
        },
        Case {
            name: "calibration known position too large",
            robot: None,
            args: &["calibrate", "--input", "{dir}/far.csv"],
            stdin: b"",
            status: 2,
            says: "row 2 (line 3): known position = 1e300 m is too large",
            warning: false,
        },
        Case {
            name: "calibration too few poses",
            robot: None,
            args: &["calibrate", "--input", "{dir}/two.csv"],
            stdin: b"",
            status: 2,
            says: "2 poses give 2 equations for 6 robot parameters: at least 4 more poses are needed",
            warning: false,
        },
        Case {
            name: "calibration poses at one point",
            robot: None,
            args: &["calibrate", "--input", "{dir}/point.csv"],
            stdin: b"",
            status: 2,
            says: "the poses are (nearly) all at one point",
            warning: false,
        },
        Case {
            name: "calibration readings the noise does not explain",
            robot: None,
            args: &["calibrate", "--input", "{dir}/planned.csv"],
            stdin: b"",
            status: 2,
            says: "outlier poses: row 11 (line 12)",
            warning: false,
        },
    ];
    let mut failures = Vec::new();
    for case in &cases {
        if let Err(e) = std::panic::catch_unwind(|| check(case, dir.path())) {
            let message = e
                .downcast_ref::<String>()
                .cloned()
                .unwrap_or_else(|| "panic".to_owned());
            failures.push(message);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
