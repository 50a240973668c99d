//! `cargo xtask firmware`: builds both firmware ELFs into `<target>/firmware/` and measures
//! them: flash and static RAM (llvm-size), panic call sites (llvm-objdump), peak stack (stack
//! painting) and instructions per step (QEMU `-icount shift=0,sleep=off` with SysTick).

use crate::{cargo, project_root, run, target_dir};
use anyhow::{anyhow, bail, Context, Result};
use isolator_link::builds::{elf_dir, Build, QEMU_ARGS};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Budgets of issue 4.
const FLASH_BUDGET: u64 = 48 * 1024;
const RAM_BUDGET: u64 = 16 * 1024;
const STACK_BUDGET: u64 = 4 * 1024;
/// Target for an event-free two-DOF step on the M4F, instructions.
const STEP_TARGET: u64 = 600;
/// Cycles per instruction assumed for a 168 MHz Cortex-M4F (STM32F4: flash wait states behind
/// the ART cache, 14-cycle divisions, load/store latency): a conservative 1.5.
const CYCLE_FACTOR: f64 = 1.5;
const M4F_HZ: f64 = 168e6;

/// Longest QEMU run of the runner script and the on-target tests, seconds.
const QEMU_TIMEOUT_S: u32 = 120;

fn firmware_dir() -> PathBuf {
    project_root().join("firmware")
}

/// Where the ELFs go: `<target>/firmware/`.
pub fn out_dir() -> PathBuf {
    elf_dir(&target_dir())
}

/// firmware/qemu-runner.sh, the cargo runner of `cargo run` in firmware/, as generated from
/// [`Build::ALL`] (the first build is the fallback).
pub fn runner_script() -> String {
    let mut cases = String::new();
    for b in &Build::ALL[1..] {
        cases += &format!("  *{}*) machine={}; cpu={} ;;\n", b.name, b.machine, b.cpu);
    }
    let d = Build::ALL[0];
    let others: Vec<String> = Build::ALL[1..].iter().map(|b| format!("`{}`", b.name)).collect();
    format!(
        r#"#!/bin/sh
# Generated from isolator_link::builds (firmware/link/src/builds.rs) by `cargo xtask firmware`;
# edit the table there, not this file (`cargo test -p xtask` checks that it is current).
# Cargo runner: boots an ELF under QEMU with semihosting on stdout, UART0 unconnected.
# The {others} build (an ELF whose path contains its name, as `cargo xtask firmware` builds it
# into firmware/target/<build>/, or ISOLATOR_BUILD=<build>) runs on its machine, everything
# else as `{}` on {}.
elf="$1"; shift
case "${{ISOLATOR_BUILD:-$elf}}" in
{cases}  *) machine={}; cpu={} ;;
esac
exec timeout {QEMU_TIMEOUT_S} qemu-system-arm -machine "$machine" -cpu "$cpu" -serial null \
  {} \
  -kernel "$elf" "$@"
"#,
        d.name,
        d.machine,
        d.machine,
        d.cpu,
        QEMU_ARGS.join(" "),
        others = others.join(", "),
    )
}

fn runner_path() -> PathBuf {
    firmware_dir().join("qemu-runner.sh")
}

/// Rewrites firmware/qemu-runner.sh if the table changed.
fn write_runner_script() -> Result<()> {
    let want = runner_script();
    if std::fs::read_to_string(runner_path()).ok().as_deref() != Some(want.as_str()) {
        eprintln!(
            "xtask: regenerating {} from isolator_link::builds",
            runner_path().display()
        );
        std::fs::write(runner_path(), want).with_context(|| format!("writing {}", runner_path().display()))?;
    }
    Ok(())
}

fn tool(candidates: &[&str]) -> Result<String> {
    for c in candidates {
        if Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
        {
            return Ok(c.to_string());
        }
    }
    bail!(
        "none of {} found; run `cargo xtask setup` (Debian package llvm) or apt-get install llvm",
        candidates.join(", ")
    )
}

