//! The FMI 2.0 FMU (`cargo xtask fmu`), loaded from target/fmu/FrictionIsolator.fmu or
//! $ISOLATOR_FMU and driven through its exported C functions (fmi-sys binding, libloading), with
//! the value references and the guid its own modelDescription.xml declares.
//!
//! Difference from `native`: FMI holds an input over a communication step unless its derivative
//! is set. For excitation = 0 this backend sets `a_in` and its slope at each communication
//! point, so the input ramps linearly like the native backend's when the input samples lie on
//! the output grid; samples between output times are not seen (native splits at them).

use super::fmi_common::{check, on_output_grid, set_parameters, unpack, ValueType};
use super::Backend;
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use anyhow::{bail, Context, Result};
use fmi_sys::fmi2::*;
use fmu_description::paths::Fmi;
use isolator_core::{Excitation, OUTPUTS};
use std::ffi::CString;

pub struct Fmu;

fn ok(status: fmi2Status, what: &str) -> Result<()> {
    check(status == fmi2Status_fmi2OK, status, what)
}

/// Prints the FMU's log messages to stderr. fmi-sys's FMI 2.0 logger callback
/// (`callback_logger_handler`, which formats the variadic C message) hands them to the `log`
/// crate; without a logger installed they would vanish.
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, record: &log::Record) {
        eprintln!("fmu [{}] {}: {}", record.level(), record.target(), record.args());
    }

    fn flush(&self) {}
}

/// Installs [`StderrLog`] unless the program already has a logger (then that one gets them).
fn log_to_stderr() {
    static LOGGER: StderrLog = StderrLog;
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

impl Backend for Fmu {
    fn name(&self) -> &str {
        "fmu"
    }

    fn run(&mut self, sc: &Scenario) -> Result<Trajectory> {
        let fmu = unpack(Fmi::V2, "linux64")?;
        let md = &fmu.description;
        log_to_stderr();
        // SAFETY: the library is the FMU's binary; calls follow the FMI 2.0 sequence.
        let lib = unsafe { Fmi2Binding::new(&fmu.binary) }
            .with_context(|| format!("cannot load {}", fmu.binary.display()))?;
        let callbacks = fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let name = CString::new("isolator")?;
        let guid = CString::new(md.token.as_str())?;
        let c = unsafe {
            lib.fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            bail!("fmi2Instantiate failed (see the FMU's log above)");
        }
        let result = (|| -> Result<Trajectory> {
            let stop = *sc.output_times().last().unwrap_or(&0.0);
            unsafe {
                ok(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, stop), "fmi2SetupExperiment")?;
                ok(lib.fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode")?;
            }
            set_parameters(sc, md, |var, v| unsafe {
                let vr = &var.value_reference;
                match var.ty {
                    ValueType::Float => ok(lib.fmi2SetReal(c, vr, 1, &v), "fmi2SetReal"),
                    ValueType::Integer => ok(lib.fmi2SetInteger(c, vr, 1, &(v as i32)), "fmi2SetInteger"),
                    other => bail!("`{}` is {other:?} in the FMI 2.0 FMU", var.name),
                }
            })?;
            let external = sc.params.excitation == Excitation::External;
            let a_in = md.variable("a_in")?.value_reference;
            if external {
                ok(
                    unsafe { lib.fmi2SetReal(c, &a_in, 1, &sc.a_in(0.0)) },
                    "fmi2SetReal(a_in)",
                )?;
            }
            unsafe { ok(lib.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")? };
            let vrs = md.value_references(OUTPUTS.iter().map(|o| o.name))?;
            let advance = |t0: f64, t1: f64| -> Result<()> {
                if external {
                    let (a0, a1) = (sc.a_in(t0), sc.a_in(t1));
                    let slope = (a1 - a0) / (t1 - t0);
                    unsafe {
                        ok(lib.fmi2SetReal(c, &a_in, 1, &a0), "fmi2SetReal(a_in)")?;
                        ok(
                            lib.fmi2SetRealInputDerivatives(c, &a_in, 1, &1, &slope),
                            "fmi2SetRealInputDerivatives",
                        )?;
                    }
                }
                ok(unsafe { lib.fmi2DoStep(c, t0, t1 - t0, 1) }, "fmi2DoStep")
            };
            let read = |out: &mut [f64]| {
                ok(
                    unsafe { lib.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
                    "fmi2GetReal",
                )
            };
            let out = on_output_grid(sc, advance, read)?;
            unsafe { ok(lib.fmi2Terminate(c), "fmi2Terminate")? };
            Ok(out)
        })();
        unsafe { lib.fmi2FreeInstance(c) };
        result
    }
}
