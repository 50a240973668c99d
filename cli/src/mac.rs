//! `isolator mac`: the Modal Assurance Criterion of the paper's eq. 5.1 between two sets of
//! mode shapes (section 5.2: measured operational deflection shapes against FE modes).
//!
//! MAC(i, j) = |φa_iᴴ φb_j|² / ((φa_iᴴ φa_i)(φb_jᴴ φb_j)): 1 for shapes that are proportional
//! (by any nonzero, also negative or complex, factor), 0 for orthogonal ones.

use crate::trajectory::{csv_header, parse_finite, push_number};
use anyhow::{bail, Context, Result};
use std::path::Path;

/// What `isolator mac --help` adds after the options.
pub const HELP: &str = "\
Input CSV: a header naming the modes, one column per mode, one row per measurement point \
(the same points, in the same order, in both files); `#` comment lines and blank lines are \
skipped. A complex shape is a pair of columns `re_NAME,im_NAME` (any order, anywhere in the \
header): it is the mode NAME, in the place of its `re_` column; every other column is a real mode.

Output: the matrix MAC(i, j) of eq. 5.1, one row per mode of --a, one column per mode of --b, \
each in [0, 1]: 1 when the two shapes are proportional (the scale and sign of a shape do not \
matter), 0 when they are orthogonal. The CSV (--csv) has the header `mode,<modes of --b>` and \
one row per mode of --a, the numbers written so that they read back exactly.";

/// A set of mode shapes: names and, per mode, its complex value at each point.
#[derive(Clone, Debug, PartialEq)]
pub struct Shapes {
    pub names: Vec<String>,
    /// `shapes[mode][point] = (re, im)`.
    pub shapes: Vec<Vec<(f64, f64)>>,
}

/// Where a mode's values are in a row: one real column, or the columns of `re_` and `im_`.
enum Source {
    Real(usize),
    Complex(usize, usize),
}

impl Shapes {
    /// Reads a mode-shape CSV (see [`HELP`]).
    pub fn read_csv(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse_csv(&text, &path.display().to_string())
    }

    /// [`Shapes::read_csv`] on the file's text; `name` only names it in messages.
    pub fn parse_csv(text: &str, name: &str) -> Result<Self> {
        let (h, lines) = csv_header(text, name, "naming the modes (one column per mode)")?;
        let (hn, header, cols) = (h.line, h.text, h.columns);
        for (i, c) in cols.iter().enumerate() {
            if c.is_empty() {
                bail!("{name}:{hn}: column {} of the header has no name", i + 1);
            }
            if cols[..i].contains(c) {
                bail!("{name}:{hn}: the column `{c}` appears twice in the header");
            }
            if c.parse::<f64>().is_ok() {
                bail!("{name}:{hn}: the first line `{header}` is not a header: `{c}` is a number, not a mode's name");
            }
        }
        let find = |c: &str| cols.iter().position(|h| *h == c);
        let (mut names, mut sources) = (vec![], vec![]);
        for (i, c) in cols.iter().enumerate() {
            if let Some(mode) = c.strip_prefix("re_") {
                if let Some(j) = find(&format!("im_{mode}")) {
                    names.push(mode.to_string());
                    sources.push(Source::Complex(i, j));
                    continue;
                }
            }
            if let Some(mode) = c.strip_prefix("im_") {
                if find(&format!("re_{mode}")).is_some() {
                    continue;
                }
            }
            names.push(c.to_string());
            sources.push(Source::Real(i));
        }
        for (i, mode) in names.iter().enumerate() {
            if names[..i].contains(mode) {
                bail!("{name}:{hn}: two modes are named `{mode}` (a column and a `re_{mode},im_{mode}` pair)");
            }
        }
        let mut shapes = vec![vec![]; names.len()];
        for (n, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != cols.len() {
                bail!(
                    "{name}:{n}: {} field(s), the header has {} columns",
                    fields.len(),
                    cols.len()
                );
            }
            let place = format!("{name}:{n}");
            let number = |i: usize| parse_finite(&place, cols[i], fields[i]);
            for (shape, source) in shapes.iter_mut().zip(&sources) {
                shape.push(match *source {
                    Source::Real(i) => (number(i)?, 0.0),
                    Source::Complex(i, j) => (number(i)?, number(j)?),
                });
            }
        }
        if shapes[0].is_empty() {
            bail!("{name}: no rows after the header: a mode shape needs its value at one or more points (one row per point)");
        }
        for (mode, shape) in names.iter().zip(&shapes) {
            if norm2(shape) == 0.0 {
                bail!(
                    "{name}: mode `{mode}` is zero at every point: its MAC is undefined (eq. 5.1 divides by its norm)"
                );
            }
        }
        Ok(Shapes { names, shapes })
    }

    /// Number of measurement points.
    pub fn points(&self) -> usize {
        self.shapes[0].len()
    }
}

/// aᴴ b.
fn dot(a: &[(f64, f64)], b: &[(f64, f64)]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(re, im), (&(ar, ai), &(br, bi))| {
        (re + ar * br + ai * bi, im + ar * bi - ai * br)
    })
}

/// aᴴ a, computed as [`dot`] does, so that the MAC of a shape with itself is exactly 1.
fn norm2(a: &[(f64, f64)]) -> f64 {
    dot(a, a).0
}