/// A build's rustflags (beyond firmware/.cargo/config.toml's), with the checkout's and cargo's
/// home paths remapped: panic locations carry source paths into flash, so without this the
/// same commit's ELF is larger in a longer checkout path (CI's m7 measured 64 B more than
/// here, over its flash ratchet).
fn rustflags(b: Build) -> Vec<String> {
    let mut flags: Vec<String> = b.rustflags.iter().map(|f| f.to_string()).collect();
    let mut remap = |from: PathBuf, to: &str| {
        flags.push(format!("--remap-path-prefix={}={to}", from.display()));
    };
    remap(project_root(), "/isolator");
    let cargo_home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    if let Some(home) = cargo_home {
        remap(home, "/cargo");
    }
    flags
}

/// Builds both ELFs (firmware and on-target tests) and copies them to [`out_dir`].
pub fn build() -> Result<()> {
    let out = out_dir();
    std::fs::create_dir_all(&out)?;
    write_runner_script()?;
    for b in Build::ALL {
        let tdir = firmware_dir().join("target").join(b.name);
        let mut cmd = cargo();
        cmd.current_dir(firmware_dir())
            .args(["build", "--release", "--bins", "--features", b.feature, "--target-dir"])
            .arg(&tdir)
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("CARGO_TARGET_DIR");
        let list: Vec<String> = rustflags(b).iter().map(|f| format!("{f:?}")).collect();
        cmd.arg("--config")
            .arg(format!("target.thumbv7em-none-eabihf.rustflags=[{}]", list.join(",")));
        run(&mut cmd)?;
        let bin = tdir.join("thumbv7em-none-eabihf/release");
        for (from, to) in [
            ("isolator-firmware", b.elf_name()),
            ("isolator-selftest", b.selftest_elf_name()),
        ] {
            std::fs::copy(bin.join(from), out.join(&to))
                .with_context(|| format!("copying {} to {}", bin.join(from).display(), out.join(&to).display()))?;
        }
    }
    Ok(())
}

/// Flash (vector table, code, read-only data, .data image) and static RAM (.data, .bss), bytes.
pub fn sizes(elf: &Path) -> Result<(u64, u64)> {
    let size = tool(&["llvm-size", "llvm-size-14"])?;
    let o = Command::new(&size).arg("-A").arg(elf).output()?;
    if !o.status.success() {
        bail!("{size} -A {} failed", elf.display());
    }
    let text = String::from_utf8_lossy(&o.stdout);
    let (mut flash, mut ram) = (0, 0);
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 2 {
            continue;
        }
        let Ok(n) = f[1].parse::<u64>() else { continue };
        match f[0] {
            ".vector_table" | ".text" | ".rodata" => flash += n,
            ".data" => {
                flash += n;
                ram += n
            }
            ".bss" | ".uninit" => ram += n,
            _ => {}
        }
    }
    Ok((flash, ram))
}

/// Call sites of panic entry points (`core::panicking::*`, bounds and slice-index checks,
/// `unwrap`/`expect` failures) outside the panic machinery itself.
pub fn panic_sites(elf: &Path) -> Result<usize> {
    let objdump = tool(&["llvm-objdump", "llvm-objdump-14"])?;
    let o = Command::new(&objdump)
        .args(["-d", "--demangle", "--no-show-raw-insn", "--mcpu=cortex-m7"])
        .arg(elf)
        .output()?;
    if !o.status.success() {
        bail!("{objdump} -d {} failed", elf.display());
    }
    let is_panic = |s: &str| {
        s.contains("core::panicking::")
            || s.contains("panic_bounds_check")
            || s.contains("slice_index_fail")
            || s.contains("slice_start_index")
            || s.contains("slice_end_index")
            || s.contains("index_order_fail")
            || s.contains("unwrap_failed")
            || s.contains("expect_failed")
            || s.contains("rust_begin_unwind")
            || s.contains("panic_fmt")
    };
    let text = String::from_utf8_lossy(&o.stdout);
    let mut in_panic_fn = false;
    let mut count = 0;
    for line in text.lines() {
        if line.ends_with(">:") {
            in_panic_fn = is_panic(line) || line.contains("core::fmt") || line.contains("panic");
            continue;
        }
        // `    6a4:      \tbl\t0x368c <core::slice::index::slice_index_fail> @ imm = #12260`
        let Some((addr, ins)) = line.split_once(':') else {
            continue;
        };
        if addr.trim().is_empty() || !addr.trim().chars().all(|c| c.is_ascii_hexdigit()) {
            continue;
        }
        let mnemonic = ins.split_whitespace().next().unwrap_or("");
        if matches!(mnemonic, "bl" | "b" | "b.w" | "blx") && !in_panic_fn {
            if let Some(target) = ins.split('<').nth(1) {
                if is_panic(target) {
                    count += 1;
                }
            }
        }
    }
    Ok(count)
}

