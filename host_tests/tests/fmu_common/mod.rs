//! Shared by the FMU tests: where the built FMU and the venv's Python are, and the native
//! reference on the same communication grid.
#![allow(dead_code)]

pub mod harness;
pub mod jacobian;

use fmu_description::paths::{self, Fmi};
use isolator_core::{Params, Simulator};
use std::path::PathBuf;

/// The FMU under test for `fmi`: [`paths::fmu`] ($ISOLATOR_FMU / $ISOLATOR_FMU3, else what
/// `cargo xtask fmu` writes); fails with the fix when it is missing.
fn existing_fmu(fmi: Fmi) -> PathBuf {
    let p = paths::fmu(fmi);
    assert!(
        p.exists(),
        "{} does not exist: run `cargo xtask fmu` first (or set {})",
        p.display(),
        fmi.env_var()
    );
    p
}

/// The FMI 2.0 FMU under test.
pub fn fmu() -> PathBuf {
    existing_fmu(Fmi::V2)
}

/// The FMI 3.0 FMU under test.
pub fn fmu3() -> PathBuf {
    existing_fmu(Fmi::V3)
}

/// The shared library inside the FMI 3.0 FMU (binaries/x86_64-linux), extracted to `dir`.
pub fn extract_so3(dir: &std::path::Path) -> PathBuf {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu3()).unwrap()).unwrap();
    let mut entry = zip.by_name("binaries/x86_64-linux/friction_isolator.so").unwrap();
    let so = dir.join("friction_isolator.so");
    std::io::copy(&mut entry, &mut std::fs::File::create(&so).unwrap()).unwrap();
    so
}

/// Native transition times over `times` (the communication grid): the core's
/// `advance_until_event` looped to each communication point, as an FMI 3.0 importer with early
/// return steps the FMU. Returns (event times, each with whether it ended a step early, i.e.
/// it is not at a communication point; rows at the communication points).
pub fn native_events(p: &Params, times: &[f64]) -> (Vec<(f64, bool)>, Vec<Vec<f64>>) {
    let mut sim = Simulator::<f64>::new(p, times[1] - times[0]).unwrap();
    let row = |sim: &Simulator<f64>, t: f64| {
        let mut r = vec![t];
        r.extend(sim.outputs().to_array());
        r
    };
    let mut rows = vec![row(&sim, 0.0)];
    let mut events = vec![];
    let mut t = times[0];
    for &t1 in &times[1..] {
        loop {
            let adv = sim.advance_until_event(t1 - t, 0.0, 0.0).unwrap();
            let early = adv.advanced < t1 - t;
            if let Some(e) = adv.event {
                events.push((e.time, early));
            }
            // The importer's next step starts at lastSuccessfulTime.
            t = sim.time();
            if !early {
                break;
            }
        }
        rows.push(row(&sim, t1));
    }
    (events, rows)
}

/// The venv's Python with fmpy, libcosimpy, ecospy: $ISOLATOR_PYTHON or target/venv/bin/python.
pub fn python() -> PathBuf {
    let p = std::env::var_os("ISOLATOR_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| paths::workspace_root().join("target/venv/bin/python"));
    assert!(
        p.exists(),
        "{} does not exist: run `cargo xtask setup` (creates the venv from xtask/requirements.txt)",
        p.display()
    );
    p
}

/// The shared library inside the FMU, extracted to `dir`.
pub fn extract_so(dir: &std::path::Path) -> PathBuf {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu()).unwrap()).unwrap();
    let mut entry = zip.by_name("binaries/linux64/friction_isolator.so").unwrap();
    let so = dir.join("friction_isolator.so");
    std::io::copy(&mut entry, &mut std::fs::File::create(&so).unwrap()).unwrap();
    so
}

/// Communication points as fmpy makes them: start + k·H, the last one clamped to the stop time.
pub fn grid(stop: f64, h: f64) -> Vec<f64> {
    let mut t = vec![0.0];
    let mut n = 0usize;
    loop {
        let last = *t.last().unwrap();
        if last > stop || (last - stop).abs() <= 1e-9 * stop.abs().max(1.0) {
            break;
        }
        let mut next = (n + 1) as f64 * h;
        if next > stop && (next - stop).abs() > 1e-9 * stop.abs().max(1.0) {
            next = stop;
        }
        t.push(next);
        n += 1;
    }
    t
}

/// Native rows (time + 16 outputs) at `times`; `input(t0, t1)` gives a_in at the ends of a step.
pub fn native(p: &Params, times: &[f64], input: impl Fn(f64, f64) -> (f64, f64)) -> Vec<Vec<f64>> {
    let mut sim = Simulator::<f64>::new(p, times[1] - times[0]).unwrap();
    if p.excitation == isolator_core::Excitation::External {
        sim.set_base_acceleration(input(0.0, times[1]).0).unwrap();
    }
    let row = |sim: &Simulator<f64>, t: f64| {
        let mut r = vec![t];
        r.extend(sim.outputs().to_array());
        r
    };
    let mut rows = vec![row(&sim, 0.0)];
    for w in times.windows(2) {
        let (a0, a1) = input(w[0], w[1]);
        sim.advance(w[1] - w[0], a0, a1).unwrap();
        rows.push(row(&sim, w[1]));
    }
    rows
}

/// Reads a CSV of numbers with a header.
pub fn read_csv(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(|s| s.parse().unwrap()).collect())
        .collect()
}

/// Largest difference of `a` from `b` over every output column, relative to that column's
/// largest magnitude in `b` (columns that stay 0 compare absolutely); rows matched by index.
pub fn max_rel_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len(), "different numbers of rows");
    let cols = b[0].len();
    let mut worst: f64 = 0.0;
    for c in 1..cols {
        let scale = b.iter().map(|r| r[c].abs()).fold(0.0, f64::max).max(1e-300);
        for (ra, rb) in a.iter().zip(b) {
            let d = (ra[c] - rb[c]).abs();
            let rel = if scale > 1e-300 { d / scale } else { d };
            worst = worst.max(rel);
        }
    }
    worst
}
