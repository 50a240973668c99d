//! Installs what the project needs on a fresh machine, or fails loudly with the exact fix.

use crate::{project_root, run};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use std::process::Command;

/// Debian packages the tests and the demo use, with the program or file that shows each is there.
const APT: &[(&str, &str)] = &[
    ("qemu-system-arm", "/usr/bin/qemu-system-arm"),
    ("libclang-dev", "/usr/lib/llvm-14/lib/libclang.so"),
    ("libtbb12", "/usr/lib/x86_64-linux-gnu/libtbb.so.12"),
    ("valgrind", "/usr/bin/valgrind"),
    ("llvm", "/usr/bin/llvm-size"),
    // The FMU's other platforms: the Windows linker and Wine to test it; AArch64's glibc and
    // qemu-aarch64 to run its test importer.
    ("gcc-mingw-w64-x86-64", "/usr/bin/x86_64-w64-mingw32-gcc"),
    ("wine64", "/usr/lib/wine/wine64"),
    ("qemu-user", "/usr/bin/qemu-aarch64"),
    ("libc6-arm64-cross", "/usr/aarch64-linux-gnu/lib/ld-linux-aarch64.so.1"),
    ("libgcc-s1-arm64-cross", "/usr/aarch64-linux-gnu/lib/libgcc_s.so.1"),
];

/// rustup targets: the firmware's, and those of the FMU's binaries (`fmu::platforms`).
const RUST_TARGETS: &[&str] = &[
    "thumbv7em-none-eabihf",
    "x86_64-pc-windows-gnu",
    "aarch64-unknown-linux-gnu",
];

fn missing_apt() -> Vec<&'static str> {
    APT.iter()
        .filter(|(_, probe)| !std::path::Path::new(probe).exists())
        .map(|(p, _)| *p)
        .collect()
}

/// Installs missing Debian packages (needs root, as on the project's machines and CI).
pub fn apt() -> Result<()> {
    let missing = missing_apt();
    if missing.is_empty() {
        return Ok(());
    }
    eprintln!("xtask: installing Debian packages {}", missing.join(" "));
    let fix = format!(
        "run: sudo apt-get update && sudo apt-get install -y {}",
        missing.join(" ")
    );
    let root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout == b"0\n")
        .unwrap_or(false);
    if !root {
        bail!("missing Debian packages {}; {fix}", missing.join(" "));
    }
    run(Command::new("apt-get").args(["update", "-qq"])).context(fix.clone())?;
    run(Command::new("apt-get")
        .args(["install", "-y", "-qq", "--no-install-recommends"])
        .args(&missing)
        .env("DEBIAN_FRONTEND", "noninteractive"))
    .context(fix.clone())?;
    let still = missing_apt();
    if !still.is_empty() {
        bail!("Debian packages {} did not install; {fix}", still.join(" "));
    }
    Ok(())
}

/// The rustup targets of [`RUST_TARGETS`] (rustup does not add a toolchain file's targets to a
/// toolchain installed before, and xtask's cargo bypasses the rustup proxy anyway).
pub fn rust_targets() -> Result<()> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .current_dir(project_root())
        .output()
        .context("rustup not found: install it from your distribution or rustup's installer, then rerun")?;
    let installed = String::from_utf8_lossy(&out.stdout);
    let missing: Vec<&str> = RUST_TARGETS
        .iter()
        .copied()
        .filter(|t| !installed.lines().any(|l| l.trim() == *t))
        .collect();
    if !missing.is_empty() {
        run(Command::new("rustup").args(["target", "add"]).args(&missing))
            .with_context(|| format!("run: rustup target add {}", missing.join(" ")))?;
    }
    Ok(())
}

/// The nightly toolchain with rust-src, for the sanitizer builds (`crate::sanitize`):
/// `-Zsanitizer` needs nightly, and ThreadSanitizer's `-Zbuild-std` the standard library's source.
pub fn nightly() -> Result<()> {
    let toolchain = crate::sanitize::NIGHTLY;
    let installed = Command::new("rustup")
        .args(["component", "list", "--installed", "--toolchain", toolchain])
        .output()
        .context("rustup not found: install it from your distribution or rustup's installer, then rerun")?;
    if installed.status.success()
        && String::from_utf8_lossy(&installed.stdout)
            .lines()
            .any(|l| l.starts_with("rust-src"))
    {
        return Ok(());
    }
    run(Command::new("rustup").args([
        "toolchain",
        "install",
        toolchain,
        "--profile",
        "minimal",
        "--component",
        "rust-src",
    ]))
    .with_context(|| format!("run: rustup toolchain install {toolchain} --profile minimal --component rust-src"))
}

