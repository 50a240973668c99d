//! Co-simulation: fmi2DoStep, input derivatives and the status queries.

use super::*;
use crate::ffi::SET;
use crate::instance::State::{Error, StepComplete, Terminated};

const STATUS: States = States::of(&[StepComplete, Terminated, Error]);

/// Writes `v` to `*value` if `s` is `kind`, the one status kind with a value of type `ty`.
///
/// # Safety
/// `value` is NULL or writable.
unsafe fn status_value<T>(
    value: *mut T, s: fmi2StatusKind, ty: &str, kind: (fmi2StatusKind, &str), v: T,
) -> CallResult {
    if value.is_null() {
        return instance::error("value is NULL");
    }
    if s != kind.0 {
        return instance::error(format!("status kind {s} has no {ty} value (only {} does)", kind.1));
    }
    unsafe { *value = v };
    Ok(())
}

guarded_fns! {
    fn fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize,
        order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status [SET] |i| {
        let (vr, order, value) = (slice(vr, nvr, "vr")?, slice(order, nvr, "order")?, slice(value, nvr, "value")?);
        for ((v, o), x) in vr.iter().zip(order).zip(value) {
            i.set_input_derivative(*v, *o, *x)?;
        }
        Ok(())
    };
    fn fmi2DoStep(c: fmi2Component, t: fmi2Real, dt: fmi2Real, _no_set_fmu_state_prior: fmi2Boolean) -> fmi2Status
        [StepComplete] |i| {
        let r = i.do_step(t, dt)?;
        ffi::log_step_events(i, t, r.events, false);
        Ok(())
    };

    fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status [STATUS] |_| {
        instance::error(format!(
            "status kind {s}: fmi2DoStep never returns fmi2Pending, so there is no asynchronous status"
        ))
    };
    fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status [STATUS] |i| {
        status_value(value, s, "Real", (fmi2StatusKind_fmi2LastSuccessfulTime, "fmi2LastSuccessfulTime"), i.time())
    };
    fn fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status
        [STATUS] |_| instance::error(format!("status kind {s} has no Integer value in FMI 2.0"));
    // The model never asks to end the simulation.
    fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status [STATUS] |_| {
        status_value(value, s, "Boolean", (fmi2StatusKind_fmi2Terminated, "fmi2Terminated"), fmi2False as fmi2Boolean)
    };
    fn fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status [STATUS] |_| {
        instance::error(format!(
            "status kind {s}: fmi2DoStep never returns fmi2Pending, so there is no pending-status text"
        ))
    };
}
