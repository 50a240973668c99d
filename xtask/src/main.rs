//! `cargo xtask <command>`: the project's build, test and demo automation.
//!
//! - `demo`: the paper's headline cases on every backend, CSV and SVG under target/demo/
//! - `test`: everything CI checks (format, clippy, all tests, the no_std target build)
//! - `setup`: installs Debian packages, the rustup target and the Python venv

mod firmware;
mod fmu;
mod fuzz;
mod readme;
mod sanitize;
mod setup;

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

pub fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Cargo's target directory (honours CARGO_TARGET_DIR), the one the FMU importers look in.
pub use fmu_description::paths::target_dir;

/// Runs a command in the project root, echoing it; fails if it fails.
pub fn run(cmd: &mut Command) -> Result<()> {
    if cmd.get_current_dir().is_none() {
        cmd.current_dir(project_root());
    }
    eprintln!("+ {}", describe(cmd));
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {}", describe(cmd)))?;
    if !status.success() {
        bail!("`{}` failed ({status})", describe(cmd));
    }
    Ok(())
}

fn describe(cmd: &Command) -> String {
    std::iter::once(cmd.get_program().to_string_lossy().into_owned())
        .chain(cmd.get_args().map(|a| a.to_string_lossy().into_owned()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The Cargo profile of `cargo xtask test`'s own builds (Cargo.toml `[profile.checks]`).
pub const CHECKS: &str = "checks";

/// Builds the `isolator` CLI in `profile` ("release", or [`CHECKS`] for the checks) and
/// returns its path.
pub fn build_isolator(profile: &str) -> Result<PathBuf> {
    run(cargo().args(["build", "--profile", profile, "-p", "isolator-cli"]))?;
    Ok(target_dir().join(profile).join("isolator"))
}

pub fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// A named check of `cargo xtask test`, timed and counted.
struct Checks {
    passed: Vec<(String, f64)>,
    failed: Vec<(String, String)>,
}

impl Checks {
    fn run(&mut self, name: &str, f: impl FnOnce() -> Result<()>) {
        eprintln!("\n=== {name}");
        let t = Instant::now();
        match f() {
            Ok(()) => self.passed.push((name.into(), t.elapsed().as_secs_f64())),
            Err(e) => {
                let e = format!("{e:#} [{}]", resources());
                eprintln!("FAILED {name}: {e}");
                self.failed.push((name.into(), e))
            }
        }
    }
}

/// Free disk under the target directory and available memory, read when a check fails: a
/// compiler that fails without a message of its own on a full disk (CI's fuzz build once did)
/// then tells why.
fn resources() -> String {
    let disk = Command::new("df")
        .args(["-Pk"])
        .arg(target_dir().ancestors().find(|p| p.exists()).unwrap_or(Path::new("/")))
        .output()
        .ok()
        .and_then(|o| {
            let text = String::from_utf8_lossy(&o.stdout).into_owned();
            let free_kib: f64 = text.lines().nth(1)?.split_whitespace().nth(3)?.parse().ok()?;
            Some(free_kib / 1048576.0)
        });
    let memory = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib / 1048576.0)
    });
    let gib = |v: Option<f64>| v.map_or("unknown".into(), |v| format!("{v:.1} GiB"));
    format!("disk free {}, memory available {}", gib(disk), gib(memory))
}

