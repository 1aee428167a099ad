//! CSV input read one physical line at a time, shared by every command that reads CSV (and by
//! `track`'s JSON lines): one record per line, so that a stray quote costs its own row, not
//! the rest of the file; lines numbered as an editor numbers them, blank ones included; blank
//! lines skipped by one rule, said on stderr.

use std::borrow::Cow;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read};
use std::path::Path;

use anyhow::{Context, Result, bail};

/// How every message names a row: its number among the rows (from 1, the header and blank
/// lines not counted) and its line in the file (from 1, every line counted).
pub fn row_at(row: usize, line: usize) -> String {
    format!("row {row} (line {line})")
}

/// Where a row stands, printed as [`row_at`] prints it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Place {
    /// Its number among the rows, from 1.
    pub row: usize,
    /// Its line in the file, from 1.
    pub line: usize,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&row_at(self.row, self.line))
    }
}

/// The lines of an input, each without its line ending (`\n` or `\r\n`), blank lines (empty
/// or only spaces and tabs) left out: they are not rows. The first blank line is said on
/// stderr when it is met, and how many there were at the end.
pub struct Lines<R> {
    source: String,
    reader: R,
    buffer: Vec<u8>,
    /// The number of the last line read (from 1).
    number: usize,
    blanks: usize,
}

impl<R: BufRead> Lines<R> {
    /// The lines of `reader`; `source` names it in messages.
    pub fn new(source: &str, reader: R) -> Self {
        Self {
            source: source.to_owned(),
            reader,
            buffer: Vec::new(),
            number: 0,
            blanks: 0,
        }
    }

    /// The next line that is not blank, with its number; `None` at the end of the input.
    pub fn next_line(&mut self) -> io::Result<Option<(usize, &[u8])>> {
        loop {
            self.buffer.clear();
            if self.reader.read_until(b'\n', &mut self.buffer)? == 0 {
                if self.blanks > 1 {
                    eprintln!("dscr: {}: {} blank lines skipped", self.source, self.blanks);
                }
                return Ok(None);
            }
            self.number += 1;
            let mut end = self.buffer.len();
            if self.buffer[..end].ends_with(b"\n") {
                end -= 1;
            }
            if self.buffer[..end].ends_with(b"\r") {
                end -= 1;
            }
            let bom = "\u{feff}".as_bytes();
            let start = if self.number == 1 && self.buffer[..end].starts_with(bom) {
                bom.len()
            } else {
                0
            };
            if self.buffer[start..end]
                .iter()
                .all(|&c| c == b' ' || c == b'\t')
            {
                self.blanks += 1;
                if self.blanks == 1 {
                    eprintln!(
                        "dscr: {}: line {} is blank; blank lines are skipped (they are not \
                         rows, but line numbers count them)",
                        self.source, self.number
                    );
                }
                continue;
            }
            return Ok(Some((self.number, &self.buffer[start..end])));
        }
    }
}

impl<R: Read> Lines<BufReader<R>> {
    /// Whether more input has arrived than has been read (without waiting for any): when not,
    /// a live stream's answers are flushed.
    pub fn pending(&self) -> bool {
        !self.reader.buffer().is_empty()
    }
}

/// A quote that opens a field and does not close on its line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnclosedQuote {
    /// Its column in the line (from 1, in bytes).
    pub column: usize,
}

impl UnclosedQuote {
    /// The message for a row of line `line`.
    pub fn message(&self, line: usize) -> String {
        format!(
            "unclosed quote (opened at column {}) on line {line}",
            self.column
        )
    }
}

