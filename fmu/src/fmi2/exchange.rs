//! Model Exchange: time, continuous states, derivatives, event indicators and event mode.

use super::*;
use crate::ffi::{put, ME_EVENT, ME_GET, ME_STATES, ME_TIME};
use crate::instance::State::{ContinuousTimeMode, EventMode};

guarded_fns! {
    fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status [ME_EVENT] Instance::enter_event_mode;
    fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status [EventMode] |i| {
        if info.is_null() {
            return instance::error("fmi2EventInfo is NULL");
        }
        let (e, _) = i.update_discrete_states()?;
        let info = &mut *info;
        info.newDiscreteStatesNeeded = fmi2False as fmi2Boolean;
        info.terminateSimulation = fmi2False as fmi2Boolean;
        info.nominalsOfContinuousStatesChanged = fmi2False as fmi2Boolean;
        info.valuesOfContinuousStatesChanged = e.values_changed as fmi2Boolean;
        info.nextEventTimeDefined = e.next_event_time.is_some() as fmi2Boolean;
        info.nextEventTime = e.next_event_time.unwrap_or(0.0);
        Ok(())
    };
    fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status [EventMode] Instance::enter_continuous_time_mode;
    fn fmi2CompletedIntegratorStep(c: fmi2Component, _no_set_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean,
        terminate: *mut fmi2Boolean) -> fmi2Status [ContinuousTimeMode] |i| {
        let event = i.completed_integrator_step()?;
        put(enter_event_mode, event as fmi2Boolean, "enterEventMode")?;
        put(terminate, fmi2False as fmi2Boolean, "terminateSimulation")
    };
    fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status [ME_TIME] |i| i.set_time(time);
    fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status [ME_STATES]
        |i| i.set_continuous_states(slice(x, nx, "x")?);
    fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status [ME_GET]
        |i| i.get_derivatives(slice_mut(dx, nx, "derivatives")?);
    fn fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, nz: usize) -> fmi2Status [ME_GET]
        |i| i.get_event_indicators(slice_mut(z, nz, "eventIndicators")?);
    fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status [ME_GET]
        |i| i.get_continuous_states(slice_mut(x, nx, "x")?);
    fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status
        [ME_GET] |i| i.get_nominals(slice_mut(x_nominal, nx, "x_nominal")?);
}
