//! `cargo xtask fmu`: builds the cdylib and packages `target/fmu/FrictionIsolator.fmu` (FMI 2.0)
//! and `target/fmu/FrictionIsolator-fmi3.fmu` (FMI 3.0, the same binary: both versions' exports
//! sit side by side) — modelDescription.xml generated from the FMU crate's variable table, the
//! Linux binary, documentation, FMI-LS-REF reference results — plus the cross-check files.

use crate::{cargo, project_root, run, target_dir};
use anyhow::{bail, Context, Result};
use friction_isolator::model_description::{self as md, esc, DEFAULT_EXPERIMENT, MODEL_NAME};
use friction_isolator::variables::{Causality, Type, VARIABLES};
use isolator_core::{Params, Simulator, OUTPUTS};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::Command;

/// Outputs in the reference CSV (time first; FMI cross-check files carry at most 10 columns).
const REF_OUTPUTS: [&str; 9] = [
    "x_base",
    "x1",
    "v1",
    "a1",
    "x2",
    "friction_force",
    "peak_x1",
    "dissipated_energy",
    "events",
];

/// Directory of the FMU and its cross-check files.
pub fn out_dir() -> PathBuf {
    target_dir().join("fmu")
}

/// Path of the FMI 2.0 FMU.
pub fn fmu_path() -> PathBuf {
    out_dir().join(format!("{MODEL_NAME}.fmu"))
}

/// Path of the FMI 3.0 FMU.
pub fn fmu3_path() -> PathBuf {
    out_dir().join(format!("{MODEL_NAME}-fmi3.fmu"))
}

/// The two FMI versions this FMU is packaged for.
#[derive(Clone, Copy, PartialEq)]
enum Fmi {
    V2,
    V3,
}

/// The paper's default case on the default experiment's grid, native core: (time, row) pairs.
fn reference() -> Result<String> {
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let mut sim = Simulator::<f64>::new(&Params::default(), step).map_err(|e| anyhow::anyhow!("{e}"))?;
    let idx: Vec<usize> = REF_OUTPUTS
        .iter()
        .map(|n| OUTPUTS.iter().position(|o| o.name == *n).expect("output name"))
        .collect();
    let mut csv = format!("time,{}\n", REF_OUTPUTS.join(","));
    let n = ((stop - start) / step).round() as usize;
    let row = |csv: &mut String, t: f64, sim: &Simulator<f64>| {
        let o = sim.outputs().to_array();
        let _ = write!(csv, "{t:?}");
        for i in &idx {
            let _ = write!(csv, ",{:?}", o[*i]);
        }
        csv.push('\n');
    };
    row(&mut csv, start, &sim);
    let mut t0 = start;
    for k in 1..=n {
        // The same grid as fmpy and the CLI: t_k = start + k * step.
        let t1 = start + k as f64 * step;
        sim.advance(t1 - t0, 0.0, 0.0).map_err(|e| anyhow::anyhow!("{e}"))?;
        row(&mut csv, t1, &sim);
        t0 = t1;
    }
    Ok(csv)
}

fn ref_opt() -> String {
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    format!("StartTime,{start}\nStopTime,{stop}\nStepSize,{step}\nRelTol,1e-12\n")
}

fn in_csv() -> String {
    let (start, stop, _) = DEFAULT_EXPERIMENT;
    format!("time,a_in\n{start},0\n{stop},0\n")
}

fn readme() -> String {
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    format!(
        "# {MODEL_NAME} cross-check files\n\n\
         FMI 2.0 co-simulation FMU `{MODEL_NAME}.fmu` (guid {guid}) and FMI 3.0 co-simulation FMU\n\
         `{MODEL_NAME}-fmi3.fmu` (instantiationToken {token}), made by `cargo xtask fmu`.\n\n\
         - `{MODEL_NAME}_ref.csv`: the paper's default case (two-DOF design, k2 = 2.5 N/m, F = 3.1 N, versed-sine\n  \
         pulse of 10 m over one first natural period), every parameter at its default, computed by the native\n  \
         core (isolator-core, f64) at the communication points of the default experiment.\n\
         - `{MODEL_NAME}_in.csv`: the input `a_in` (unused with excitation = 1: zero).\n\
         - `{MODEL_NAME}_ref.opt`: start {start} s, stop {stop} s, communication step {step} s.\n\n\
         The FMU's stepper is exact for any communication step: an importer using this step reproduces the\n\
         reference to rounding (relative 1e-12).\n",
        guid = md::guid(),
        token = md::instantiation_token()
    )
}

fn fmi_ls_manifest() -> String {
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiLayeredStandardManifest\n  \
     xmlns:fmi-ls=\"http://fmi-standard.org/fmi-ls-manifest\"\n  fmi-ls:fmi-ls-name=\"org.fmi-standard.fmi-ls-ref\"\n  \
     fmi-ls:fmi-ls-version=\"1.0.0\"\n  fmi-ls:fmi-ls-description=\"Reference results of the default experiment\"/>\n"
        .to_string()
}