/// The byte ranges of the fields of one CSV line as they stand (quotes kept), into `spans`.
/// As in RFC 4180 and the csv crate, a quote is special only at the start of a field, where
/// it opens a quoted field that ends at the next quote not doubled; a comma inside one does
/// not split. A quoted field that does not close on its line is an error: fields never span
/// lines.
pub fn split(line: &[u8], spans: &mut Vec<(usize, usize)>) -> Result<(), UnclosedQuote> {
    spans.clear();
    let mut start = 0;
    loop {
        let mut k = start;
        if line.get(k) == Some(&b'"') {
            k += 1;
            loop {
                match line[k..].iter().position(|&c| c == b'"') {
                    None => return Err(UnclosedQuote { column: start + 1 }),
                    Some(q) if line.get(k + q + 1) == Some(&b'"') => k += q + 2,
                    Some(q) => {
                        k += q + 1;
                        break;
                    }
                }
            }
        }
        match line[k..].iter().position(|&c| c == b',') {
            Some(c) => {
                spans.push((start, k + c));
                start = k + c + 1;
            }
            None => {
                spans.push((start, line.len()));
                return Ok(());
            }
        }
    }
}

/// A field's value: a quoted field without its quotes and with doubled quotes made single
/// (bytes after its closing quote kept, as the csv crate keeps them); any other field as it
/// stands.
pub fn unquote(field: &[u8]) -> Cow<'_, [u8]> {
    let Some(inner) = field.strip_prefix(b"\"") else {
        return Cow::Borrowed(field);
    };
    let mut value = Vec::with_capacity(inner.len());
    let mut k = 0;
    while let Some(&c) = inner.get(k) {
        if c == b'"' {
            if inner.get(k + 1) == Some(&b'"') {
                value.push(b'"');
                k += 2;
                continue;
            }
            value.extend_from_slice(&inner[k + 1..]);
            break;
        }
        value.push(c);
        k += 1;
    }
    Cow::Owned(value)
}

/// Whether `field` can be written back as it stands in CSV that reads as the same fields:
/// plain text without quotes, or one quoted field that ends with its closing quote.
pub fn writes_back(field: &[u8]) -> bool {
    match field.strip_prefix(b"\"") {
        None => !field.contains(&b'"'),
        Some(inner) => {
            let mut k = 0;
            while let Some(q) = inner[k..].iter().position(|&c| c == b'"') {
                if inner.get(k + q + 1) == Some(&b'"') {
                    k += q + 2;
                } else {
                    return k + q + 1 == inner.len();
                }
            }
            false
        }
    }
}

/// A field's value as text: quotes removed (see [`unquote`]).
pub fn unquote_text(field: &str) -> Cow<'_, str> {
    match unquote(field.as_bytes()) {
        Cow::Borrowed(_) => field.into(),
        Cow::Owned(value) => String::from_utf8_lossy(&value).into_owned().into(),
    }
}

/// `text` as one CSV field: quoted when it holds a comma, quote or line break.
pub fn quote(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// Where the columns of a CSV stream are, and what goes in each field of an output line:
/// the input's fields, with the added columns (and `error`) in place of any of the same name.
pub struct Layout {
    /// Fields of the header.
    pub width: usize,
    /// Field index of each needed input column.
    pub inputs: Vec<usize>,
    /// What goes in each field of an output line.
    pub slots: Vec<Slot>,
}

/// The content of one output field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Input field k, carried through.
    Input(usize),
    /// Added column j.
    Output(usize),
    /// The error message.
    Error,
}

impl Layout {
    /// The layout from the header of `lines` (which must hold the columns `choose` picks
    /// from it; `expected` names them for an input without a header), with the `added`
    /// columns and `error`; and the output's header line: the header as it came, with the
    /// names of the added columns it lacks after it.
    pub fn read(
        source: &str,
        lines: &mut Lines<impl BufRead>,
        expected: &[String],
        choose: impl FnOnce(&Header) -> Result<Vec<String>>,
        added: &[&str],
    ) -> Result<(Self, String)> {
        let header = Header::read(lines, expected)?;
        let needed = choose(&header).with_context(|| source.to_owned())?;
        let inputs = header.columns(source, &needed)?;
        let mut names = header.names.clone();
        let width = names.len();
        let mut text = header
            .fields
            .iter()
            .map(|f| quote(&String::from_utf8_lossy(f)))
            .collect::<Vec<_>>()
            .join(",");
        let mut place = |names: &mut Vec<String>, name: &str| match names
            .iter()
            .position(|n| n.eq_ignore_ascii_case(name))
        {
            Some(k) => k,
            None => {
                names.push(name.to_owned());
                text.push(',');
                text.push_str(name);
                names.len() - 1
            }
        };
        let outputs: Vec<usize> = added.iter().map(|c| place(&mut names, c)).collect();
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
        let layout = Self {
            width,
            inputs,
            slots,
        };
        Ok((layout, text))
    }
}

