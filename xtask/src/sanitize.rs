//! `cargo xtask sanitize [asan|tsan|soak [CYCLES]]`: the FMU's C-API tests under
//! AddressSanitizer (with LeakSanitizer) and its 8-thread tests under ThreadSanitizer, and a soak
//! of instantiate–simulate–free cycles with constant memory (a check of `cargo xtask test`).
//!
//! How the sanitizers reach the FMU: the tests load the library inside the FMU with dlopen, as
//! every importer does, so both sides are built with nightly's `-Zsanitizer` (the FMU's
//! `friction_isolator.so` and the test executables, from the same files as the ordinary suite;
//! `host_tests/sanitize` says why that package exists). rustc links the sanitizer runtime into
//! executables only, statically and unexported, so an instrumented library fails to load
//! ("undefined symbol: __asan_option_detect_stack_use_after_return"); `-rdynamic` on the
//! executables exports it. Debian's shared runtimes are no way around that: GCC 12's libasan
//! would do for ASan, but its libtsan lacks the `__tsan_memcpy` family LLVM 22 instruments with.
//! ThreadSanitizer also rebuilds std (`-Zbuild-std`, rust-src), so that std's own
//! synchronisation is seen and cannot show as races. The sanitized FMUs are the packaged ones
//! with their Linux x86-64 binary replaced (everything else, the XML the tests compare, as
//! shipped). A canary (`host_tests/sanitize/examples/canary.rs`) must be reported first, so a
//! clean run cannot be a blind one.
//!
//! Both builds share `target/sanitize` (the build scripts and proc macros, uninstrumented, are
//! built once; every instrumented crate differs in its std and so in its hash). Only the
//! library's file name carries no hash: each build copies it out before the next.

use crate::{project_root, run, setup, target_dir};
use anyhow::{bail, Context, Result};
use fmu_description::paths::Fmi;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The toolchain of the sanitizer builds (`cargo xtask setup` installs it with rust-src).
pub const NIGHTLY: &str = "nightly";

/// Soak cycles in `cargo xtask test`: 20 000 (some 16 s of CPU here; see [`soak`]). After the
/// 1000 warm-up cycles the heap check is exact, and 19 000 cycles make even the smallest leak
/// (a 32-byte glibc chunk per cycle: 600 KiB) exceed the resident-memory tolerance.
const CI_CYCLES: usize = 20_000;

#[derive(Clone, Copy, PartialEq)]
enum Sanitizer {
    Address,
    Thread,
}

impl Sanitizer {
    fn name(self) -> &'static str {
        match self {
            Sanitizer::Address => "address",
            Sanitizer::Thread => "thread",
        }
    }

    /// A symbol the instrumented library must import (proof the flag took effect).
    fn hook(self) -> &'static str {
        match self {
            Sanitizer::Address => "__asan_report_load8",
            Sanitizer::Thread => "__tsan_func_entry",
        }
    }
}

/// `cargo xtask sanitize [asan|tsan|soak [CYCLES]]`; nothing: all three, as `test` runs them.
pub fn main(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        None => check(),
        Some("asan") => address(),
        Some("tsan") => thread(),
        Some("soak") => {
            let cycles = match args.get(1) {
                Some(n) => n.parse().with_context(|| format!("CYCLES must be a count, got {n}"))?,
                None => CI_CYCLES,
            };
            soak(cycles)
        }
        Some(other) => bail!("unknown `cargo xtask sanitize {other}`; expected nothing, asan, tsan or soak [CYCLES]"),
    }
}

/// The check of `cargo xtask test`.
pub fn check() -> Result<()> {
    address()?;
    thread()?;
    soak(CI_CYCLES)
}

/// AddressSanitizer and LeakSanitizer over every test of the FMI 2.0 and 3.0 C-API suites.
pub fn address() -> Result<()> {
    let built = build(Sanitizer::Address)?;
    canary(&built, "overflow", &["heap-buffer-overflow", "friction_isolator::"])?;
    // Use after return is off by default; leaks are checked at exit (the default on Linux).
    let options = "detect_stack_use_after_return=1:detect_leaks=1:halt_on_error=1";
    for exe in &built.tests {
        run(Command::new(exe).env("ASAN_OPTIONS", options).envs(built.fmus()))?;
    }
    Ok(())
}

