//! Shared helpers of the integration tests: the committed reference trajectories
//! (`reference/`, made by `reference/generate.py`, an event-driven DOP853 solver).

use isolator_core::Params;
use serde::Deserialize;
use std::path::{Path, PathBuf};

pub fn reference_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference")
}

/// One case of `reference/cases.json`.
#[derive(Clone, Debug, Deserialize)]
pub struct Case {
    pub id: String,
    pub params: std::collections::BTreeMap<String, f64>,
    pub stop_time: f64,
    pub output_interval: f64,
}

/// `reference/CASE.json`: the solver's summary of a case.
#[derive(Clone, Debug, Deserialize)]
pub struct Summary {
    pub tp: f64,
    pub peak_x1: f64,
    pub peak_x2: f64,
    pub events: u32,
    pub event_times: Vec<f64>,
    pub event_kinds: Vec<String>,
    pub dissipated_energy: f64,
    pub final_mode: String,
}

/// `reference/CASE.csv` rows: time, x_base, x1, v1, x2, v2, stuck.
#[derive(Clone, Debug, Default)]
pub struct Reference {
    pub time: Vec<f64>,
    pub x_base: Vec<f64>,
    pub x1: Vec<f64>,
    pub v1: Vec<f64>,
    pub x2: Vec<f64>,
    pub v2: Vec<f64>,
    pub stuck: Vec<f64>,
}

impl Case {
    pub fn params(&self) -> Params {
        let mut p = Params::default();
        for (k, v) in &self.params {
            p.set(k, *v)
                .unwrap_or_else(|e| panic!("case {}: {k} = {v}: {e}", self.id));
        }
        p
    }

    pub fn summary(&self) -> Summary {
        let path = reference_dir().join(format!("{}.json", self.id));
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
    }

    pub fn reference(&self) -> Reference {
        let path = reference_dir().join(format!("{}.csv", self.id));
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("time,x_base,x1,v1,x2,v2,stuck"),
            "{}",
            path.display()
        );
        let mut r = Reference::default();
        for line in lines.filter(|l| !l.is_empty()) {
            let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
            r.time.push(v[0]);
            r.x_base.push(v[1]);
            r.x1.push(v[2]);
            r.v1.push(v[3]);
            r.x2.push(v[4]);
            r.v2.push(v[5]);
            r.stuck.push(v[6]);
        }
        r
    }
}

pub fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(reference_dir().join("cases.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let list = v.get("cases").cloned().unwrap_or(v);
    serde_json::from_value(list).unwrap()
}

pub fn case(id: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("no reference case {id}"))
}