fn test() -> Result<()> {
    setup::all()?;
    let mut c = Checks {
        passed: vec![],
        failed: vec![],
    };
    c.run("format (cargo fmt --check)", || {
        run(cargo().args(["fmt", "--all", "--check"]))
    });
    c.run("clippy (warnings are errors)", || {
        run(cargo().args(["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"]))
    });
    c.run(
        "no_std core for thumbv7em-none-eabihf (default features, and none)",
        || {
            let thumb = [
                "build",
                "--release",
                "-p",
                "isolator-core",
                "--target",
                "thumbv7em-none-eabihf",
            ];
            run(cargo().args(thumb))?;
            run(cargo().args(thumb).arg("--no-default-features"))
        },
    );
    c.run(
        "core as the firmware builds it (no default features): clippy and tests on the host",
        || {
            let core = ["-p", "isolator-core", "--no-default-features"];
            run(cargo()
                .arg("clippy")
                .args(core)
                .args(["--all-targets", "--", "-D", "warnings"]))?;
            run(cargo().args(["test", "--profile", CHECKS]).args(core))
        },
    );
    c.run("workspace tests (cargo test --profile checks)", || {
        run(cargo().args(["test", "--workspace", "--profile", CHECKS]))
    });
    c.run("CSV files open as they are in pandas, fmpy and Python's csv", || {
        run(cargo()
            .args(["test", "--profile", CHECKS, "-p", "host_tests", "--test", "csv_readers"])
            .env("ISOLATOR_PYTHON", setup::venv()?))
    });
    c.run("README: every command runs as written", readme::check);
    c.run(
        "firmware: fmt, clippy, build, budgets, panic and step-cost ratchets",
        firmware::check,
    );
    c.run(
        "firmware: on-target unit tests under QEMU (m4f, m7)",
        firmware::selftests,
    );
    c.run(
        "firmware: reference cases, Step input and link robustness through QEMU",
        firmware::host_tests,
    );
    c.run(
        "FMU (FMI 2.0 and 3.0): C API, fmpy, libcosim, ecos, fmi-rs and fmi-sim tests",
        fmu::tests,
    );
    c.run(
        "FMU: valgrind memcheck of an instantiate-simulate-free cycle",
        fmu::memcheck,
    );
    c.run(
        "FMU: C-API tests under ASan and LeakSanitizer, 8 threads under TSan, soak of 20 000 cycles",
        sanitize::check,
    );
    c.run(
        "FMU platforms: exports, strip, glibc baseline; importers on Linux, Wine and qemu-aarch64",
        fmu::platforms::tests,
    );
    c.run(
        &format!(
            "fuzz: every target for {} s from its committed corpus",
            fuzz::CI_SECONDS
        ),
        fuzz::check,
    );
    eprintln!("\n=== summary");
    for (n, s) in &c.passed {
        eprintln!("  ok     {n} ({s:.1} s)");
    }
    for (n, e) in &c.failed {
        eprintln!("  FAILED {n}: {e}");
    }
    println!("xtask: {} passed, {} failed", c.passed.len(), c.failed.len());
    if !c.failed.is_empty() {
        bail!("{} check(s) failed", c.failed.len());
    }
    Ok(())
}

