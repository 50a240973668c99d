//! What an FMU user reads, checked on both packaged FMUs: fmpy's validation, the FMI-LS-REF
//! manifest against the draft's own XSD (host_tests/schema), the documentation's example run as
//! written, the licence texts, the declared ModelStructure dependencies against what changing a
//! known actually changes, and FMI 3.0's `der(a_in)` ramp against FMI 2.0's input derivative.
//! Python side: `python/fmu_package.py`. Needs `cargo xtask fmu` and the venv (`cargo xtask
//! test` provides both).

mod fmu_common;

use fmu_common::*;
use friction_isolator::model_description::{direct_dependencies, feedthrough};
use isolator_core::{Params, Simulator};
use serde_json::Value;
use std::collections::BTreeSet;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Agreement of the documentation's example with the native core (relative): both use the
/// exact stepper on the same grid, so only rounding differs.
const EXAMPLE_TOL: f64 = 1e-12;

/// Error of peak_x1 with a piecewise-linear a_in at h = 0.01 s against the internal pulse
/// (relative): FMI 2.0's input-derivative ramp measures 1.15e-5; the bound leaves room.
const RAMP_TOL: f64 = 2e-5;

/// The held input is first order: its error at h = 0.01 s is about 1e-2; more than this shows
/// the slope is what makes the ramp accurate.
const HELD_MIN_ERROR: f64 = 1e-3;

fn both() -> [PathBuf; 2] {
    [fmu(), fmu3()]
}

/// Runs `fmu_package.py CMD FMU ARGS...` and parses its JSON.
fn script(cmd: &str, fmu: &Path, args: &[&Path]) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/fmu_package.py");
    let out = Command::new(python())
        .arg(&path)
        .arg(cmd)
        .arg(fmu)
        .args(args)
        .output()
        .expect("cannot start the venv's python");
    assert!(
        out.status.success(),
        "fmu_package.py {cmd} {} failed:\n{}",
        fmu.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("fmu_package.py printed no JSON")
}

fn strings(v: &Value) -> BTreeSet<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("not a list: {v}"))
        .iter()
        .map(|s| s.as_str().expect("a string").to_string())
        .collect()
}

fn read_entry(fmu: &Path, name: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut entry = zip
        .by_name(name)
        .unwrap_or_else(|_| panic!("{name} missing from {}", fmu.display()));
    let mut bytes = vec![];
    entry.read_to_end(&mut bytes).unwrap();
    bytes
}

#[test]
fn fmpy_validation_finds_no_problems() {
    for fmu in both() {
        let out = script("validate", &fmu, &[]);
        assert_eq!(out["problems"], Value::Array(vec![]), "{}", fmu.display());
    }
}

/// The FMU Manipulation Toolbox's checker (`fmutool -check`: the FMI schemas and its semantic
/// checks of Model Exchange and co-simulation) passes both FMUs; it exits non-zero on any error.
#[test]
fn fmu_manipulation_toolbox_check_passes() {
    let fmutool = python().with_file_name("fmutool");
    for fmu in both() {
        let out = Command::new(&fmutool)
            .args(["-input"])
            .arg(&fmu)
            .arg("-check")
            .output()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", fmutool.display()));
        let log = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "{}: fmutool -check failed:\n{log}", fmu.display());
        assert!(
            log.contains("seems to be compliant") && log.contains("No semantic error"),
            "{}:\n{log}",
            fmu.display()
        );
        assert!(!log.contains("ERROR"), "{}:\n{log}", fmu.display());
    }
}

#[test]
fn ls_ref_manifest_validates_against_the_draft_schema_and_lists_every_file() {
    let schema = Path::new(env!("CARGO_MANIFEST_DIR")).join("schema");
    for fmu in both() {
        let out = script("lsref", &fmu, &[&schema]);
        let name = fmu.display();
        assert_eq!(out["root"], "fmiReferences", "{name}");
        assert_eq!(out["errors"], Value::Array(vec![]), "{name}: schema errors");
        assert_eq!(out["missing"], Value::Array(vec![]), "{name}: listed but absent");
        assert_eq!(out["unlisted"], Value::Array(vec![]), "{name}: present but not listed");
        let results: Vec<&Value> = out["related"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["role"] == "result")
            .collect();
        assert_eq!(results.len(), 1, "{name}: one reference result");
        assert_eq!(results[0]["source"], "FrictionIsolator_ref.csv", "{name}");
    }
}

#[test]
fn licence_texts_are_the_repository_ones() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    for fmu in both() {
        for name in ["LICENSE-MIT", "LICENSE-APACHE"] {
            let shipped = read_entry(&fmu, &format!("documentation/licenses/{name}"));
            assert_eq!(
                shipped,
                std::fs::read(root.join(name)).unwrap(),
                "{name} in {}",
                fmu.display()
            );
        }
    }
}

/// peak_x1 / U of the documentation's example case, native core on fmpy's grid.
fn native_example_peak() -> f64 {
    let mut p = Params::default();
    for (k, v) in [("configuration", 2.0), ("k2", 2.5), ("F", 3.1)] {
        p.set(k, v).unwrap();
    }
    let rows = native(&p, &grid(6.2, 0.01), |_, _| (0.0, 0.0));
    let peak = isolator_core::OUTPUTS.iter().position(|o| o.name == "peak_x1").unwrap();
    rows.last().unwrap()[1 + peak] / p.pulse_amplitude
}

