//! Co-simulation: fmi3DoStep, with early return at stick-slip transitions.

use super::*;
use crate::instance::State::StepComplete;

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
        call(c, "fmi3DoStep", StepComplete, |inst| {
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
            ffi::log_step_events(inst, current_communication_point, r.events, r.early_return);
            Ok(())
        })
    }
}