/// The committed ratchets (`firmware/ratchet.txt`: `key = value` lines).
fn ratchet(key: &str) -> Result<u64> {
    let path = firmware_dir().join("ratchet.txt");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .filter_map(|l| l.split_once('='))
        .find(|(k, _)| k.trim() == key)
        .and_then(|(_, v)| v.trim().parse().ok())
        .ok_or_else(|| anyhow!("{}: no `{key} = N` line", path.display()))
}

/// What a firmware run reported (the qemu backend's summary line).
#[derive(Debug, Default)]
pub struct RunStats {
    pub steps: u64,
    pub mean: u64,
    pub event_free: u64,
    pub min: u64,
    pub max: u64,
    pub stack: u64,
    pub stack_run: u64,
    pub peak_x1: f64,
    pub peak_x2: f64,
}

/// Numbers after `key` in `text`.
fn number_after(text: &str, key: &str) -> Option<f64> {
    let rest = &text[text.find(key)? + key.len()..];
    let s: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '-' || *c == 'e')
        .collect();
    s.parse().ok()
}

/// Runs the paper's headline two-DOF case (k2 = 2.5, F = 3.1; T_p = T1 in 1000 steps, the
/// CLI's default) on `backend` and reads its peaks (and the firmware's statistics).
pub fn headline(isolator: &Path, backend: &str) -> Result<RunStats> {
    let csv = target_dir().join(format!("firmware/headline-{backend}.csv"));
    std::fs::create_dir_all(out_dir())?;
    let o = Command::new(isolator)
        .args(["simulate", "--backend", backend, "--set", "k2=2.5", "--set", "F=3.1"])
        .arg("--csv")
        .arg(&csv)
        .env("ISOLATOR_FIRMWARE_DIR", out_dir())
        .output()
        .with_context(|| format!("cannot run {}", isolator.display()))?;
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() {
        bail!("isolator simulate --backend {backend} failed: {err}");
    }
    let mut s = RunStats {
        peak_x1: number_after(&out, "peak_x1 =").unwrap_or(f64::NAN),
        peak_x2: number_after(&out, "peak_x2 =").unwrap_or(f64::NAN),
        ..Default::default()
    };
    if backend.starts_with("qemu") {
        let line = err
            .lines()
            .find(|l| l.starts_with(&format!("{backend}:")))
            .ok_or_else(|| anyhow!("no statistics line from {backend}: {err}"))?;
        let g = |k: &str| {
            number_after(line, k)
                .map(|v| v as u64)
                .ok_or_else(|| anyhow!("`{k}` not in `{line}`"))
        };
        s.steps = g(":")?;
        s.mean = g("overruns,")?;
        s.event_free = g("event-free")?;
        s.min = g("min")?;
        s.max = g("max")?;
        s.stack = g("peak stack")?;
        s.stack_run = g("B (")?;
    }
    Ok(s)
}

/// Runs one build's on-target unit tests under QEMU; their output and exit status.
pub fn selftest(b: Build) -> Result<String> {
    let name = b.name;
    let elf = out_dir().join(b.selftest_elf_name());
    let o = Command::new("timeout")
        .arg(QEMU_TIMEOUT_S.to_string())
        .args([
            "qemu-system-arm",
            "-machine",
            b.machine,
            "-cpu",
            b.cpu,
            "-serial",
            "null",
        ])
        .args(QEMU_ARGS)
        .arg("-kernel")
        .arg(&elf)
        .output()
        .map_err(|e| anyhow!("cannot start qemu-system-arm ({e}); run `cargo xtask setup`"))?;
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    eprint!("{text}");
    let closing = text
        .lines()
        .rev()
        .find(|l| l.ends_with(" failed") && l.contains(" passed, "));
    match (o.status.success(), closing) {
        (true, Some(l)) if l.ends_with(" 0 failed") => Ok(text),
        (_, l) => bail!(
            "on-target tests of {name} failed ({}; closing line {:?}): {}",
            o.status,
            l,
            String::from_utf8_lossy(&o.stderr)
        ),
    }
}

