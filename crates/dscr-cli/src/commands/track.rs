//! `dscr track`: forward kinematics on a live stream of encoder readings, one line in, one line
//! out, each flushed as soon as no further input is waiting.

use std::collections::BTreeMap;
use std::io::{BufReader, Read, Write};

use anyhow::{Context, Result, bail};
use dscr::fk::{FkSolution, ForwardKinematics, Method};
use nalgebra::Vector3;
use serde_json::Value;
use serde_json::value::RawValue;

use super::fk::{self, COLUMNS, REGION_COLUMNS, Settings};
use crate::Outcome;
use crate::args::{Io, StreamFormat};
use crate::csv_line::{self, Header, Lines, row_at};
use crate::csv_table::{open_input, open_io};
use crate::number;
use crate::output::Output;

/// Bytes read from the input at a time. Lines that have arrived together are solved together
/// and flushed once; a line that arrives alone is flushed alone.
const INPUT_BUFFER: usize = 1 << 16;

/// At most this many line errors are echoed on stderr; the output lines have them all.
const STDERR_LINE_ERRORS: usize = 100;

/// Runs `track` on the input and output `io` names.
pub fn run(
    robot: &dscr::Robot,
    settings: &Settings,
    format: StreamFormat,
    io: &Io,
) -> Result<Outcome> {
    let solver = fk::solver(robot, settings)?;
    // Streamed in place, not renamed at the end: a reader of the file sees each line when it
    // is answered, and a stream stopped by Ctrl-C keeps what it answered.
    let mut output = open_io(io, Output::live)?;
    let (source, input) = open_input(io.input.as_deref())?;
    let mut tracker = Tracker::new(solver.as_ref(), settings.method, robot.cable_count());
    let outcome = tracker.run(
        &source,
        format,
        BufReader::with_capacity(INPUT_BUFFER, input),
        &mut output,
    )?;
    output.finish()?;
    Ok(outcome)
}

/// The state of one stream: the solver, the previous solution for the warm start, counts.
pub struct Tracker<'a> {
    solver: &'a dyn ForwardKinematics,
    method: Method,
    cables: usize,
    previous: Option<Vector3<f64>>,
    /// The solution before `previous`, when both were solved in a row.
    before: Option<Vector3<f64>>,
    failed: usize,
    /// Reused per line: the fields' byte ranges and the readings.
    spans: Vec<(usize, usize)>,
    readings: Vec<f64>,
}

/// Where the columns of a CSV stream are.
struct CsvLayout {
    /// Fields of the header.
    width: usize,
    /// Field index of l1..ln.
    inputs: Vec<usize>,
    /// What goes in each field of an output line.
    slots: Vec<Slot>,
}

/// The content of one output field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    /// Input field k, carried through.
    Input(usize),
    /// Cell j of the solution ([`fk::write_cell`]).
    Output(usize),
    /// The error message.
    Error,
}

impl<'a> Tracker<'a> {
    /// A tracker for a robot of `cables` cables solved by `solver` (of `method`).
    pub fn new(solver: &'a dyn ForwardKinematics, method: Method, cables: usize) -> Self {
        Self {
            solver,
            method,
            cables,
            previous: None,
            before: None,
            failed: 0,
            spans: Vec::new(),
            readings: Vec::new(),
        }
    }

