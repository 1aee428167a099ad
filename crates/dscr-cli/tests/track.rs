//! `dscr track` through real pipes: one line out per line in, flushed while the input is still
//! open, bad lines in place, a closed output pipe, warm starts.

mod common;

use std::io::{BufRead, BufReader, Write};
use std::sync::mpsc;
use std::time::Duration;

use common::{column, dscr, run, spawn_piped, stderr, stdout, table, value};
use dscr::robots;
use nalgebra::Vector3;

/// A smooth path through the built-in robot's workspace, `count` samples (m).
fn path(count: usize) -> Vec<Vector3<f64>> {
    (0..count)
        .map(|k| {
            let a = k as f64 * 0.01;
            Vector3::new(2.5 * a.cos(), 1.8 * a.sin(), -1.9 + 0.8 * (0.37 * a).sin())
        })
        .collect()
}

/// The CSV stream `t,l1,..,l4` of `poses`, readings from the built-in robot's inverse
/// kinematics (computed here, independently of `dscr ik`).
fn readings_csv(poses: &[Vector3<f64>]) -> String {
    let robot = robots::aras_cam();
    let mut text = String::from("t,l1,l2,l3,l4\n");
    for (k, p) in poses.iter().enumerate() {
        let l: Vec<String> = robot
            .anchors()
            .map(|a| format!("{:?}", (p - a).norm()))
            .collect();
        text.push_str(&format!("{k},{}\n", l.join(",")));
    }
    text
}

#[test]
fn csv_stream_gives_every_pose_in_order_with_its_timestamp() {
    let poses = path(500);
    let out = run(&["track"], &readings_csv(&poses));
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), poses.len());
    for (k, (row, truth)) in rows.iter().zip(&poses).enumerate() {
        assert_eq!(row[column(&h, "t")], k.to_string());
        let p = Vector3::new(
            value(&h, row, "x"),
            value(&h, row, "y"),
            value(&h, row, "z"),
        );
        assert!((p - truth).norm() < 1e-9, "sample {k}: {p} vs {truth}");
        assert_eq!(row[column(&h, "error")], "");
        // Warm starts from the previous pose, 2 cm away, converge in a few iterations.
        if k > 0 {
            assert!(value(&h, row, "iterations") <= 6.0, "sample {k}: {row:?}");
        }
    }
}

#[test]
fn bad_lines_are_answered_in_place_and_the_stream_goes_on() {
    let poses = path(3);
    let good = readings_csv(&poses);
    let lines: Vec<&str> = good.lines().collect();
    let input = [
        lines[0],
        lines[1],
        "1,abc,5,5,5",
        "2,5,5,5",
        "3,1,1,1,1",
        "4,,5,5,5",
        "5,NaN,5,5,5",
        "6,-1,5,5,5",
        lines[2],
        lines[3],
    ]
    .join("\n");
    let out = run(&["track"], &input);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let (h, rows) = table(&stdout(&out));
    assert_eq!(rows.len(), 9);
    let error = |k: usize| rows[k][column(&h, "error")].clone();
    assert!(
        error(1).contains("l1") && error(1).contains("abc"),
        "{}",
        error(1)
    );
    assert!(error(2).contains("4 fields"), "{}", error(2));
    assert!(error(3).contains("inconsistent"), "{}", error(3));
    assert!(error(4).contains("l1 is empty"), "{}", error(4));
    assert!(error(5).contains("cable 1"), "{}", error(5));
    assert!(error(6).contains("cable 1"), "{}", error(6));
    for (k, row) in rows.iter().enumerate().take(7).skip(1) {
        assert_eq!(row[column(&h, "x")], "", "line {k}");
    }
    // After the bad lines a cold start finds the pose again.
    for (k, truth) in [(0, poses[0]), (7, poses[1]), (8, poses[2])] {
        let row = &rows[k];
        let p = Vector3::new(
            value(&h, row, "x"),
            value(&h, row, "y"),
            value(&h, row, "z"),
        );
        assert!((p - truth).norm() < 1e-9, "line {k}");
    }
    assert!(stderr(&out).contains("row 2 (line 3):"), "{}", stderr(&out));
}

#[test]
fn jsonl_stream_adds_the_pose_to_each_object() {
    let robot = robots::aras_cam();
    let poses = path(20);
    let mut input = String::new();
    for (k, p) in poses.iter().enumerate() {
        let l: Vec<f64> = robot.anchors().map(|a| (p - a).norm()).collect();
        if k % 2 == 0 {
            input.push_str(&format!(
                "{{\"t\":{k},\"l1\":{:?},\"l2\":{:?},\"l3\":{:?},\"l4\":{:?}}}\n",
                l[0], l[1], l[2], l[3]
            ));
        } else {
            input.push_str(&format!("{{\"t\":{k},\"lengths\":{l:?}}}\n"));
        }
    }
    input.push_str("not json\n{\"l1\":5}\n[1,2]\n");
    let out = run(&["track", "--format", "jsonl"], &input);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let lines: Vec<serde_json::Value> = stdout(&out)
        .lines()
        .map(|l| serde_json::from_str(l).expect("each output line is JSON"))
        .collect();
    assert_eq!(lines.len(), poses.len() + 3);
    for (k, (v, truth)) in lines.iter().zip(&poses).enumerate() {
        assert_eq!(v["t"], k);
        let p = Vector3::new(
            v["x"].as_f64().unwrap(),
            v["y"].as_f64().unwrap(),
            v["z"].as_f64().unwrap(),
        );
        assert!((p - truth).norm() < 1e-9, "sample {k}");
        assert_eq!(v["converged"], true);
        assert!(v["warnings"].as_array().is_some_and(Vec::is_empty), "{v}");
        assert!(v.get("error").is_none());
    }
    let errors: Vec<&str> = lines[poses.len()..]
        .iter()
        .map(|v| v["error"].as_str().unwrap_or(""))
        .collect();
    assert!(errors[0].contains("not valid JSON"), "{errors:?}");
    assert!(errors[1].contains("l2 is missing"), "{errors:?}");
    assert!(errors[2].contains("not a JSON object"), "{errors:?}");
}

