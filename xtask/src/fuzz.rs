//! `cargo xtask fuzz [--seconds N | --runs N] [--merge] [--sanitizer NAME] [TARGET ...]`: the
//! cargo-fuzz (libFuzzer) targets of `fuzz/`, each from its committed corpus, with
//! AddressSanitizer (cargo-fuzz's default, so that LeakSanitizer checks every input too; `--sanitizer
//! none` runs the safe-Rust targets several times faster for a long run). Without TARGETs, every target
//! `cargo fuzz list` names: a target added to fuzz/Cargo.toml is run without changing this file.
//!
//! libFuzzer writes the inputs it finds into the first corpus directory it is given, so each
//! run gets a scratch directory under target/ first and the committed `fuzz/corpus/TARGET`
//! second: a run never changes the committed corpus. The scratch directory starts empty, so a
//! run is always "from the committed corpus". Findings go to `fuzz/artifacts/TARGET/`
//! (ignored by git); the run fails with the reproducing command. With `--merge`, the inputs
//! of the run that reach edges the committed corpus does not are added to it afterwards (a
//! set cover over edges: few, small files), which is how the committed corpora grow.
//!
//! On a bare machine it installs what it needs: the nightly toolchain (cargo-fuzz needs
//! `-Z sanitizer`) and cargo-fuzz itself.

use crate::{describe, project_root, run, target_dir};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// What `cargo xtask test` runs: every target for this long (s).
pub const CI_SECONDS: u64 = 20;

/// A single input taking longer than this (s) is a finding (a hang). Above the slowest
/// accepted call: a doStep of the 1e7 internal steps the core allows in one call takes about
/// 0.7 s natively and 13 s of CPU under ASan and coverage (measured), and the targets let an
/// input make two or three such calls; with room for a loaded machine.
const TIMEOUT_SECONDS: u64 = 60;

/// Memory limit of one fuzzing process (MB): ASan's quarantine alone holds 256 MB.
const RSS_LIMIT_MB: u64 = 2048;

/// Inputs are capped at this many bytes: every committed seed is smaller, and small inputs
/// keep the corpus files small and the runs fast.
const MAX_LEN: usize = 4096;

/// Build options given to both `cargo fuzz build` and `cargo fuzz run` (the same, so the run
/// does not rebuild): more codegen units than cargo-fuzz's default of one build the
/// instrumented core and nalgebra several times faster, at little cost in speed.
const BUILD_OPTIONS: [&str; 2] = ["--codegen-units", "16"];

/// cargo-fuzz's own default.
const DEFAULT_SANITIZER: &str = "address";

/// How long each target runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    Seconds(u64),
    Runs(u64),
}

/// What `cargo xtask fuzz` was asked to do.
#[derive(Debug, PartialEq)]
struct Options {
    budget: Budget,
    /// Add the run's new inputs to the committed corpus.
    merge: bool,
    /// cargo-fuzz's `--sanitizer` (address, none, ...).
    sanitizer: String,
    /// Empty: every target.
    targets: Vec<String>,
}

/// `cargo xtask fuzz` with its arguments.
pub fn main(args: &[String]) -> Result<()> {
    fuzz(&parse(args)?)
}

/// The check of `cargo xtask test`: every target for [`CI_SECONDS`] from its committed corpus.
pub fn check() -> Result<()> {
    fuzz(&Options {
        budget: Budget::Seconds(CI_SECONDS),
        merge: false,
        sanitizer: DEFAULT_SANITIZER.into(),
        targets: vec![],
    })
}

fn parse(args: &[String]) -> Result<Options> {
    let (mut budget, mut merge) = (Budget::Seconds(CI_SECONDS), false);
    let mut sanitizer = DEFAULT_SANITIZER.to_string();
    let mut targets = vec![];
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut number = |what: &str| -> Result<u64> {
            let v = it.next().with_context(|| format!("{what} needs a number"))?;
            v.parse().with_context(|| format!("{what} {v}: not a whole number"))
        };
        match a.as_str() {
            "--seconds" => budget = Budget::Seconds(number("--seconds")?),
            "--runs" => budget = Budget::Runs(number("--runs")?),
            "--merge" => merge = true,
            "--sanitizer" => sanitizer = it.next().context("--sanitizer needs a name (address, none)")?.clone(),
            s if s.starts_with('-') => {
                bail!(
                    "unknown option {s}; usage: cargo xtask fuzz [--seconds N | --runs N] [--merge] [--sanitizer NAME] [TARGET ...]"
                )
            }
            t => targets.push(t.to_string()),
        }
    }
    Ok(Options {
        budget,
        merge,
        sanitizer,
        targets,
    })
}

fn fuzz_dir() -> PathBuf {
    project_root().join("fuzz")
}

/// Nightly cargo in fuzz/ (`rustup run nightly cargo`, which holds whatever PATH and
/// rust-toolchain.toml say), without the variables of the cargo that runs xtask (they name the
/// stable one) and with fuzz/'s own target directory (a CARGO_TARGET_DIR shared with the root
/// workspace would make the two builds, with their different flags, undo each other).
fn nightly_cargo() -> Command {
    let mut c = Command::new("rustup");
    c.args(["run", "nightly", "cargo"]).current_dir(fuzz_dir());
    for v in [
        "CARGO",
        "RUSTC",
        "RUSTDOC",
        "RUSTUP_TOOLCHAIN",
        "CARGO_TARGET_DIR",
        "RUSTFLAGS",
    ] {
        c.env_remove(v);
    }
    c
}

