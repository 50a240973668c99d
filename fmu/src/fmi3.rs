//! The 75 `fmi3*` exports of FMI 3.0 (co-simulation, with early return) over the same generic
//! layer as FMI 2.0 ([`crate::instance`], [`crate::ffi`]): one state machine, one variable
//! table, one error and logging path. Types come from the bindgen bindings of `fmi-sys`; the
//! constants at the end check every export's signature against the header's at compile time.
//!
//! Functions that do not apply (Model Exchange, Scheduled Execution, clocks, event mode,
//! configuration mode, derivatives, types this FMU has no variables of) log why and return
//! fmi3Error.

use crate::ffi::{cstring, free_instance, free_state, guarded, no_such_type, owned, slice, slice_mut, store, str_arg};
use crate::instance::{self, states::*, CallResult, Instance, Kind, Status, Version};
use crate::model_description::instantiation_token;
use fmi_sys::fmi3::*;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

const ERROR: fmi3Status = fmi3Status_fmi3Error;
const ERROR_STATE: u32 = crate::instance::states::ERROR;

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
    c: fmi3Instance,
    function: &str,
    allowed: u32,
    f: impl FnOnce(&mut Instance) -> CallResult,
) -> fmi3Status {
    unsafe { guarded(c, Version::Fmi3, function, allowed, f) }.map_or(ERROR, status)
}

/// A function that does not apply to this FMU: logs why and returns fmi3Error.
unsafe fn not_applicable(c: fmi3Instance, function: &str, why: &str) -> fmi3Status {
    unsafe { call(c, function, ANY, |_| instance::error(format!("not supported: {why}"))) }
}

const NOT_ME: &str = "this FMU is co-simulation only (no ModelExchange element)";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_EVENT_MODE: &str =
    "hasEventMode is false: fmi3DoStep returns early at stick-slip transitions without event mode";

/// Checks that `n_values` matches the scalar value references.
fn check_n(nvr: usize, n_values: usize) -> CallResult {
    if nvr != n_values {
        return instance::error(format!(
            "nValues = {n_values} but {nvr} value references were passed (every variable of this FMU is a scalar)"
        ));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Inquire version, logging

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    fmi3Version.as_ptr() as *const c_char
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `categories` holds `n` C strings.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetDebugLogging", ANY, |inst| {
            let list = slice(categories, n, "categories")?;
            let mut names = vec![];
            for (i, p) in list.iter().enumerate() {
                match str_arg(*p) {
                    Some(s) => names.push(s.to_string()),
                    None => return instance::error(format!("category {i} is NULL or not UTF-8")),
                }
            }
            inst.set_debug_logging(logging_on, &names)
        })
    }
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

/// # Safety
/// Only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    catch_unwind(|| refuse(log_message, env, "fmi3InstantiateModelExchange", NOT_ME)).unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Arguments as in FMI 3.0; a NULL resourcePath and a NULL logMessage are accepted.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let fail = |msg: String| refuse(log_message, env, "fmi3InstantiateCoSimulation", &msg);
        let name = unsafe { str_arg(instance_name) }.unwrap_or("");
        if name.is_empty() {
            return fail("instanceName is NULL or empty".into());
        }
        let expected = instantiation_token();
        match unsafe { str_arg(token) } {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(format!(
                    "instantiationToken {g} does not match this FMU's {expected}: the modelDescription.xml is from another build"
                ))
            }
            None => return fail(format!("instantiationToken is NULL; expected {expected}")),
        }
        if event_mode_used {
            return fail(format!("eventModeUsed is true but {NO_EVENT_MODE}"));
        }
        if n_required_intermediate_variables > 0 {
            return fail(format!(
                "{n_required_intermediate_variables} required intermediate variables, but providesIntermediateUpdate is false"
            ));
        }
        // The resource path may be NULL: this FMU needs no resources.
        let log: instance::LogFn = match log_message {
            Some(f) => {
                let l = CLogger { f, env };
                Box::new(move |s, c, m| l.log(s, c, m))
            }
            None => Box::new(|_, _, _| {}),
        };
        let mut inst = Box::new(Instance::new(name.to_string(), log, Version::Fmi3));
        inst.early_return_allowed = early_return_allowed;
        if logging_on {
            let _ = inst.set_debug_logging(true, &[]);
        }
        Box::into_raw(inst) as fmi3Instance
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// Only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock: fmi3LockPreemptionCallback,
    _unlock: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    catch_unwind(|| {
        refuse(
            log_message,
            env,
            "fmi3InstantiateScheduledExecution",
            "this FMU is co-simulation only (no ScheduledExecution element)",
        )
    })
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

