//! The functions that do not apply to this FMU: each logs why and returns fmi2Error.

use super::*;
use crate::ffi::not_applicable_fns;

const NOT_ME: &str = "this FMU is co-simulation only (no ModelExchange element)";
const NO_DIRECTIONAL: &str =
    "providesDirectionalDerivative is false (the outputs are not differentiable at stick-slip transitions)";
const NO_OUTPUT_DERIVATIVES: &str =
    "maxOutputDerivativeOrder is 0 (the outputs are not differentiable at stick-slip transitions)";
const NOT_ASYNCHRONOUS: &str = "canRunAsynchronuously is false: fmi2DoStep always completes before it returns";

not_applicable_fns! {
    fn fmi2GetDirectionalDerivative(c: fmi2Component, _v_unknown: *const fmi2ValueReference, _n_unknown: usize,
        _v_known: *const fmi2ValueReference, _n_known: usize, _dv_known: *const fmi2Real, _dv_unknown: *mut fmi2Real)
        -> fmi2Status => NO_DIRECTIONAL;

    // Model Exchange: not provided
    fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status => NOT_ME;
    fn fmi2NewDiscreteStates(c: fmi2Component, _info: *mut fmi2EventInfo) -> fmi2Status => NOT_ME;
    fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status => NOT_ME;
    fn fmi2CompletedIntegratorStep(c: fmi2Component, _no_set_prior: fmi2Boolean, _enter_event_mode: *mut fmi2Boolean,
        _terminate: *mut fmi2Boolean) -> fmi2Status => NOT_ME;
    fn fmi2SetTime(c: fmi2Component, _time: fmi2Real) -> fmi2Status => NOT_ME;
    fn fmi2SetContinuousStates(c: fmi2Component, _x: *const fmi2Real, _nx: usize) -> fmi2Status => NOT_ME;
    fn fmi2GetDerivatives(c: fmi2Component, _dx: *mut fmi2Real, _nx: usize) -> fmi2Status => NOT_ME;
    fn fmi2GetEventIndicators(c: fmi2Component, _z: *mut fmi2Real, _nz: usize) -> fmi2Status => NOT_ME;
    fn fmi2GetContinuousStates(c: fmi2Component, _x: *mut fmi2Real, _nx: usize) -> fmi2Status => NOT_ME;
    fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, _x_nominal: *mut fmi2Real, _nx: usize) -> fmi2Status
        => NOT_ME;

    // Co-simulation
    fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize,
        _order: *const fmi2Integer, _value: *mut fmi2Real) -> fmi2Status => NO_OUTPUT_DERIVATIVES;
    fn fmi2CancelStep(c: fmi2Component) -> fmi2Status => NOT_ASYNCHRONOUS;
}
