//! Getting and setting values: Real and Integer variables; this FMU has no Boolean or String ones.

use super::*;
use crate::ffi::no_such_type;
use crate::instance::State::{Error, InitializationMode, Instantiated, StepComplete, Terminated};

pub(super) const GET: States = States::of(&[InitializationMode, StepComplete, Terminated, Error]);
pub(super) const SET: States = States::of(&[Instantiated, InitializationMode, StepComplete]);

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetReal", GET, |inst| {
            inst.get_many(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2GetInteger", GET, |inst| {
            ffi::get_integers(inst, slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetReal", SET, |inst| {
            inst.set_many(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `vr` and `value` hold `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SetInteger", SET, |inst| {
            ffi::set_integers(inst, slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)
        })
    }
}

/// Get and set of the types this FMU has no variables of: any value reference is an error.
macro_rules! no_such_type_fns {
    ($($get:ident / $set:ident : $t:ty, $name:literal;)*) => {$(
        /// # Safety
        /// `c` from fmi2Instantiate; `vr` holds `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> fmi2Status {
            unsafe {
                call(c, stringify!($get), GET, |inst| {
                    slice_mut(value, nvr, "value")?;
                    no_such_type(inst, slice(vr, nvr, "vr")?, $name)
                })
            }
        }

        /// # Safety
        /// `c` from fmi2Instantiate; `vr` holds `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> fmi2Status {
            unsafe {
                call(c, stringify!($set), SET, |inst| {
                    slice(value, nvr, "value")?;
                    no_such_type(inst, slice(vr, nvr, "vr")?, $name)
                })
            }
        }
    )*};
}

no_such_type_fns! {
    fmi2GetBoolean / fmi2SetBoolean: fmi2Boolean, "Boolean";
    fmi2GetString / fmi2SetString: fmi2String, "String";
}
