//! The 44 `fmi2*` exports of FMI 2.0 (co-simulation) over the generic layer in
//! [`crate::instance`]. Types come from the bindgen bindings of `fmi-sys`; the constants at the
//! end check every export's signature against the header's function types at compile time.
//!
//! Every export: catches any unwind, checks its pointers, checks the state machine (allowed
//! states per function, "illegal call sequence" otherwise) and logs every failure with the
//! numbers involved. Functions that do not apply to this FMU log why and return fmi2Error.

use crate::ffi::{cstring, free_instance, free_state, guarded, no_such_type, owned, slice, slice_mut, store, str_arg};
use crate::instance::{self, states::*, CallResult, Instance, Kind, Status, Version};
use crate::model_description::guid;
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

const ERROR: fmi2Status = fmi2Status_fmi2Error;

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

const ERROR_STATE: u32 = crate::instance::states::ERROR;

/// The one guarded call path of [`crate::ffi::guarded`], with the FMI 2.0 status.
unsafe fn call(
    c: fmi2Component,
    function: &str,
    allowed: u32,
    f: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi2Status {
    unsafe { guarded(c, Version::Fmi2, function, allowed, f) }.map_or(ERROR, status)
}

/// A function that does not apply to this FMU: logs why and returns fmi2Error.
unsafe fn not_applicable(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    unsafe { call(c, function, ANY, |_| instance::error(format!("not supported: {why}"))) }
}

const NOT_ME: &str = "this FMU is co-simulation only (no ModelExchange element)";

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

/// # Safety
/// `c` from fmi2Instantiate; `categories` holds `n` C strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetDebugLogging", ANY, |inst| {
            let list = slice(categories, n, "categories")?;
            let mut names = vec![];
            for (i, p) in list.iter().enumerate() {
                match str_arg(*p) {
                    Some(s) => names.push(s.to_string()),
                    None => return instance::error(format!("category {i} is NULL or not UTF-8")),
                }
            }
            inst.set_debug_logging(logging_on != 0, &names)
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction

/// # Safety
/// Arguments as in FMI 2.0; NULL pointers are answered with NULL and, if possible, a log line.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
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
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return fail(format!(
                "fmuType = {fmu_type} but this FMU supports only fmi2CoSimulation ({})",
                fmi2Type_fmi2CoSimulation
            ));
        }
        let expected = guid();
        match unsafe { str_arg(fmu_guid) } {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(format!(
                    "fmuGUID {g} does not match this FMU's {expected}: the modelDescription.xml is from another build"
                ))
            }
            None => return fail(format!("fmuGUID is NULL; expected {expected}")),
        }
        // The resource location may be NULL or missing: this FMU needs no resources.
        let name = name.to_string();
        let mut inst = Box::new(Instance::new(
            name,
            Box::new(move |s, c, m| log.log(s, c, m)),
            Version::Fmi2,
        ));
        if logging_on != 0 {
            let _ = inst.set_debug_logging(true, &[]);
        }
        Box::into_raw(inst) as fmi2Component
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

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetupExperiment", INSTANTIATED, |inst| {
            // The stepper is exact: a tolerance has nothing to control.
            inst.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, "fmi2EnterInitializationMode", INSTANTIATED, |i| {
            i.enter_initialization()
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, "fmi2ExitInitializationMode", INITIALIZATION_MODE, |i| {
            i.exit_initialization()
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, "fmi2Terminate", STEP_COMPLETE, |i| {
            i.state = TERMINATED;
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, "fmi2Reset", ANY, |i| {
            i.reset();
            Ok(())
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Getting and setting values

const GET: u32 = INITIALIZATION_MODE | STEP_COMPLETE | TERMINATED | ERROR_STATE;
const SET: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetReal", GET, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let value = slice_mut(value, nvr, "value")?;
            inst.get_many(vr, value, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetInteger", GET, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let value = slice_mut(value, nvr, "value")?;
            let mut f = vec![0.0; nvr];
            inst.get_many(vr, &mut f, Kind::Integer)?;
            for (v, x) in value.iter_mut().zip(f) {
                *v = x as fmi2Integer;
            }
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetBoolean", GET, |inst| {
            slice_mut(value, nvr, "value")?;
            no_such_type(inst, slice(vr, nvr, "vr")?, "Boolean")
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetString", GET, |inst| {
            slice_mut(value, nvr, "value")?;
            no_such_type(inst, slice(vr, nvr, "vr")?, "String")
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetReal", SET, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let value = slice(value, nvr, "value")?;
            inst.set_many(vr, value, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetInteger", SET, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let value: Vec<f64> = slice(value, nvr, "value")?.iter().map(|v| *v as f64).collect();
            inst.set_many(vr, &value, Kind::Integer)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetBoolean", SET, |inst| {
            slice(value, nvr, "value")?;
            no_such_type(inst, slice(vr, nvr, "vr")?, "Boolean")
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetString", SET, |inst| {
            slice(value, nvr, "value")?;
            no_such_type(inst, slice(vr, nvr, "vr")?, "String")
        })
    }
}

// ---------------------------------------------------------------------------------------------
// FMU state

const STATE_GET: u32 = ANY;
const STATE_SET: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | TERMINATED;

/// # Safety
/// `c` from fmi2Instantiate; `state` points at a slot that is NULL or holds one of our states.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetFMUstate", STATE_GET, |inst| {
            if state.is_null() {
                return instance::error("the FMUstate pointer is NULL");
            }
            let saved = inst.save();
            store(inst, &mut *state, saved)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` from fmi2GetFMUstate of this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetFMUstate", STATE_SET, |inst| {
            let saved = owned(inst, state)?.saved.clone();
            inst.restore(&saved)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` points at a slot that is NULL or holds one of our states.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { call(c, "fmi2FreeFMUstate", ANY, |inst| free_state(inst, state)) }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` one of ours; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SerializedFMUstateSize", STATE_GET, |inst| {
            if size.is_null() {
                return instance::error("the size pointer is NULL");
            }
            *size = instance::serialize(&owned(inst, state)?.saved, &guid())?.len();
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` one of ours; `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SerializeFMUstate", STATE_GET, |inst| {
            let data = instance::serialize(&owned(inst, state)?.saved, &guid())?;
            if size < data.len() {
                return instance::error(format!(
                    "the buffer has {size} bytes, the state needs {} (ask fmi2SerializedFMUstateSize)",
                    data.len()
                ));
            }
            let out = slice_mut(bytes as *mut u8, size, "serializedState")?;
            out[..data.len()].copy_from_slice(&data);
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `bytes` holds `size` bytes; `state` points at a slot.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2DeSerializeFMUstate", STATE_SET, |inst| {
            if state.is_null() {
                return instance::error("the FMUstate pointer is NULL");
            }
            let data = slice(bytes as *const u8, size, "serializedState")?;
            let saved = instance::deserialize(data, &guid())?;
            store(inst, &mut *state, saved)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _v_unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        not_applicable(
            c,
            "fmi2GetDirectionalDerivative",
            "providesDirectionalDerivative is false (the outputs are not differentiable at stick-slip transitions)",
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Model Exchange: not provided

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2EnterEventMode", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, _info: *mut fmi2EventInfo) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2NewDiscreteStates", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2EnterContinuousTimeMode", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    _enter_event_mode: *mut fmi2Boolean,
    _terminate: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2CompletedIntegratorStep", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, _time: fmi2Real) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2SetTime", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, _x: *const fmi2Real, _nx: usize) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2SetContinuousStates", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, _dx: *mut fmi2Real, _nx: usize) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2GetDerivatives", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, _z: *mut fmi2Real, _nz: usize) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2GetEventIndicators", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, _x: *mut fmi2Real, _nx: usize) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2GetContinuousStates", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    _x_nominal: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    unsafe { not_applicable(c, "fmi2GetNominalsOfContinuousStates", NOT_ME) }
}

// ---------------------------------------------------------------------------------------------
// Co-simulation

/// # Safety
/// `c` from fmi2Instantiate; `vr`, `order` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetRealInputDerivatives", SET, |inst| {
            let vr = slice(vr, nvr, "vr")?;
            let order = slice(order, nvr, "order")?;
            let value = slice(value, nvr, "value")?;
            for ((v, o), x) in vr.iter().zip(order).zip(value) {
                inst.set_input_derivative(*v, *o, *x)?;
            }
            Ok(())
        })
    }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        not_applicable(
            c,
            "fmi2GetRealOutputDerivatives",
            "maxOutputDerivativeOrder is 0 (the outputs are not differentiable at stick-slip transitions)",
        )
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2DoStep", STEP_COMPLETE, |inst| {
            let events = inst
                .do_step(current_communication_point, communication_step_size)?
                .events;
            if events > 0 && inst.logging("logEvents") {
                let msg = format!(
                    "{events} stick-slip transition(s) in ({current_communication_point}, {}] s",
                    inst.time()
                );
                inst.log(Status::Ok, "logEvents", &msg);
            }
            Ok(())
        })
    }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        not_applicable(
            c,
            "fmi2CancelStep",
            "canRunAsynchronuously is false: fmi2DoStep always completes before it returns",
        )
    }
}

const STATUS: u32 = STEP_COMPLETE | TERMINATED | ERROR_STATE;

/// # Safety
/// `c` from fmi2Instantiate; `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetStatus", STATUS, |_| {
            instance::error(format!(
                "status kind {s}: fmi2DoStep never returns fmi2Pending, so there is no asynchronous status"
            ))
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetRealStatus", STATUS, |inst| {
            if value.is_null() {
                return instance::error("value is NULL");
            }
            if s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return instance::error(format!(
                    "status kind {s} has no Real value (only fmi2LastSuccessfulTime does)"
                ));
            }
            *value = inst.time();
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetIntegerStatus", STATUS, |_| {
            instance::error(format!("status kind {s} has no Integer value in FMI 2.0"))
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetBooleanStatus", STATUS, |_| {
            if value.is_null() {
                return instance::error("value is NULL");
            }
            if s != fmi2StatusKind_fmi2Terminated {
                return instance::error(format!(
                    "status kind {s} has no Boolean value (only fmi2Terminated does)"
                ));
            }
            // The model never asks to end the simulation.
            *value = fmi2False as fmi2Boolean;
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetStringStatus", STATUS, |_| {
            instance::error(format!(
                "status kind {s}: fmi2DoStep never returns fmi2Pending, so there is no pending-status text"
            ))
        })
    }
}

/// Names of every export, for tests and the documentation (44 in FMI 2.0).
pub const EXPORTS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

// Every export has exactly the signature of the standard's header (fmi2FunctionTypes.h).
const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
const _: fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
const _: fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
const _: fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
const _: fmi2SetTimeTYPE = Some(fmi2SetTime);
const _: fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
const _: fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
const _: fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
const _: fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
const _: fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
