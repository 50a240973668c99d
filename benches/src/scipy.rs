//! The SciPy side of the comparison: the JSON that `benches/python/scipy_paper_method.py
//! --json PATH` writes (the paper's method, erf a = 1000 with solve_ivp, timed per simulation).

use anyhow::{Context, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where the example looks for the JSON unless given a path.
pub fn default_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/scipy_paper_method.json")
}

/// The command that writes it (a few minutes).
pub const COMMAND: &str = "target/venv/bin/python benches/python/scipy_paper_method.py --sweep-stride 1 --repeat 3 --sweep-repeat 3 --json target/scipy_paper_method.json";

#[derive(Clone, Debug, Deserialize)]
pub struct Scipy {
    /// Every method on every Table 1 reference case.
    pub cases: Vec<CaseRun>,
    /// The Table 1 sweep with one method (absent with `--sweep-only` runs of old scripts).
    pub sweep: Option<Sweep>,
}

/// One method on one reference case.
#[derive(Clone, Debug, Deserialize)]
pub struct CaseRun {
    /// The reference case id, e.g. `tdof_k0.4_F0.6`.
    pub case: String,
    /// The method's label, e.g. `LSODA rtol 1e-6`.
    pub method: String,
    /// Time per simulation, s (the best of `--repeat` runs).
    pub time: f64,
    /// Max trajectory error and peak error against the reference, /U.
    pub max_err: f64,
    pub peak_err: f64,
}

/// SciPy's Table 1 sweep.
#[derive(Clone, Debug, Deserialize)]
pub struct Sweep {
    pub method: String,
    /// Points run.
    pub runs: usize,
    /// Each point timed as the best of this many runs.
    #[serde(default = "one")]
    pub repeat: usize,
    /// Mean time per simulation, s, overall and per k2 (keyed by k2 as Python prints it).
    pub per_sim: f64,
    pub per_k2: BTreeMap<String, f64>,
}

fn one() -> usize {
    1
}

impl Scipy {
    pub fn read(path: &Path) -> Result<Scipy> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{}: not the JSON of scipy_paper_method.py", path.display()))
    }

    /// The method labels in their first order of appearance.
    pub fn methods(&self) -> Vec<&str> {
        let mut labels: Vec<&str> = vec![];
        for c in &self.cases {
            if !labels.contains(&c.method.as_str()) {
                labels.push(&c.method);
            }
        }
        labels
    }
}

impl Sweep {
    /// The mean time per simulation (s) for stiffness ratio `k2`.
    pub fn per_sim_at(&self, k2: f64) -> Option<f64> {
        self.per_k2
            .iter()
            .find(|(k, _)| k.parse::<f64>().ok() == Some(k2))
            .map(|(_, t)| *t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_scripts_json() {
        let text = r#"{"cases": [{"case": "tdof_k0.4_F0.6", "method": "RK45 rtol 1e-3", "time": 0.01,
            "max_err": 1e-3, "peak_err": 2e-4, "nfev": 1200}], "sweep": {"method": "LSODA rtol 1e-6",
            "runs": 44, "repeat": 3, "seconds": 1.0, "wall_seconds": 1.1, "per_sim": 0.02,
            "per_k2": {"0.4": 0.01, "250.0": 0.03}, "whole_sweep_estimate": 8.0},
            "worst": {"RK45 rtol 1e-3": [1e-3, 2e-4, 0.01]}}"#;
        let s: Scipy = serde_json::from_str(text).unwrap();
        assert_eq!(s.methods(), ["RK45 rtol 1e-3"]);
        assert_eq!(s.cases[0].peak_err, 2e-4);
        let sw = s.sweep.unwrap();
        assert_eq!((sw.runs, sw.repeat), (44, 3));
        assert_eq!(sw.per_sim_at(250.0), Some(0.03));
        assert_eq!(sw.per_sim_at(2.5), None);
        let old: Scipy = serde_json::from_str(
            r#"{"cases": [], "sweep": {"method": "m", "runs": 1,
            "per_sim": 1.0, "per_k2": {}}}"#,
        )
        .unwrap();
        assert_eq!(old.sweep.unwrap().repeat, 1, "old JSONs have no repeat");
        let none: Scipy = serde_json::from_str(r#"{"cases": [], "sweep": null}"#).unwrap();
        assert!(none.sweep.is_none());
    }
}
