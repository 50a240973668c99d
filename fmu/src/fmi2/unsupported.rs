//! The functions that do not apply to this FMU: each logs why and returns fmi2Error.

use super::*;
use crate::ffi::not_applicable_fns;

const NO_OUTPUT_DERIVATIVES: &str =
    "maxOutputDerivativeOrder is 0 (the outputs are not differentiable at stick-slip transitions)";
const NOT_ASYNCHRONOUS: &str = "canRunAsynchronuously is false: fmi2DoStep always completes before it returns";

not_applicable_fns! {
    // Co-simulation
    fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize,
        _order: *const fmi2Integer, _value: *mut fmi2Real) -> fmi2Status => NO_OUTPUT_DERIVATIVES;
    fn fmi2CancelStep(c: fmi2Component) -> fmi2Status => NOT_ASYNCHRONOUS;
}