/// documentation/index.html: the model, the equations, every variable, an fmpy example.
fn documentation(fmi: Fmi) -> String {
    let mut rows = String::new();
    for v in VARIABLES.iter().filter(|v| fmi == Fmi::V3 || !v.fmi3_only) {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculated parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Independent => "independent",
        };
        let (real, int) = if fmi == Fmi::V3 {
            ("Float64", "Int32")
        } else {
            ("Real", "Integer")
        };
        let ty = match v.ty {
            Type::Real => real.to_string(),
            Type::Integer(items) => {
                let list: Vec<String> = items.iter().map(|(k, n, _)| format!("{k} = {n}")).collect();
                format!("{int} ({})", list.join(", "))
            }
            Type::Boolean => "Boolean".to_string(),
        };
        let _ = writeln!(
            rows,
            "<tr><td>{}</td><td><code>{}</code></td><td>{causality}, {:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            v.vr,
            v.name,
            v.variability,
            esc(&ty),
            if v.unit.is_empty() { "-" } else { v.unit },
            v.start.map(|s| s.to_string()).unwrap_or_else(|| "calculated".into()),
            esc(v.description)
        );
    }
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let (version, file, extra, example) = match fmi {
        Fmi::V2 => (
            "FMI 2.0",
            format!("{MODEL_NAME}.fmu"),
            "<li><code>a_in</code> is held over a communication step, or ramps linearly when the importer sets its \
             first derivative (fmi2SetRealInputDerivatives; canInterpolateInputs).</li>",
            "",
        ),
        Fmi::V3 => (
            "FMI 3.0",
            format!("{MODEL_NAME}-fmi3.fmu"),
            "<li><code>a_in</code> is held over a communication step.</li>\n\
             <li>Early return: with <code>earlyReturnAllowed</code> at instantiation and the parameter \
             <code>early_return_at_events</code> = true, fmi3DoStep stops at the first stick-slip transition \
             inside the step and reports <code>earlyReturn</code> = true with <code>lastSuccessfulTime</code> \
             = the exact transition time (mightReturnEarlyFromDoStep; no event mode: hasEventMode = false). \
             Otherwise it steps through transitions exactly like the FMI 2.0 FMU.</li>",
            ",\n                 early_return_allowed=True)  # with start_values[\"early_return_at_events\"] = True",
        ),
    };
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_NAME}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:auto}} td,th{{border:1px solid #ccc;padding:2px 6px}} table{{border-collapse:collapse}}</style>
</head><body>
<h1>{MODEL_NAME}: friction shock isolator ({version} co-simulation)</h1>
<p>The friction shock-isolation model of Ismail &amp; Ferguson: the single-DOF benchmark with Coulomb
friction on the isolated mass (configuration 1) and the two-DOF design with friction on a secondary
mass (configuration 2), under a versed-sine base pulse or an external base acceleration <code>a_in</code>.
The FMU advances the model with the core's exact stepper (exact per-mode flows, stick-slip
transitions located inside the step), so the outputs at the communication points do not depend on
the importer's communication step.</p>
<h2>Equations</h2>
<p>Single-DOF (eq. 3.1): m x'' + k x + F sgn(x' - u') = k u(t).</p>
<p>Two-DOF (eqs. 4.1-4.2): m1 x1'' + k1 x1 + k2 (x1 - x2) = k1 u(t);
m2 x2'' - k2 (x1 - x2) + F sgn(x2' - u') = 0 (with the dampers c1, c2 parallel to k1, k2).</p>
<p>Versed-sine base pulse (eqs. 3.2-3.3): u(t) = (u_mag / 2)(1 - cos(2 pi t / T_p)) for 0 &le; t &le; T_p,
u(t) = 0 after; T_p = <code>pulse_duration</code>, or the first natural period T1 when it is 0.</p>
<p>Coulomb stick-slip: the friction mass sticks while the force needed to hold it stays within
F_s = <code>static_friction_ratio</code> &middot; F, and slides against a force F otherwise.</p>
<h2>Co-simulation behaviour</h2>
<ul>
<li><code>F</code> is tunable during the run (semi-active friction); all other parameters are fixed.</li>
{extra}
<li>FMU state: get/set/free and serialize/deserialize (versioned, checked against the guid / instantiationToken).</li>
<li>Default experiment: {start} s to {stop} s, step {step} s.</li>
</ul>
<h2>Variables</h2>
<table><tr><th>vr</th><th>name</th><th>causality, variability</th><th>type</th><th>unit</th><th>default</th><th>description</th></tr>
{rows}</table>
<h2>Example (fmpy)</h2>
<pre>
from fmpy import simulate_fmu, validate_fmu
assert not validate_fmu("{file}")
r = simulate_fmu("{file}", start_values={{"configuration": 2, "k2": 2.5, "F": 3.1}},
                 stop_time=6.2, output_interval=0.01, output=["x1", "x2", "peak_x1"]{example})
print(r["peak_x1"][-1] / 10.0)   # peak |x1| over the pulse amplitude
</pre>
</body></html>
"#
    )
}