/// MAC(a, b) of eq. 5.1 for two shapes at the same points, both of nonzero norm.
pub fn mac_pair(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let (re, im) = dot(a, b);
    (re * re + im * im) / (norm2(a) * norm2(b))
}

/// The MAC matrix: `m[i][j]` = MAC(mode i of `a`, mode j of `b`). `a_name` and `b_name`
/// name the sets in the message when their numbers of points differ.
pub fn mac_matrix(a: &Shapes, b: &Shapes, a_name: &str, b_name: &str) -> Result<Vec<Vec<f64>>> {
    if a.points() != b.points() {
        bail!(
            "{a_name} has {} points (rows) and {b_name} has {}: the shapes must be given at the same points, in the same order",
            a.points(),
            b.points()
        );
    }
    Ok(a.shapes
        .iter()
        .map(|sa| b.shapes.iter().map(|sb| mac_pair(sa, sb)).collect())
        .collect())
}

/// The matrix as a table for the terminal: the modes of `a` down, those of `b` across, 4 decimals.
pub fn table(a: &Shapes, b: &Shapes, m: &[Vec<f64>]) -> String {
    let label = a.names.iter().map(|n| n.chars().count()).max().unwrap_or(0).max(4);
    let cell = b.names.iter().map(|n| n.chars().count()).max().unwrap_or(0).max(6);
    let mut s = format!("{:<label$}", "MAC");
    for n in &b.names {
        s.push_str(&format!("  {n:>cell$}"));
    }
    s.push('\n');
    for (n, row) in a.names.iter().zip(m) {
        s.push_str(&format!("{n:<label$}"));
        for v in row {
            s.push_str(&format!("  {v:>cell$.4}"));
        }
        s.push('\n');
    }
    s
}

/// The matrix as CSV: header `mode,<modes of b>`, one row per mode of `a`, numbers that read back exactly.
pub fn csv(a: &Shapes, b: &Shapes, m: &[Vec<f64>]) -> String {
    let mut s = format!("mode,{}\n", b.names.join(","));
    for (n, row) in a.names.iter().zip(m) {
        s.push_str(n);
        for &v in row {
            s.push(',');
            push_number(&mut s, v);
        }
        s.push('\n');
    }
    s
}

/// `isolator mac`: reads both sets, returns the table to print (and writes `csv_out`).
pub fn run(a_path: &Path, b_path: &Path, csv_out: Option<&Path>) -> Result<String> {
    let a = Shapes::read_csv(a_path)?;
    let b = Shapes::read_csv(b_path)?;
    let m = mac_matrix(&a, &b, &a_path.display().to_string(), &b_path.display().to_string())?;
    let mut out = format!(
        "MAC (eq. 5.1) of {} modes of {} (rows) against {} modes of {} (columns), {} points\n",
        a.names.len(),
        a_path.display(),
        b.names.len(),
        b_path.display(),
        a.points()
    );
    out.push_str(&table(&a, &b, &m));
    if let Some(path) = csv_out {
        std::fs::write(path, csv(&a, &b, &m)).with_context(|| format!("cannot write {}", path.display()))?;
        out.push_str(&format!("wrote {}\n", path.display()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_file_line_and_problem() {
        let bad = |text: &str, want: &str| {
            let e = format!("{:#}", Shapes::parse_csv(text, "a.csv").unwrap_err());
            assert!(e.contains(want), "{e:?} should contain {want:?}");
        };
        bad("", "a.csv: empty file, expected a header");
        bad("# only a comment\n\n", "a.csv: empty file");
        bad("1,2\n3,4\n", "a.csv:1: the first line `1,2` is not a header");
        bad("m1,\n1,2\n", "a.csv:1: column 2 of the header has no name");
        bad("m1,m1\n1,2\n", "a.csv:1: the column `m1` appears twice");
        bad("m1,m2\n", "a.csv: no rows after the header");
        bad("m1,m2\n1,2\n3\n", "a.csv:3: 1 field(s), the header has 2 columns");
        bad("m1,m2\n1,2\n3,x\n", "a.csv:3: m2 `x` is not a number");
        bad("m1,m2\n1,NaN\n", "a.csv:2: m2 `NaN` is not a finite number");
        bad("m1,m2\n1,inf\n", "a.csv:2: m2 `inf` is not a finite number");
        bad(
            "m1,m2\n1,0\n2,0\n",
            "a.csv: mode `m2` is zero at every point: its MAC is undefined",
        );
        bad("re_m,im_m\n0,0\n", "a.csv: mode `m` is zero at every point");
        bad("m,re_m,im_m\n1,1,0\n", "a.csv:1: two modes are named `m`");
    }

    #[test]
    fn complex_pairs_are_one_mode_and_other_columns_real() {
        let s = Shapes::parse_csv("im_b,a,re_b,im_c\n# p1\n1,2,3,4\n5,6,7,8\n", "x").unwrap();
        assert_eq!(s.names, ["a", "b", "im_c"]);
        assert_eq!(s.shapes[0], [(2.0, 0.0), (6.0, 0.0)]);
        assert_eq!(s.shapes[1], [(3.0, 1.0), (7.0, 5.0)]);
        assert_eq!(s.shapes[2], [(4.0, 0.0), (8.0, 0.0)]);
    }
}
