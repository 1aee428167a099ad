//! `dscr track`: forward kinematics on a live stream of encoder readings (lengths or motor
//! angles), one line in, one line out, each flushed as soon as no further input is waiting.

use std::io::{BufReader, Read, Write};

use anyhow::{Context, Result, bail};
use dscr::fk::{FkSolution, ForwardKinematics};

use super::fk::{self, Settings};
use crate::Outcome;
use crate::args::{Io, StreamFormat};
use crate::csv_line::{self, Header, Layout, Lines, Slot, quote, row_at, unquote_text};
use crate::csv_table::{open_input, open_io};
use crate::json_line;
use crate::number;
use crate::output::Output;
use crate::readings::{Converter, Kind};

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
    let mut tracker = Tracker::new(solver.as_ref(), robot);
    let outcome = tracker.run(
        &source,
        format,
        BufReader::with_capacity(INPUT_BUFFER, input),
        &mut output,
    )?;
    output.finish()?;
    Ok(outcome)
}

/// One stream: the library's [`dscr::fk::Tracker`], which keeps the warm start, and the
/// state of the lines.
pub struct Tracker<'a> {
    tracker: dscr::fk::Tracker<&'a dyn ForwardKinematics>,
    robot: &'a dscr::Robot,
    failed: usize,
    /// Reused per line: the fields' byte ranges, the values read and their length readings.
    spans: Vec<(usize, usize)>,
    readings: Vec<f64>,
    converter: Converter<'a>,
}

impl<'a> Tracker<'a> {
    /// A tracker for `robot` solved by `solver`.
    pub fn new(solver: &'a dyn ForwardKinematics, robot: &'a dscr::Robot) -> Self {
        Self {
            tracker: dscr::fk::Tracker::new(solver),
            robot,
            failed: 0,
            spans: Vec::new(),
            readings: Vec::new(),
            converter: Converter::new(robot),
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
        let cables = self.robot.cable_count();
        if format == StreamFormat::Csv {
            let expected = Kind::Lengths.names(cables);
            let added = fk::columns(self.tracker.solver().method());
            let robot = self.robot;
            let mut kind = Kind::Lengths;
            let choose = |header: &Header| {
                kind = Kind::of_header(robot, header)?;
                Ok(kind.names(cables))
            };
            let (l, header) = Layout::read(source, &mut lines, &expected, choose, &added)?;
            layout = Some((l, kind));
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
                Some((l, kind)) => self.csv_line(l, *kind, &text, line, &mut out),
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
                "{source} is empty: expected one JSON object per line, with numbers l1..l{cables} \
                 or an array lengths (or motor angles m1..m{cables})"
            );
        }
        Ok(if self.failed == 0 {
            Outcome::Success
        } else {
            Outcome::RowsFailed(self.failed)
        })
    }

    /// The solution for the values of `self.readings` of `kind` ([`dscr::fk::Tracker::update`]
    /// on their length readings), or its error's message.
    fn solve(&mut self, kind: Kind) -> Result<FkSolution, String> {
        let lengths = self.converter.lengths(kind, &self.readings)?;
        self.tracker.update(lengths).map_err(|e| e.to_string())
    }

    /// One CSV sample of line `line`: its fields with the outputs (or the error) in place,
    /// into `out`.
    fn csv_line(
        &mut self,
        layout: &Layout,
        kind: Kind,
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
            Ok(()) => self
                .csv_readings(layout, kind, text)
                .and_then(|()| self.solve(kind)),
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
                        out.push_str(&quote(&unquote_text(field)));
                    }
                }
                (Slot::Output(j), Ok(s)) => fk::write_cell(out, s, *j),
                (Slot::Error, Err(message)) => out.push_str(&quote(message)),
                _ => {}
            }
        }
        result.map(|_| ())
    }

    /// The readings of `kind` (l1..ln or m1..mn) of a CSV sample into `self.readings`.
    fn csv_readings(&mut self, layout: &Layout, kind: Kind, text: &str) -> Result<(), String> {
        self.readings.clear();
        let prefix = kind.prefix();
        for (i, &k) in layout.inputs.iter().enumerate() {
            let field = self
                .spans
                .get(k)
                .and_then(|&(a, b)| text.get(a..b))
                .unwrap_or_default();
            let value = match number::parse_fast(field) {
                Some(v) => v,
                None => number::parse(&format!("{prefix}{}", i + 1), &unquote_text(field))?,
            };
            self.readings.push(value);
        }
        Ok(())
    }

    /// One JSON sample: the object with the outputs (or the error) added, into `out`.
    fn json_line(&mut self, text: &str, out: &mut String) -> Result<(), String> {
        let object = json_line::parse(text);
        let result = json_line::readings(text, &object, self.robot).and_then(|(kind, values)| {
            self.readings = values;
            self.solve(kind)
        });
        out.push_str(&json_line::answer(object, &result)?);
        result.map(|_| ())
    }
}