    /// Reads `input` line by line to its end and writes one line to `output` for each (after
    /// the header, for CSV); blank lines are skipped, as in every command. `source` names the
    /// input in messages.
    pub fn run<R: Read, W: Write>(
        &mut self,
        source: &str,
        format: StreamFormat,
        input: BufReader<R>,
        mut output: W,
    ) -> Result<Outcome> {
        let mut lines = Lines::new(source, input);
        let mut layout = None;
        let mut out = String::new();
        let mut number = 0usize;
        if format == StreamFormat::Csv {
            let needed = super::length_columns(self.cables);
            let (l, header) = self.csv_header(source, &mut lines, &needed)?;
            layout = Some(l);
            output.write_all(header.as_bytes())?;
            if !lines.pending() {
                output.flush()?;
            }
        }
        while let Some((line, bytes)) = lines
            .next_line()
            .with_context(|| format!("cannot read {source}"))?
        {
            number += 1;
            let text = String::from_utf8_lossy(bytes);
            out.clear();
            let result = match &layout {
                Some(l) => self.csv_line(l, &text, line, &mut out),
                None => self.json_line(&text, &mut out),
            };
            if let Err(message) = result {
                self.failed += 1;
                if self.failed <= STDERR_LINE_ERRORS {
                    eprintln!("dscr: {source}: {}: {message}", row_at(number, line));
                } else if self.failed == STDERR_LINE_ERRORS + 1 {
                    eprintln!("dscr: {source}: further line errors are only in the output");
                }
            }
            out.push('\n');
            output.write_all(out.as_bytes())?;
            // Nothing more has arrived: the consumer gets this line now, not when the next
            // one comes.
            if !lines.pending() {
                output.flush()?;
            }
        }
        output.flush()?;
        if format == StreamFormat::Jsonl && number == 0 {
            bail!(
                "{source} is empty: expected one JSON object per line, with numbers l1..l{} or \
                 an array lengths",
                self.cables
            );
        }
        Ok(if self.failed == 0 {
            Outcome::Success
        } else {
            Outcome::RowsFailed(self.failed)
        })
    }

    /// The solution for `readings`: warm-started where there is a previous solution (the
    /// solver falls back to a cold start when that fails), from the pose the last two
    /// solutions extrapolate to at constant velocity, which on a smooth feed is much nearer
    /// than the last pose.
    fn solve(&mut self, readings: &[f64]) -> Result<FkSolution, String> {
        let result = match (&self.previous, &self.before) {
            (Some(p), Some(q)) => self.solver.solve_near(readings, &(2.0 * p - q)),
            (Some(p), None) => self.solver.solve_near(readings, p),
            _ => self.solver.solve(readings),
        };
        let solution = result
            .map_err(|e| e.to_string())
            .and_then(|s| fk::converged(self.method, &s).map(|()| s));
        let position = solution.as_ref().ok().map(|s| s.position);
        self.before = position.and(self.previous);
        self.previous = position;
        solution
    }

    /// The layout of the stream and the output header line, from the input's header.
    fn csv_header(
        &self,
        source: &str,
        lines: &mut Lines<BufReader<impl Read>>,
        needed: &[String],
    ) -> Result<(CsvLayout, String)> {
        let header = Header::read(lines, needed)?;
        let inputs = header.columns(source, needed)?;
        let mut names = header.names.clone();
        let width = names.len();
        // The header as it came, with the names of the added columns after it.
        let mut text = header
            .fields
            .iter()
            .map(|f| quote(&String::from_utf8_lossy(f)))
            .collect::<Vec<_>>()
            .join(",");
        let find =
            |names: &[String], name: &str| names.iter().position(|n| n.eq_ignore_ascii_case(name));
        let mut place = |names: &mut Vec<String>, name: &str| match find(names, name) {
            Some(k) => k,
            None => {
                names.push(name.to_owned());
                text.push(',');
                text.push_str(name);
                names.len() - 1
            }
        };
        let mut columns = COLUMNS.to_vec();
        if self.method == Method::Geometric {
            columns.extend(REGION_COLUMNS);
        }
        let outputs: Vec<usize> = columns.iter().map(|c| place(&mut names, c)).collect();
        let error = place(&mut names, "error");
        text.push('\n');
        let slots = (0..names.len())
            .map(|k| {
                if k == error {
                    Slot::Error
                } else if let Some(j) = outputs.iter().position(|&o| o == k) {
                    Slot::Output(j)
                } else {
                    Slot::Input(k)
                }
            })
            .collect();
        let layout = CsvLayout {
            width,
            inputs,
            slots,
        };
        Ok((layout, text))
    }

