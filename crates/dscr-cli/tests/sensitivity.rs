//! `dscr sensitivity`, run as a user runs it.

mod common;

use common::{column as col, run, table as rows};

use dscr::sensitivity::{Norm, ParameterSet, sensitivity, worst_case_error};
use nalgebra::Vector3;

#[test]
fn points_get_the_library_index_in_full_precision() {
    let robot = dscr::robots::aras_cam();
    let positions = [
        Vector3::new(0.0, 0.0, -2.0),
        Vector3::new(1.5, -1.0, -0.5),
        Vector3::new(-3.0, 2.0, -3.0),
    ];
    let mut input = String::from("id,x,y,z\n");
    for (k, p) in positions.iter().enumerate() {
        input += &format!("{k},{},{},{}\n", p.x, p.y, p.z);
    }
    let out = run(
        &[
            "sensitivity",
            "--params",
            "lengths,anchor-x",
            "--anchor-bound",
            "0.2",
            "--length-bound",
            "0.001",
        ],
        &input,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (h, table) = rows(&String::from_utf8_lossy(&out.stdout));
    let n = robot.cable_count();
    let bounds: Vec<f64> = (0..n).flat_map(|_| [0.2, 0.2, 0.2, 0.001]).collect();
    for (row, p) in table.iter().zip(&positions) {
        for set in [ParameterSet::Lengths, ParameterSet::AnchorX] {
            let expected = sensitivity(&robot, p, set, Norm::Infinity).expect("index");
            let printed: f64 = row[col(&h, &format!("sigma_{set}"))].parse().expect("f64");
            assert_eq!(printed, expected);
            let bound = worst_case_error(&robot, p, set, &bounds, Norm::Infinity).expect("bound");
            let printed: f64 = row[col(&h, &format!("error_bound_{set}"))]
                .parse()
                .expect("f64");
            assert_eq!(printed, bound);
        }
    }
    // One set: a plain `sigma` column, here with the 2-norm.
    let out = run(&["sensitivity", "--norm", "2"], "x,y,z\n0.5,0.5,-1\n");
    let (h, table) = rows(&String::from_utf8_lossy(&out.stdout));
    let expected = sensitivity(
        &robot,
        &Vector3::new(0.5, 0.5, -1.0),
        ParameterSet::All,
        Norm::Two,
    )
    .expect("index");
    assert_eq!(
        table[0][col(&h, "sigma")].parse::<f64>().ok(),
        Some(expected)
    );
}

#[test]
fn bad_positions_are_row_errors_and_bad_sets_stop() {
    let out = run(
        &["sensitivity"],
        "x,y,z\n0,0,-1\n0,0,1\nnan,0,-1\n-4,-3,0\n0,0,0\n",
    );
    assert_eq!(out.status.code(), Some(1));
    let (h, table) = rows(&String::from_utf8_lossy(&out.stdout));
    assert_eq!(table.len(), 5);
    let error = col(&h, "error");
    assert_eq!(table[0][error], "");
    for row in &table[1..] {
        assert!(!row[error].is_empty(), "{row:?}");
        assert_eq!(row[col(&h, "sigma")], "");
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");

    let out = run(&["sensitivity", "--params", "anchor-w"], "x,y,z\n0,0,-1\n");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("anchor-w"), "{err}");
}

#[test]
fn a_map_writes_its_grid_and_pictures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = run(
        &[
            "sensitivity",
            "--map",
            "--params",
            "lengths,anchor-z",
            "--heights",
            "-0.5,-2",
            "--step",
            "0.5",
            "--out",
            dir.path().to_str().expect("utf-8"),
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("map.csv")).expect("map.csv");
    let (h, table) = rows(&csv);
    // The workspace [-3.5, 3.5] x [-2.5, 2.5] at 0.5 m: 15 x 11 points, 2 heights, 2 sets.
    assert_eq!(table.len(), 2 * 2 * 15 * 11);
    let robot = dscr::robots::aras_cam();
    for row in table.iter().step_by(37) {
        let set: ParameterSet = row[col(&h, "set")].parse().expect("set");
        let p = Vector3::new(
            row[col(&h, "x")].parse().expect("x"),
            row[col(&h, "y")].parse().expect("y"),
            row[col(&h, "z")].parse().expect("z"),
        );
        let expected = sensitivity(&robot, &p, set, Norm::Infinity).expect("index");
        let printed: f64 = row[col(&h, "sigma")].parse().expect("sigma");
        assert!(
            (printed - expected).abs() <= 1e-12 * expected,
            "{printed} vs {expected}"
        );
    }
    for name in [
        "sensitivity-lengths.png",
        "sensitivity-anchor-z.png",
        "height-profile.png",
    ] {
        let bytes = std::fs::read(dir.path().join(name)).expect(name);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name} is a PNG");
    }
}