/// ThreadSanitizer over the 8-thread test of both C-API suites (100 instances side by side,
/// then 8 threads with one each, against the single-threaded results).
pub fn thread() -> Result<()> {
    let built = build(Sanitizer::Thread)?;
    canary(&built, "race", &["data race", "friction_isolator::"])?;
    for exe in &built.tests {
        run(Command::new(exe)
            .args(["--exact", "hundred_instances_and_eight_threads"])
            .env("TSAN_OPTIONS", "halt_on_error=1")
            .envs(built.fmus()))?;
    }
    Ok(())
}

/// One sanitizer's build: the test executables, the canary and the sanitized FMUs.
struct Built {
    tests: Vec<PathBuf>,
    canary: PathBuf,
    library: PathBuf,
    fmu2: PathBuf,
    fmu3: PathBuf,
}

impl Built {
    /// The environment that points the tests at the sanitized FMUs.
    fn fmus(&self) -> [(&'static str, &Path); 2] {
        [(Fmi::V2.env_var(), &self.fmu2), (Fmi::V3.env_var(), &self.fmu3)]
    }
}

fn build(sanitizer: Sanitizer) -> Result<Built> {
    setup::nightly()?;
    // The shipped FMUs, whose Linux binary is then replaced.
    crate::fmu::build()?;
    let dir = target_dir().join("sanitize");
    // One invocation, one profile: `cargo build --test` makes the test executables, and the
    // canary is built as the program it is (`cargo test --example` would make it a test
    // harness; a second invocation under another profile would rebuild std).
    let mut cargo = Command::new("rustup");
    cargo
        .args(["run", NIGHTLY, "cargo", "build", "-p", "fmu-capi-sanitize"])
        .args(["--test", "fmu_capi", "--test", "fmu_fmi3_capi", "--example", "canary"])
        .arg("--message-format=json-render-diagnostics")
        // With --target, RUSTFLAGS reach the target's crates only, not build scripts or proc macros.
        .args(["--target", "x86_64-unknown-linux-gnu"])
        .env("CARGO_TARGET_DIR", &dir)
        .env(
            "RUSTFLAGS",
            format!("-Zsanitizer={} -Clink-arg=-rdynamic", sanitizer.name()),
        )
        // xtask runs under the stable toolchain's cargo, whose settings would override nightly.
        .env_remove("RUSTUP_TOOLCHAIN")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .current_dir(project_root());
    if sanitizer == Sanitizer::Thread {
        cargo.arg("-Zbuild-std");
    }
    eprintln!(
        "+ (RUSTFLAGS=-Zsanitizer={}) {}",
        sanitizer.name(),
        crate::describe(&cargo)
    );
    let out = cargo
        .stderr(std::process::Stdio::inherit())
        .output()
        .context("cannot run rustup (install it, then: cargo xtask setup)")?;
    if !out.status.success() {
        bail!("the {} sanitizer build failed ({})", sanitizer.name(), out.status);
    }
    let (mut tests, mut canary, mut library) = (vec![], None, None);
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if msg["reason"] != "compiler-artifact" {
            continue;
        }
        let kind = msg["target"]["kind"][0].as_str().unwrap_or("");
        let exe = msg["executable"].as_str().map(PathBuf::from);
        match (kind, msg["target"]["name"].as_str()) {
            ("test", _) => tests.extend(exe),
            ("example", Some("canary")) => canary = exe,
            (_, Some("friction_isolator")) => {
                library = msg["filenames"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|f| f.as_str())
                    .find(|f| f.ends_with(".so"))
                    .map(PathBuf::from)
                    .or(library)
            }
            _ => {}
        }
    }
    let (canary, built_library) = (
        canary.context("cargo named no canary executable")?,
        library.context("cargo named no friction_isolator.so")?,
    );
    if tests.len() != 2 {
        bail!("expected the 2 C-API test executables, cargo named {tests:?}");
    }
    // Copied out at once: the other sanitizer's build writes the same file name.
    let out_dir = dir.join(sanitizer.name());
    std::fs::create_dir_all(&out_dir)?;
    let library = out_dir.join("friction_isolator.so");
    std::fs::copy(&built_library, &library)?;
    let bytes = std::fs::read(&library)?;
    let imports_hook = {
        use object::{Object, ObjectSymbol};
        let file = object::File::parse(&*bytes)?;
        file.dynamic_symbols()
            .any(|s| s.is_undefined() && s.name() == Ok(sanitizer.hook()))
    };
    if !imports_hook {
        bail!(
            "{} does not import {}: the {} sanitizer did not instrument it",
            library.display(),
            sanitizer.hook(),
            sanitizer.name()
        );
    }
    let fmu2 = out_dir.join(Fmi::V2.file_name());
    let fmu3 = out_dir.join(Fmi::V3.file_name());
    with_linux_binary(&crate::fmu::fmu_path(), &fmu2, "linux64", &bytes)?;
    with_linux_binary(&crate::fmu::fmu3_path(), &fmu3, "x86_64-linux", &bytes)?;
    Ok(Built {
        tests,
        canary,
        library,
        fmu2,
        fmu3,
    })
}

