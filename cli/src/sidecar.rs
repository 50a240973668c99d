//! The provenance of a sweep CSV, kept in a JSON file beside it: `table1.csv` → `table1.csv.json`.
//!
//! The CSV itself is a header line and rows, nothing else: a description line before the header
//! made pandas take the description for the header (a 405 × 4 frame of comment pieces), fmpy's
//! `read_csv` fail, and spreadsheets show it as data. The sidecar's name is the CSV's plus
//! `.json`, so it says which file it describes, lists beside it, and a `*.csv` glob never picks it
//! up; JSON because every tool reads it (Python's `json`, jq) and serde_json writes and checks it
//! here. `isolator merge` reads it to refuse shards that are not of one grid and one version.

use crate::grid::{parse_axis, parse_axis_within, Grid, Shard, MAX_POINTS};
use anyhow::{anyhow, bail, Result};
use isolator_core::PARAMETERS;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `format` field: tells our sidecar from any other JSON file.
pub const FORMAT: &str = "isolator sweep";
/// The layout of the fields below; a reader refuses layouts it does not know.
pub const FORMAT_VERSION: u32 = 1;

/// What a sweep CSV holds and how it was made.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Provenance {
    pub format: String,
    pub format_version: u32,
    /// The version of the `isolator` that ran the simulations.
    pub isolator_version: String,
    /// The `--set` words, as given.
    pub sets: Vec<String>,
    /// The `--sweep` specs, as given (the first varies slowest).
    pub sweeps: Vec<String>,
    /// `--stop-time`, s; none: each run ends with its pulse.
    pub stop_time: Option<f64>,
    /// Every parameter that is not swept (defaults with the `--set` values), SI units: what a
    /// reader needs without knowing this version's defaults.
    pub fixed_parameters: BTreeMap<String, f64>,
    /// Points of the whole grid.
    pub points: usize,
    /// Which slice of the grid the CSV holds (1/1: all of it).
    pub shard: Shard,
    /// The CSV's header, column by column.
    pub columns: Vec<String>,
}

/// The sidecar's path: the CSV's path with `.json` appended.
pub fn path_for(csv: &Path) -> PathBuf {
    let mut p = csv.as_os_str().to_owned();
    p.push(".json");
    PathBuf::from(p)
}

impl Provenance {
    /// The provenance of shard `shard` of `grid`, whose CSV has the header `columns`.
    pub fn new(grid: &Grid, sweeps: &[String], stop_time: Option<f64>, shard: Shard, columns: Vec<String>) -> Self {
        let fixed_parameters = PARAMETERS
            .iter()
            .enumerate()
            .filter(|(i, _)| !grid.axes.iter().any(|a| a.index == *i))
            .filter_map(|(i, p)| Some((p.name.to_string(), grid.base.get_index(i)?)))
            .collect();
        Provenance {
            format: FORMAT.to_string(),
            format_version: FORMAT_VERSION,
            isolator_version: env!("CARGO_PKG_VERSION").to_string(),
            sets: grid.sets.iter().map(|s| s.trim().to_string()).collect(),
            sweeps: sweeps.iter().map(|s| s.trim().to_string()).collect(),
            stop_time,
            fixed_parameters,
            points: grid.len(),
            shard,
            columns,
        }
    }

    /// The grid as command-line words, e.g. `--set m2=0.1 --sweep F=0:10:0.1`.
    pub fn command(&self) -> String {
        let sets = self.sets.iter().map(|s| format!("--set {s}"));
        let sweeps = self.sweeps.iter().map(|s| format!("--sweep {s}"));
        let stop = self.stop_time.map(|t| format!("--stop-time {t}"));
        sets.chain(sweeps).chain(stop).collect::<Vec<_>>().join(" ")
    }

    /// Writes the sidecar of `csv`.
    pub fn write(&self, csv: &Path) -> Result<()> {
        let path = path_for(csv);
        let mut text = serde_json::to_string_pretty(self)?;
        text.push('\n');
        std::fs::write(&path, text).map_err(|e| anyhow!("cannot write {}: {e}", path.display()))
    }

