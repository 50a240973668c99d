//! Co-simulation: fmi2DoStep, input derivatives and the status queries.

use super::*;
use crate::ffi::SET;
use crate::instance::State::{Error, StepComplete, Terminated};

const STATUS: States = States::of(&[StepComplete, Terminated, Error]);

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
        if value.is_null() {
            return instance::error("value is NULL");
        }
        if s != fmi2StatusKind_fmi2LastSuccessfulTime {
            return instance::error(format!("status kind {s} has no Real value (only fmi2LastSuccessfulTime does)"));
        }
        *value = i.time();
        Ok(())
    };
    fn fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status
        [STATUS] |_| instance::error(format!("status kind {s} has no Integer value in FMI 2.0"));
    fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status [STATUS] |_| {
        if value.is_null() {
            return instance::error("value is NULL");
        }
        if s != fmi2StatusKind_fmi2Terminated {
            return instance::error(format!("status kind {s} has no Boolean value (only fmi2Terminated does)"));
        }
        // The model never asks to end the simulation.
        *value = fmi2False as fmi2Boolean;
        Ok(())
    };
    fn fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status [STATUS] |_| {
        instance::error(format!(
            "status kind {s}: fmi2DoStep never returns fmi2Pending, so there is no pending-status text"
        ))
    };
}
