//! What the examples share: their `main` (arguments in, an error on stderr and a failure
//! status out), a robot file, and a CSV log of numbers whose columns are found by name (as
//! `dscr` does).

use std::error::Error;
use std::fs;
use std::process::ExitCode;

use dscr::Robot;

/// What an example does with its command-line arguments.
pub type Run = fn(&[String]) -> Result<(), Box<dyn Error>>;

/// Runs `run` on the command-line arguments (the program name left out): success, or the
/// error on stderr and a failure status.
pub fn main_with(run: Run) -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The robot of the robot file at `path`; an error names the file.
pub fn read_robot(path: &str) -> Result<Robot, Box<dyn Error>> {
    let text = fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    Ok(Robot::from_toml_str(&text).map_err(|e| format!("{path}: {e}"))?)
}

/// The names `l1..ln` of the reading columns of a robot with `cable_count` cables.
pub fn reading_columns(cable_count: usize) -> Vec<String> {
    (1..=cable_count).map(|i| format!("l{i}")).collect()
}

/// A CSV file: a header row naming the columns, then one record per line (blank lines
/// skipped). Quoting is not supported.
pub struct Csv {
    path: String,
    /// Column names, trimmed and in lower case.
    columns: Vec<String>,
    /// Each record's line number in the file (from 1) and its fields, trimmed.
    pub records: Vec<(usize, Vec<String>)>,
}

impl Csv {
    /// Reads the file at `path`; an error names the file.
    pub fn read(path: &str) -> Result<Self, Box<dyn Error>> {
        let text = fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.trim().is_empty())
            .map(|(k, line)| (k + 1, split(line)));
        let (_, header) = lines.next().ok_or(format!("{path}: no header row"))?;
        Ok(Self {
            path: path.to_owned(),
            columns: header.iter().map(|c| c.to_lowercase()).collect(),
            records: lines.collect(),
        })
    }

    /// The positions of the columns named `names` (case and spaces around names ignored); an
    /// error names the first one missing.
    pub fn columns(&self, names: &[String]) -> Result<Vec<usize>, String> {
        names
            .iter()
            .map(|name| {
                self.columns
                    .iter()
                    .position(|c| *c == name.to_lowercase())
                    .ok_or_else(|| format!("{}: no column `{name}`", self.path))
            })
            .collect()
    }

    /// The number in `column` of the record at `line`, `None` when the field is empty; an error
    /// names the line and the column.
    pub fn number(
        &self,
        line: usize,
        fields: &[String],
        column: usize,
    ) -> Result<Option<f64>, String> {
        let name = self.columns.get(column).map_or("?", String::as_str);
        let place = format!("{}, line {line}, column {name}", self.path);
        if fields.len() != self.columns.len() {
            return Err(format!(
                "{}, line {line}: {} fields under {} columns",
                self.path,
                fields.len(),
                self.columns.len()
            ));
        }
        match fields.get(column).map(String::as_str) {
            None | Some("") => Ok(None),
            Some(field) => field
                .parse()
                .map(Some)
                .map_err(|_| format!("{place}: `{field}` is not a number")),
        }
    }

    /// The numbers in `columns` of the record at `line`, every one required.
    pub fn numbers(
        &self,
        line: usize,
        fields: &[String],
        columns: &[usize],
    ) -> Result<Vec<f64>, String> {
        columns
            .iter()
            .map(|&c| {
                self.number(line, fields, c)?.ok_or_else(|| {
                    let name = self.columns.get(c).map_or("?", String::as_str);
                    format!("{}, line {line}, column {name}: empty", self.path)
                })
            })
            .collect()
    }
}

/// The fields of one line, trimmed.
fn split(line: &str) -> Vec<String> {
    line.split(',').map(|f| f.trim().to_owned()).collect()
}