/// Installs the nightly toolchain and cargo-fuzz if they are missing.
fn ensure_tools() -> Result<()> {
    crate::setup::nightly()?;
    let has_fuzz = nightly_cargo()
        .args(["fuzz", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_fuzz {
        // A debug build: cargo-fuzz only runs cargo, and builds in 1 min instead of 4 (measured).
        run(crate::cargo().args(["install", "cargo-fuzz", "--locked", "--debug"])).context(
            "cannot install cargo-fuzz: run `cargo install cargo-fuzz --locked --debug` where crates.io is reachable",
        )?;
    }
    Ok(())
}

/// The targets fuzz/Cargo.toml declares.
fn list() -> Result<Vec<String>> {
    let out = nightly_cargo()
        .args(["fuzz", "list"])
        .output()
        .context("cargo fuzz list")?;
    if !out.status.success() {
        bail!("`cargo fuzz list` failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(String::from)
        .collect())
}

/// Runs the targets for their budget each; fails at the first finding.
fn fuzz(o: &Options) -> Result<()> {
    ensure_tools()?;
    let all = list()?;
    let targets = if o.targets.is_empty() {
        all.clone()
    } else {
        o.targets.clone()
    };
    if let Some(t) = targets.iter().find(|t| !all.contains(t)) {
        bail!("no fuzz target {t}; fuzz/Cargo.toml has {}", all.join(", "));
    }
    let t = Instant::now();
    // One build for all: the targets share their instrumented dependencies.
    let build = [BUILD_OPTIONS[0], BUILD_OPTIONS[1], "--sanitizer", &o.sanitizer];
    run(nightly_cargo().args(["fuzz", "build"]).args(build))?;
    eprintln!("fuzz build: {:.0} s", t.elapsed().as_secs_f64());
    let mut rows = vec![];
    for target in &targets {
        rows.push(run_target(target, o.budget, &build)?);
        if o.merge {
            merge(target, &build)?;
        }
    }
    println!("{}", Stats::HEADER);
    for r in &rows {
        println!("{r}");
    }
    Ok(())
}

/// One target's run: scratch corpus first, committed corpus second.
fn run_target(target: &str, budget: Budget, build: &[&str]) -> Result<Stats> {
    let committed = fuzz_dir().join("corpus").join(target);
    std::fs::create_dir_all(&committed)?;
    let work = target_dir().join("fuzz");
    let scratch = work.join("corpus").join(target);
    if scratch.exists() {
        std::fs::remove_dir_all(&scratch)?;
    }
    std::fs::create_dir_all(&scratch)?;
    let log_path = work.join(format!("{target}.log"));
    let limit = match budget {
        Budget::Seconds(s) => format!("-max_total_time={s}"),
        Budget::Runs(n) => format!("-runs={n}"),
    };
    let mut cmd = nightly_cargo();
    cmd.args(["fuzz", "run"])
        .args(build)
        .arg(target)
        .arg(&scratch)
        .arg(&committed)
        .args([
            "--".to_string(),
            limit,
            format!("-timeout={TIMEOUT_SECONDS}"),
            format!("-rss_limit_mb={RSS_LIMIT_MB}"),
            format!("-max_len={MAX_LEN}"),
            "-print_final_stats=1".into(),
        ]);
    eprintln!("+ {}  (log: {})", describe(&cmd), log_path.display());
    let log = std::fs::File::create(&log_path)?;
    let status = cmd
        .stdout(log.try_clone()?)
        .stderr(log)
        .status()
        .context("cannot start cargo fuzz run")?;
    let text = std::fs::read_to_string(&log_path).unwrap_or_default();
    if !status.success() {
        let tail: Vec<&str> = text.lines().rev().take(60).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        bail!(
            "fuzz target {target} found a problem ({status}); the input is in fuzz/artifacts/{target}/ \
             (reproduce: cd fuzz && cargo +nightly fuzz run {target} artifacts/{target}/<file>); \
             full log {}:\n{}",
            log_path.display(),
            tail.join("\n")
        );
    }
    Stats::parse(target, &text, &[&scratch, &committed])
}

/// Adds the inputs of the scratch corpus that reach edges the committed corpus does not to
/// it (libFuzzer's set-cover merge over edges, hit counts ignored, into the first directory).
fn merge(target: &str, build: &[&str]) -> Result<()> {
    let committed = fuzz_dir().join("corpus").join(target);
    let scratch = target_dir().join("fuzz").join("corpus").join(target);
    let before = std::fs::read_dir(&committed)?.count();
    run(nightly_cargo()
        .args(["fuzz", "run"])
        .args(build)
        .arg(target)
        .arg(&committed)
        .arg(&scratch)
        .args(["--", "-set_cover_merge=1", "-use_counters=0"])
        .arg(format!("-rss_limit_mb={RSS_LIMIT_MB}")))?;
    let after = std::fs::read_dir(&committed)?.count();
    eprintln!("{target}: {} new inputs in {}", after - before, committed.display());
    Ok(())
}

/// What a run reports: libFuzzer's final statistics and its last status line.
#[derive(Debug, PartialEq)]
struct Stats {
    target: String,
    executions: u64,
    per_second: u64,
    /// Covered edges and features (`cov:` and `ft:`).
    cov: u64,
    ft: u64,
    /// Inputs in the committed plus the scratch corpus after the run, and their bytes.
    corpus_files: usize,
    corpus_bytes: u64,
    new_units: u64,
    peak_rss_mb: u64,
    slowest_s: u64,
}

impl Stats {
    const HEADER: &'static str =
        "target            executions   exec/s     cov      ft   corpus (files, KB)   new   rss MB   slowest s";

    fn parse(target: &str, log: &str, dirs: &[&Path]) -> Result<Stats> {
        let stat = |name: &str| -> Result<u64> {
            log.lines()
                .find_map(|l| l.strip_prefix(&format!("stat::{name}:")))
                .with_context(|| format!("{target}: no stat::{name} in libFuzzer's output"))?
                .trim()
                .parse()
                .with_context(|| format!("{target}: stat::{name} is not a number"))
        };
        let last = log
            .lines()
            .rev()
            .find(|l| l.contains(" cov: ") && l.contains(" ft: "))
            .with_context(|| format!("{target}: no coverage line in libFuzzer's output"))?;
        let field = |name: &str| -> u64 {
            last.split_whitespace()
                .skip_while(|w| *w != name)
                .nth(1)
                .and_then(|v| v.parse().ok())
                .unwrap_or(0)
        };
        let (mut corpus_files, mut corpus_bytes) = (0, 0);
        for d in dirs {
            for e in std::fs::read_dir(d)? {
                let m = e?.metadata()?;
                if m.is_file() {
                    corpus_files += 1;
                    corpus_bytes += m.len();
                }
            }
        }
        Ok(Stats {
            target: target.to_string(),
            executions: stat("number_of_executed_units")?,
            per_second: stat("average_exec_per_sec")?,
            cov: field("cov:"),
            ft: field("ft:"),
            corpus_files,
            corpus_bytes,
            new_units: stat("new_units_added")?,
            peak_rss_mb: stat("peak_rss_mb")?,
            slowest_s: stat("slowest_unit_time_sec")?,
        })
    }
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:<16} {:>11} {:>8} {:>7} {:>7}   {:>8} {:>10.1}   {:>5} {:>8} {:>11}",
            self.target,
            self.executions,
            self.per_second,
            self.cov,
            self.ft,
            self.corpus_files,
            self.corpus_bytes as f64 / 1024.0,
            self.new_units,
            self.peak_rss_mb,
            self.slowest_s
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments() {
        let args = |s: &str| s.split_whitespace().map(String::from).collect::<Vec<_>>();
        assert_eq!(
            parse(&[]).unwrap(),
            Options {
                budget: Budget::Seconds(CI_SECONDS),
                merge: false,
                sanitizer: "address".into(),
                targets: vec![]
            }
        );
        assert_eq!(
            parse(&args("--runs 10000000 fmu_state --merge --sanitizer none fmu_calls")).unwrap(),
            Options {
                budget: Budget::Runs(10_000_000),
                merge: true,
                sanitizer: "none".into(),
                targets: args("fmu_state fmu_calls")
            }
        );
        assert_eq!(parse(&args("--seconds 5")).unwrap().budget, Budget::Seconds(5));
        assert!(parse(&args("--seconds")).is_err());
        assert!(parse(&args("--sanitizer")).is_err());
        assert!(parse(&args("--seconds x")).is_err());
        assert!(parse(&args("--bogus")).is_err());
    }

    #[test]
    fn statistics_from_a_libfuzzer_log() {
        let dir = std::env::temp_dir().join(format!("xtask-fuzz-stats-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a"), [0u8; 100]).unwrap();
        let log = "#2\tINITED cov: 10 ft: 11 corp: 1/1b exec/s: 0 rss: 44Mb\n\
                   #1651\tDONE   cov: 1090 ft: 2005 corp: 9/98b lim: 17 exec/s: 53 rss: 460Mb\n\
                   Done 1651 runs in 31 second(s)\n\
                   stat::number_of_executed_units: 1651\n\
                   stat::average_exec_per_sec:     53\n\
                   stat::new_units_added:          8\n\
                   stat::slowest_unit_time_sec:    0\n\
                   stat::peak_rss_mb:              460\n";
        let s = Stats::parse("t", log, &[&dir]).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(
            s,
            Stats {
                target: "t".into(),
                executions: 1651,
                per_second: 53,
                cov: 1090,
                ft: 2005,
                corpus_files: 1,
                corpus_bytes: 100,
                new_units: 8,
                peak_rss_mb: 460,
                slowest_s: 0,
            }
        );
        assert!(Stats::parse("t", "no stats", &[]).is_err());
    }
}
