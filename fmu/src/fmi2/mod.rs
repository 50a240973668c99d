//! The 44 `fmi2*` exports of FMI 2.0 (Model Exchange and co-simulation) over the generic layer in
//! [`crate::instance`] and [`crate::ffi`]. Types come from the bindgen bindings of `fmi-sys`.
//!
//! Every export: catches any unwind, checks its pointers, checks the state machine (allowed
//! states per function, "illegal call sequence" otherwise) and logs every failure with the
//! numbers involved. Functions that do not apply to this FMU log why and return fmi2Error.
//!
//! Each guarded export is a few lines of `ffi::guarded_fns!`: its C name and signature,
//! the states it is allowed in and its body, run through this module's `call`.
//!
//! - this file: status, logger, the guarded `call`, lifecycle and debug logging;
//! - `values`: typed get/set and the directional derivatives; `state`: the six FMU-state functions;
//! - `cosim`: fmi2DoStep, input derivatives and the status queries;
//! - `exchange`: Model Exchange (time, states, derivatives, event indicators, event mode);
//! - `unsupported`: the functions that do not apply (output derivatives, asynchronous steps);
//! - `exports`: [`EXPORTS`] and the compile-time check of every signature against the header.

mod cosim;
mod exchange;
mod exports;
mod state;
mod unsupported;
mod values;

pub use cosim::*;
pub use exchange::*;
pub use exports::EXPORTS;
pub use state::*;
pub use unsupported::*;
pub use values::*;

use crate::ffi::{self, cstring, free_instance, guarded, guarded_fns, slice, slice_mut, str_arg};
use crate::instance::State::{InitializationMode, Instantiated};
use crate::instance::{self, CallResult, Instance, Interface, Kind, States, Status, Version};
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

fn status(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

/// The importer's logger with its environment pointer (only ever used by the one instance).
struct CLogger {
    f: unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: FMI lets an importer call an instance from any thread (one call at a time); the
// environment pointer is the importer's and is passed back unchanged.
unsafe impl Send for CLogger {}

impl CLogger {
    fn log(&self, s: Status, category: &str, msg: &str) {
        let (cat, msg) = (cstring(category), cstring(msg));
        // SAFETY: the importer's logger, called with NUL-terminated strings and the
        // constant format "%s" so that '%' in messages is harmless.
        unsafe {
            (self.f)(
                self.env,
                self.name.as_ptr(),
                status(s),
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        };
    }
}

/// The one guarded call path of [`crate::ffi::guarded`], with the FMI 2.0 status.
unsafe fn call(
    c: fmi2Component, function: &str, allowed: impl Into<States>, f: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi2Status {
    unsafe { guarded(c, Version::Fmi2, function, allowed.into(), f) }.map_or(fmi2Status_fmi2Error, status)
}

// ---------------------------------------------------------------------------------------------
// Inquire platform and version, logging

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

guarded_fns! {
    fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status
        [States::ANY] |i| ffi::set_debug_logging(i, on != 0, n, categories);
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction

/// # Safety
/// Arguments as in FMI 2.0; NULL pointers are answered with NULL and, if possible, a log line.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String, fmu_type: fmi2Type, fmu_guid: fmi2String, _fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions, _visible: fmi2Boolean, logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, points at the importer's callback struct.
        let cb = unsafe { &*functions };
        let Some(logger) = cb.logger else {
            return std::ptr::null_mut();
        };
        let name = unsafe { str_arg(instance_name) }.unwrap_or("");
        let log = CLogger {
            f: logger,
            env: cb.componentEnvironment,
            name: cstring(if name.is_empty() { "?" } else { name }),
        };
        let fail = |msg: String| {
            log.log(Status::Error, "logStatusError", &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return fail("instanceName is NULL or empty".into());
        }
        #[allow(non_upper_case_globals)]
        let interface = match fmu_type {
            fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
            _ => {
                return fail(format!(
                    "fmuType = {fmu_type} is neither fmi2ModelExchange ({fmi2Type_fmi2ModelExchange}) nor \
                     fmi2CoSimulation ({fmi2Type_fmi2CoSimulation})"
                ))
            }
        };
        if let Err(msg) = unsafe { ffi::check_token(fmu_guid, Version::Fmi2) } {
            return fail(msg);
        }
        // The resource location may be NULL or missing: this FMU needs no resources.
        let log = Box::new(move |s, c: &str, m: &str| log.log(s, c, m));
        Box::into_raw(ffi::new_instance(name, log, Version::Fmi2, interface, logging_on != 0)) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` from fmi2Instantiate, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    unsafe { free_instance(c) }
}

// ---------------------------------------------------------------------------------------------
// Initialization, termination, reset

guarded_fns! {
    fn fmi2SetupExperiment(c: fmi2Component, _tolerance_defined: fmi2Boolean, _tolerance: fmi2Real, start: fmi2Real,
        stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status
        // The stepper is exact: a tolerance has nothing to control.
        [Instantiated] |i| i.setup_experiment(start, (stop_defined != 0).then_some(stop));
    fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status [Instantiated] Instance::enter_initialization;
    fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status [InitializationMode] Instance::exit_initialization;
    fn fmi2Terminate(c: fmi2Component) -> fmi2Status [ffi::RUNNING] ffi::terminate;
    fn fmi2Reset(c: fmi2Component) -> fmi2Status [States::ANY] ffi::reset;
}
