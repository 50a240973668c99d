//! The FMI 3.0 FMU (`cargo xtask fmu`), loaded from target/fmu/FrictionIsolator-fmi3.fmu or
//! $ISOLATOR_FMU3 and driven through its exported `fmi3*` functions (fmi-sys binding).
//!
//! Difference from `native`: FMI 3.0 has no input derivatives, so for excitation = 0 the input
//! `a_in` is held over each output interval at its value at the interval's start (native ramps
//! linearly between samples). For the versed-sine pulse the outputs equal native's.

use super::Backend;
use crate::scenario::Scenario;
use crate::trajectory::{Trajectory, COLUMNS};
use anyhow::{anyhow, bail, Context, Result};
use fmi_sys::fmi3::*;
use friction_isolator::model_description::instantiation_token;
use friction_isolator::variables::{by_name, Type};
use isolator_core::{Excitation, OUTPUTS, PARAMETERS};
use std::ffi::{CStr, CString};
use std::path::PathBuf;

pub struct Fmu3;

/// The FMU file: $ISOLATOR_FMU3, else $CARGO_TARGET_DIR/fmu/FrictionIsolator-fmi3.fmu, else
/// target/fmu/FrictionIsolator-fmi3.fmu of the workspace.
pub fn fmu3_path() -> PathBuf {
    if let Some(p) = std::env::var_os("ISOLATOR_FMU3") {
        return PathBuf::from(p);
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"));
    target.join("fmu/FrictionIsolator-fmi3.fmu").components().collect()
}

fn check(status: fmi3Status, what: &str) -> Result<()> {
    if status != fmi3Status_fmi3OK {
        bail!("the FMU answered {what} with status {status} (see its log above)");
    }
    Ok(())
}

/// The FMU's log messages go to stderr.
unsafe extern "C" fn log_message(
    _env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the FMU passes NUL-terminated strings.
    let (c, m) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(message)) };
    eprintln!("fmu3 [{status}] {}: {}", c.to_string_lossy(), m.to_string_lossy());
}

impl Backend for Fmu3 {
    fn name(&self) -> &str {
        "fmu3"
    }

    fn run(&mut self, sc: &Scenario) -> Result<Trajectory> {
        let path = fmu3_path();
        let token = instantiation_token();
        let (_dir, so) = super::fmu::unpack(&path, "x86_64-linux", "instantiationToken", &token)?;
        // SAFETY: the library is the FMU's binary; calls follow the FMI 3.0 sequence.
        let lib = unsafe { Fmi3Binding::new(&so) }.with_context(|| format!("cannot load {}", so.display()))?;
        let name = CString::new("isolator")?;
        let t = CString::new(token.as_str())?;
        let c = unsafe {
            lib.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                t.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(log_message),
                None,
            )
        };
        if c.is_null() {
            bail!("fmi3InstantiateCoSimulation failed");
        }
        let result = (|| -> Result<Trajectory> {
            let times = sc.output_times();
            let stop = *times.last().unwrap_or(&0.0);
            unsafe {
                check(
                    lib.fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, stop),
                    "fmi3EnterInitializationMode",
                )?;
                for (i, info) in PARAMETERS.iter().enumerate() {
                    let v = sc.params.get_index(i).unwrap_or(f64::NAN);
                    let var = by_name(info.name).ok_or_else(|| anyhow!("FMU has no `{}`", info.name))?;
                    match var.ty {
                        Type::Real => check(lib.fmi3SetFloat64(c, &var.vr, 1, &v, 1), info.name)?,
                        Type::Integer(_) => check(lib.fmi3SetInt32(c, &var.vr, 1, &(v as i32), 1), info.name)?,
                        Type::Boolean => check(lib.fmi3SetBoolean(c, &var.vr, 1, &(v != 0.0), 1), info.name)?,
                    }
                }
            }
            let external = sc.params.excitation == Excitation::External;
            let a_in = by_name("a_in").map(|v| v.vr).unwrap_or(u32::MAX);
            if external {
                check(
                    unsafe { lib.fmi3SetFloat64(c, &a_in, 1, &sc.a_in(0.0), 1) },
                    "fmi3SetFloat64(a_in)",
                )?;
            }
            unsafe { check(lib.fmi3ExitInitializationMode(c), "fmi3ExitInitializationMode")? };
            let vrs: Vec<u32> = OUTPUTS
                .iter()
                .map(|o| by_name(o.name).map(|v| v.vr).unwrap_or(u32::MAX))
                .collect();
            let read = |t: f64| -> Result<[f64; COLUMNS]> {
                let mut r = [0.0; COLUMNS];
                r[0] = t;
                check(
                    unsafe { lib.fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), r[1..].as_mut_ptr(), vrs.len()) },
                    "fmi3GetFloat64",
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
                    check(
                        unsafe { lib.fmi3SetFloat64(c, &a_in, 1, &sc.a_in(t0), 1) },
                        "fmi3SetFloat64(a_in)",
                    )?;
                }
                let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
                check(
                    unsafe { lib.fmi3DoStep(c, t0, t1 - t0, true, &mut ev, &mut term, &mut early, &mut last) },
                    "fmi3DoStep",
                )
                .with_context(|| format!("at t = {t0} s"))?;
                out.rows.push(read(t1)?);
            }
            unsafe { check(lib.fmi3Terminate(c), "fmi3Terminate")? };
            Ok(out)
        })();
        unsafe { lib.fmi3FreeInstance(c) };
        result
    }
}