    /// One CSV sample of line `line`: its fields with the outputs (or the error) in place,
    /// into `out`.
    fn csv_line(
        &mut self,
        layout: &CsvLayout,
        text: &str,
        line: usize,
        out: &mut String,
    ) -> Result<(), String> {
        let split = csv_line::split(text.as_bytes(), &mut self.spans);
        let result = match split {
            // Where its fields end is not known: none is carried.
            Err(quote) => {
                self.spans.clear();
                Err(quote.message(line))
            }
            Ok(()) if self.spans.len() != layout.width => Err(format!(
                "the line has {} fields but the header has {}",
                self.spans.len(),
                layout.width
            )),
            Ok(()) => self.csv_readings(layout, text).and_then(|()| {
                let readings = std::mem::take(&mut self.readings);
                let solution = self.solve(&readings);
                self.readings = readings;
                solution
            }),
        };
        for (k, slot) in layout.slots.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            match (slot, &result) {
                (Slot::Input(i), _) => {
                    let field = self
                        .spans
                        .get(*i)
                        .and_then(|&(a, b)| text.get(a..b))
                        .unwrap_or_default();
                    // Carried as it came when that reads back as the same field, so that
                    // the output parses with one record per line.
                    if csv_line::writes_back(field.as_bytes()) {
                        out.push_str(field);
                    } else {
                        out.push_str(&quote(&unquote(field)));
                    }
                }
                (Slot::Output(j), Ok(s)) => fk::write_cell(out, s, *j),
                (Slot::Error, Err(message)) => out.push_str(&quote(message)),
                _ => {}
            }
        }
        result.map(|_| ())
    }

    /// The readings l1..ln of a CSV sample into `self.readings`.
    fn csv_readings(&mut self, layout: &CsvLayout, text: &str) -> Result<(), String> {
        self.readings.clear();
        for (i, &k) in layout.inputs.iter().enumerate() {
            let field = self
                .spans
                .get(k)
                .and_then(|&(a, b)| text.get(a..b))
                .unwrap_or_default();
            let value = match number::parse_fast(field) {
                Some(v) => v,
                None => number::parse(&format!("l{}", i + 1), &unquote(field))?,
            };
            self.readings.push(value);
        }
        Ok(())
    }

    /// One JSON sample: the object with the outputs (or the error) added, into `out`.
    fn json_line(&mut self, text: &str, out: &mut String) -> Result<(), String> {
        // Every value is kept as its text, so that a carried value is written back as it came
        // (an integer of 30 digits stays that integer, not the nearest f64).
        let mut object = serde_json::from_str::<JsonObject>(text).unwrap_or_default();
        let result =
            json_readings(text, &object, self.cables).and_then(|readings| self.solve(&readings));
        for key in JSON_OUTPUTS {
            object.remove(key);
        }
        let mut insert = |key: &str, value: Value| {
            // A Value always serialises.
            if let Ok(raw) = serde_json::value::to_raw_value(&value) {
                object.insert(key.to_owned(), raw);
            }
        };
        let message = match result {
            Ok(s) => {
                for (key, value) in ["x", "y", "z"].into_iter().zip(s.position.iter()) {
                    insert(key, Value::from(*value));
                }
                insert("residual_rms", Value::from(s.residual_rms));
                insert("residual_max", Value::from(s.residual_max));
                // JSON has no infinity: an infinite condition number is null.
                insert("condition", Value::from(s.condition));
                insert("iterations", Value::from(s.iterations));
                insert("converged", Value::from(s.converged));
                let codes: Vec<Value> = s.warnings.iter().map(|w| Value::from(w.code())).collect();
                insert("warnings", Value::from(codes));
                if let Some(region) = &s.region {
                    insert("volume", Value::from(region.volume));
                    insert("min", Value::from(region.min.as_slice().to_vec()));
                    insert("max", Value::from(region.max.as_slice().to_vec()));
                    insert("max_error", Value::from(region.max_distance));
                }
                None
            }
            Err(message) => {
                insert("error", Value::from(message.clone()));
                Some(message)
            }
        };
        out.push_str(&serde_json::to_string(&object).map_err(|e| e.to_string())?);
        message.map_or(Ok(()), Err)
    }
}