/// 1e-13 m below ARAS-CAM's anchor plane the Jacobian is singular: every index, and every
/// error bound, is printed as `inf`, and the row is no error.
#[test]
fn a_singular_position_prints_inf() {
    let out = run(
        &[
            "sensitivity",
            "--params",
            "lengths,anchor-z,all",
            "--norm",
            "2",
            "--anchor-bound",
            "0.2",
            "--length-bound",
            "0.001",
        ],
        "x,y,z\n0,0,-1e-13\n0,0,-2\n",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (h, table) = rows(&String::from_utf8_lossy(&out.stdout));
    for set in ["lengths", "anchor-z", "all"] {
        for prefix in ["sigma", "error_bound"] {
            let column = col(&h, &format!("{prefix}_{set}"));
            assert_eq!(table[0][column], "inf", "{prefix}_{set}");
            let regular: f64 = table[1][column].parse().expect("f64");
            assert!(regular.is_finite() && regular > 0.0, "{prefix}_{set}");
        }
    }
    assert_eq!(table[0][col(&h, "error")], "");
}

fn map_run(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    let mut all = vec!["sensitivity", "--map"];
    all.extend_from_slice(args);
    all.extend(["--out", dir.to_str().expect("utf-8")]);
    run(&all, "")
}

/// `map_run` that must succeed; the PNG of `set` it drew, as bytes.
fn map_png(args: &[&str], dir: &std::path::Path, set: &str) -> Vec<u8> {
    let out = map_run(args, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(dir.join(format!("sensitivity-{set}.png"))).expect("png")
}

/// A map where every point is singular is still written and drawn (grey, with a note).
#[test]
fn a_map_without_a_finite_value_is_written_and_drawn() {
    let dir = tempfile::tempdir().expect("temp dir");
    let png = map_png(
        &["--params", "lengths", "--heights", "-1e-13", "--step", "1"],
        dir.path(),
        "lengths",
    );
    let csv = std::fs::read_to_string(dir.path().join("map.csv")).expect("map.csv");
    let (h, table) = rows(&csv);
    // [-3.5, 3.5] x [-2.5, 2.5] at 1 m: 8 x 6 points.
    assert_eq!(table.len(), 48);
    assert!(table.iter().all(|row| row[col(&h, "sigma")] == "inf"));
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

/// Many heights give a taller figure, rows of four panels; more than a figure holds are
/// refused before any work, as is a step that is not a positive length.
#[test]
fn many_heights_are_drawn_in_rows_and_too_many_are_refused() {
    let heights = |n: usize| {
        (1..=n)
            .map(|k| format!("{}", -0.05 * k as f64))
            .collect::<Vec<_>>()
            .join(",")
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let fifty = heights(50);
    let png = map_png(
        &["--params", "anchor-x", "--heights", &fifty, "--step", "1"],
        dir.path(),
        "anchor-x",
    );
    // The PNG header's height (bytes 20-23): 13 rows of panels, taller than wide.
    let height = u32::from_be_bytes([png[20], png[21], png[22], png[23]]);
    assert!(height > 3000, "{height}");

    let refused = |args: &[&str], message: &str| {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = map_run(args, dir.path());
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{err}");
        assert!(!dir.path().join("map.csv").exists());
    };
    let many = heights(65);
    refused(
        &["--heights", &many],
        "--heights: 65 heights; a map draws at most 64 (one panel each)",
    );
    refused(
        &["--step", "-1"],
        "--step must be a finite step > 0 (got -1)",
    );
}