/// # Safety
/// `c` from fmi3InstantiateCoSimulation.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3EnterInitializationMode", INSTANTIATED, |inst| {
            // The stepper is exact: a tolerance has nothing to control.
            inst.setup_experiment(start_time, stop_time_defined.then_some(stop_time))?;
            inst.enter_initialization()
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    unsafe {
        call(c, "fmi3ExitInitializationMode", INITIALIZATION_MODE, |i| {
            i.exit_initialization()
        })
    }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3EnterEventMode", NO_EVENT_MODE) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    unsafe {
        call(c, "fmi3Terminate", STEP_COMPLETE, |i| {
            i.state = TERMINATED;
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    unsafe {
        call(c, "fmi3Reset", ANY, |i| {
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
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3GetFloat64", GET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            let values = slice_mut(values, n, "values")?;
            inst.get_many(vr, values, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3GetInt32", GET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            let values = slice_mut(values, n, "values")?;
            let mut f = vec![0.0; nvr];
            inst.get_many(vr, &mut f, Kind::Integer)?;
            for (v, x) in values.iter_mut().zip(f) {
                *v = x as fmi3Int32;
            }
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3GetBoolean", GET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            let values = slice_mut(values, n, "values")?;
            let mut f = vec![0.0; nvr];
            inst.get_many(vr, &mut f, Kind::Boolean)?;
            for (v, x) in values.iter_mut().zip(f) {
                *v = x != 0.0;
            }
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetFloat64", SET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            let values = slice(values, n, "values")?;
            inst.set_many(vr, values, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetInt32", SET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            let values: Vec<f64> = slice(values, n, "values")?.iter().map(|v| *v as f64).collect();
            inst.set_many(vr, &values, Kind::Integer)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetBoolean", SET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            // Read as bytes: a C importer may pass any non-zero value for true.
            let values: Vec<f64> = slice(values as *const u8, n, "values")?
                .iter()
                .map(|v| (*v != 0) as u8 as f64)
                .collect();
            inst.set_many(vr, &values, Kind::Boolean)
        })
    }
}

/// Get and set of the types this FMU has no variables of: any value reference is an error.
macro_rules! no_such_type_fns {
    ($($get:ident / $set:ident : $t:ty, $name:literal;)*) => {$(
        /// # Safety
        /// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *mut $t,
            n: usize,
        ) -> fmi3Status {
            unsafe {
                call(c, stringify!($get), GET, |inst| {
                    check_n(nvr, n)?;
                    no_such_type(inst, slice(vr, nvr, "valueReferences")?, $name)
                })
            }
        }

        /// # Safety
        /// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *const $t,
            n: usize,
        ) -> fmi3Status {
            unsafe {
                call(c, stringify!($set), SET, |inst| {
                    check_n(nvr, n)?;
                    no_such_type(inst, slice(vr, nvr, "valueReferences")?, $name)
                })
            }
        }
    )*};
}

no_such_type_fns! {
    fmi3GetFloat32 / fmi3SetFloat32: fmi3Float32, "Float32";
    fmi3GetInt8 / fmi3SetInt8: fmi3Int8, "Int8";
    fmi3GetUInt8 / fmi3SetUInt8: fmi3UInt8, "UInt8";
    fmi3GetInt16 / fmi3SetInt16: fmi3Int16, "Int16";
    fmi3GetUInt16 / fmi3SetUInt16: fmi3UInt16, "UInt16";
    fmi3GetUInt32 / fmi3SetUInt32: fmi3UInt32, "UInt32";
    fmi3GetInt64 / fmi3SetInt64: fmi3Int64, "Int64";
    fmi3GetUInt64 / fmi3SetUInt64: fmi3UInt64, "UInt64";
    fmi3GetString / fmi3SetString: fmi3String, "String";
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut fmi3Binary,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3GetBinary", GET, |inst| {
            check_n(nvr, n)?;
            no_such_type(inst, slice(vr, nvr, "valueReferences")?, "Binary")
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *const usize,
    _values: *const fmi3Binary,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetBinary", SET, |inst| {
            check_n(nvr, n)?;
            no_such_type(inst, slice(vr, nvr, "valueReferences")?, "Binary")
        })
    }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetClock", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetClock", NO_CLOCKS) }
}

// ---------------------------------------------------------------------------------------------
// Variable dependencies

const NO_DEPENDENCIES: &str =
    "providesPerElementDependencies is false: the dependencies are those of the ModelStructure";

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: fmi3Instance,
    _vr: fmi3ValueReference,
    _n: *mut usize,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetNumberOfVariableDependencies", NO_DEPENDENCIES) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: fmi3Instance,
    _dependent: fmi3ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _element_indices_of_independents: *mut usize,
    _kinds: *mut fmi3DependencyKind,
    _n: usize,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetVariableDependencies", NO_DEPENDENCIES) }
}

