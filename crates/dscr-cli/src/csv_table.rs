//! Row-by-row CSV processing shared by the batch commands: columns found by name, other
//! columns carried through, one output row per input row, bad rows reported in an `error`
//! column and on stderr.

use std::fs::File;
use std::io::{self, BufReader, Read, Write};
use std::path::Path;

use anyhow::{Context, Result};

use crate::Outcome;
use crate::args::Io;
use crate::csv_line::{self, Header, Lines, row_at};
use crate::output::{self, Output};

/// At most this many row errors are echoed on stderr; the `error` column has them all.
const STDERR_ROW_ERRORS: usize = 100;

/// Bytes read from the input at a time.
const INPUT_BUFFER: usize = 1 << 16;

/// What a command computes for one row: the values of its output columns, or why not.
pub type RowResult = std::result::Result<Vec<String>, String>;

/// Reads `io.input`, finds the `needed` columns, and writes every row with the `added` columns
/// (plus `error`) filled by `row` from the needed columns' numbers.
///
/// Output columns whose names are already in the input replace them in place; the others are
/// appended in order.
pub fn process(
    io: &Io,
    needed: &[String],
    added: &[&str],
    row: impl FnMut(&[f64]) -> RowResult,
) -> Result<Outcome> {
    process_chosen(io, needed, |_| Ok(needed.to_vec()), added, row)
}

/// [`process`] with the needed columns chosen from the header by `choose`; `expected` names
/// them in the message for an input without a header.
pub fn process_chosen(
    io: &Io,
    expected: &[String],
    choose: impl FnOnce(&Header) -> Result<Vec<String>>,
    added: &[&str],
    row: impl FnMut(&[f64]) -> RowResult,
) -> Result<Outcome> {
    let mut output = open_io(io, Output::create)?;
    let (source, input) = open_input(io.input.as_deref())?;
    let outcome = process_streams(&source, input, &mut output, expected, choose, added, row)?;
    output.finish()?;
    Ok(outcome)
}

/// The output `io` names, opened by `open` once it is known not to be the input file.
pub fn open_io(io: &Io, open: fn(Option<&Path>) -> Result<Output>) -> Result<Output> {
    output::check_not_input(
        ("--input", io.input.as_deref()),
        ("--output", io.output.as_deref()),
    )?;
    open(io.output.as_deref())
}

/// [`process_chosen`] on open streams; `source` names the input in messages.
pub fn process_streams(
    source: &str,
    input: impl Read,
    output: impl Write,
    expected: &[String],
    choose: impl FnOnce(&Header) -> Result<Vec<String>>,
    added: &[&str],
    mut row: impl FnMut(&[f64]) -> RowResult,
) -> Result<Outcome> {
    let read_error = || format!("cannot read {source}");
    let mut lines = Lines::new(source, BufReader::with_capacity(INPUT_BUFFER, input));
    let header = Header::read(&mut lines, expected)?;
    let needed = choose(&header).with_context(|| source.to_owned())?;
    let inputs = header.columns(source, &needed)?;
    let mut out_header = header.fields.clone();
    let width = out_header.len();
    let mut place = |name: &str| match header.find(name) {
        Some(k) => k,
        None => {
            out_header.push(name.as_bytes().to_vec());
            out_header.len() - 1
        }
    };
    let outputs: Vec<usize> = added.iter().map(|name| place(name)).collect();
    let error_column = place("error");

    let mut writer = csv::Writer::from_writer(output);
    writer.write_record(&out_header)?;
    let mut spans = Vec::new();
    let mut fields: Vec<Vec<u8>> = Vec::new();
    let mut values = Vec::with_capacity(needed.len());
    let mut failed = 0usize;
    let mut number = 0usize;
    while let Some((line, text)) = lines.next_line().with_context(read_error)? {
        number += 1;
        fields.clear();
        let result = match csv_line::split(text, &mut spans) {
            // Where its fields end is not known: none is carried.
            Err(quote) => Err(quote.message(line)),
            Ok(()) => {
                fields.extend(
                    spans
                        .iter()
                        .map(|&(a, b)| csv_line::unquote(&text[a..b]).into_owned()),
                );
                if fields.len() != width {
                    Err(format!(
                        "the row has {} fields but the header has {width}",
                        fields.len()
                    ))
                } else {
                    values.clear();
                    inputs
                        .iter()
                        .zip(&needed)
                        .try_for_each(|(&k, name)| {
                            let text = std::str::from_utf8(&fields[k])
                                .map_err(|_| format!("{name} is not valid UTF-8"))?;
                            values.push(crate::number::parse(name, text)?);
                            Ok::<(), String>(())
                        })
                        .and_then(|()| row(&values))
                }
            }
        };
        fields.resize(out_header.len(), Vec::new());
        match result {
            Ok(cells) => {
                for (&k, cell) in outputs.iter().zip(cells) {
                    fields[k] = cell.into_bytes();
                }
                fields[error_column].clear();
            }
            Err(message) => {
                failed += 1;
                for &k in &outputs {
                    fields[k].clear();
                }
                if failed <= STDERR_ROW_ERRORS {
                    eprintln!("dscr: {source}: {}: {message}", row_at(number, line));
                } else if failed == STDERR_ROW_ERRORS + 1 {
                    eprintln!("dscr: {source}: further row errors are only in the error column");
                }
                fields[error_column] = message.into_bytes();
            }
        }
        writer.write_record(&fields)?;
    }
    writer.flush()?;
    Ok(if failed == 0 {
        Outcome::Success
    } else {
        Outcome::RowsFailed(failed)
    })
}

/// The input `path` names (standard input for none or `-`), and its name for messages.
pub fn open_input(path: Option<&Path>) -> Result<(String, Box<dyn Read>)> {
    match path {
        None => Ok(("standard input".to_owned(), Box::new(io::stdin().lock()))),
        Some(p) if p.as_os_str() == "-" => {
            Ok(("standard input".to_owned(), Box::new(io::stdin().lock())))
        }
        Some(p) => {
            let file =
                File::open(p).with_context(|| format!("cannot open input file {}", p.display()))?;
            Ok((p.display().to_string(), Box::new(BufReader::new(file))))
        }
    }
}