/// A CSV header: the column names, found case-insensitively and without the spaces around
/// them.
pub struct Header {
    /// The fields' values (quotes removed), as they stand.
    pub fields: Vec<Vec<u8>>,
    /// The names: the values trimmed, as text.
    pub names: Vec<String>,
}

impl Header {
    /// The first line of `lines` that is not blank, as a header. `needed` names the
    /// columns the command needs, for the message when the input is empty.
    pub fn read(lines: &mut Lines<impl BufRead>, needed: &[String]) -> Result<Self> {
        let source = lines.source.clone();
        let Some((line, text)) = lines
            .next_line()
            .with_context(|| format!("cannot read {source}"))?
        else {
            bail!(
                "{source} is empty: expected a CSV header row naming the columns {}",
                needed.join(",")
            );
        };
        let mut spans = Vec::new();
        if let Err(quote) = split(text, &mut spans) {
            bail!("{source}: the header has an {}", quote.message(line));
        }
        let fields: Vec<Vec<u8>> = spans
            .iter()
            .map(|&(a, b)| unquote(&text[a..b]).into_owned())
            .collect();
        let names: Vec<String> = fields
            .iter()
            .map(|f| String::from_utf8_lossy(f).trim().to_owned())
            .collect();
        if names.iter().all(String::is_empty) {
            bail!(
                "{source}: line {line}: the header names no columns; expected a CSV header \
                 row naming the columns {}",
                needed.join(",")
            );
        }
        Ok(Self { fields, names })
    }

    /// The index of column `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n.eq_ignore_ascii_case(name))
    }

    /// The indices of the `needed` columns of `source`: an error when one is missing or
    /// there more than once.
    pub fn columns(&self, source: &str, needed: &[String]) -> Result<Vec<usize>> {
        needed
            .iter()
            .map(|name| {
                let Some(k) = self.find(name) else {
                    bail!(
                        "{source} has no column `{name}` (its columns: {}); this command needs \
                         {}",
                        self.names.join(", "),
                        needed.join(", ")
                    );
                };
                if self
                    .names
                    .iter()
                    .filter(|n| n.eq_ignore_ascii_case(name))
                    .count()
                    > 1
                {
                    bail!(
                        "{source} has column `{name}` more than once; which one to use is unclear"
                    );
                }
                Ok(k)
            })
            .collect()
    }
}

/// A CSV file read row by row by a command that stops at its first bad row (a path, a
/// calibration log), each error naming the file, the row and the line.
pub struct FileRows {
    source: String,
    lines: Lines<BufReader<File>>,
    /// The file's header.
    pub header: Header,
    spans: Vec<(usize, usize)>,
    row: usize,
}

/// One row of a [`FileRows`]: its fields' values.
pub struct Row {
    source: String,
    number: usize,
    line: usize,
    fields: Vec<Vec<u8>>,
}

impl FileRows {
    /// Opens `path` (`what` it is, for messages: `path file`, `log`) and reads its header,
    /// which must have the `needed` columns.
    pub fn open(path: &Path, what: &str, needed: &[String]) -> Result<Self> {
        let source = path.display().to_string();
        let file = File::open(path).with_context(|| format!("cannot open {what} {source}"))?;
        let mut lines = Lines::new(&source, BufReader::new(file));
        let header = Header::read(&mut lines, needed)?;
        header.columns(&source, needed)?;
        Ok(Self {
            source,
            lines,
            header,
            spans: Vec::new(),
            row: 0,
        })
    }

    /// The next row; `None` at the end of the file.
    pub fn next_row(&mut self) -> Result<Option<Row>> {
        let Some((line, text)) = self
            .lines
            .next_line()
            .with_context(|| format!("cannot read {}", self.source))?
        else {
            return Ok(None);
        };
        self.row += 1;
        let split = split(text, &mut self.spans);
        let fields = self
            .spans
            .iter()
            .map(|&(a, b)| unquote(&text[a..b]).into_owned())
            .collect();
        let row = Row {
            source: self.source.clone(),
            number: self.row,
            line,
            fields,
        };
        match split {
            Ok(()) => Ok(Some(row)),
            Err(quote) => Err(row.error(quote.message(line))),
        }
    }
}

