//! Parameter grids: `--sweep NAME=START:STOP:STEP` or `--sweep NAME=v1,v2,...` axes, their
//! cartesian product in row-major order (the first axis varies slowest) and `--shard I/N`.

use crate::scenario::{apply_sets, param_by_name, parse_value};
use anyhow::{anyhow, bail, Context, Result};
use isolator_core::{Params, PARAMETERS};

/// Largest number of points a grid may have.
pub const MAX_POINTS: usize = 100_000_000;

/// One swept parameter and its values (SI units of the parameter).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub name: String,
    /// Index into [`PARAMETERS`].
    pub index: usize,
    pub values: Vec<f64>,
}

/// Rounds a computed grid value to 12 significant digits, so `0:1:0.1` gives 0.3, not
/// 0.30000000000000004.
fn tidy(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// Number of values of the range `start:stop:step` (`stop` included when it is on the grid,
/// to 1e-12 relative), as f64 so that a huge count can be refused before it is allocated.
fn range_len(start: f64, stop: f64, step: f64) -> f64 {
    ((stop - start) / step * (1.0 + 1e-12) + 1e-9).floor() + 1.0
}

/// The values start, start + step, … up to stop (inclusive when on the grid), each tidied to
/// 12 significant digits: what `--sweep NAME=START:STOP:STEP` sweeps. Needs step > 0 and
/// start <= stop.
pub fn range(start: f64, stop: f64, step: f64) -> Vec<f64> {
    let n = range_len(start, stop, step) as usize;
    (0..n).map(|i| tidy(start + i as f64 * step)).collect()
}

/// One finite value of parameter `param` from a `--sweep` spec (`what`: START, STOP, STEP or
/// value, for the message).
fn number(param: usize, s: &str, what: &str, spec: &str) -> Result<f64> {
    let v = parse_value(param, s).map_err(|e| anyhow!("--sweep {spec}: {what} {e}"))?;
    if !v.is_finite() {
        bail!("--sweep {spec}: {what} `{}` is not finite", s.trim());
    }
    Ok(v)
}

/// Parses `NAME=START:STOP:STEP` (inclusive of STOP when it falls on the grid, STEP > 0,
/// START <= STOP) or `NAME=v1,v2,...`.
pub fn parse_axis(spec: &str) -> Result<Axis> {
    parse_axis_within(spec, MAX_POINTS)
}

/// [`parse_axis`] of an axis that may have at most `max` values: a range with more is refused
/// before its values are made (a sidecar's sweeps are read within the points it claims).
pub fn parse_axis_within(spec: &str, max: usize) -> Result<Axis> {
    let (name, rest) = spec
        .split_once('=')
        .ok_or_else(|| anyhow!("--sweep `{spec}`: expected NAME=START:STOP:STEP or NAME=v1,v2,..."))?;
    let name = name.trim();
    let index = param_by_name(name, &format!("--sweep {spec}"))?;
    let rest = rest.trim();
    let values = if rest.contains(':') {
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            bail!("--sweep {spec}: a range is START:STOP:STEP (three numbers), got `{rest}`");
        }
        let start = number(index, parts[0], "START", spec)?;
        let stop = number(index, parts[1], "STOP", spec)?;
        let step = number(index, parts[2], "STEP", spec)?;
        if step <= 0.0 {
            bail!("--sweep {spec}: bad range, STEP must be > 0 (got {step})");
        }
        if stop < start {
            bail!("--sweep {spec}: bad range, STOP {stop} is below START {start}");
        }
        let n = range_len(start, stop, step);
        if n > max as f64 {
            bail!("--sweep {spec}: the range has {n} points, more than {max}");
        }
        range(start, stop, step)
    } else {
        rest.split(',')
            .map(|s| number(index, s, "value", spec))
            .collect::<Result<Vec<f64>>>()?
    };
    if values.is_empty() {
        bail!("--sweep {spec}: no values");
    }
    if values.len() > max {
        bail!("--sweep {spec}: {} values, more than {max}", values.len());
    }
    // Each value must be acceptable on its own (ranges across parameters are checked per run).
    let mut p = Params::default();
    for &v in &values {
        p.set_index(index, v).map_err(|e| anyhow!("--sweep {spec}: {e}"))?;
    }
    Ok(Axis {
        name: name.to_string(),
        index,
        values,
    })
}

