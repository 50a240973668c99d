//! What to simulate: parameters by their shared names, the time grid and an optional
//! external base-acceleration signal.

use crate::units::{parse_quantity, Quantity};
use anyhow::{anyhow, bail, Context, Result};
use isolator_core::{param_index, Excitation, ParamKind, Params, Work, MAX_WORK_PER_CALL, PARAMETERS};
use std::path::Path;

/// Most work units (internal steps; see `isolator_core::work`) one `simulate` run may take:
/// about a minute of event-free steps on a desktop, more with frequent transitions.
pub const MAX_WORK_PER_RUN: f64 = 2.0e9;

/// A base-acceleration signal a_in(t), m/s², linear between samples and held after the last.
#[derive(Clone, Debug, PartialEq)]
pub struct InputSignal {
    pub time: Vec<f64>,
    pub a_in: Vec<f64>,
}

impl InputSignal {
    /// Reads a CSV with a header naming the columns `time` (s) and `a_in` (m/s²), or `time`
    /// and `u` (the base displacement, m; [`InputSignal::parse_csv`]). Other columns are
    /// ignored, in any order; `#` comment lines allowed.
    pub fn read_csv(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("cannot read input file {}", path.display()))?;
        Self::parse_csv(&text, path)
    }

    /// [`InputSignal::read_csv`] on the file's text; `path` only names it in messages. With an
    /// `a_in` column that is the signal (a `u` beside it is ignored). With only `u`, the signal
    /// is the displacement's acceleration ([`crate::spline`]): the record must start at time 0,
    /// where the model's base is at rest, and is taken relative to its first sample.
    pub fn parse_csv(text: &str, path: &Path) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
        let (_, header) = lines.next().ok_or_else(|| {
            anyhow!(
                "{}: empty file, expected a header `time,a_in` or `time,u`",
                path.display()
            )
        })?;
        let cols: Vec<&str> = header.split(',').map(|c| c.trim().trim_matches('"')).collect();
        let find = |name: &str| cols.iter().position(|c| *c == name);
        let missing = |name: &str| {
            anyhow!(
                "{}: no column `{name}` in the header `{header}` (expected `time,a_in` or `time,u`)",
                path.display()
            )
        };
        let it = find("time").ok_or_else(|| missing("time"))?;
        let (iv, name) = match (find("a_in"), find("u")) {
            (Some(i), _) => (i, "a_in"),
            (None, Some(i)) => (i, "u"),
            (None, None) => return Err(missing("a_in")),
        };
        let (time, values) = read_columns(lines, it, iv, name, path)?;
        if name == "a_in" {
            return Ok(InputSignal { time, a_in: values });
        }
        if time[0] != 0.0 {
            bail!(
                "{}: the displacement record starts at time {} s; it must start at 0, where the model's base is at rest (shift its times)",
                path.display(),
                time[0]
            );
        }
        let u: Vec<f64> = values.iter().map(|u| u - values[0]).collect();
        let a_in =
            crate::spline::acceleration_of_displacement(&time, &u).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        // As for a_in records: `at` interpolates with the changes, so each must be a number.
        if let Some(w) = a_in.windows(2).position(|w| !(w[1] - w[0]).is_finite()) {
            bail!(
                "{}: the acceleration of the displacement changes beyond the number range near time {} s",
                path.display(),
                time[w]
            );
        }
        Ok(InputSignal { time, a_in })
    }

    /// a_in at time t (linear between samples, held outside them).
    pub fn at(&self, t: f64) -> f64 {
        let i = self.time.partition_point(|&s| s <= t);
        if i == 0 {
            return self.a_in[0];
        }
        if i == self.time.len() {
            return self.a_in[i - 1];
        }
        let (t0, t1) = (self.time[i - 1], self.time[i]);
        let w = (t - t0) / (t1 - t0);
        self.a_in[i - 1] + w * (self.a_in[i] - self.a_in[i - 1])
    }

    /// Sample times strictly inside (t0, t1): where the signal's slope changes.
    pub fn breakpoints(&self, t0: f64, t1: f64) -> impl Iterator<Item = f64> + '_ {
        let i = self.time.partition_point(|&s| s <= t0);
        self.time[i..].iter().copied().take_while(move |&s| s < t1)
    }
}