fn demo() -> Result<()> {
    setup::all()?;
    let out = target_dir().join("demo");
    std::fs::create_dir_all(&out)?;
    let isolator = build_isolator("release")?;
    // The paper's headline cases: (label, --set list, published peak |x1| / u_mag).
    let cases: &[(&str, &[&str], &str)] = &[
        ("sdof_F0", &["configuration=1", "F=0"], "1.7 (analytic 1.70514)"),
        ("sdof_F4", &["configuration=1", "F=4"], "0.99"),
        ("sdof_F5", &["configuration=1", "F=5"], "1.0 (stuck)"),
        ("tdof_k0.4_F0.6", &["k2=0.4", "F=0.6"], "1.56"),
        ("tdof_k2.5_F3.1", &["k2=2.5", "F=3.1"], "(Table 1: F_opt = 3.1)"),
    ];
    println!("{:<16} {:>12} {:>8}  paper", "case", "peak_x1/U", "events");
    for (name, sets, paper) in cases {
        let csv = out.join(format!("{name}.csv"));
        let mut cmd = Command::new(&isolator);
        cmd.arg("simulate").arg("--backend").arg("native");
        for s in *sets {
            cmd.args(["--set", s]);
        }
        // Without --stop-time the run ends with the pulse (T_p = T1), in 1000 output steps.
        let output = cmd
            .arg("--csv")
            .arg(&csv)
            .arg("--plot")
            .arg(out.join(format!("{name}.svg")))
            .output()?;
        if !output.status.success() {
            bail!(
                "isolator simulate failed for {name}: {}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
        let text = String::from_utf8_lossy(&output.stdout);
        let field = |key: &str| {
            text.lines()
                .find_map(|l| l.strip_prefix(key))
                .unwrap_or("?")
                .trim()
                .to_string()
        };
        let ratio = field("peak_x1 =");
        let ratio = ratio
            .split('(')
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .unwrap_or("?")
            .to_string();
        println!("{name:<16} {ratio:>12} {:>8}  {paper}", field("events ="));
    }
    println!("CSV and SVG files are in {}", out.display());
    // The paper's figures 2, 3, 5-8 and Table 1, with the comparison report.
    let paper = out.join("paper");
    let output = Command::new(&isolator).arg("paper").arg("--out").arg(&paper).output()?;
    if !output.status.success() {
        bail!("isolator paper failed: {}", String::from_utf8_lossy(&output.stderr));
    }
    print!("{}", String::from_utf8_lossy(&output.stdout));
    fmu::demo()?;
    firmware::demo()?;
    Ok(())
}

fn main() -> std::process::ExitCode {
    if let Some(linker) = std::env::var_os(fmu::platforms::LINK_WITH) {
        return match fmu::platforms::link_with_fmi_exports_only(&linker) {
            Ok(()) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("xtask (as linker): {e:#}");
                std::process::ExitCode::FAILURE
            }
        };
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("demo") => demo(),
        Some("test") => test(),
        Some("setup") => setup::all(),
        Some("readme") => readme::check(),
        Some("firmware") => setup::system().and_then(|()| firmware::report()),
        Some("fmu") => setup::system().and_then(|()| fmu::main(&args[1..])),
        Some("fuzz") => setup::system().and_then(|()| fuzz::main(&args[1..])),
        Some("sanitize") => setup::system().and_then(|()| sanitize::main(&args[1..])),
        _ => {
            eprintln!("usage: cargo xtask <demo|test|fmu|fuzz|sanitize|firmware|setup|readme>");
            eprintln!("  fmu    build target/fmu/FrictionIsolator.fmu and its cross-check files");
            eprintln!("         (`fmu test`, `fmu memcheck`, `fmu platforms`, `fmu demo`: only the FMU's checks of `test`/`demo`)");
            eprintln!("  fuzz   [--seconds N | --runs N] [TARGET ...]: the fuzz targets from their committed corpora");
            eprintln!("  sanitize  the FMU under ASan and TSan, and a soak (`sanitize asan|tsan|soak [CYCLES]`)");
            eprintln!("  demo   the paper's headline cases, printed beside the published values");
            eprintln!("  test   format, clippy, every test, the no_std thumbv7em build");
            eprintln!("  setup  install Debian packages, the rustup targets and the Python venv");
            eprintln!("  readme run every command of README.md as written (a check of `test`)");
            eprintln!("  firmware  build both firmware ELFs into target/firmware/ and print their budgets");
            return std::process::ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xtask installs the system libraries, so it must build without them: no crate in its own
    /// dependency tree may have a build script that needs one (bindgen needs libclang).
    #[test]
    fn xtask_builds_without_system_libraries() {
        let out = cargo()
            .args(["tree", "-p", "xtask", "-e", "normal,build", "--prefix", "none"])
            .current_dir(project_root())
            .output()
            .expect("cargo tree runs");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let tree = String::from_utf8_lossy(&out.stdout);
        let needs_system: Vec<&str> = tree
            .lines()
            .filter_map(|l| l.split_whitespace().next())
            .filter(|name| ["bindgen", "clang-sys", "cc", "pkg-config", "cmake"].contains(name))
            .collect();
        assert!(
            needs_system.is_empty(),
            "xtask's dependency tree contains {needs_system:?}, whose build scripts need system tools; \
             build such crates from xtask after `setup`, never as xtask's dependencies"
        );
        assert!(tree.lines().count() > 10, "cargo tree printed too little:\n{tree}");
    }

    #[test]
    fn a_failure_reports_free_disk_and_memory() {
        let r = super::resources();
        assert!(r.starts_with("disk free ") && r.ends_with(" GiB"), "{r}");
        assert!(!r.contains("unknown"), "{r}");
    }
}