/// `cargo xtask firmware`: build and print every budget.
pub fn report() -> Result<()> {
    build()?;
    let iso = crate::build_isolator("release")?;
    println!(
        "{:<5} {:>14} {:>14} {:>20} {:>22} {:>12}",
        "build", "flash [B]", "static RAM [B]", "stack run/all [B]", "instr/step free/mean", "panic sites"
    );
    let mut over = vec![];
    let mut m4f_free = 0;
    let mut m4f_max = 0;
    for b in Build::ALL {
        let name = b.name;
        let elf = out_dir().join(b.elf_name());
        let (flash, ram) = sizes(&elf)?;
        let panics = panic_sites(&elf)?;
        let s = headline(&iso, &format!("qemu-{name}"))?;
        for (what, value, budget) in [
            ("flash", flash, FLASH_BUDGET),
            ("static RAM", ram, RAM_BUDGET),
            ("stack while stepping", s.stack_run, STACK_BUDGET),
            ("stack with set-up", s.stack, STACK_BUDGET),
        ] {
            if value > budget {
                over.push(format!("{name}: {what} {value} B > {budget} B"));
            }
        }
        if name == "m4f" {
            m4f_free = s.event_free;
            m4f_max = s.max;
        }
        println!(
            "{name:<5} {:>14} {:>14} {:>20} {:>22} {panics:>12}",
            format!("{flash} / {FLASH_BUDGET}"),
            format!("{ram} / {RAM_BUDGET}"),
            format!("{} / {}", s.stack_run, s.stack),
            format!("{} / {}", s.event_free, s.mean),
        );
    }
    let rate = |instr: u64| M4F_HZ / (instr.max(1) as f64 * CYCLE_FACTOR);
    println!("m4f event-free two-DOF step: {m4f_free} instructions (target <= {STEP_TARGET}); worst step {m4f_max}");
    println!(
        "168 MHz Cortex-M4F at {CYCLE_FACTOR} cycles/instruction: {:.0} steps/s event-free, {:.0} steps/s guaranteed by the worst step",
        rate(m4f_free),
        rate(m4f_max)
    );
    println!(
        "stack budget {STACK_BUDGET} B: 'run' is the stepping after set-up; 'all' is the peak since reset, set-up (Simulator::configure) included"
    );
    for o in &over {
        println!("OVER BUDGET: {o}");
    }
    if m4f_free > STEP_TARGET {
        println!("OVER TARGET: m4f event-free step {m4f_free} > {STEP_TARGET} instructions");
    }
    println!("ELFs in {}", out_dir().display());
    Ok(())
}

