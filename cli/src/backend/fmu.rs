//! The FMI 2.0 FMU (`cargo xtask fmu`), loaded from target/fmu/FrictionIsolator.fmu or
//! $ISOLATOR_FMU and driven through its exported C functions (fmi-sys binding, libloading).
//!
//! Difference from `native`: FMI holds an input over a communication step unless its derivative
//! is set. For excitation = 0 this backend sets `a_in` and its slope at each communication
//! point, so the input ramps linearly like the native backend's when the input samples lie on
//! the output grid; samples between output times are not seen (native splits at them).

use super::Backend;
use crate::scenario::Scenario;
use crate::trajectory::{Trajectory, COLUMNS};
use anyhow::{anyhow, bail, Context, Result};
use fmi_sys::fmi2::*;
use friction_isolator::model_description::{guid, MODEL_IDENTIFIER};
use friction_isolator::variables::{by_name, Type, VARIABLES};
use isolator_core::{Excitation, OUTPUTS, PARAMETERS};
use std::ffi::CString;
use std::path::PathBuf;

pub struct Fmu;

/// The FMU file: $ISOLATOR_FMU, else $CARGO_TARGET_DIR/fmu/FrictionIsolator.fmu, else
/// target/fmu/FrictionIsolator.fmu of the workspace.
pub fn fmu_path() -> PathBuf {
    if let Some(p) = std::env::var_os("ISOLATOR_FMU") {
        return PathBuf::from(p);
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"));
    target.join("fmu/FrictionIsolator.fmu").components().collect()
}

fn check(status: fmi2Status, what: &str) -> Result<()> {
    if status != fmi2Status_fmi2OK {
        bail!("the FMU answered {what} with status {status} (see its log above)");
    }
    Ok(())
}

/// Unpacks the FMU's binary for `platform` into a temporary directory (kept alive by the returned
/// guard) after checking that its modelDescription.xml carries `attribute="expected"` (the guid
/// or instantiationToken this program was built against).
pub(super) fn unpack(
    path: &std::path::Path,
    platform: &str,
    attribute: &str,
    expected: &str,
) -> Result<(tempfile::TempDir, std::path::PathBuf)> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot open {} (build it with `cargo xtask fmu`)", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("{} is not a zip", path.display()))?;
    let dir = tempfile::tempdir()?;
    let so = dir.path().join(format!("{MODEL_IDENTIFIER}.so"));
    {
        let mut entry = zip.by_name(&format!("binaries/{platform}/{MODEL_IDENTIFIER}.so"))?;
        std::io::copy(&mut entry, &mut std::fs::File::create(&so)?)?;
    }
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml")?, &mut xml)?;
    let found = xml
        .split(&format!("{attribute}=\""))
        .nth(1)
        .and_then(|s| s.split('"').next())
        .ok_or_else(|| anyhow!("no {attribute} in the FMU's modelDescription.xml"))?;
    if found != expected {
        bail!(
            "{} has {attribute} {found}, this program expects {expected} (rebuild with `cargo xtask fmu`)",
            path.display()
        );
    }
    Ok((dir, so))
}

impl Backend for Fmu {
    fn name(&self) -> &str {
        "fmu"
    }

    fn run(&mut self, sc: &Scenario) -> Result<Trajectory> {
        let path = fmu_path();
        let fmu_guid = guid();
        let (_dir, so) = unpack(&path, "linux64", "guid", &fmu_guid)?;
        // SAFETY: the library is the FMU's binary; calls follow the FMI 2.0 sequence.
        let lib = unsafe { Fmi2Binding::new(&so) }.with_context(|| format!("cannot load {}", so.display()))?;
        let callbacks = fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let name = CString::new("isolator")?;
        let g = CString::new(fmu_guid.as_str())?;
        let c = unsafe {
            lib.fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                g.as_ptr(),
                std::ptr::null(),
                &callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            bail!("fmi2Instantiate failed");
        }
        let result = (|| -> Result<Trajectory> {
            let times = sc.output_times();
            let stop = *times.last().unwrap_or(&0.0);
            unsafe {
                check(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, stop), "fmi2SetupExperiment")?;
                check(lib.fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode")?;
                for (i, info) in PARAMETERS.iter().enumerate() {
                    let v = sc.params.get_index(i).unwrap_or(f64::NAN);
                    let var = by_name(info.name).ok_or_else(|| anyhow!("FMU has no `{}`", info.name))?;
                    match var.ty {
                        Type::Real => check(lib.fmi2SetReal(c, &var.vr, 1, &v), info.name)?,
                        Type::Integer(_) => check(lib.fmi2SetInteger(c, &var.vr, 1, &(v as i32)), info.name)?,
                        Type::Boolean => bail!("`{}` is a Boolean: FMI 3.0 only", info.name),
                    }
                }
            }
            let external = sc.params.excitation == Excitation::External;
            let a_in = by_name("a_in").map(|v| v.vr).unwrap_or(u32::MAX);
            if external {
                check(
                    unsafe { lib.fmi2SetReal(c, &a_in, 1, &sc.a_in(0.0)) },
                    "fmi2SetReal(a_in)",
                )?;
            }
            unsafe { check(lib.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")? };
            let vrs: Vec<u32> = OUTPUTS
                .iter()
                .map(|o| {
                    VARIABLES
                        .iter()
                        .find(|v| v.name == o.name)
                        .map(|v| v.vr)
                        .unwrap_or(u32::MAX)
                })
                .collect();
            let read = |t: f64| -> Result<[f64; COLUMNS]> {
                let mut r = [0.0; COLUMNS];
                r[0] = t;
                check(
                    unsafe { lib.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), r[1..].as_mut_ptr()) },
                    "fmi2GetReal",
                )?;
                Ok(r)
            };
            let mut out = Trajectory {
                rows: Vec::with_capacity(times.len()),
            };
            out.rows.push(read(0.0)?);
            for w in times.windows(2) {
                let (t0, t1) = (w[0], w[1]);
                if external {
                    let (a0, a1) = (sc.a_in(t0), sc.a_in(t1));
                    let slope = (a1 - a0) / (t1 - t0);
                    unsafe {
                        check(lib.fmi2SetReal(c, &a_in, 1, &a0), "fmi2SetReal(a_in)")?;
                        check(
                            lib.fmi2SetRealInputDerivatives(c, &a_in, 1, &1, &slope),
                            "fmi2SetRealInputDerivatives",
                        )?;
                    }
                }
                check(unsafe { lib.fmi2DoStep(c, t0, t1 - t0, 1) }, "fmi2DoStep")
                    .with_context(|| format!("at t = {t0} s"))?;
                out.rows.push(read(t1)?);
            }
            unsafe { check(lib.fmi2Terminate(c), "fmi2Terminate")? };
            Ok(out)
        })();
        unsafe { lib.fmi2FreeInstance(c) };
        result
    }
}
