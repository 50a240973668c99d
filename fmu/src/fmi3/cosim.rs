//! Co-simulation: fmi3DoStep, with early return at stick-slip transitions.

use super::*;

guarded_fns! {
    fn fmi3DoStep(c: fmi3Instance, t: fmi3Float64, dt: fmi3Float64, _no_set_fmu_state_prior: fmi3Boolean,
        event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, early_return: *mut fmi3Boolean,
        last_successful_time: *mut fmi3Float64) -> fmi3Status [StepComplete] |i| {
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
        let r = i.do_step(t, dt);
        *last_successful_time = i.time();
        *event_handling_needed = false;
        *terminate_simulation = false;
        *early_return = false;
        let r = r?;
        *early_return = r.early_return;
        ffi::log_step_events(i, t, r.events, r.early_return);
        Ok(())
    };
}
