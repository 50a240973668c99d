//! The FMUs' own log reaches the user: `isolator simulate --backend fmu|fmu3` with parameters
//! every check before the FMU accepts but the FMU refuses (a smoothed friction law too stiff for
//! the step, found only when the simulator is built) fails, and stderr carries the FMU's reason
//! above the CLI's "see its log above". Needs the FMUs of `cargo xtask fmu` (or ISOLATOR_FMU /
//! ISOLATOR_FMU3), so `cargo xtask test` runs it after building them.

use std::process::Command;

fn simulate_too_stiff(backend: &str) -> (bool, String) {
    let csv = std::env::temp_dir().join(format!("fmu_log_{backend}_{}.csv", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_isolator"))
        .args([
            "simulate",
            "--backend",
            backend,
            "--set",
            "friction_law=1",
            "--set",
            "smoothing=1e12",
        ])
        .arg("--csv")
        .arg(&csv)
        .output()
        .expect("cannot run isolator");
    let _ = std::fs::remove_file(&csv);
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The line the FMU logged (prefix `fmu_prefix`), which must come before the CLI's error.
fn fmu_line<'a>(stderr: &'a str, fmu_prefix: &str) -> &'a str {
    let lines: Vec<&str> = stderr.lines().collect();
    let fmu = lines.iter().position(|l| l.starts_with(fmu_prefix));
    let cli = lines.iter().position(|l| l.starts_with("error: the FMU answered"));
    match (fmu, cli) {
        (Some(f), Some(c)) if f < c => lines[f],
        _ => panic!("no FMU log line `{fmu_prefix}` before the CLI's error in:\n{stderr}"),
    }
}

/// `backend` fails on the too-stiff law and stderr has the FMU's line about `smoothing` from
/// `function`, before the CLI's error.
fn assert_the_fmus_reason_is_printed(backend: &str, fmu_prefix: &str, function: &str) {
    let (ok, stderr) = simulate_too_stiff(backend);
    assert!(!ok, "{stderr}");
    let line = fmu_line(&stderr, fmu_prefix);
    assert!(line.contains(function) && line.contains("smoothing"), "{line}");
}

#[test]
fn fmi2_backend_prints_the_fmus_error_message() {
    assert_the_fmus_reason_is_printed("fmu", "fmu [ERROR]", "fmi2ExitInitializationMode");
}

#[test]
fn fmi3_backend_prints_the_fmus_error_message() {
    assert_the_fmus_reason_is_printed("fmu3", "fmu3 [", "fmi3ExitInitializationMode");
}