/// The checks of `cargo xtask test`: format and clippy of the firmware crates, the build,
/// flash/RAM/stack budgets, the flash, panic-site, stack and step-cost ratchets.
pub fn check() -> Result<()> {
    // rustfmt on the crate roots (it follows their modules); `cargo fmt --all` here would also
    // reach the core through the path dependency.
    run(Command::new("rustfmt")
        .current_dir(firmware_dir())
        .args(["--check", "--edition", "2021"])
        .args([
            "build.rs",
            "src/lib.rs",
            "src/main.rs",
            "src/bin/selftest.rs",
            "stepper/src/lib.rs",
        ]))?;
    for b in Build::ALL {
        let tdir = firmware_dir().join("target").join(b.name);
        run(cargo()
            .current_dir(firmware_dir())
            .args([
                "clippy",
                "--release",
                "--workspace",
                "--bins",
                "--features",
                b.feature,
                "--target-dir",
            ])
            .arg(&tdir)
            .args(["--", "-D", "warnings"])
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_TARGET_DIR"))?;
    }
    build()?;
    let iso = crate::build_isolator(crate::CHECKS)?;
    let mut problems = vec![];
    for b in Build::ALL {
        let name = b.name;
        let elf = out_dir().join(b.elf_name());
        let (flash, ram) = sizes(&elf)?;
        let panics = panic_sites(&elf)? as u64;
        let allowed = ratchet(&format!("panic_sites.{name}"))?;
        let s = headline(&iso, &format!("qemu-{name}"))?;
        eprintln!(
            "{name}: flash {flash} B, static RAM {ram} B, stack {} B stepping ({} B with set-up), {} instructions per event-free step, {panics} panic call sites (ratchet {allowed})",
            s.stack_run, s.stack, s.event_free
        );
        if flash > FLASH_BUDGET {
            problems.push(format!("{name}: flash {flash} B > {FLASH_BUDGET} B"));
        }
        // The budget is 48 KiB; the ratchet makes every growth a decision (the m4f's margin is
        // a few hundred bytes, see firmware/ratchet.txt).
        let flash_allowed = ratchet(&format!("flash.{name}"))?;
        if flash > flash_allowed {
            problems.push(format!(
                "{name}: flash {flash} B > the ratchet {flash_allowed} B (firmware/ratchet.txt): make it smaller, \
                 or raise the ratchet with the reason"
            ));
        }
        if ram > RAM_BUDGET {
            problems.push(format!("{name}: static RAM {ram} B > {RAM_BUDGET} B"));
        }
        // The budget is 4 KiB; the ratchet holds each build's line below it (the m7's f64 Taylor
        // workspace in the core's stepper leaves it the thinner margin, see firmware/ratchet.txt).
        let stack_allowed = ratchet(&format!("stack_stepping.{name}"))?;
        if s.stack_run > stack_allowed {
            problems.push(format!(
                "{name}: stack while stepping {} B > the ratchet {stack_allowed} B",
                s.stack_run
            ));
        }
        if s.stack_run > STACK_BUDGET {
            eprintln!(
                "{name}: stack while stepping {} B is over the {STACK_BUDGET} B budget (core change needed, see firmware/README.md)",
                s.stack_run
            );
        }
        if panics > allowed {
            problems.push(format!(
                "{name}: {panics} panic call sites > the ratchet {allowed} (firmware/ratchet.txt); remove the new ones"
            ));
        } else if panics < allowed {
            eprintln!("{name}: {panics} panic call sites < ratchet {allowed}: lower panic_sites.{name} in firmware/ratchet.txt");
        }
        let step_allowed = ratchet(&format!("instructions_event_free.{name}"))?;
        if s.event_free > step_allowed {
            problems.push(format!(
                "{name}: {} instructions per event-free step > the ratchet {step_allowed}",
                s.event_free
            ));
        }
    }
    if !problems.is_empty() {
        bail!("{}", problems.join("; "));
    }
    Ok(())
}

/// The on-target unit tests of both builds.
pub fn selftests() -> Result<()> {
    for b in Build::ALL {
        selftest(b)?;
    }
    Ok(())
}

/// The host-side firmware tests (reference cases, Step input, link robustness) through QEMU.
pub fn host_tests() -> Result<()> {
    run(cargo()
        .args([
            "test",
            "--profile",
            crate::CHECKS,
            "-p",
            "host_tests",
            "--features",
            "firmware",
        ])
        .args([
            "--test",
            "firmware_reference",
            "--test",
            "firmware_external",
            "--test",
            "firmware_link",
        ])
        .env("ISOLATOR_FIRMWARE_DIR", out_dir()))?;
    run(cargo()
        .args([
            "clippy",
            "-p",
            "host_tests",
            "--features",
            "firmware",
            "--tests",
            "--",
            "-D",
            "warnings",
        ])
        .env("ISOLATOR_FIRMWARE_DIR", out_dir()))
}

/// The headline case on both firmware builds beside the native run (for `cargo xtask demo`).
pub fn demo() -> Result<()> {
    build()?;
    let iso = crate::build_isolator("release")?;
    println!("\nheadline case k2 = 2.5, F = 3.1 (T_p = T1, 1000 steps) on the firmware:");
    println!(
        "{:<10} {:>14} {:>14} {:>22}",
        "backend", "peak_x1 [m]", "peak_x2 [m]", "instructions/step"
    );
    for backend in ["native", "qemu-m4f", "qemu-m7"] {
        let s = headline(&iso, backend)?;
        let instr = if backend == "native" {
            "-".to_string()
        } else {
            format!("{} (event-free {})", s.mean, s.event_free)
        };
        println!("{backend:<10} {:>14.9} {:>14.9} {instr:>22}", s.peak_x1, s.peak_x2);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn runner_script_is_current() {
        let path = super::runner_path();
        let committed = std::fs::read_to_string(&path).unwrap();
        assert!(
            committed == super::runner_script(),
            "{} is not the one generated from isolator_link::builds; run `cargo xtask firmware`",
            path.display()
        );
    }
}
