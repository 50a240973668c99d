//! `cargo xtask fmu`: builds the cdylib for every platform of [`platforms::PLATFORMS`] and
//! packages `target/fmu/FrictionIsolator.fmu` (FMI 2.0) and `target/fmu/FrictionIsolator-fmi3.fmu`
//! (FMI 3.0; the same binaries: both versions' exports sit side by side) — modelDescription.xml
//! generated from the FMU crate's variable table, the binaries, documentation, FMI-LS-REF
//! reference results — plus the cross-check files.

mod documentation;
pub mod platforms;
mod reference;

use crate::{cargo, project_root, run, target_dir};
use anyhow::{bail, Context, Result};
use fmu_description::model_description::{self as md, MODEL_NAME};
use fmu_description::paths;
use isolator_core::{Params, Simulator};
use reference::{in_csv, readme, ref_opt, reference};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::Command;

/// Directory of the FMUs and their cross-check files.
pub use fmu_description::paths::fmu_dir as out_dir;
/// The two FMI versions this FMU is packaged for.
pub use fmu_description::paths::Fmi;

/// Path of the FMI 2.0 FMU this task writes.
pub fn fmu_path() -> PathBuf {
    paths::built_fmu(Fmi::V2)
}

/// Path of the FMI 3.0 FMU this task writes.
pub fn fmu3_path() -> PathBuf {
    paths::built_fmu(Fmi::V3)
}

/// `cargo xtask fmu [test|memcheck|platforms|demo]`.
pub fn main(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        None => build().map(|_| ()),
        Some("test") => tests(),
        Some("memcheck") => memcheck(),
        Some("demo") => demo(),
        Some("platforms") => platforms::tests(),
        Some(other) => bail!("unknown `cargo xtask fmu {other}`; expected nothing, test, memcheck, platforms or demo"),
    }
}

/// A built binary for one platform.
struct Binary {
    platform: &'static platforms::Platform,
    bytes: Vec<u8>,
}

