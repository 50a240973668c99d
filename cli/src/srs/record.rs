//! The sampled acceleration record of `isolator srs --input`.

use crate::trajectory::{csv_header, parse_finite};
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;

/// How far a sample interval may differ from the record's first one, relative: 0.1 %.
pub const STEP_TOLERANCE: f64 = 1e-3;

/// A uniformly sampled acceleration record.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Time of the first sample, s.
    pub t0: f64,
    /// Sample interval, s (> 0).
    pub step: f64,
    /// Absolute acceleration samples, m/s² (at least 2).
    pub a: Vec<f64>,
}

impl Record {
    /// Reads a CSV with a header naming `time` and the acceleration column: `column`, or
    /// without one `a` (or `a_in` when there is no `a`); any order, other columns ignored, `#`
    /// comment lines and blank lines skipped.
    pub fn read_csv(path: &Path, column: Option<&str>) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse_csv(&text, &path.display().to_string(), column)
    }

    /// [`Record::read_csv`] on the file's text; `name` only names it in messages.
    pub fn parse_csv(text: &str, name: &str, column: Option<&str>) -> Result<Self> {
        let (h, lines) = csv_header(text, name, "with the columns `time,a`")?;
        let (hn, header, cols) = (h.line, h.text, h.columns);
        let find = |c: &str| cols.iter().position(|h| *h == c);
        let it = find("time").ok_or_else(|| anyhow!("{name}:{hn}: no column `time` in the header `{header}`"))?;
        let (ia, aname) = match (column, find("a"), find("a_in")) {
            (Some(c), ..) => (
                find(c).ok_or_else(|| anyhow!("{name}:{hn}: no column `{c}` (--column) in the header `{header}`"))?,
                c,
            ),
            (None, Some(i), _) => (i, "a"),
            (None, None, Some(i)) => (i, "a_in"),
            (None, None, None) => bail!("{name}:{hn}: no column `a` (nor `a_in`) in the header `{header}`"),
        };
        let (mut time, mut a, mut line_of) = (vec![], vec![], vec![]);
        for (n, line) in lines {
            let fields: Vec<&str> = line.split(',').collect();
            let number = |i: usize, col: &str| -> Result<f64> {
                parse_finite(&format!("{name}:{n}"), col, fields.get(i).map_or("", |s| s.trim()))
            };
            let (t, v) = (number(it, "time")?, number(ia, aname)?);
            if let Some(&last) = time.last() {
                if t <= last {
                    bail!("{name}:{n}: time {t} does not increase (previous {last})");
                }
            }
            time.push(t);
            a.push(v);
            line_of.push(n);
        }
        Self::uniform(name, &time, a, |k| format!("{name}:{}", line_of[k]))
    }

    /// A record from sample times, which must be uniform within [`STEP_TOLERANCE`], and
    /// values; `name` names the source and `place(k)` sample k in messages.
    pub fn uniform(name: &str, time: &[f64], a: Vec<f64>, place: impl Fn(usize) -> String) -> Result<Self> {
        let n = time.len();
        if n < 2 {
            bail!("{name}: {n} sample(s); a record needs at least 2");
        }
        let step = (time[n - 1] - time[0]) / (n - 1) as f64;
        if !(step.is_finite() && step > 0.0) {
            bail!(
                "{}: the mean sample interval {step} s is not a positive number",
                place(n - 1)
            );
        }
        let first = time[1] - time[0];
        for k in 1..n {
            let d = time[k] - time[k - 1];
            if (d - first).abs() > STEP_TOLERANCE * first {
                bail!(
                    "{}: nonuniform sampling: the interval {d:e} s before this sample differs from the first one, {first:e} s, \
                     by more than {}% (the recursive filter needs a constant step; resample the record)",
                    place(k),
                    STEP_TOLERANCE * 100.0
                );
            }
        }
        Ok(Record { t0: time[0], step, a })
    }

    /// Length of the record, s.
    pub fn duration(&self) -> f64 {
        self.step * (self.a.len() - 1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_file_line_and_problem() {
        let bad = |text: &str, want: &str| {
            let e = format!("{:#}", Record::parse_csv(text, "x.csv", None).unwrap_err());
            assert!(e.contains(want), "{e:?} should contain {want:?}");
        };
        bad("", "x.csv: empty file");
        bad("t,a\n0,1\n", "x.csv:1: no column `time`");
        bad("time,b\n0,1\n", "x.csv:1: no column `a` (nor `a_in`)");
        bad("time,a\n0,1\n1,zz\n", "x.csv:3: a `zz` is not a number");
        bad("time,a\n0,1\n1,NaN\n", "x.csv:3: a `NaN` is not a finite number");
        bad("time,a\n0,1\n1\n", "x.csv:3: a `` is not a number");
        bad("time,a\n0,1\n1,2\n1,3\n", "x.csv:4: time 1 does not increase");
        bad("time,a\n0,1\n", "x.csv: 1 sample(s)");
        bad("time,a\n0,0\n1,0\n2,0\n4,0\n", "x.csv:5: nonuniform sampling");
        bad("# c\ntime,a_in\n0,0\n1,0\n3,0\n", "x.csv:5: nonuniform sampling");
        let r = Record::parse_csv("x,a_in,time\n9,1,0\n9,2,0.5\n", "x.csv", None).unwrap();
        assert_eq!((r.t0, r.step, r.a), (0.0, 0.5, vec![1.0, 2.0]));
        let r = Record::parse_csv("time,a,b\n0,1,3\n1,2,4\n", "x.csv", Some("b")).unwrap();
        assert_eq!(r.a, [3.0, 4.0]);
        let e = format!(
            "{:#}",
            Record::parse_csv("time,a\n0,1\n", "x.csv", Some("a1")).unwrap_err()
        );
        assert!(e.contains("x.csv:1: no column `a1` (--column)"), "{e}");
    }
}