#[test]
fn documentation_example_runs_as_written_and_matches_native() {
    let want = native_example_peak();
    let dir = tempfile::tempdir().unwrap();
    for fmu in both() {
        let out = script("example", &fmu, &[dir.path()]);
        let printed: f64 = out["printed"]
            .as_str()
            .unwrap()
            .parse()
            .expect("the example prints a number");
        let d = (printed - want).abs() / want;
        eprintln!(
            "{}: example prints {printed}, native {want} (rel {d:.1e})",
            fmu.display()
        );
        assert!(d <= EXAMPLE_TOL, "{}: {printed} vs native {want}", fmu.display());
        let page = out["page"].as_str().unwrap();
        for needed in [
            "MIT OR Apache-2.0",
            "licenses/LICENSE-MIT",
            "licenses/LICENSE-APACHE",
            "doi:10.1155/2017/7313809",
        ] {
            assert!(
                page.contains(needed),
                "index.html of {} lacks `{needed}`",
                fmu.display()
            );
        }
    }
}

#[test]
fn declared_dependencies_are_what_a_change_of_a_known_changes() {
    for fmu in both() {
        let name = fmu.display();
        let out = script("feedthrough", &fmu, &[]);
        // Outputs: the declaration is the crate's, with its dependenciesKind.
        let mut declared: BTreeSet<(String, String)> = BTreeSet::new();
        for o in out["outputs"].as_array().unwrap().iter().map(|o| o.as_str().unwrap()) {
            // The continuous states (Model Exchange) and the inputs it depends on directly.
            let known = direct_dependencies(o);
            let expected: BTreeSet<String> = known.iter().map(|(k, _)| k.to_string()).collect();
            assert_eq!(strings(&out["declared_outputs"][o]), expected, "{name}: {o}");
            let kinds = &out["declared_output_kinds"][o];
            if known.is_empty() {
                assert!(kinds.is_null(), "{name}: {o}");
            }
            for (k, (known, kind)) in known.iter().enumerate() {
                // fmpy lists the dependencies and their kinds in the file's order.
                assert_eq!(kinds[k], *kind, "{name}: {o} on {known}");
            }
            for (input, _) in feedthrough(o) {
                declared.insert((o.to_string(), input.to_string()));
            }
        }
        // Changing an input at a communication point changes only outputs declared to depend
        // on it, and each declared dependency in some case: the declaration is complete and tight.
        let mut seen = BTreeSet::new();
        for case in out["output_changes"].as_array().unwrap() {
            let input = case["input"].as_str().unwrap().to_string();
            for o in strings(&case["changed"]) {
                assert!(
                    declared.contains(&(o.clone(), input.clone())),
                    "{name}: {case} changed `{o}`, not declared to depend on {input}"
                );
                seen.insert((o, input.clone()));
            }
        }
        assert_eq!(seen, declared, "{name}: declared feedthrough never seen");
        // Initial unknowns: whatever a known changes in initialization mode is declared.
        let initial = out["declared_initial"].as_object().unwrap();
        for (unknown, knowns) in out["initial_changes"].as_object().unwrap() {
            let declared = &initial[unknown];
            assert!(!declared.is_null(), "{name}: {unknown} declares no dependencies");
            let missing: Vec<String> = strings(knowns).difference(&strings(declared)).cloned().collect();
            assert!(
                missing.is_empty(),
                "{name}: {unknown} depends on undeclared {missing:?}"
            );
        }
    }
}

/// peak_x1 / U of the FMU driven by the versed-sine acceleration as a_in on `times`, with or
/// without the slope over each step.
fn external_peak(fmu: &Path, p: &Params, times: &[f64], slope: bool, dir: &Path) -> f64 {
    let tp = p.effective_pulse_duration();
    let w = 2.0 * std::f64::consts::PI / tp;
    let amp = 0.5 * p.pulse_amplitude * w * w;
    let a: Vec<f64> = times
        .iter()
        .map(|&t| if t <= tp { amp * (w * t).cos() } else { 0.0 })
        .collect();
    let job = serde_json::json!({
        "start_values": {"configuration": 2, "k2": p.k2, "F": p.F, "excitation": 0},
        "time": times,
        "a_in": a,
        "slope": slope,
    });
    let path = dir.join("ramp.json");
    std::fs::write(&path, job.to_string()).unwrap();
    script("ramp", fmu, &[&path])["peak_x1"].as_f64().unwrap() / p.pulse_amplitude
}

#[test]
fn fmi3_der_a_in_ramps_like_fmi2_input_derivatives() {
    let mut p = Params::default();
    p.set("k2", 0.4).unwrap();
    p.set("F", 0.6).unwrap();
    let tp = p.effective_pulse_duration();
    let times = grid(tp, 0.01);
    let mut sim = Simulator::<f64>::new(&p, 0.01).unwrap();
    for w in times.windows(2) {
        sim.advance(w[1] - w[0], 0.0, 0.0).unwrap();
    }
    let pulse = sim.outputs().peak_x1 / p.pulse_amplitude;
    let dir = tempfile::tempdir().unwrap();
    let fmi2 = external_peak(&fmu(), &p, &times, true, dir.path());
    let fmi3 = external_peak(&fmu3(), &p, &times, true, dir.path());
    let held = external_peak(&fmu3(), &p, &times, false, dir.path());
    let err = |x: f64| (x - pulse).abs() / pulse;
    eprintln!(
        "peak_x1/U, h = 0.01 s: internal pulse {pulse}; FMI 2.0 ramp {fmi2} ({:.2e}); \
         FMI 3.0 der(a_in) {fmi3} ({:.2e}); FMI 3.0 held {held} ({:.2e})",
        err(fmi2),
        err(fmi3),
        err(held)
    );
    assert!(err(fmi3) <= RAMP_TOL, "FMI 3.0 with der(a_in): error {:e}", err(fmi3));
    assert!((fmi3 - fmi2).abs() <= 1e-12 * pulse, "FMI 3.0 {fmi3} vs FMI 2.0 {fmi2}");
    assert!(err(held) >= HELD_MIN_ERROR, "held input: error {:e}", err(held));
}
