//! Co-simulation: fmi2DoStep, input derivatives and the status queries.

use super::values::SET;
use super::*;
use crate::instance::State::{Error, StepComplete, Terminated};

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
/// `c` from fmi2Instantiate.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2DoStep", StepComplete, |inst| {
            let r = inst.do_step(current_communication_point, communication_step_size)?;
            ffi::log_step_events(inst, current_communication_point, r.events, false);
            Ok(())
        })
    }
}

const STATUS: States = States::of(&[StepComplete, Terminated, Error]);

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