/// The `time` column (index `it`) and the column `name` (index `iv`) of the data lines: finite
/// numbers, time increasing, and no two consecutive samples whose interval or change is not
/// finite (`InputSignal::at` interpolates with them: fuzzing found 0,-1.7e308 then
/// 5e-324,1.7e308 giving NaN at t = 0). At least one sample.
fn read_columns<'a>(
    lines: impl Iterator<Item = (usize, &'a str)>,
    it: usize,
    iv: usize,
    name: &str,
    path: &Path,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let (mut time, mut values): (Vec<f64>, Vec<f64>) = (vec![], vec![]);
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let get = |i: usize, name: &str| -> Result<f64> {
            let s = fields.get(i).map(|s| s.trim()).unwrap_or("");
            let v: f64 = s
                .parse()
                .map_err(|_| anyhow!("{}:{}: {name} `{s}` is not a number", path.display(), n + 1))?;
            if !v.is_finite() {
                bail!("{}:{}: {name} `{s}` is not finite", path.display(), n + 1);
            }
            Ok(v)
        };
        let (t, v) = (get(it, "time")?, get(iv, name)?);
        if let (Some(&last), Some(&v_last)) = (time.last(), values.last()) {
            if t <= last {
                bail!(
                    "{}:{}: time {t} does not increase (previous {last})",
                    path.display(),
                    n + 1
                );
            }
            if !(t - last).is_finite() {
                bail!(
                    "{}:{}: time {t:?} is too far from the previous {last:?} (the interval is not finite)",
                    path.display(),
                    n + 1
                );
            }
            if !(v - v_last).is_finite() {
                bail!(
                    "{}:{}: {name} {v:?} is too far from the previous {v_last:?} (the change is not finite)",
                    path.display(),
                    n + 1
                );
            }
        }
        time.push(t);
        values.push(v);
    }
    if time.is_empty() {
        bail!("{}: no samples after the header", path.display());
    }
    Ok((time, values))
}

/// A complete simulation request.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub params: Params,
    /// End time, s (≥ 0).
    pub stop_time: f64,
    /// Spacing of the output rows, s (> 0).
    pub output_interval: f64,
    pub input: Option<InputSignal>,
}

/// Applies `NAME=VALUE` assignments (the shared parameter names) to `params`.
pub fn apply_sets(params: &mut Params, sets: &[String]) -> Result<()> {
    for s in sets {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| anyhow!("--set `{s}`: expected NAME=VALUE, for example --set F=3.1"))?;
        let i = param_by_name(name.trim(), &format!("--set {s}"))?;
        let v = read_value(i, value).with_context(|| format!("--set {s}"))?;
        params.set_index(i, v.si).map_err(|e| anyhow!("--set {s}: {e}"))?;
        if v.had_unit {
            let p = &PARAMETERS[i];
            eprintln!("--set {s}: {} = {} {}", p.name, v.si, p.unit);
        }
    }
    Ok(())
}

/// The index into [`PARAMETERS`] of the parameter `name`; the error names the `option` it came
/// from (e.g. `--set F=3.1`) and lists the known names.
pub fn param_by_name(name: &str, option: &str) -> Result<usize> {
    param_index(name).ok_or_else(|| {
        let known: Vec<&str> = PARAMETERS.iter().map(|p| p.name).collect();
        anyhow!(
            "{option}: unknown parameter `{name}`; known parameters: {}",
            known.join(", ")
        )
    })
}

/// The value of parameter `i` in SI units, written as a number, a number with a unit of the
/// parameter's kind (`11ms`, see [`crate::units`]), or for an enumeration also as its option
/// name (`--set friction_law=Erf`); surrounding blanks are ignored. Not checked for range or
/// finiteness (the callers do, each with its own message).
pub fn parse_value(i: usize, value: &str) -> Result<f64> {
    Ok(read_value(i, value)?.si)
}