/// Python of the project's venv under target/venv, created and filled from
/// xtask/requirements.txt when missing or out of date.
pub fn venv() -> Result<PathBuf> {
    let root = project_root();
    let dir = root.join("target/venv");
    let python = dir.join("bin/python");
    let req = root.join("xtask/requirements.txt");
    let stamp = dir.join("requirements.installed");
    let wanted = std::fs::read_to_string(&req).context("xtask/requirements.txt")?;
    if python.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return Ok(python);
    }
    eprintln!(
        "xtask: creating the Python venv {} from xtask/requirements.txt",
        dir.display()
    );
    let fix = "install Python 3 with venv and pip (apt-get install python3-venv python3-pip), then rerun";
    run(Command::new("python3").args(["-m", "venv"]).arg(&dir)).context(fix)?;
    run(Command::new(&python)
        .args(["-m", "pip", "install", "-q", "--disable-pip-version-check", "-r"])
        .arg(&req))
    .context("pip could not install xtask/requirements.txt (is PyPI reachable?); once it is, run: cargo xtask setup")?;
    std::fs::write(&stamp, wanted)?;
    Ok(python)
}

/// A program installed in the venv by xtask/requirements.txt (cargo-zigbuild), creating the
/// venv first if needed.
pub fn venv_bin(name: &str) -> Result<PathBuf> {
    let bin = venv()?.with_file_name(name);
    if !bin.exists() {
        bail!(
            "{} is missing; delete target/venv and rerun (it is in xtask/requirements.txt)",
            bin.display()
        );
    }
    Ok(bin)
}

/// PATH with the venv's bin folder first (cargo-zigbuild runs zig as the venv's python).
pub fn path_with_venv() -> Result<std::ffi::OsString> {
    let bin = venv()?.parent().map(PathBuf::from).context("venv has no bin folder")?;
    path_with_first(bin)
}

/// This process's PATH with `dir` searched first.
pub fn path_with_first(dir: PathBuf) -> Result<std::ffi::OsString> {
    let rest = std::env::var_os("PATH").unwrap_or_default();
    Ok(std::env::join_paths(
        std::iter::once(dir).chain(std::env::split_paths(&rest)),
    )?)
}

/// zig's library folder (its copies of the C libraries' headers), from the venv's ziglang.
pub fn zig_lib_dir() -> Result<PathBuf> {
    let python = venv()?;
    let out = Command::new(&python)
        .args([
            "-c",
            "import ziglang, pathlib; print(pathlib.Path(ziglang.__file__).parent / 'lib')",
        ])
        .output()
        .context("cannot run the venv's python")?;
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if !out.status.success() || !dir.join("libc/include").is_dir() {
        bail!("zig's libc headers not found (ziglang in target/venv); delete target/venv and rerun");
    }
    Ok(dir)
}

/// What building the FMU and the firmware needs: the Debian packages and the rustup targets.
pub fn system() -> Result<()> {
    apt()?;
    rust_targets()
}

/// Everything at once (`cargo xtask setup`, and first in `demo` and `test`).
pub fn all() -> Result<()> {
    system()?;
    nightly()?;
    venv()?;
    Ok(())
}

/// The fmi-sim release the FMUs' Model Exchange test runs (`host_tests` `fmu_importers`).
const FMI_SIM: &str = "0.7.0";

/// fmi-sim, rust-fmi's command-line importer, under target/tools/fmi-sim-VERSION, installed
/// from crates.io when missing. A debug build: its dependencies (arrow) take twice as long to
/// build optimised (6.7 min at opt-level 1 against 3.3 min, measured), which the 30 s saved
/// on the test's runs do not repay.
pub fn fmi_sim() -> Result<PathBuf> {
    let root = project_root().join(format!("target/tools/fmi-sim-{FMI_SIM}"));
    let bin = root.join("bin/fmi-sim");
    if bin.exists() {
        return Ok(bin);
    }
    eprintln!("xtask: installing fmi-sim {FMI_SIM} into {}", root.display());
    run(crate::cargo()
        .args(["install", &format!("fmi-sim@{FMI_SIM}"), "--locked", "--debug", "--root"])
        .arg(&root))
    .with_context(|| {
        format!(
            "cannot install fmi-sim: run `cargo install fmi-sim@{FMI_SIM} --locked --debug --root {}` where crates.io is reachable",
            root.display()
        )
    })?;
    Ok(bin)
}