/// A JSON sample's members, each value as its text.
type JsonObject = BTreeMap<String, Box<RawValue>>;

/// The members `track` writes into a JSON sample (any the input has are replaced).
const JSON_OUTPUTS: [&str; 14] = [
    "x",
    "y",
    "z",
    "residual_rms",
    "residual_max",
    "condition",
    "iterations",
    "converged",
    "warnings",
    "error",
    "volume",
    "min",
    "max",
    "max_error",
];

/// The readings of a JSON sample: numbers `l1`..`ln`, or an array `lengths` of n numbers
/// (not both).
fn json_readings(text: &str, object: &JsonObject, cables: usize) -> Result<Vec<f64>, String> {
    if object.is_empty() {
        return match serde_json::from_str::<Value>(text) {
            Ok(Value::Object(_)) => Err(format!(
                "the object has no readings: expected numbers l1..l{cables} or an array lengths"
            )),
            Ok(_) => Err("the line is not a JSON object".to_owned()),
            Err(e) => Err(format!("the line is not valid JSON: {e}")),
        };
    }
    // A JSON number is also a Rust float literal, read to the nearest f64 (beyond f64's
    // range: infinite, which the solver reports as it reports it from CSV).
    let number = |name: &str, raw: &str| {
        let text = raw.trim();
        match text.as_bytes().first() {
            Some(b'-' | b'0'..=b'9') => text.parse::<f64>().ok(),
            _ => None,
        }
        .ok_or_else(|| format!("{name} = {text} is not a number"))
    };
    let names: Vec<String> = (1..=cables).map(|i| format!("l{i}")).collect();
    if let Some(lengths) = object.get("lengths") {
        if let Some(name) = names.iter().find(|n| object.contains_key(n.as_str())) {
            return Err(format!(
                "the object has both lengths and {name}: give the readings once, as l1..l{cables} \
                 or as lengths"
            ));
        }
        let Ok(array) = serde_json::from_str::<Vec<Box<RawValue>>>(lengths.get()) else {
            return Err("lengths is not an array".to_owned());
        };
        if array.len() != cables {
            return Err(format!(
                "lengths has {} values; the robot has {cables} cables",
                array.len()
            ));
        }
        return array
            .iter()
            .enumerate()
            .map(|(i, v)| number(&format!("lengths[{i}]"), v.get()))
            .collect();
    }
    names
        .iter()
        .map(|name| {
            object
                .get(name)
                .ok_or_else(|| format!("{name} is missing (expected l1..l{cables} or lengths)"))
                .and_then(|v| number(name, v.get()))
        })
        .collect()
}

/// A field's value as text: quotes removed (see [`csv_line::unquote`]).
fn unquote(field: &str) -> std::borrow::Cow<'_, str> {
    match csv_line::unquote(field.as_bytes()) {
        std::borrow::Cow::Borrowed(_) => field.into(),
        std::borrow::Cow::Owned(value) => String::from_utf8_lossy(&value).into_owned().into(),
    }
}

/// `text` as one CSV field: quoted when it holds a comma, quote or line break.
fn quote(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_they_must_be() {
        assert_eq!(quote("a,b"), r#""a,b""#);
        assert_eq!(quote(r#"say "hi""#), r#""say ""hi""""#);
        assert_eq!(quote("plain"), "plain");
        assert_eq!(unquote(r#""say ""hi""""#), r#"say "hi""#);
    }
}