/// [`parse_value`], telling whether a unit was written.
fn read_value(i: usize, value: &str) -> Result<Quantity> {
    let value = value.trim();
    if let ParamKind::Enumeration(opts) = PARAMETERS[i].kind {
        if let Some((v, _, _)) = opts.iter().find(|(_, n, _)| n.eq_ignore_ascii_case(value)) {
            return Ok(Quantity {
                si: *v as f64,
                had_unit: false,
            });
        }
    }
    parse_quantity(value, PARAMETERS[i].unit)
}

impl Scenario {
    /// Builds and checks a scenario; every message names the option or parameter at fault.
    /// Without a stop time the run ends with the pulse; without an interval it has 1000 steps.
    pub fn new(
        sets: &[String],
        stop_time: Option<f64>,
        output_interval: Option<f64>,
        input: Option<&Path>,
    ) -> Result<Self> {
        let mut params = Params::default();
        apply_sets(&mut params, sets)?;
        params.validate()?;
        // The same rule `check` applies, asked first so that a misplaced --input is named
        // before its file is read and a missing one before the stop time is asked for.
        Self::check_input(params.excitation, input.is_some())?;
        let input = input.map(InputSignal::read_csv).transpose()?;
        let stop_time = match (stop_time, params.excitation) {
            (Some(t), _) => t,
            (None, Excitation::VersedSine) => params.effective_pulse_duration(),
            (None, Excitation::External) => {
                bail!("--stop-time is needed with excitation = 0 (there is no pulse to end with)")
            }
        };
        let output_interval = output_interval.unwrap_or(stop_time / 1000.0);
        let sc = Scenario {
            params,
            stop_time,
            output_interval,
            input,
        };
        sc.check()?;
        Ok(sc)
    }

    pub fn check(&self) -> Result<()> {
        if !(self.stop_time.is_finite() && self.stop_time >= 0.0) {
            bail!(
                "--stop-time must be a finite number of seconds >= 0 (got {})",
                self.stop_time
            );
        }
        if !(self.output_interval.is_finite() && self.output_interval > 0.0) {
            bail!(
                "--output-interval must be a finite number of seconds > 0 (got {})",
                self.output_interval
            );
        }
        if self.stop_time / self.output_interval > 1e8 {
            bail!("--stop-time / --output-interval gives more than 1e8 rows; choose a larger interval");
        }
        self.check_work()?;
        Self::check_input(self.params.excitation, self.input.is_some())
    }

    /// Refuses, before any backend starts, a run whose work (see `isolator_core::work`) exceeds
    /// the core's limit per output interval or [`MAX_WORK_PER_RUN`] in all.
    fn check_work(&self) -> Result<()> {
        let interval = self.output_interval;
        let work = Work::of(&self.params, interval).map_err(|e| anyhow!("--output-interval {interval} s: {e}"))?;
        work.within(MAX_WORK_PER_CALL)
            .map_err(|e| anyhow!("--output-interval {interval} s: {e}"))?;
        let run = work.of_run(self.stop_time);
        if run > MAX_WORK_PER_RUN {
            bail!(
                "--stop-time {} s: the run takes {run:.3e} work units, more than the limit of {MAX_WORK_PER_RUN:e} per run \
                 (about a minute); {work}. Shorten the run or make the system slower",
                self.stop_time
            );
        }
        Ok(())
    }

    /// External excitation needs an input signal; the internal pulse refuses one.
    fn check_input(excitation: Excitation, has_input: bool) -> Result<()> {
        match (excitation, has_input) {
            (Excitation::External, false) => {
                bail!("excitation = 0 (external base acceleration) needs --input PATH.csv with columns time,a_in")
            }
            (Excitation::VersedSine, true) => {
                bail!("--input was given but excitation = 1 (internal pulse) ignores it; add --set excitation=0")
            }
            _ => Ok(()),
        }
    }

    /// Output times 0, H, 2H, … up to and including the stop time.
    pub fn output_times(&self) -> Vec<f64> {
        let n = (self.stop_time / self.output_interval - 1e-9).ceil().max(0.0) as usize;
        (0..=n)
            .map(|k| (k as f64 * self.output_interval).min(self.stop_time))
            .collect()
    }

    /// Base acceleration a_in at time t for external excitation (0 for the pulse).
    pub fn a_in(&self, t: f64) -> f64 {
        self.input.as_ref().map_or(0.0, |s| s.at(t))
    }
}
