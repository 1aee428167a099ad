//! One record per line in every command that reads CSV: a stray quote costs its own row, line
//! numbers count every line, blank lines get one rule everywhere.

mod common;

use std::fs;

use common::{column, run, stderr, stdout, table};

/// The length of every cable of the built-in robot at (0, 0, -2).
const L: &str = "5.385164807134504";

/// Each command that reads CSV rows, with a header and a good row for it (an `id` column
/// first, carried through).
fn commands() -> Vec<(Vec<&'static str>, String, String)> {
    let lengths = format!("{L},{L},{L},{L}");
    vec![
        (vec!["ik"], "id,x,y,z".into(), "0,0,-2".into()),
        (vec!["fk"], "id,l1,l2,l3,l4".into(), lengths.clone()),
        (vec!["sensitivity"], "id,x,y,z".into(), "0,0,-2".into()),
        (vec!["track"], "id,l1,l2,l3,l4".into(), lengths),
    ]
}

#[test]
fn a_stray_quote_costs_its_own_row_only() {
    for (args, header, good) in commands() {
        let mut input = format!("{header}\n");
        for k in 0..1000 {
            if k == 0 {
                // r0,"0,0,-2 (or the lengths): the quote never closes on its line.
                input.push_str(&format!("r{k},\"{good}\n"));
            } else {
                input.push_str(&format!("r{k},{good}\n"));
            }
        }
        let out = run(&args, &input);
        let name = args[0];
        assert_eq!(out.status.code(), Some(1), "{name}: {}", stderr(&out));
        let (h, rows) = table(&stdout(&out));
        assert_eq!(rows.len(), 1000, "{name}");
        let error = column(&h, "error");
        assert_eq!(
            rows[0][error], "unclosed quote (opened at column 4) on line 2",
            "{name}"
        );
        // Where the bad line's fields end is unknown: nothing of it is carried.
        assert_eq!(rows[0][column(&h, "id")], "", "{name}");
        for (k, row) in rows.iter().enumerate().skip(1) {
            assert_eq!(row[error], "", "{name} row {k}");
            assert_eq!(row[column(&h, "id")], format!("r{k}"), "{name}");
        }
        assert!(
            stderr(&out).contains("row 1 (line 2): unclosed quote (opened at column 4) on line 2"),
            "{name}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn quoted_fields_that_close_on_their_line_are_read() {
    for (args, header, good) in commands() {
        let input = format!("{header}\n\"a,b\",{good}\n\"say \"\"hi\"\"\",{good}\n");
        let out = run(&args, &input);
        let name = args[0];
        assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
        let (h, rows) = table(&stdout(&out));
        assert_eq!(rows.len(), 2, "{name}");
        assert_eq!(rows[0][column(&h, "id")], "a,b", "{name}");
        assert_eq!(rows[1][column(&h, "id")], "say \"hi\"", "{name}");
        assert_eq!(rows[0][column(&h, "error")], "", "{name}");
    }
}

#[test]
fn an_unclosed_quote_in_the_header_stops() {
    for (args, header, good) in commands() {
        let input = format!("\"{header}\n{good}\n");
        let out = run(&args, &input);
        let name = args[0];
        assert_eq!(out.status.code(), Some(2), "{name}: {}", stderr(&out));
        assert_eq!(
            stderr(&out),
            "dscr: error: standard input: the header has an unclosed quote (opened at column \
             1) on line 1\n",
            "{name}"
        );
    }
}

/// `track` carries a field as it came only when that reads back as the same field; a quote
/// inside a plain field is quoted on the way out.
#[test]
fn track_output_parses_with_one_record_per_input_line() {
    let input = format!("id,l1,l2,l3,l4\na\"b,{L},{L},{L},{L}\n\"c\"d,{L},{L},{L},{L}\n");
    let out = run(&["track"], &input);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = stdout(&out);
    assert_eq!(text.lines().count(), 3, "{text}");
    let (h, rows) = table(&text);
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][column(&h, "id")], "a\"b");
    assert_eq!(rows[1][column(&h, "id")], "cd");
}

/// The example: three blank lines, then a bad row on line 6.
#[test]
fn line_numbers_count_blank_lines_and_blank_lines_are_skipped() {
    for (args, header, good) in commands() {
        let input = format!("{header}\n\nr1,{good}\n\n\n\nr2,foo,{good}\n\n");
        let out = run(&args, &input);
        let name = args[0];
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        let (h, rows) = table(&stdout(&out));
        // Blank lines are not rows: two rows in, two rows out, in order.
        assert_eq!(rows.len(), 2, "{name}");
        assert_eq!(rows[0][column(&h, "id")], "r1");
        assert_eq!(rows[0][column(&h, "error")], "", "{name}");
        assert_eq!(rows[1][column(&h, "id")], "r2");
        assert!(
            err.contains("standard input: row 2 (line 7): "),
            "{name}: {err}"
        );
        assert!(
            err.contains(
                "dscr: standard input: line 2 is blank; blank lines are skipped (they are not \
                 rows, but line numbers count them)\n"
            ),
            "{name}: {err}"
        );
        assert!(
            err.contains("dscr: standard input: 5 blank lines skipped\n"),
            "{name}: {err}"
        );
    }
    // The issue's own example.
    let out = run(&["ik"], "x,y,z\n0,0,-2\n\n\n\nfoo,1,-1\n");
    assert!(
        stderr(&out).contains("row 2 (line 6): x = \"foo\" is not a number"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn jsonl_skips_blank_lines_by_the_same_rule() {
    let out = run(
        &["track", "--format", "jsonl"],
        &format!("\n{{\"lengths\":[{L},{L},{L},{L}]}}\n\nnot json\n"),
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(stdout(&out).lines().count(), 2);
    assert!(err.contains("line 1 is blank"), "{err}");
    assert!(
        err.contains("row 2 (line 4): the line is not valid JSON"),
        "{err}"
    );
    // No input, or nothing but blank lines, is an empty input, as in every command.
    for empty in ["", "\n\n"] {
        let out = run(&["track", "--format", "jsonl"], empty);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(
            stderr(&out).contains("dscr: error: standard input is empty: expected one JSON object"),
            "{}",
            stderr(&out)
        );
    }
}

/// Commands that stop at a bad row (a path file, a calibration log) number it the same way.
#[test]
fn files_read_whole_name_the_row_and_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("path.csv");
    fs::write(&path, "x,y,z\n0,0,-2\n\n1,1,oops\n").expect("write");
    let out = run(&["simulate", "--path", path.to_str().unwrap()], "");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("path.csv: row 2 (line 4): z = \"oops\" is not a number"),
        "{}",
        stderr(&out)
    );
    fs::write(&path, "x,y,z\n0,0,-2\n\"1,1,-2\n").expect("write");
    let out = run(&["simulate", "--path", path.to_str().unwrap()], "");
    assert!(
        stderr(&out)
            .contains("path.csv: row 2 (line 3): unclosed quote (opened at column 1) on line 3"),
        "{}",
        stderr(&out)
    );

    let log = dir.path().join("log.csv");
    fs::write(
        &log,
        format!("l1,l2,l3,l4\n\n{L},{L},{L},{L}\n{L},inf,{L},{L}\n"),
    )
    .expect("write");
    let out = run(&["calibrate", "--input", log.to_str().unwrap()], "");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("log.csv: row 2 (line 4): l2 = inf is not finite"),
        "{}",
        stderr(&out)
    );
}
