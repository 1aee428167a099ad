//! Every row of the bad-input table of `docs/cli.md`, as a case: what the user feeds in, and the
//! exit status and message the real binary gives. No case may panic (a panic exits with 101).

mod common;

use std::path::Path;

use common::{column, dscr, stderr, stdout, table};

/// One row of the bad-input table (`docs/cli.md`).
struct Case {
    /// The row's name in the bad-input table.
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
        // A warning (a path point outside the workspace) may come first.
        assert!(
            err.lines().any(|l| l.starts_with("dscr: error:")),
            "{}: {err}",
            case.name
        );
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

/// Three anchors low and one high (a printer-style layout), without a workspace.
const PRINTER: &str = "name = \"printer\"\n[[cables]]\nanchor = [-2.0, -1.5, 0.0]\n[[cables]]\nanchor = [-2.0, 1.5, 0.0]\n[[cables]]\nanchor = [2.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 0.0, 3.0]\n[uncertainty]\nanchor_radius = 0.01\n";

/// The same with a workspace that reaches above the low anchors.
const PRINTER_WITH_WORKSPACE: &str = "name = \"printer\"\n[[cables]]\nanchor = [-2.0, -1.5, 0.0]\n[[cables]]\nanchor = [-2.0, 1.5, 0.0]\n[[cables]]\nanchor = [2.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 0.0, 3.0]\n[uncertainty]\nanchor_radius = 0.01\n[workspace]\nmin = [-1.0, -1.0, -2.0]\nmax = [1.0, 1.0, 1.5]\n";

/// Six anchors at heights from -0.3 m to 1.2 m.
const HEXAGON: &str = "name = \"hexagon\"\n[[cables]]\nanchor = [2.0, 0.0, 1.2]\n[[cables]]\nanchor = [1.0, 1.7, -0.3]\n[[cables]]\nanchor = [-1.0, 1.7, 0.6]\n[[cables]]\nanchor = [-2.0, 0.0, 0.0]\n[[cables]]\nanchor = [-1.0, -1.7, 0.9]\n[[cables]]\nanchor = [1.0, -1.7, -0.2]\n[uncertainty]\nanchor_radius = 0.05\n";

#[test]
fn every_kind_of_bad_input_gets_its_answer() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Files some cases name: an input, and a plain file no folder can be made under.
    std::fs::write(dir.path().join("same.csv"), "x,y,z\n0,0,-2\n").expect("write");
    std::fs::write(dir.path().join("plain-file"), "").expect("write");
    std::fs::write(dir.path().join("above.csv"), "x,y,z\n0,0,-1\n0,0,1\n").expect("write");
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
            name: "robot file home far from its lengths",
            // Readings of 1 m at a pose 1.41 m and more from every anchor (R = 0.25 m).
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [2.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 2.0, 0.0]\n[uncertainty]\nanchor_radius = 0.25\n[home]\nposition = [0.5, 0.5, -1.0]\nlengths = [2.5, 2.5, 2.5]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "fix home.position or home.lengths",
            warning: false,
        },
        Case {
            name: "robot file workspace above the anchors",
            robot: Some(
                "name = \"t\"\n[[cables]]\nanchor = [0.0, 0.0, 0.0]\n[[cables]]\nanchor = [2.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 2.0, 0.0]\n[workspace]\nmin = [0.2, 0.2, -2.0]\nmax = [1.0, 1.0, 0.5]\n",
            ),
            args: &["robot"],
            stdin: b"",
            status: 2,
            says: "workspace.max z = 0.5 m is above the highest anchor",
            warning: false,
        },
        Case {
            name: "geometric on a printer-style robot",
            robot: Some(PRINTER_WITH_WORKSPACE),
            args: &["fk", "--method", "geometric"],
            stdin: b"l1,l2,l3,l4
2,2,2,2
",
            status: 2,
            says: "printer-style",
            warning: false,
        },
        Case {
            name: "simulated path above the anchors",
            robot: None,
            args: &["simulate", "--path", "{dir}/above.csv"],
            stdin: b"",
            status: 2,
            says: "above.csv: row 2 (line 3): the path point [0.0, 0.0, 1.0] is above the anchors",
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
        Case {
            name: "output is the input",
            robot: None,
            args: &["ik", "--input", "{dir}/same.csv", "--output", "{dir}/same.csv"],
            stdin: b"",
            status: 2,
            says: "are the same file",
            warning: false,
        },
        Case {
            name: "output folder cannot be written",
            robot: None,
            args: &["simulate", "--out", "{dir}/plain-file/out"],
            stdin: b"",
            status: 2,
            says: "cannot create the output folder",
            warning: false,
        },
        // Option values.
        Case {
            name: "option below its minimum",
            robot: None,
            args: &["fk", "--condition-limit", "0.5"],
            stdin: b"",
            status: 2,
            says: "--condition-limit must be at least 1 (got 0.5)",
            warning: false,
        },
        Case {
            name: "negative option value track",
            robot: None,
            args: &["track", "--condition-limit", "-5"],
            stdin: b"",
            status: 2,
            says: "--condition-limit must be at least 1 (got -5)",
            warning: false,
        },
        Case {
            name: "negative tolerance",
            robot: None,
            args: &["fk", "--method", "geometric", "--tolerance", "-1"],
            stdin: b"",
            status: 2,
            says: "--tolerance must be a finite tolerance > 0 (got -1)",
            warning: false,
        },
        Case {
            name: "tolerance below the floor",
            robot: None,
            args: &["fk", "--method", "geometric", "--tolerance", "1e-9"],
            stdin: b"",
            status: 2,
            says: "--tolerance must be at least 2.5e-7 m with anchor radius 0.25 m",
            warning: false,
        },
        Case {
            name: "negative grid",
            robot: None,
            args: &["simulate", "--grid", "-1"],
            stdin: b"",
            status: 2,
            says: "--grid must be a finite step > 0 (got -1)",
            warning: false,
        },
        Case {
            name: "negative step",
            robot: None,
            args: &["sensitivity", "--map", "--step", "-1", "--out", "{dir}/map"],
            stdin: b"",
            status: 2,
            says: "--step must be a finite step > 0 (got -1)",
            warning: false,
        },
        Case {
            name: "negative length noise",
            robot: None,
            args: &["simulate", "--length-noise", "-1"],
            stdin: b"",
            status: 2,
            says: "--length-noise must be a finite standard deviation >= 0 (got -1)",
            warning: false,
        },
        Case {
            name: "negative anchor radius",
            robot: None,
            args: &["fk", "--anchor-radius", "-0.1"],
            stdin: b"",
            status: 2,
            says: "--anchor-radius must be a finite radius >= 0 (got -0.1)",
            warning: false,
        },
        Case {
            name: "marks beyond the plan",
            robot: None,
            args: &["calibrate", "--plan", "2"],
            stdin: b"",
            status: 2,
            says: "--marks must be at most --plan 2",
            warning: false,
        },
        Case {
            name: "picture not named png",
            robot: None,
            args: &["geometric-plot", "--lengths", "5.4,5.3,5.5,5.2", "--out", "{dir}/a.svg"],
            stdin: b"",
            status: 2,
            says: "geometric-plot writes PNG pictures; name the file *.png",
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
            name: "unclosed quote",
            robot: None,
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n\"5,5,5,5\n",
            status: 1,
            says: "unclosed quote (opened at column 1) on line 2",
            warning: false,
        },
        Case {
            name: "unclosed quote in the header",
            robot: None,
            args: &["fk"],
            stdin: b"l1,\"l2,l3,l4\n5,5,5,5\n",
            status: 2,
            says: "the header has an unclosed quote (opened at column 4) on line 1",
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
            name: "lengths no position has geometric",
            robot: None,
            args: &["fk", "--method", "geometric"],
            stdin: b"l1,l2,l3,l4\n1,1,1,1\n",
            status: 1,
            says: "leaves cable 1 off by 4.000000 m, more than R",
            warning: false,
        },
        Case {
            name: "pose above some anchors geometric",
            // The printer without a workspace: (0.2, 0.1, 0.8) is above the three low anchors.
            robot: Some(PRINTER),
            args: &["fk", "--method", "geometric"],
            stdin: b"l1,l2,l3,l4\n2.8354893757515653,2.727636339397171,1.972308292331602,2.2113344387495983\n",
            status: 1,
            says: "above anchor 1",
            warning: false,
        },
        Case {
            name: "anchors in a vertical plane",
            // Exact lengths of (0, 1, -2); its mirror (0, -1, -2) has the same.
            robot: Some(
                "name = \"wall\"\n[[cables]]\nanchor = [-2.0, 0.0, 0.0]\n[[cables]]\nanchor = [2.0, 0.0, 0.0]\n[[cables]]\nanchor = [0.0, 0.0, 1.0]\n[[cables]]\nanchor = [1.0, 0.0, 2.0]\n",
            ),
            args: &["fk"],
            stdin: b"l1,l2,l3,l4\n3,3,3.1622776601683795,4.242640687119285\n",
            status: 0,
            says: "ambiguous-mirror",
            warning: true,
        },
        Case {
            name: "estimate above the anchors",
            robot: Some(HEXAGON),
            args: &["fk", "--method", "least-squares"],
            stdin: b"l1,l2,l3,l4,l5,l6\n2.170,3.193,2.482,3.273,3.040,3.471\n",
            status: 0,
            says: "above-anchors",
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
    check_all(&cases, dir.path());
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

/// The rows of the bad-input table (`docs/cli.md`) for `dscr calibrate`: logs written to the
/// scratch folder, each a case run against the real binary like the others.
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
            says: "row 2 (line 4): l3 = NaN is not finite",
            warning: false,
        },
        Case {
            name: "calibration known position too large",
            robot: None,
            args: &["calibrate", "--input", "{dir}/far.csv"],
            stdin: b"",
            status: 2,
            says: "row 2 (line 3): x = 1e300 m is too large",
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
    check_all(&cases, dir.path());
}

/// Checks every case, and fails with the messages of all that fail (not only the first).
fn check_all(cases: &[Case], dir: &Path) {
    let mut failures = Vec::new();
    for case in cases {
        if let Err(e) = std::panic::catch_unwind(|| check(case, dir)) {
            let message = e
                .downcast_ref::<String>()
                .cloned()
                .unwrap_or_else(|| "panic".to_owned());
            failures.push(message);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