// ---------------------------------------------------------------------------------------------
// FMU state

const STATE_GET: u32 = ANY;
const STATE_SET: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | TERMINATED;

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` points at a slot (NULL or one of our states).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        call(c, "fmi3GetFMUState", STATE_GET, |inst| {
            if state.is_null() {
                return instance::error("the FMUState pointer is NULL");
            }
            let saved = inst.save();
            store(inst, &mut *state, saved)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` from fmi3GetFMUState of this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetFMUState", STATE_SET, |inst| {
            let saved = owned(inst, state)?.saved.clone();
            inst.restore(&saved)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` points at a slot (NULL or one of our states).
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { call(c, "fmi3FreeFMUState", ANY, |inst| free_state(inst, state)) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` one of ours; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SerializedFMUStateSize", STATE_GET, |inst| {
            if size.is_null() {
                return instance::error("the size pointer is NULL");
            }
            *size = instance::serialize(&owned(inst, state)?.saved, &inst.token())?.len();
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` one of ours; `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SerializeFMUState", STATE_GET, |inst| {
            let data = instance::serialize(&owned(inst, state)?.saved, &inst.token())?;
            if size < data.len() {
                return instance::error(format!(
                    "the buffer has {size} bytes, the state needs {} (ask fmi3SerializedFMUStateSize)",
                    data.len()
                ));
            }
            let out = slice_mut(bytes, size, "serializedState")?;
            out[..data.len()].copy_from_slice(&data);
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `bytes` holds `size` bytes; `state` points at a slot.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3DeserializeFMUState", STATE_SET, |inst| {
            if state.is_null() {
                return instance::error("the FMUState pointer is NULL");
            }
            let data = slice(bytes, size, "serializedState")?;
            let saved = instance::deserialize(data, &inst.token())?;
            store(inst, &mut *state, saved)
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Derivatives

const NO_DERIVATIVES: &str =
    "providesDirectionalDerivatives and providesAdjointDerivatives are false (the outputs are not differentiable at stick-slip transitions)";

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _n_unknowns: usize,
    _knowns: *const fmi3ValueReference,
    _n_knowns: usize,
    _seed: *const fmi3Float64,
    _n_seed: usize,
    _sensitivity: *mut fmi3Float64,
    _n_sensitivity: usize,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetDirectionalDerivative", NO_DERIVATIVES) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _n_unknowns: usize,
    _knowns: *const fmi3ValueReference,
    _n_knowns: usize,
    _seed: *const fmi3Float64,
    _n_seed: usize,
    _sensitivity: *mut fmi3Float64,
    _n_sensitivity: usize,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetAdjointDerivative", NO_DERIVATIVES) }
}

// ---------------------------------------------------------------------------------------------
// Configuration mode, clocks, discrete states: not provided

const NO_STRUCTURAL: &str = "this FMU has no structural parameters (no configuration mode)";

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3EnterConfigurationMode", NO_STRUCTURAL) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3ExitConfigurationMode", NO_STRUCTURAL) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _intervals: *mut fmi3Float64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetIntervalDecimal", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetIntervalFraction", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _shifts: *mut fmi3Float64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetShiftDecimal", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetShiftFraction", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _intervals: *const fmi3Float64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetIntervalDecimal", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetIntervalFraction", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _shifts: *const fmi3Float64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetShiftDecimal", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetShiftFraction", NO_CLOCKS) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
    unsafe {
        not_applicable(
            c,
            "fmi3EvaluateDiscreteStates",
            "providesEvaluateDiscreteStates is false",
        )
    }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: fmi3Instance,
    _discrete_states_need_update: *mut fmi3Boolean,
    _terminate_simulation: *mut fmi3Boolean,
    _nominals_changed: *mut fmi3Boolean,
    _values_changed: *mut fmi3Boolean,
    _next_event_time_defined: *mut fmi3Boolean,
    _next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3UpdateDiscreteStates", NO_EVENT_MODE) }
}