/// Copies the FMU `from` to `to` with `binaries/<folder>/friction_isolator.so` replaced by `so`.
fn with_linux_binary(from: &Path, to: &Path, folder: &str, so: &[u8]) -> Result<()> {
    let entry = format!(
        "binaries/{folder}/{}.so",
        fmu_description::model_description::MODEL_IDENTIFIER
    );
    let mut input = zip::ZipArchive::new(std::fs::File::open(from).with_context(|| from.display().to_string())?)?;
    let mut output = zip::ZipWriter::new(std::fs::File::create(to)?);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut replaced = false;
    for i in 0..input.len() {
        let mut file = input.by_index(i)?;
        let name = file.name().to_string();
        output.start_file(name.as_str(), opts)?;
        if name == entry {
            std::io::Write::write_all(&mut output, so)?;
            replaced = true;
        } else {
            std::io::copy(&mut file, &mut output)?;
        }
    }
    output.finish()?;
    if !replaced {
        bail!("{} has no {entry}", from.display());
    }
    Ok(())
}

/// Runs the canary `mode` on the sanitized library and asks for a report naming every `needle`.
fn canary(built: &Built, mode: &str, needles: &[&str]) -> Result<()> {
    let out = Command::new(&built.canary)
        .arg(&built.library)
        .arg(mode)
        .output()
        .with_context(|| format!("cannot start {}", built.canary.display()))?;
    let log = String::from_utf8_lossy(&out.stderr);
    let missing: Vec<&&str> = needles.iter().filter(|n| !log.contains(**n)).collect();
    if out.status.success() || !missing.is_empty() {
        eprintln!("{log}");
        bail!(
            "the canary `{mode}` was not reported as it must be ({}; missing {missing:?}): the sanitizer does not see into the FMU",
            out.status
        );
    }
    eprintln!("xtask: canary `{mode}` reported inside the FMU, as it must be");
    Ok(())
}

/// `cycles` instantiate–simulate–free cycles (FMI 2.0 and 3.0) through the packaged Linux
/// binaries, heap and resident memory checked after a warm-up (`fmu/examples/soak.rs`).
/// `cargo xtask sanitize soak 1000000` is the long run.
pub fn soak(cycles: usize) -> Result<()> {
    let (so2, so3) = crate::fmu::linux_binaries()?;
    let soak = crate::fmu::build_example("soak")?;
    let t = Instant::now();
    run(Command::new(soak).arg(&so2).arg(&so3).arg(cycles.to_string()))?;
    eprintln!("xtask: soak of {cycles} cycles took {:.1} s", t.elapsed().as_secs_f64());
    Ok(())
}
