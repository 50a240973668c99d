//! Simulation results: one row per output time, `time` then every core output.

use anyhow::{anyhow, bail, Context, Result};
use isolator_core::OUTPUTS;
use std::io::Write;
use std::path::Path;

/// Columns: `time` followed by the names of [`OUTPUTS`].
pub fn header() -> Vec<&'static str> {
    std::iter::once("time").chain(OUTPUTS.iter().map(|o| o.name)).collect()
}

/// Number of columns of a row.
pub const COLUMNS: usize = 1 + OUTPUTS.len();

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    pub rows: Vec<[f64; COLUMNS]>,
}

impl Trajectory {
    /// Column index by name (`time` is 0).
    pub fn column(name: &str) -> Option<usize> {
        header().iter().position(|c| *c == name)
    }

    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let i = Self::column(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    pub fn last(&self, name: &str) -> Option<f64> {
        let i = Self::column(name)?;
        self.rows.last().map(|r| r[i])
    }

    /// CSV that fmpy, pandas and spreadsheets read: a header line, then values with 17
    /// significant digits (round-trip exact).
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let file = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut w = std::io::BufWriter::new(file);
        writeln!(w, "{}", header().join(","))?;
        for row in &self.rows {
            let mut line = String::with_capacity(COLUMNS * 24);
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&format_number(*v));
            }
            writeln!(w, "{line}")?;
        }
        w.flush().with_context(|| format!("cannot write {}", path.display()))
    }

    /// Reads a CSV written by [`Trajectory::write_csv`] (or any with the same header).
    pub fn read_csv(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse_csv(&text, path)
    }

    /// [`Trajectory::read_csv`] on the file's text; `path` only names it in messages.
    pub fn parse_csv(text: &str, path: &Path) -> Result<Self> {
        let mut lines = text.lines();
        let head = lines.next().ok_or_else(|| anyhow!("{}: empty", path.display()))?;
        let cols: Vec<&str> = head.split(',').map(|c| c.trim().trim_matches('"')).collect();
        let map: Vec<usize> = header()
            .iter()
            .map(|c| {
                cols.iter()
                    .position(|h| h == c)
                    .ok_or_else(|| anyhow!("{}: no column `{c}`", path.display()))
            })
            .collect::<Result<_>>()?;
        let mut t = Trajectory::default();
        for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let f: Vec<&str> = line.split(',').collect();
            let mut row = [0.0; COLUMNS];
            for (k, &i) in map.iter().enumerate() {
                let s = f.get(i).map(|s| s.trim()).unwrap_or("");
                row[k] = s
                    .parse()
                    .map_err(|_| anyhow!("{}:{}: `{s}` is not a number", path.display(), n + 2))?;
            }
            t.rows.push(row);
        }
        if t.rows.is_empty() {
            bail!("{}: no rows", path.display());
        }
        Ok(t)
    }
}

/// The header of a CSV text: its line number (from 1), the line, its column names trimmed and unquoted.
pub struct CsvHeader<'a> {
    pub line: usize,
    pub text: &'a str,
    pub columns: Vec<&'a str>,
}

/// A CSV text's header and its data lines, numbered from 1, blank and `#` comment lines left
/// out. `name` names the file and `expected` says what the header should hold, in the message
/// for a text with no header.
pub fn csv_header<'a>(
    text: &'a str,
    name: &str,
    expected: &str,
) -> Result<(CsvHeader<'a>, impl Iterator<Item = (usize, &'a str)> + 'a)> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (line, header) = lines
        .next()
        .ok_or_else(|| anyhow!("{name}: empty file, expected a header {expected}"))?;
    let columns = header.split(',').map(|c| c.trim().trim_matches('"')).collect();
    Ok((
        CsvHeader {
            line,
            text: header,
            columns,
        },
        lines,
    ))
}

/// A CSV field as a finite number; `place` (`file:line`) and `column` name it in the messages.
pub fn parse_finite(place: &str, column: &str, text: &str) -> Result<f64> {
    let v: f64 = text
        .parse()
        .map_err(|_| anyhow!("{place}: {column} `{text}` is not a number"))?;
    if !v.is_finite() {
        bail!("{place}: {column} `{text}` is not a finite number");
    }
    Ok(v)
}

/// Shortest text that reads back as the same f64 (Rust's `{:?}` round-trips), integers plain.
pub fn format_number(v: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, v);
    s
}

/// Appends [`format_number`]`(v)` to `s` without a temporary string (a large sweep writes millions).
pub fn push_number(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    let _ = if v == v.trunc() && v.abs() < 1e15 {
        write!(s, "{}", v as i64)
    } else {
        write!(s, "{v:?}")
    };
}
