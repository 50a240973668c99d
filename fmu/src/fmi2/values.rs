//! Getting and setting values: Real and Integer variables; this FMU has no Boolean or String ones.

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
