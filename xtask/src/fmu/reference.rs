//! The FMI-LS-REF reference results packed into both FMUs (`extra/org.fmi-standard.fmi-ls-ref/`)
//! and the cross-check files beside them.

use anyhow::Result;
use fmu_description::model_description::{self as md, DEFAULT_EXPERIMENT, MODEL_NAME};
use isolator_core::{Params, Simulator, OUTPUTS};
use std::fmt::Write as _;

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

/// Directory of the FMI-LS-REF files inside the FMU.
const DIR: &str = "extra/org.fmi-standard.fmi-ls-ref";

/// The related files the manifest describes: (file name in [`DIR`], MIME type, FMI-LS-REF role,
/// description). The draft leaves the names free; these are the FMI cross-check names the files
/// beside the FMU have too.
const RELATED: [(&str, &str, &str, &str); 3] = [
    (
        "_ref.csv",
        "text/csv",
        "result",
        "Outputs of the default experiment (time and 9 outputs), computed by the native core",
    ),
    (
        "_in.csv",
        "text/csv",
        "experiment",
        "Input a_in of the default experiment (zero: excitation = 1 uses the internal versed-sine pulse)",
    ),
    (
        "_ref.opt",
        "text/csv",
        "experiment",
        "Start time, stop time, communication step and tolerance of the default experiment (FMI cross-check format)",
    ),
];

/// The FMI-LS-REF files of both FMUs, from the reference CSV: (path inside the FMU, contents).
pub fn files(reference: &str) -> Vec<(String, Vec<u8>)> {
    let contents = [reference.to_string(), in_csv(), ref_opt()];
    let mut files = vec![(format!("{DIR}/fmi-ls-manifest.xml"), fmi_ls_manifest().into_bytes())];
    for ((suffix, ..), data) in RELATED.iter().zip(contents) {
        files.push((format!("{DIR}/{MODEL_NAME}{suffix}"), data.into_bytes()));
    }
    files
}

/// The paper's default case on the default experiment's grid, native core: (time, row) pairs.
pub fn reference() -> Result<String> {
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let mut sim = Simulator::<f64>::new(&Params::default(), step)?;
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
        sim.advance(t1 - t0, 0.0, 0.0)?;
        row(&mut csv, t1, &sim);
        t0 = t1;
    }
    Ok(csv)
}

pub fn ref_opt() -> String {
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    format!("StartTime,{start}\nStopTime,{stop}\nStepSize,{step}\nRelTol,1e-12\n")
}

pub fn in_csv() -> String {
    let (start, stop, _) = DEFAULT_EXPERIMENT;
    format!("time,a_in\n{start},0\n{stop},0\n")
}

pub fn readme() -> String {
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

/// `fmi-ls-manifest.xml` as the FMI-LS-REF draft (modelica/fmi-ls-ref 1.0.0-alpha.1) has it:
/// root `fmiReferences`, its fixed name and description, one `<Related>` per reference file.
fn fmi_ls_manifest() -> String {
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiReferences\n  \
         xmlns:fmi-ls=\"http://fmi-standard.org/fmi-ls-manifest\"\n  \
         fmi-ls:fmi-ls-name=\"org.fmi-standard.fmi-ls-ref\"\n  \
         fmi-ls:fmi-ls-version=\"1.0.0-alpha.1\"\n  \
         fmi-ls:fmi-ls-description=\"Layered Standard providing information on related files included in an FMU.\">\n",
    );
    for (suffix, mime, role, description) in RELATED {
        let _ = writeln!(
            x,
            "  <Related type=\"{mime}\" source=\"{MODEL_NAME}{suffix}\" role=\"{role}\" description=\"{}\"/>",
            md::esc(description)
        );
    }
    x.push_str("</fmiReferences>\n");
    x
}
