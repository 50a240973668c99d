//! The 75 `fmi3*` exports of FMI 3.0 (co-simulation, with early return) over the same generic
//! layer as FMI 2.0 ([`crate::instance`], [`crate::ffi`]): one state machine, one variable
//! table, one error and logging path. Types come from the bindgen bindings of `fmi-sys`.
//!
//! Functions that do not apply (Model Exchange, Scheduled Execution, clocks, event mode,
//! configuration mode, derivatives, types this FMU has no variables of) log why and return
//! fmi3Error.
//!
//! Each guarded export is a few lines of `ffi::guarded_fns!`: its C name and signature,
//! the states it is allowed in and its body, run through this module's `call`.
//!
//! - this file: status, logger, the guarded `call`, lifecycle and debug logging;
//! - `values`: typed get/set, directional and adjoint derivatives; `state`: the six FMU-state
//!   functions; `cosim`: fmi3DoStep;
//! - `unsupported`: the functions that do not apply;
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
use crate::instance::State::{InitializationMode, Instantiated, StepComplete};
use crate::instance::{self, CallResult, Instance, Interface, Kind, States, Status, Version};
use fmi_sys::fmi3::*;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

fn status(s: Status) -> fmi3Status {
    match s {
        Status::Ok => fmi3Status_fmi3OK,
        Status::Warning => fmi3Status_fmi3Warning,
        Status::Discard => fmi3Status_fmi3Discard,
        Status::Error => fmi3Status_fmi3Error,
        Status::Fatal => fmi3Status_fmi3Fatal,
    }
}

/// The importer's logMessage callback with its instanceEnvironment (passed back unchanged).
struct CLogger {
    f: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    env: fmi3InstanceEnvironment,
}

// SAFETY: FMI lets an importer call an instance from any thread (one call at a time); the
// environment pointer is the importer's and is only handed back to it.
unsafe impl Send for CLogger {}

impl CLogger {
    fn log(&self, s: Status, category: &str, msg: &str) {
        let (cat, msg) = (cstring(category), cstring(msg));
        // SAFETY: the importer's callback with NUL-terminated strings (FMI 3.0 messages are
        // not format strings).
        unsafe { (self.f)(self.env, status(s), cat.as_ptr(), msg.as_ptr()) };
    }
}

/// The guarded call path of [`crate::ffi::guarded`], with the FMI 3.0 status.
unsafe fn call(
    c: fmi3Instance, function: &str, allowed: impl Into<States>, f: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi3Status {
    unsafe { guarded(c, Version::Fmi3, function, allowed.into(), f) }.map_or(fmi3Status_fmi3Error, status)
}

const NOT_SE: &str = "this FMU has no ScheduledExecution element (Model Exchange and co-simulation only)";
const NO_EVENT_MODE: &str =
    "hasEventMode is false: fmi3DoStep returns early at stick-slip transitions without event mode";

// ---------------------------------------------------------------------------------------------
// Inquire version, logging

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    fmi3Version.as_ptr() as *const c_char
}

guarded_fns! {
    fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, categories: *const fmi3String) -> fmi3Status
        [States::ANY] |i| ffi::set_debug_logging(i, on, n, categories);
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction

/// Logs an instantiation failure through the importer's callback (if any); returns NULL.
fn refuse(logger: fmi3LogMessageCallback, env: fmi3InstanceEnvironment, function: &str, msg: &str) -> fmi3Instance {
    if let Some(f) = logger {
        CLogger { f, env }.log(Status::Error, "logStatusError", &format!("{function}: {msg}"));
    }
    std::ptr::null_mut()
}

/// A new instance of `interface` for `function`, or NULL after logging why (through the
/// importer's callback, if any).
///
/// # Safety
/// `instance_name` and `token` are NULL or NUL-terminated.
unsafe fn instantiate(
    function: &str, interface: Interface, instance_name: fmi3String, token: fmi3String, logging_on: bool,
    env: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
) -> Option<Box<Instance>> {
    let fail = |msg: String| {
        refuse(log_message, env, function, &msg);
        None
    };
    let name = unsafe { str_arg(instance_name) }.unwrap_or("");
    if name.is_empty() {
        return fail("instanceName is NULL or empty".into());
    }
    if let Err(msg) = unsafe { ffi::check_token(token, Version::Fmi3) } {
        return fail(msg);
    }
    // The resource path may be NULL: this FMU needs no resources.
    let log: instance::LogFn = match log_message {
        Some(f) => {
            let l = CLogger { f, env };
            Box::new(move |s, c, m| l.log(s, c, m))
        }
        None => Box::new(|_, _, _| {}),
    };
    Some(ffi::new_instance(name, log, Version::Fmi3, interface, logging_on))
}

/// # Safety
/// Arguments as in FMI 3.0; a NULL resourcePath and a NULL logMessage are accepted.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: fmi3String, token: fmi3String, _resource_path: fmi3String, _visible: fmi3Boolean,
    logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let inst = unsafe {
            instantiate(
                "fmi3InstantiateModelExchange",
                Interface::ModelExchange,
                instance_name,
                token,
                logging_on,
                env,
                log_message,
            )
        };
        inst.map_or(std::ptr::null_mut(), |i| Box::into_raw(i) as fmi3Instance)
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Arguments as in FMI 3.0; a NULL resourcePath and a NULL logMessage are accepted.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: fmi3String, token: fmi3String, _resource_path: fmi3String, _visible: fmi3Boolean,
    logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference, n_required_intermediate_variables: usize,
    env: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let refused = if event_mode_used {
            Some(format!("eventModeUsed is true but {NO_EVENT_MODE}"))
        } else if n_required_intermediate_variables > 0 {
            Some(format!(
                "{n_required_intermediate_variables} required intermediate variables, but providesIntermediateUpdate is false"
            ))
        } else {
            None
        };
        if let Some(msg) = refused {
            return refuse(log_message, env, "fmi3InstantiateCoSimulation", &msg);
        }
        let inst = unsafe {
            instantiate(
                "fmi3InstantiateCoSimulation",
                Interface::CoSimulation,
                instance_name,
                token,
                logging_on,
                env,
                log_message,
            )
        };
        inst.map_or(std::ptr::null_mut(), |mut i| {
            i.early_return_allowed = early_return_allowed;
            Box::into_raw(i) as fmi3Instance
        })
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: fmi3String, _token: fmi3String, _resource_path: fmi3String, _visible: fmi3Boolean,
    _logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback, _lock: fmi3LockPreemptionCallback, _unlock: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    catch_unwind(|| refuse(log_message, env, "fmi3InstantiateScheduledExecution", NOT_SE))
        .unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    unsafe { free_instance(c) }
}

// ---------------------------------------------------------------------------------------------
// Initialization, termination, reset

guarded_fns! {
    fn fmi3EnterInitializationMode(c: fmi3Instance, _tolerance_defined: fmi3Boolean, _tolerance: fmi3Float64,
        start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status [Instantiated] |i| {
        // The stepper is exact: a tolerance has nothing to control.
        i.setup_experiment(start, stop_defined.then_some(stop))?;
        i.enter_initialization()
    };
    fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status [InitializationMode] Instance::exit_initialization;
    fn fmi3Terminate(c: fmi3Instance) -> fmi3Status [ffi::RUNNING] ffi::terminate;
    fn fmi3Reset(c: fmi3Instance) -> fmi3Status [States::ANY] ffi::reset;
}