/// The answer to a line comes while the input is still open: the consumer of a live feed
/// does not wait for the next sample, let alone the end of the stream.
#[test]
fn each_line_is_flushed_before_the_next_arrives() {
    let poses = path(3);
    let text = readings_csv(&poses);
    let lines: Vec<&str> = text.lines().collect();
    let (mut child, mut stdin) = spawn_piped(dscr().arg("track"));
    let stdout = child.stdout.take().expect("stdout");
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if send.send(line.expect("utf-8")).is_err() {
                break;
            }
        }
    });
    let wait = Duration::from_secs(20);
    writeln!(stdin, "{}", lines[0]).unwrap();
    stdin.flush().unwrap();
    let header = receive
        .recv_timeout(wait)
        .expect("the header comes at once");
    assert!(header.starts_with("t,l1,l2,l3,l4,x,y,z"), "{header}");
    for (line, truth) in lines[1..].iter().zip(&poses) {
        writeln!(stdin, "{line}").unwrap();
        stdin.flush().unwrap();
        let answer = receive
            .recv_timeout(wait)
            .expect("the answer comes before the next line is written");
        let x: f64 = answer.split(',').nth(5).unwrap().parse().unwrap();
        assert!((x - truth.x).abs() < 1e-9, "{answer}");
    }
    drop(stdin);
    let status = child.wait().expect("dscr ends");
    assert!(status.success());
}

/// `dscr track | head -n 3`: when the consumer goes away, track stops quietly.
#[test]
fn a_closed_output_pipe_ends_the_stream_quietly() {
    let text = readings_csv(&path(200_000));
    let (mut child, mut stdin) = spawn_piped(dscr().arg("track"));
    let writer = std::thread::spawn(move || {
        // Fails once track has stopped reading: that is the point.
        let _ = stdin.write_all(text.as_bytes());
    });
    {
        let mut out = BufReader::new(child.stdout.take().expect("stdout"));
        let mut first = String::new();
        out.read_line(&mut first).unwrap();
        out.read_line(&mut first).unwrap();
        assert!(first.contains(",x,y,z,"));
    }
    let output = child.wait_with_output().expect("dscr ends");
    writer.join().unwrap();
    assert!(output.status.success(), "{:?}", output.status);
    assert_eq!(stderr(&output), "", "no error spew");
}

#[test]
fn a_stream_without_its_columns_stops_at_once() {
    let out = run(&["track"], "t,a,b\n1,2,3\n");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no column `l1`"), "{}", stderr(&out));
    let out = run(&["track"], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("empty"), "{}", stderr(&out));
}

/// A jump (the encoder feed resumed after a gap) is more than a warm start can bridge from
/// the mirror-like far side: the answer is still the pose, by the fallback to a cold start.
#[test]
fn a_jump_in_the_stream_is_still_solved() {
    let poses = [
        Vector3::new(3.0, 2.0, -0.5),
        Vector3::new(-3.0, -2.0, -3.2),
        Vector3::new(3.2, -2.2, -0.4),
        Vector3::new(0.0, 0.0, -2.0),
    ];
    let out = run(&["track", "--method", "nonlinear"], &readings_csv(&poses));
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = table(&stdout(&out));
    for (row, truth) in rows.iter().zip(&poses) {
        let p = Vector3::new(
            value(&h, row, "x"),
            value(&h, row, "y"),
            value(&h, row, "z"),
        );
        assert!((p - truth).norm() < 1e-9, "{p} vs {truth}");
    }
}

/// JSON lines: carried values are written back as they came (an integer of 30 digits, a
/// decimal with more digits than an f64 holds, a nested object), not as the nearest f64;
/// an object with both `lengths` and `l1..ln` is an error line, not a guess.
#[test]
fn jsonl_carries_values_unchanged_and_refuses_readings_given_twice() {
    let l = "5.385164807134504";
    let input = format!(
        "{{\"id\":123456789012345678901234567890,\"f\":0.1000000000000000000001,\"n\":{{\"a\": [1, 2]}},\"lengths\":[{l},{l},{l},{l}]}}\n\
         {{\"l1\":{l},\"lengths\":[{l},{l},{l},{l}]}}\n"
    );
    let out = run(&["track", "--format", "jsonl"], &input);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    assert!(
        lines[0].contains("\"id\":123456789012345678901234567890,")
            && lines[0].contains("\"f\":0.1000000000000000000001,")
            && lines[0].contains("\"n\":{\"a\": [1, 2]},"),
        "{}",
        lines[0]
    );
    let first: serde_json::Value = serde_json::from_str(lines[0]).expect("JSON");
    for (axis, truth) in ["x", "y", "z"].into_iter().zip([0.0, 0.0, -2.0]) {
        let c = first[axis].as_f64().expect("a number");
        assert!((c - truth).abs() < 1e-9, "{axis} = {c}");
    }
    let second: serde_json::Value = serde_json::from_str(lines[1]).expect("JSON");
    assert_eq!(
        second["error"],
        "the object has both lengths and l1: give the readings once, as l1..l4 or as lengths"
    );
    assert!(second.get("x").is_none());
}
