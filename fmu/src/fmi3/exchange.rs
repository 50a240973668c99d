//! Model Exchange: time, continuous states, derivatives, event indicators and event mode.

use super::*;
use crate::ffi::{put, ME_EVENT, ME_GET, ME_STATES, ME_TIME};
use crate::instance::State::{ContinuousTimeMode, EventMode};
use isolator_core::continuous::{EVENT_INDICATOR_COUNT, STATE_COUNT};

guarded_fns! {
    fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status [ME_EVENT] Instance::enter_event_mode;
    fn fmi3UpdateDiscreteStates(c: fmi3Instance, discrete_states_need_update: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean, nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean,
        next_event_time_defined: *mut fmi3Boolean, next_event_time: *mut fmi3Float64) -> fmi3Status [EventMode] |i| {
        for (p, what) in [
            (discrete_states_need_update, "discreteStatesNeedUpdate"),
            (terminate_simulation, "terminateSimulation"),
            (nominals_changed, "nominalsOfContinuousStatesChanged"),
            (values_changed, "valuesOfContinuousStatesChanged"),
            (next_event_time_defined, "nextEventTimeDefined"),
        ] {
            if p.is_null() {
                return instance::error(format!("{what} is NULL"));
            }
        }
        put(next_event_time, 0.0, "nextEventTime")?;
        let (e, _) = i.update_discrete_states()?;
        *discrete_states_need_update = false;
        *terminate_simulation = false;
        *nominals_changed = false;
        *values_changed = e.values_changed;
        *next_event_time_defined = e.next_event_time.is_some();
        *next_event_time = e.next_event_time.unwrap_or(0.0);
        Ok(())
    };
    fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status [EventMode] Instance::enter_continuous_time_mode;
    fn fmi3CompletedIntegratorStep(c: fmi3Instance, _no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean,
        terminate: *mut fmi3Boolean) -> fmi3Status [ContinuousTimeMode] |i| {
        let event = i.completed_integrator_step()?;
        put(enter_event_mode, event, "enterEventMode")?;
        put(terminate, false, "terminateSimulation")
    };
    fn fmi3SetTime(c: fmi3Instance, time: fmi3Float64) -> fmi3Status [ME_TIME] |i| i.set_time(time);
    fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status [ME_STATES]
        |i| i.set_continuous_states(slice(x, nx, "continuousStates")?);
    fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut fmi3Float64, nx: usize) -> fmi3Status [ME_GET]
        |i| i.get_derivatives(slice_mut(dx, nx, "derivatives")?);
    fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut fmi3Float64, nz: usize) -> fmi3Status [ME_GET]
        |i| i.get_event_indicators(slice_mut(z, nz, "eventIndicators")?);
    fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status [ME_GET]
        |i| i.get_continuous_states(slice_mut(x, nx, "continuousStates")?);
    fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, nominals: *mut fmi3Float64, nx: usize) -> fmi3Status
        [ME_GET] |i| i.get_nominals(slice_mut(nominals, nx, "nominals")?);
    fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status [States::ANY] |i| {
        i.model_exchange()?;
        put(n, EVENT_INDICATOR_COUNT, "nEventIndicators")
    };
    fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status [States::ANY] |i| {
        i.model_exchange()?;
        put(n, STATE_COUNT, "nContinuousStates")
    };
}