// ---------------------------------------------------------------------------------------------
// Model Exchange: not provided

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3EnterContinuousTimeMode", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: fmi3Instance,
    _no_set_prior: fmi3Boolean,
    _enter_event_mode: *mut fmi3Boolean,
    _terminate: *mut fmi3Boolean,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3CompletedIntegratorStep", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, _time: fmi3Float64) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetTime", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, _x: *const fmi3Float64, _nx: usize) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3SetContinuousStates", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: fmi3Instance,
    _dx: *mut fmi3Float64,
    _nx: usize,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetContinuousStateDerivatives", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, _z: *mut fmi3Float64, _nz: usize) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetEventIndicators", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _nx: usize) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetContinuousStates", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: fmi3Instance,
    _nominals: *mut fmi3Float64,
    _nx: usize,
) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetNominalsOfContinuousStates", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, _n: *mut usize) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetNumberOfEventIndicators", NOT_ME) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, _n: *mut usize) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3GetNumberOfContinuousStates", NOT_ME) }
}

// ---------------------------------------------------------------------------------------------
// Co-simulation

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
    unsafe { not_applicable(c, "fmi3EnterStepMode", NO_EVENT_MODE) }
}

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _n: usize,
) -> fmi3Status {
    unsafe {
        not_applicable(
            c,
            "fmi3GetOutputDerivatives",
            "maxOutputDerivativeOrder is 0 (the outputs are not differentiable at stick-slip transitions)",
        )
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; the four result pointers writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3DoStep", STEP_COMPLETE, |inst| {
            for (p, what) in [
                (event_handling_needed.is_null(), "eventHandlingNeeded"),
                (terminate_simulation.is_null(), "terminateSimulation"),
                (early_return.is_null(), "earlyReturn"),
                (last_successful_time.is_null(), "lastSuccessfulTime"),
            ] {
                if p {
                    return instance::error(format!("{what} is NULL"));
                }
            }
            let r = inst.do_step(current_communication_point, communication_step_size);
            *last_successful_time = inst.time();
            *event_handling_needed = false;
            *terminate_simulation = false;
            *early_return = false;
            let r = r?;
            *early_return = r.early_return;
            if r.events > 0 && inst.logging("logEvents") {
                let msg = format!(
                    "{} stick-slip transition(s) in ({current_communication_point}, {}] s{}",
                    r.events,
                    inst.time(),
                    if r.early_return { ": early return" } else { "" }
                );
                inst.log(Status::Ok, "logEvents", &msg);
            }
            Ok(())
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Scheduled Execution: not provided

/// # Safety
/// Any pointer; only logged.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    c: fmi3Instance,
    _clock: fmi3ValueReference,
    _time: fmi3Float64,
) -> fmi3Status {
    unsafe {
        not_applicable(
            c,
            "fmi3ActivateModelPartition",
            "this FMU is co-simulation only (no ScheduledExecution element)",
        )
    }
}

/// Names of every export, for tests and the documentation (75 in FMI 3.0).
pub const EXPORTS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

// Every export has exactly the signature of the standard's header (fmi3FunctionTypes.h).
const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
const _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
const _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
const _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
const _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
const _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
const _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
const _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
const _: fmi3TerminateTYPE = Some(fmi3Terminate);
const _: fmi3ResetTYPE = Some(fmi3Reset);
const _: fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
const _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
const _: fmi3GetInt8TYPE = Some(fmi3GetInt8);
const _: fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
const _: fmi3GetInt16TYPE = Some(fmi3GetInt16);
const _: fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
const _: fmi3GetInt32TYPE = Some(fmi3GetInt32);
const _: fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
const _: fmi3GetInt64TYPE = Some(fmi3GetInt64);
const _: fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
const _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
const _: fmi3GetStringTYPE = Some(fmi3GetString);
const _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);
const _: fmi3GetClockTYPE = Some(fmi3GetClock);
const _: fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
const _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
const _: fmi3SetInt8TYPE = Some(fmi3SetInt8);
const _: fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
const _: fmi3SetInt16TYPE = Some(fmi3SetInt16);
const _: fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
const _: fmi3SetInt32TYPE = Some(fmi3SetInt32);
const _: fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
const _: fmi3SetInt64TYPE = Some(fmi3SetInt64);
const _: fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
const _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
const _: fmi3SetStringTYPE = Some(fmi3SetString);
const _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);
const _: fmi3SetClockTYPE = Some(fmi3SetClock);
const _: fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
const _: fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
const _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
const _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
const _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
const _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
const _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
const _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
const _: fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
const _: fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
const _: fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
const _: fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
const _: fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
const _: fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
const _: fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
const _: fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
const _: fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
const _: fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
const _: fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
const _: fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
const _: fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
const _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
const _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
const _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
const _: fmi3SetTimeTYPE = Some(fmi3SetTime);
const _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
const _: fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
const _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
const _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
const _: fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
const _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
const _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
const _: fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
const _: fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
const _: fmi3DoStepTYPE = Some(fmi3DoStep);
const _: fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
