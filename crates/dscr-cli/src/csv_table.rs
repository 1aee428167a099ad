//! Row-by-row CSV processing shared by the batch commands: columns found by name, other
//! columns carried through, one output row per input row, bad rows reported in an `error`
//! column and on stderr.

use std::fs::File;
use std::io::{self, BufReader, Read, Write};
use std::path::Path;

use anyhow::{Context, Result, bail};
use csv::ByteRecord;

use crate::Outcome;
use crate::args::Io;
use crate::output::{self, Output};

/// At most this many row errors are echoed on stderr; the `error` column has them all.
const STDERR_ROW_ERRORS: usize = 100;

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
    let mut output = open_io(io, Output::create)?;
    let (source, input) = open_input(io.input.as_deref())?;
    let outcome = process_streams(&source, input, &mut output, needed, added, row)?;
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

/// [`process`] on open streams; `source` names the input in messages.
pub fn process_streams(
    source: &str,
    input: impl Read,
    output: impl Write,
    needed: &[String],
    added: &[&str],
    mut row: impl FnMut(&[f64]) -> RowResult,
) -> Result<Outcome> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .has_headers(false)
        .from_reader(input);
    let mut header = ByteRecord::new();
    if !reader
        .read_byte_record(&mut header)
        .with_context(|| format!("cannot read {source}"))?
        || header.iter().all(|f| f.is_empty())
    {
        bail!(
            "{source} is empty: expected a CSV header row naming the columns {}",
            needed.join(",")
        );
    }
    let names: Vec<String> = header
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let name = String::from_utf8_lossy(f);
            let name = if k == 0 {
                name.trim_start_matches('\u{feff}')
            } else {
                &name
            };
            name.trim().to_owned()
        })
        .collect();
    let find = |name: &str| names.iter().position(|n| n.eq_ignore_ascii_case(name));
    let mut inputs = Vec::with_capacity(needed.len());
    for name in needed {
        let Some(k) = find(name) else {
            bail!(
                "{source} has no column `{name}` (its columns: {}); this command needs {}",
                names.join(", "),
                needed.join(", ")
            );
        };
        if names
            .iter()
            .filter(|n| n.eq_ignore_ascii_case(name))
            .count()
            > 1
        {
            bail!("{source} has column `{name}` more than once; which one to use is unclear");
        }
        inputs.push(k);
    }
    let mut out_header = header.iter().map(<[u8]>::to_vec).collect::<Vec<_>>();
    let width = out_header.len();
    let mut place = |name: &str| match find(name) {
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
    let mut record = ByteRecord::new();
    let mut fields: Vec<Vec<u8>> = Vec::new();
    let mut values = Vec::with_capacity(needed.len());
    let mut failed = 0usize;
    let mut number = 0usize;
    loop {
        let line = reader.position().line();
        match reader.read_byte_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) if e.is_io_error() => {
                return Err(e).with_context(|| format!("cannot read {source}"));
            }
            Err(e) => bail!("{source}: line {line}: {e}"),
        }
        number += 1;
        fields.clear();
        fields.extend(record.iter().map(<[u8]>::to_vec));
        fields.resize(out_header.len(), Vec::new());
        let result = if record.len() != width {
            Err(format!(
                "the row has {} fields but the header has {width}",
                record.len()
            ))
        } else {
            values.clear();
            inputs
                .iter()
                .zip(needed)
                .try_for_each(|(&k, name)| {
                    let text = std::str::from_utf8(record.get(k).unwrap_or_default())
                        .map_err(|_| format!("{name} is not valid UTF-8"))?;
                    values.push(crate::number::parse(name, text)?);
                    Ok::<(), String>(())
                })
                .and_then(|()| row(&values))
        };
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
                    eprintln!("dscr: {source}: row {number} (line {line}): {message}");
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
