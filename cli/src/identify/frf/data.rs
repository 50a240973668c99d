//! The measured transmissibilities of `identify frf --input`.

use super::*;
use crate::trajectory::{csv_header, parse_finite};
use anyhow::{anyhow, bail, Context, Result};
use num_complex::Complex64;
use std::path::Path;

/// Measured transmissibilities.
#[derive(Clone, Debug)]
pub struct FrfData {
    /// Where they came from (for messages).
    pub name: String,
    pub frequency_hz: Vec<f64>,
    pub t1: Vec<Complex64>,
    /// Absent for configuration-1 data.
    pub t2: Option<Vec<Complex64>>,
}

impl FrfData {
    /// Reads an FRF CSV (see [`HELP`]).
    pub fn read_csv(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse_csv(&text, &path.display().to_string())
    }

    /// [`FrfData::read_csv`] on the file's text; `name` only names it in messages.
    pub fn parse_csv(text: &str, name: &str) -> Result<Self> {
        let (h, lines) = csv_header(text, name, "`frequency_hz,re_t1,im_t1,re_t2,im_t2`")?;
        let (hn, header, cols) = (h.line, h.text, h.columns);
        let find = |c: &str| cols.iter().position(|h| *h == c);
        let need = |c: &str| find(c).ok_or_else(|| anyhow!("{name}:{hn}: no column `{c}` in the header `{header}`"));
        let (f, r1, i1) = (need("frequency_hz")?, need("re_t1")?, need("im_t1")?);
        let c2 = match (find("re_t2"), find("im_t2")) {
            (Some(r), Some(i)) => Some((r, i)),
            (None, None) => None,
            (Some(_), None) => bail!("{name}:{hn}: column `re_t2` without `im_t2` in the header `{header}`"),
            (None, Some(_)) => bail!("{name}:{hn}: column `im_t2` without `re_t2` in the header `{header}`"),
        };
        let mut d = FrfData {
            name: name.to_string(),
            frequency_hz: vec![],
            t1: vec![],
            t2: c2.map(|_| vec![]),
        };
        for (n, line) in lines {
            let fields: Vec<&str> = line.split(',').collect();
            let place = format!("{name}:{n}");
            let number = |i: usize| parse_finite(&place, cols[i], fields.get(i).map_or("", |s| s.trim()));
            let fr = number(f)?;
            if fr < 0.0 {
                bail!("{name}:{n}: frequency_hz {fr} is negative");
            }
            if let Some(&last) = d.frequency_hz.last() {
                if fr <= last {
                    bail!("{name}:{n}: frequency_hz {fr} does not increase (previous {last})");
                }
            }
            d.frequency_hz.push(fr);
            d.t1.push(Complex64::new(number(r1)?, number(i1)?));
            if let (Some((r, i)), Some(t2)) = (c2, d.t2.as_mut()) {
                t2.push(Complex64::new(number(r)?, number(i)?));
            }
        }
        Ok(d)
    }

    /// Two channels (configuration 2)?
    pub fn two(&self) -> bool {
        self.t2.is_some()
    }

    /// The parameters of the model these data fit.
    pub fn parameters(&self) -> &'static [usize] {
        if self.two() {
            &[M1, M2, K1, K2, ETA1, ETA2]
        } else {
            &SINGLE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_file_line_and_problem() {
        let h = "frequency_hz,re_t1,im_t1,re_t2,im_t2\n";
        let cases = [
            ("frequency_hz,re_t1\n1,1\n", "x.csv:1: no column `im_t1`"),
            (
                "frequency_hz,re_t1,im_t1,re_t2\n1,1,0,1\n",
                "x.csv:1: column `re_t2` without `im_t2`",
            ),
            (
                &format!("{h}1,1,0,1,0\n1,1,0,1,0\n"),
                "x.csv:3: frequency_hz 1 does not increase (previous 1)",
            ),
            (
                &format!("{h}1,1,0,1,0\n2,NaN,0,1,0\n"),
                "x.csv:3: re_t1 `NaN` is not a finite number",
            ),
            (&format!("{h}1,1,0,1\n"), "x.csv:2: im_t2 `` is not a number"),
            ("", "x.csv: empty file"),
        ];
        for (text, want) in cases {
            let e = FrfData::parse_csv(text, "x.csv").unwrap_err().to_string();
            assert!(e.starts_with(want), "{e}");
        }
        let d = FrfData::parse_csv(&format!("{h}1,1,0,1,0\n2,1,0,1,0\n"), "x.csv").unwrap();
        let e = fit(&d, &[]).unwrap_err().to_string();
        assert!(e.contains("2 frequency point(s), fewer than the 5 parameters"), "{e}");
        assert!(parse_fixes(&["mass=1".into()], true)
            .unwrap_err()
            .to_string()
            .contains("unknown parameter `mass`"));
        assert!(parse_fixes(&["k2=1".into()], false)
            .unwrap_err()
            .to_string()
            .contains("configuration-1"));
        assert!(parse_fixes(&["k2=-1".into()], true)
            .unwrap_err()
            .to_string()
            .contains("positive"));
    }
}