    /// Reads and checks the sidecar of `csv` on its own (not yet against the CSV).
    pub fn read(csv: &Path) -> Result<Provenance> {
        let path = path_for(csv);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            anyhow!(
                "cannot read {} ({e}): `isolator sweep` writes this provenance file beside {}, and merge needs it to check that the shards fit together",
                path.display(),
                csv.display()
            )
        })?;
        Self::parse(&text, csv)
    }

    /// [`Provenance::read`] on the sidecar's text; `csv` only names the files in messages.
    pub fn parse(text: &str, csv: &Path) -> Result<Provenance> {
        let path = path_for(csv);
        let p = parse(text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        p.check().map_err(|e| anyhow!("{}: {e}", path.display()))?;
        Ok(p)
    }

    /// What the fields say must hold among themselves.
    fn check(&self) -> Result<()> {
        let s = self.shard;
        if s.count == 0 || s.index == 0 || s.index > s.count {
            bail!("bad shard {}/{} (I must be between 1 and N)", s.index, s.count);
        }
        if self.points > MAX_POINTS {
            bail!(
                "says points = {}, more than a grid may have ({MAX_POINTS})",
                self.points
            );
        }
        // Each axis within what the claimed points leave it, so that a sidecar whose sweeps
        // make a larger grid is refused before their values are made: three axes of 1e8
        // values (found while writing the CSV fuzz target) took 2.4 GB and minutes, and then
        // overflowed the product.
        let mut points = 1usize;
        for spec in &self.sweeps {
            let axis = parse_axis_within(spec, self.points / points).map_err(|e| {
                anyhow!(
                    "says points = {} but its sweeps `{}` make more ({e})",
                    self.points,
                    self.sweeps.join(" ")
                )
            })?;
            points *= axis.values.len();
        }
        if points != self.points {
            bail!(
                "says points = {} but its sweeps `{}` make {points} points",
                self.points,
                self.sweeps.join(" ")
            );
        }
        Ok(())
    }

    /// The swept axes as (name, values), from the specs as `isolator sweep` parses them.
    fn axes(&self) -> Result<Vec<(String, Vec<f64>)>> {
        self.sweeps
            .iter()
            .map(|s| parse_axis(s).map(|a| (a.name, a.values)))
            .collect()
    }

    /// The first way in which `other` is not of the same grid as `self`, in words that name
    /// `a` for `self` and `b` for `other`; none when the grids are the same.
    pub fn grid_difference(&self, other: &Provenance, a: &str, b: &str) -> Result<Option<String>> {
        for name in PARAMETERS.iter().map(|p| p.name) {
            let (x, y) = (self.fixed_parameters.get(name), other.fixed_parameters.get(name));
            if x != y {
                return Ok(Some(format!(
                    "parameter `{name}` is {} in {a} but {} in {b}",
                    shown(x),
                    shown(y)
                )));
            }
        }
        let (xs, ys) = (self.axes()?, other.axes()?);
        let names = |v: &[(String, Vec<f64>)]| v.iter().map(|a| a.0.clone()).collect::<Vec<_>>().join(", ");
        if names(&xs) != names(&ys) {
            return Ok(Some(format!("{a} sweeps {} but {b} sweeps {}", names(&xs), names(&ys))));
        }
        if let Some(i) = (0..xs.len()).find(|&i| xs[i].1 != ys[i].1) {
            return Ok(Some(format!(
                "the `{}` axis is `{}` ({}) in {a} but `{}` ({}) in {b}",
                xs[i].0,
                self.sweeps[i],
                span(&xs[i].1),
                other.sweeps[i],
                span(&ys[i].1)
            )));
        }
        if self.stop_time != other.stop_time {
            return Ok(Some(format!(
                "the stop time is {} in {a} but {} in {b}",
                stop(self.stop_time),
                stop(other.stop_time)
            )));
        }
        Ok(None)
    }
}

/// Parses a sidecar, telling a file that is not one from one of a layout we do not know.
fn parse(text: &str) -> Result<Provenance> {
    let v: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| anyhow!("not JSON ({e}); expected the provenance `isolator sweep` writes"))?;
    match v.get("format").and_then(|f| f.as_str()) {
        Some(FORMAT) => {}
        other => bail!("not an isolator sweep provenance file (format is {other:?}, expected {FORMAT:?})"),
    }
    let version = v.get("format_version").and_then(|f| f.as_u64());
    if version != Some(u64::from(FORMAT_VERSION)) {
        bail!(
            "provenance format_version {version:?}, but this isolator ({}) reads version {FORMAT_VERSION}",
            env!("CARGO_PKG_VERSION")
        );
    }
    serde_json::from_value(v).map_err(|e| anyhow!("bad provenance: {e}"))
}

fn shown(v: Option<&f64>) -> String {
    v.map_or("swept".to_string(), |v| v.to_string())
}

fn span(v: &[f64]) -> String {
    match v {
        [] => "no values".to_string(),
        [x] => format!("the one value {x}"),
        [x, .., y] => format!("{} values from {x} to {y}", v.len()),
    }
}

fn stop(t: Option<f64>) -> String {
    t.map_or("the end of the pulse".to_string(), |t| format!("{t} s"))
}