/// `cargo xtask fmu [test|memcheck|demo]`.
pub fn main(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        None => build().map(|_| ()),
        Some("test") => tests(),
        Some("memcheck") => memcheck(),
        Some("demo") => demo(),
        Some(other) => bail!("unknown `cargo xtask fmu {other}`; expected nothing, test, memcheck or demo"),
    }
}

/// Writes one FMU of version `fmi` with `binary` to `path`.
fn package(fmi: Fmi, path: &std::path::Path, binary: &[u8], reference: &str) -> Result<()> {
    let ref_dir = "extra/org.fmi-standard.fmi-ls-ref";
    let (xml, platform) = match fmi {
        Fmi::V2 => (md::fmi2_model_description(), "linux64"),
        Fmi::V3 => (md::fmi3_model_description(), "x86_64-linux"),
    };
    let files: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (
            format!("binaries/{platform}/{}.so", md::MODEL_IDENTIFIER),
            binary.to_vec(),
        ),
        ("documentation/index.html".into(), documentation(fmi).into_bytes()),
        (format!("{ref_dir}/fmi-ls-manifest.xml"), fmi_ls_manifest().into_bytes()),
        (format!("{ref_dir}/{MODEL_NAME}_ref.csv"), reference.as_bytes().to_vec()),
        (format!("{ref_dir}/{MODEL_NAME}_in.csv"), in_csv().into_bytes()),
        (format!("{ref_dir}/{MODEL_NAME}_ref.opt"), ref_opt().into_bytes()),
    ];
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
    run(cargo().args(["build", "--release", "-p", "isolator-fmu"]))?;
    let so = target_dir().join("release/libfriction_isolator.so");
    let binary = std::fs::read(&so).with_context(|| format!("cannot read {}", so.display()))?;
    let out = out_dir();
    std::fs::create_dir_all(&out)?;
    let reference = reference()?;
    let path = fmu_path();
    package(Fmi::V2, &path, &binary, &reference)?;
    package(Fmi::V3, &fmu3_path(), &binary, &reference)?;
    std::fs::write(out.join(format!("{MODEL_NAME}_ref.csv")), reference)?;
    std::fs::write(out.join(format!("{MODEL_NAME}_in.csv")), in_csv())?;
    std::fs::write(out.join(format!("{MODEL_NAME}_ref.opt")), ref_opt())?;
    std::fs::write(out.join("ReadMe.md"), readme())?;
    eprintln!("xtask: wrote {} (guid {})", path.display(), md::guid());
    eprintln!(
        "xtask: wrote {} (instantiationToken {})",
        fmu3_path().display(),
        md::instantiation_token()
    );
    Ok(path)
}

/// The FMUs' integration tests (FMI 2.0 and FMI 3.0 C APIs, importers, fmi-rs), against the
/// FMUs just built.
pub fn tests() -> Result<()> {
    let fmu = build()?;
    let python = crate::setup::venv()?;
    run(cargo()
        .args(["test", "--release", "-p", "host_tests"])
        .args([
            "--test",
            "fmu_capi",
            "--test",
            "fmu_fmi3_capi",
            "--test",
            "fmu_importers",
        ])
        .env("ISOLATOR_FMU", &fmu)
        .env("ISOLATOR_FMU3", fmu3_path())
        .env("ISOLATOR_PYTHON", &python))
}

/// valgrind memcheck of full instantiate-simulate-free cycles through the packaged binaries
/// (FMI 2.0 and FMI 3.0).
pub fn memcheck() -> Result<()> {
    let fmu = build()?;
    if Command::new("valgrind").arg("--version").output().is_err() {
        bail!("valgrind not found; run: cargo xtask setup (or apt-get install -y valgrind)");
    }
    run(cargo().args(["build", "--release", "-p", "isolator-fmu", "--example", "memcheck"]))?;
    let exe = target_dir().join("release/examples/memcheck");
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
            p.set(k, *v).map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        let tp = p.effective_pulse_duration();
        let h = tp / 1000.0;
        let mut sim = Simulator::<f64>::new(&p, h).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut t0 = 0.0;
        for k in 1..=1000 {
            let t1 = (k as f64 * h).min(tp);
            sim.advance(t1 - t0, 0.0, 0.0).map_err(|e| anyhow::anyhow!("{e}"))?;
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
