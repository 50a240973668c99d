//! The FMUs' own log reaches the user: `isolator simulate --backend fmu|fmu3` with an input the
//! CLI reads but the FMU refuses (a base acceleration beyond the core's 1e12 m/s²) fails, and
//! stderr carries the FMU's reason above the CLI's "see its log above". Needs the FMUs of `cargo xtask fmu` (or ISOLATOR_FMU / ISOLATOR_FMU3),
//! so `cargo xtask test` runs it after building them.

use std::process::Command;

fn simulate_too_strong_input(backend: &str) -> (bool, String) {
    let tmp = std::env::temp_dir();
    let input = tmp.join(format!("fmu_log_{backend}_{}_in.csv", std::process::id()));
    let csv = tmp.join(format!("fmu_log_{backend}_{}.csv", std::process::id()));
    std::fs::write(&input, "time,a_in\n0,0\n0.01,2e12\n0.02,0\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_isolator"))
        .args([
            "simulate",
            "--backend",
            backend,
            "--set",
            "excitation=0",
            "--stop-time",
            "0.05",
        ])
        .arg("--input")
        .arg(&input)
        .arg("--csv")
        .arg(&csv)
        .output()
        .expect("cannot run isolator");
    let _ = std::fs::remove_file(&input);
    let _ = std::fs::remove_file(&csv);
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The line the FMU logged (prefix `fmu_prefix`), which must come before the CLI's error.
fn fmu_line<'a>(stderr: &'a str, fmu_prefix: &str) -> &'a str {
    let lines: Vec<&str> = stderr.lines().collect();
    let fmu = lines.iter().position(|l| l.starts_with(fmu_prefix));
    let cli = lines
        .iter()
        .position(|l| l.starts_with("error: ") && l.contains("the FMU answered"));
    match (fmu, cli) {
        (Some(f), Some(c)) if f < c => lines[f],
        _ => panic!("no FMU log line `{fmu_prefix}` before the CLI's error in:\n{stderr}"),
    }
}

/// `backend` fails on the input and stderr has the FMU's line about `a_in` from `function`,
/// before the CLI's error.
fn assert_the_fmus_reason_is_printed(backend: &str, fmu_prefix: &str, function: &str) {
    let (ok, stderr) = simulate_too_strong_input(backend);
    assert!(!ok, "{stderr}");
    let line = fmu_line(&stderr, fmu_prefix);
    assert!(line.contains(function) && line.contains("a_in"), "{line}");
}

#[test]
fn fmi2_backend_prints_the_fmus_error_message() {
    // The FMI 2.0 backend ramps the input (fmi2SetRealInputDerivatives): the step whose ramp
    // ends beyond the bound is refused.
    assert_the_fmus_reason_is_printed("fmu", "fmu [ERROR]", "fmi2DoStep");
}

#[test]
fn fmi3_backend_prints_the_fmus_error_message() {
    // The FMI 3.0 backend holds each sample: the one beyond the bound is refused when set.
    assert_the_fmus_reason_is_printed("fmu3", "fmu3 [", "fmi3SetFloat64");
}
