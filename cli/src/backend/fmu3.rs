//! The FMI 3.0 FMU (`cargo xtask fmu`), loaded from target/fmu/FrictionIsolator-fmi3.fmu or
//! $ISOLATOR_FMU3 and driven through its exported `fmi3*` functions (fmi-sys binding), with the
//! value references and the instantiationToken its own modelDescription.xml declares.
//!
//! Difference from `native`: FMI 3.0 has no input derivatives, so for excitation = 0 the input
//! `a_in` is held over each output interval at its value at the interval's start (native ramps
//! linearly between samples). For the versed-sine pulse the outputs equal native's.

use super::fmi_common::{check, on_output_grid, set_parameters, unpack, ValueType};
use super::Backend;
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use anyhow::{bail, Context, Result};
use fmi_sys::fmi3::*;
use fmu_description::paths::Fmi;
use isolator_core::{Excitation, OUTPUTS};
use std::ffi::{CStr, CString};

pub struct Fmu3;

fn ok(status: fmi3Status, what: &str) -> Result<()> {
    check(status == fmi3Status_fmi3OK, status, what)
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
        let fmu = unpack(Fmi::V3, "x86_64-linux")?;
        let md = &fmu.description;
        // SAFETY: the library is the FMU's binary; calls follow the FMI 3.0 sequence.
        let lib = unsafe { Fmi3Binding::new(&fmu.binary) }
            .with_context(|| format!("cannot load {}", fmu.binary.display()))?;
        let name = CString::new("isolator")?;
        let token = CString::new(md.token.as_str())?;
        let c = unsafe {
            lib.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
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
            bail!("fmi3InstantiateCoSimulation failed (see the FMU's log above)");
        }
        let result = (|| -> Result<Trajectory> {
            let stop = *sc.output_times().last().unwrap_or(&0.0);
            unsafe {
                ok(
                    lib.fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, stop),
                    "fmi3EnterInitializationMode",
                )?;
            }
            set_parameters(sc, md, |var, v| unsafe {
                let vr = &var.value_reference;
                match var.ty {
                    ValueType::Float => ok(lib.fmi3SetFloat64(c, vr, 1, &v, 1), "fmi3SetFloat64"),
                    ValueType::Integer => ok(lib.fmi3SetInt32(c, vr, 1, &(v as i32), 1), "fmi3SetInt32"),
                    ValueType::Boolean => ok(lib.fmi3SetBoolean(c, vr, 1, &(v != 0.0), 1), "fmi3SetBoolean"),
                    ValueType::Other => bail!("`{}` has a type this program does not set", var.name),
                }
            })?;
            let external = sc.params.excitation == Excitation::External;
            let a_in = md.variable("a_in")?.value_reference;
            if external {
                ok(
                    unsafe { lib.fmi3SetFloat64(c, &a_in, 1, &sc.a_in(0.0), 1) },
                    "fmi3SetFloat64(a_in)",
                )?;
            }
            unsafe { ok(lib.fmi3ExitInitializationMode(c), "fmi3ExitInitializationMode")? };
            let vrs = md.value_references(OUTPUTS.iter().map(|o| o.name))?;
            let advance = |t0: f64, t1: f64| -> Result<()> {
                if external {
                    ok(
                        unsafe { lib.fmi3SetFloat64(c, &a_in, 1, &sc.a_in(t0), 1) },
                        "fmi3SetFloat64(a_in)",
                    )?;
                }
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
                ok(
                    unsafe { lib.fmi3DoStep(c, t0, t1 - t0, true, &mut event, &mut terminate, &mut early, &mut last) },
                    "fmi3DoStep",
                )
            };
            let read = |out: &mut [f64]| {
                ok(
                    unsafe { lib.fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) },
                    "fmi3GetFloat64",
                )
            };
            let out = on_output_grid(sc, advance, read)?;
            unsafe { ok(lib.fmi3Terminate(c), "fmi3Terminate")? };
            Ok(out)
        })();
        unsafe { lib.fmi3FreeInstance(c) };
        result
    }
}