/// `--shard I/N`: the I-th (1-based) of N contiguous slices of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `I/N` with 1 <= I <= N.
    pub fn parse(s: &str) -> Result<Shard> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| anyhow!("--shard `{s}`: expected I/N, for example --shard 2/8"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{s}`: I `{i}` is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{s}`: N `{n}` is not a whole number"))?;
        if n == 0 {
            bail!("--shard `{s}`: bad shard, N must be >= 1");
        }
        if i == 0 || i > n {
            bail!("--shard `{s}`: bad shard, I must be between 1 and N = {n} (shards count from 1)");
        }
        Ok(Shard { index: i, count: n })
    }

    /// Grid indices [start, end) of this shard for a grid of `len` points.
    pub fn range(&self, len: usize) -> (usize, usize) {
        let at = |k: usize| (k as u128 * len as u128 / self.count as u128) as usize;
        (at(self.index - 1), at(self.index))
    }
}

/// A cartesian grid of parameter sets around a base set.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The `--set` words, as given.
    pub sets: Vec<String>,
    pub base: Params,
    pub axes: Vec<Axis>,
}

impl Grid {
    /// The base parameters from `--set` words, and the axes from `--sweep` specs.
    pub fn new(sets: &[String], sweeps: &[String]) -> Result<Grid> {
        let mut base = Params::default();
        apply_sets(&mut base, sets)?;
        if sweeps.is_empty() {
            bail!("--sweep is required: give at least one NAME=START:STOP:STEP or NAME=v1,v2,...");
        }
        let axes = sweeps.iter().map(|s| parse_axis(s)).collect::<Result<Vec<_>>>()?;
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.index == a.index) {
                bail!("--sweep: parameter `{}` is swept twice", a.name);
            }
        }
        let g = Grid {
            sets: sets.to_vec(),
            base,
            axes,
        };
        let total = g.axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
        match total {
            Some(n) if n <= MAX_POINTS => Ok(g),
            _ => bail!("--sweep: the grid has more than {MAX_POINTS} points"),
        }
    }

    /// The grid of one axis, parameter `index` (into [`PARAMETERS`]) taking `values` in
    /// order, around `base` (no `--set` words: the base is given whole). The values are used
    /// as they are (not checked: each point is checked when it runs, by [`Grid::params`]).
    pub fn single_axis(base: &Params, index: usize, values: Vec<f64>) -> Grid {
        Grid {
            sets: vec![],
            base: *base,
            axes: vec![Axis {
                name: PARAMETERS[index].name.to_string(),
                index,
                values,
            }],
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis values of point `k` (row-major: the last axis varies fastest).
    pub fn point(&self, mut k: usize) -> Vec<f64> {
        let mut v = vec![0.0; self.axes.len()];
        for (i, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len();
            v[i] = a.values[k % n];
            k /= n;
        }
        v
    }

    /// The full parameter set of point `k`, checked.
    pub fn params(&self, k: usize) -> Result<Params> {
        let mut p = self.base;
        let v = self.point(k);
        for (a, x) in self.axes.iter().zip(&v) {
            p.set_index(a.index, *x)?;
        }
        p.validate()
            .with_context(|| format!("grid point {k} ({})", self.describe_point(k)))?;
        Ok(p)
    }

    /// `NAME=VALUE` words of point `k`.
    pub fn describe_point(&self, k: usize) -> String {
        self.axes
            .iter()
            .zip(self.point(k))
            .map(|(a, v)| format!("{}={v}", a.name))
            .collect::<Vec<_>>()
            .join(" ")
    }
}