impl Row {
    /// Where it stands in the file.
    pub fn place(&self) -> Place {
        Place {
            row: self.number,
            line: self.line,
        }
    }

    /// The text of field `k` (empty when the row is shorter); `name` is its column's.
    pub fn text(&self, k: usize, name: &str) -> Result<&str> {
        let field = self.fields.get(k).map_or(&[][..], Vec::as_slice);
        std::str::from_utf8(field).map_err(|_| self.error(format!("{name} is not valid UTF-8")))
    }

    /// The number in field `k` of column `name`.
    pub fn value(&self, k: usize, name: &str) -> Result<f64> {
        crate::number::parse(name, self.text(k, name)?).map_err(|m| self.error(m))
    }

    /// `message` about this row, naming the file, the row and its line.
    pub fn error(&self, message: impl std::fmt::Display) -> anyhow::Error {
        anyhow::anyhow!(
            "{}: {}: {message}",
            self.source,
            row_at(self.number, self.line)
        )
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
        assert_eq!(unquote_text(r#""say ""hi""""#), r#"say "hi""#);
    }

    fn fields(line: &str) -> Result<Vec<String>, UnclosedQuote> {
        let mut spans = Vec::new();
        split(line.as_bytes(), &mut spans)?;
        Ok(spans
            .iter()
            .map(|&(a, b)| String::from_utf8_lossy(&unquote(&line.as_bytes()[a..b])).into_owned())
            .collect())
    }

    #[test]
    fn fields_split_at_commas_outside_quotes() {
        assert_eq!(fields("a,b,,c").unwrap(), ["a", "b", "", "c"]);
        assert_eq!(fields(r#""a,b",0,0,-2"#).unwrap(), ["a,b", "0", "0", "-2"]);
        assert_eq!(fields(r#""say ""hi""",1"#).unwrap(), [r#"say "hi""#, "1"]);
        assert_eq!(fields("").unwrap(), [""]);
        assert_eq!(fields(r#"""#).unwrap_err(), UnclosedQuote { column: 1 });
        // A quote inside a plain field is only a character, as in the csv crate.
        assert_eq!(fields(r#"ab"c,1"#).unwrap(), [r#"ab"c"#, "1"]);
        // Text after a closing quote is kept.
        assert_eq!(fields(r#""ab"c,1"#).unwrap(), ["abc", "1"]);
    }

    #[test]
    fn a_quote_that_does_not_close_names_its_column() {
        assert_eq!(
            fields(r#"r1,"0,0,-2"#).unwrap_err(),
            UnclosedQuote { column: 4 }
        );
        assert_eq!(
            fields(r#"r1,"a""b,c"#).unwrap_err().message(7),
            "unclosed quote (opened at column 4) on line 7"
        );
    }

    #[test]
    fn fields_that_write_back_as_they_stand() {
        assert!(writes_back(b"plain"));
        assert!(writes_back(br#""a,b""#));
        assert!(writes_back(br#""say ""hi""""#));
        assert!(!writes_back(br#"ab"c"#));
        assert!(!writes_back(br#""ab"c"#));
        assert!(!writes_back(br#""ab"#));
    }

    #[test]
    fn lines_are_numbered_with_the_blank_ones_and_lose_their_endings() {
        let text = "\u{feff}x,y\r\n1,2\n\n  \n3,4";
        let mut lines = Lines::new("t", text.as_bytes());
        let mut seen = Vec::new();
        while let Some((n, line)) = lines.next_line().unwrap() {
            seen.push((n, String::from_utf8_lossy(line).into_owned()));
        }
        assert_eq!(
            seen,
            [
                (1, "x,y".to_owned()),
                (2, "1,2".to_owned()),
                (5, "3,4".to_owned())
            ]
        );
    }
}
