//! Getting and setting values: Real and Integer variables (this FMU has no Boolean or String
//! ones), and the partial derivatives of the reals.

use super::*;
use crate::ffi::{no_such_type, GET, SET};

guarded_fns! {
    fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status
        [GET] |i| i.get_many(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?, Kind::Real);
    fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer)
        -> fmi2Status [GET] |i| ffi::get_integers(i, slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
    fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status
        [SET] |i| i.set_many(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?, Kind::Real);
    fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer)
        -> fmi2Status [SET] |i| ffi::set_integers(i, slice(vr, nvr, "vr")?, slice(value, nvr, "value")?);

    // The partial derivatives of the real outputs and the state derivatives with respect to the
    // continuous states and the inputs, exact in the current mode.
    fn fmi2GetDirectionalDerivative(c: fmi2Component, v_unknown: *const fmi2ValueReference, n_unknown: usize,
        v_known: *const fmi2ValueReference, n_known: usize, dv_known: *const fmi2Real, dv_unknown: *mut fmi2Real)
        -> fmi2Status [GET] |i| i.directional_derivative(slice(v_unknown, n_unknown, "vUnknown_ref")?,
            slice(v_known, n_known, "vKnown_ref")?, slice(dv_known, n_known, "dvKnown")?,
            slice_mut(dv_unknown, n_unknown, "dvUnknown")?);
}

/// Get and set of the types this FMU has no variables of: any value reference is an error.
macro_rules! no_such_type_fns {
    ($($get:ident / $set:ident: $t:ty, $name:literal;)*) => { guarded_fns! {$(
        fn $get(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut $t) -> fmi2Status
            [GET] |i| { slice_mut(value, nvr, "value")?; no_such_type(i, slice(vr, nvr, "vr")?, $name) };
        fn $set(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const $t) -> fmi2Status
            [SET] |i| { slice(value, nvr, "value")?; no_such_type(i, slice(vr, nvr, "vr")?, $name) };
    )*}};
}

no_such_type_fns! {
    fmi2GetBoolean / fmi2SetBoolean: fmi2Boolean, "Boolean";
    fmi2GetString / fmi2SetString: fmi2String, "String";
}