/// Writes one FMU of version `fmi` with the binaries of every platform it names to `path`.
fn package(fmi: Fmi, path: &std::path::Path, binaries: &[Binary], reference: &str) -> Result<()> {
    let xml = match fmi {
        Fmi::V2 => md::fmi2_model_description(),
        Fmi::V3 => md::fmi3_model_description(),
    };
    let mut files: Vec<(String, Vec<u8>)> = vec![("modelDescription.xml".into(), xml.into_bytes())];
    for b in binaries {
        let folder = match fmi {
            Fmi::V2 => b.platform.fmi2,
            Fmi::V3 => Some(b.platform.fmi3),
        };
        if let Some(folder) = folder {
            files.push((format!("binaries/{folder}/{}", b.platform.file_name()), b.bytes.clone()));
        }
    }
    files.extend(documentation::files(fmi));
    files.extend(reference::files(reference));
    let tmp = path.with_extension("fmu.tmp");
    {
        let file = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut zip = zip::ZipWriter::new(file);
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, data) in &files {
            zip.start_file(name.as_str(), opts)?;
            zip.write_all(data)?;
        }
        zip.finish()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// Builds the release cdylib and writes both FMUs and the cross-check files; returns the FMI
/// 2.0 FMU's path (the FMI 3.0 one is [`fmu3_path`]).
pub fn build() -> Result<PathBuf> {
    let binaries = platforms::PLATFORMS
        .iter()
        .map(|platform| {
            Ok(Binary {
                platform,
                bytes: platform.fmu_binary()?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let out = out_dir();
    std::fs::create_dir_all(&out)?;
    let reference = reference()?;
    let path = fmu_path();
    package(Fmi::V2, &path, &binaries, &reference)?;
    package(Fmi::V3, &fmu3_path(), &binaries, &reference)?;
    std::fs::write(out.join(format!("{MODEL_NAME}_ref.csv")), reference)?;
    std::fs::write(out.join(format!("{MODEL_NAME}_in.csv")), in_csv())?;
    std::fs::write(out.join(format!("{MODEL_NAME}_ref.opt")), ref_opt())?;
    std::fs::write(out.join("ReadMe.md"), readme())?;
    let folders = |fmi: fn(&platforms::Platform) -> Option<&str>| -> String {
        platforms::PLATFORMS
            .iter()
            .filter_map(fmi)
            .collect::<Vec<_>>()
            .join(", ")
    };
    eprintln!(
        "xtask: wrote {} (guid {}; binaries {})",
        path.display(),
        md::guid(),
        folders(|p| p.fmi2)
    );
    eprintln!(
        "xtask: wrote {} (instantiationToken {}; binaries {})",
        fmu3_path().display(),
        md::instantiation_token(),
        folders(|p| Some(p.fmi3))
    );
    Ok(path)
}

/// The FMUs' integration tests (FMI 2.0 and FMI 3.0 C APIs, importers, fmi-rs, fmi-sim, the
/// CLI's FMU backends' log), against the FMUs just built.
pub fn tests() -> Result<()> {
    let fmu = build()?;
    let python = crate::setup::venv()?;
    let fmi_sim = crate::setup::fmi_sim()?;
    run(cargo()
        .args(["test", "--profile", crate::CHECKS, "-p", "host_tests"])
        .args([
            "--test",
            "fmu_capi",
            "--test",
            "fmu_fmi3_capi",
            "--test",
            "fmu_importers",
            "--test",
            "fmu_package",
        ])
        .env(Fmi::V2.env_var(), &fmu)
        .env(Fmi::V3.env_var(), fmu3_path())
        .env("ISOLATOR_PYTHON", &python)
        .env("ISOLATOR_FMI_SIM", &fmi_sim))?;
    // The CLI's FMU backends print the FMUs' own log (run as the installed command would be).
    run(cargo()
        .args([
            "test",
            "--profile",
            crate::CHECKS,
            "-p",
            "isolator-cli",
            "--test",
            "fmu_log",
        ])
        .env(Fmi::V2.env_var(), &fmu)
        .env(Fmi::V3.env_var(), fmu3_path()))
}

/// Builds the `isolator-fmu` example `name` (a C-API driver: memcheck, soak) in the checks'
/// profile and returns its path.
pub fn build_example(name: &str) -> Result<PathBuf> {
    run(cargo().args([
        "build",
        "--profile",
        crate::CHECKS,
        "-p",
        "isolator-fmu",
        "--example",
        name,
    ]))?;
    Ok(target_dir().join(crate::CHECKS).join("examples").join(name))
}

/// The Linux x86-64 binaries inside the FMI 2.0 and FMI 3.0 FMUs (built first), extracted for
/// the programs that load them directly (memcheck, the soak).
pub fn linux_binaries() -> Result<(PathBuf, PathBuf)> {
    let fmu = build()?;
    // The binary inside the FMU, not the build's copy.
    let so = out_dir().join("memcheck/friction_isolator.so");
    std::fs::create_dir_all(so.parent().unwrap())?;
    let so3 = out_dir().join("memcheck/fmi3/friction_isolator.so");
    std::fs::create_dir_all(so3.parent().unwrap())?;
    for (fmu, platform, so) in [(&fmu, "linux64", &so), (&fmu3_path(), "x86_64-linux", &so3)] {
        let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu)?)?;
        let mut entry = archive.by_name(&format!("binaries/{platform}/{}.so", md::MODEL_IDENTIFIER))?;
        std::io::copy(&mut entry, &mut std::fs::File::create(so)?)?;
    }
    Ok((so, so3))
}

/// valgrind memcheck of full instantiate-simulate-free cycles through the packaged binaries
/// (FMI 2.0 and FMI 3.0).
pub fn memcheck() -> Result<()> {
    let (so, so3) = linux_binaries()?;
    if Command::new("valgrind").arg("--version").output().is_err() {
        bail!("valgrind not found; run: cargo xtask setup (or apt-get install -y valgrind)");
    }
    let exe = build_example("memcheck")?;
    let out = Command::new("valgrind")
        .args([
            "--tool=memcheck",
            "--leak-check=full",
            "--show-leak-kinds=definite,indirect,possible",
            "--errors-for-leak-kinds=definite,indirect,possible",
            "--error-exitcode=97",
        ])
        .arg(&exe)
        .arg(&so)
        .arg(&so3)
        .current_dir(project_root())
        .output()
        .context("cannot start valgrind")?;
    let log = String::from_utf8_lossy(&out.stderr);
    let summary: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("ERROR SUMMARY") || l.contains("definitely lost") || l.contains("in use at exit"))
        .collect();
    eprintln!("{}", summary.join("\n"));
    if !out.status.success() {
        eprintln!("{log}");
        bail!("valgrind memcheck failed ({})", out.status);
    }
    println!("{}", String::from_utf8_lossy(&out.stdout).trim());
    Ok(())
}

/// For `cargo xtask demo`: the paper cases in fmpy through the FMU, peaks beside the native core.
pub fn demo() -> Result<()> {
    let fmu = build()?;
    let python = crate::setup::venv()?;
    let script = project_root().join("host_tests/python/fmpy_demo.py");
    let cases: &[(&str, &[(&str, f64)])] = &[
        ("sdof_F0", &[("configuration", 1.0), ("F", 0.0)]),
        ("sdof_F4", &[("configuration", 1.0), ("F", 4.0)]),
        ("sdof_F5", &[("configuration", 1.0), ("F", 5.0)]),
        ("tdof_k0.4_F0.6", &[("k2", 0.4), ("F", 0.6)]),
        ("tdof_k2.5_F3.1", &[("k2", 2.5), ("F", 3.1)]),
    ];
    println!("\nFMU in fmpy ({}):", fmu.display());
    println!(
        "{:<16} {:>14} {:>14} {:>10}",
        "case", "native peak/U", "fmpy peak/U", "rel diff"
    );
    for (name, sets) in cases {
        let mut p = Params::default();
        for (k, v) in *sets {
            p.set(k, *v)?;
        }
        let tp = p.effective_pulse_duration();
        let h = tp / 1000.0;
        let mut sim = Simulator::<f64>::new(&p, h)?;
        let mut t0 = 0.0;
        for k in 1..=1000 {
            let t1 = (k as f64 * h).min(tp);
            sim.advance(t1 - t0, 0.0, 0.0)?;
            t0 = t1;
        }
        let native = sim.outputs().peak_x1 / p.pulse_amplitude;
        let args: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let out = Command::new(&python)
            .arg(&script)
            .arg(&fmu)
            .arg(tp.to_string())
            .arg(h.to_string())
            .args(&args)
            .output()
            .context("cannot run fmpy")?;
        if !out.status.success() {
            bail!("fmpy failed for {name}: {}", String::from_utf8_lossy(&out.stderr));
        }
        let fmpy: f64 = String::from_utf8_lossy(&out.stdout).trim().parse::<f64>()? / p.pulse_amplitude;
        println!(
            "{name:<16} {native:>14.6} {fmpy:>14.6} {:>10.1e}",
            (fmpy - native).abs() / native.abs()
        );
    }
    Ok(())
}
