//! The functions that do not apply to this FMU: each logs why and returns fmi3Error.

use super::*;
use crate::ffi::not_applicable_fns;

const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_DEPENDENCIES: &str =
    "providesPerElementDependencies is false: the dependencies are those of the ModelStructure";
const NO_OUTPUT_DERIVATIVES: &str =
    "maxOutputDerivativeOrder is 0 (the outputs are not differentiable at stick-slip transitions)";
const NO_STRUCTURAL: &str = "this FMU has no structural parameters (no configuration mode)";
const NO_EVALUATE: &str = "providesEvaluateDiscreteStates is false";

not_applicable_fns! {
    // Event mode of co-simulation
    fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status => NO_EVENT_MODE;
    fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status => NO_EVALUATE;

    // Clocks
    fn fmi3GetClock(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _values: *mut fmi3Clock)
        -> fmi3Status => NO_CLOCKS;
    fn fmi3SetClock(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _values: *const fmi3Clock)
        -> fmi3Status => NO_CLOCKS;
    fn fmi3GetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status => NO_CLOCKS;
    fn fmi3GetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64, _qualifiers: *mut fmi3IntervalQualifier)
        -> fmi3Status => NO_CLOCKS;
    fn fmi3GetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _shifts: *mut fmi3Float64)
        -> fmi3Status => NO_CLOCKS;
    fn fmi3GetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64) -> fmi3Status => NO_CLOCKS;
    fn fmi3SetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _intervals: *const fmi3Float64) -> fmi3Status => NO_CLOCKS;
    fn fmi3SetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status => NO_CLOCKS;
    fn fmi3SetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _shifts: *const fmi3Float64)
        -> fmi3Status => NO_CLOCKS;
    fn fmi3SetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status => NO_CLOCKS;

    // Variable dependencies
    fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status
        => NO_DEPENDENCIES;
    fn fmi3GetVariableDependencies(c: fmi3Instance, _dependent: fmi3ValueReference,
        _element_indices_of_dependent: *mut usize, _independents: *mut fmi3ValueReference,
        _element_indices_of_independents: *mut usize, _kinds: *mut fmi3DependencyKind, _n: usize) -> fmi3Status
        => NO_DEPENDENCIES;

    // Derivatives
    fn fmi3GetOutputDerivatives(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize,
        _orders: *const fmi3Int32, _values: *mut fmi3Float64, _n: usize) -> fmi3Status => NO_OUTPUT_DERIVATIVES;

    // Configuration mode
    fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status => NO_STRUCTURAL;
    fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status => NO_STRUCTURAL;

    // Scheduled Execution
    fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: fmi3ValueReference, _time: fmi3Float64) -> fmi3Status
        => NOT_SE;
}
