//! Getting and setting values: Float64, Int32 and Boolean variables; every other type (and
//! Binary) has none in this FMU.

use super::*;
use crate::ffi::no_such_type;
use crate::instance::State::{Error, InitializationMode, Instantiated, StepComplete, Terminated};

const GET: States = States::of(&[InitializationMode, StepComplete, Terminated, Error]);
const SET: States = States::of(&[Instantiated, InitializationMode, StepComplete]);

/// Checks that `n_values` matches the scalar value references.
fn check_n(nvr: usize, n_values: usize) -> CallResult {
    if nvr != n_values {
        return instance::error(format!(
            "nValues = {n_values} but {nvr} value references were passed (every variable of this FMU is a scalar)"
        ));
    }
    Ok(())
}

/// A typed get: the state check, `nValues`, both arrays, then `f`.
unsafe fn get<T>(
    c: fmi3Instance,
    function: &str,
    (vr, nvr): (*const fmi3ValueReference, usize),
    (values, n): (*mut T, usize),
    f: impl FnOnce(&mut Instance, &[u32], &mut [T]) -> CallResult,
) -> fmi3Status {
    unsafe {
        call(c, function, GET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            f(inst, vr, slice_mut(values, n, "values")?)
        })
    }
}

/// A typed set: the state check, `nValues`, both arrays, then `f`.
unsafe fn set<T>(
    c: fmi3Instance,
    function: &str,
    (vr, nvr): (*const fmi3ValueReference, usize),
    (values, n): (*const T, usize),
    f: impl FnOnce(&mut Instance, &[u32], &[T]) -> CallResult,
) -> fmi3Status {
    unsafe {
        call(c, function, SET, |inst| {
            check_n(nvr, n)?;
            let vr = slice(vr, nvr, "valueReferences")?;
            f(inst, vr, slice(values, n, "values")?)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    unsafe {
        get(c, "fmi3GetFloat64", (vr, nvr), (values, n), |i, vr, v| {
            i.get_many(vr, v, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n: usize,
) -> fmi3Status {
    unsafe { get(c, "fmi3GetInt32", (vr, nvr), (values, n), ffi::get_integers) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n: usize,
) -> fmi3Status {
    unsafe {
        get(c, "fmi3GetBoolean", (vr, nvr), (values, n), |inst, vr, values| {
            let mut f = vec![0.0; vr.len()];
            inst.get_many(vr, &mut f, Kind::Boolean)?;
            for (v, x) in values.iter_mut().zip(f) {
                *v = x != 0.0;
            }
            Ok(())
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n: usize,
) -> fmi3Status {
    unsafe {
        set(c, "fmi3SetFloat64", (vr, nvr), (values, n), |i, vr, v| {
            i.set_many(vr, v, Kind::Real)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n: usize,
) -> fmi3Status {
    unsafe { set(c, "fmi3SetInt32", (vr, nvr), (values, n), ffi::set_integers) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr`, `values` `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n: usize,
) -> fmi3Status {
    // Read as bytes: a C importer may pass any non-zero value for true.
    unsafe {
        set(
            c,
            "fmi3SetBoolean",
            (vr, nvr),
            (values as *const u8, n),
            |inst, vr, values| {
                let values: Vec<f64> = values.iter().map(|v| (*v != 0) as u8 as f64).collect();
                inst.set_many(vr, &values, Kind::Boolean)
            },
        )
    }
}

/// Get and set of the types this FMU has no variables of: any value reference is an error.
macro_rules! no_such_type_fns {
    ($($get:ident / $set:ident : $t:ty, $name:literal;)*) => {$(
        /// # Safety
        /// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *mut $t,
            n: usize,
        ) -> fmi3Status {
            unsafe {
                call(c, stringify!($get), GET, |inst| {
                    check_n(nvr, n)?;
                    no_such_type(inst, slice(vr, nvr, "valueReferences")?, $name)
                })
            }
        }

        /// # Safety
        /// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *const $t,
            n: usize,
        ) -> fmi3Status {
            unsafe {
                call(c, stringify!($set), SET, |inst| {
                    check_n(nvr, n)?;
                    no_such_type(inst, slice(vr, nvr, "valueReferences")?, $name)
                })
            }
        }
    )*};
}

no_such_type_fns! {
    fmi3GetFloat32 / fmi3SetFloat32: fmi3Float32, "Float32";
    fmi3GetInt8 / fmi3SetInt8: fmi3Int8, "Int8";
    fmi3GetUInt8 / fmi3SetUInt8: fmi3UInt8, "UInt8";
    fmi3GetInt16 / fmi3SetInt16: fmi3Int16, "Int16";
    fmi3GetUInt16 / fmi3SetUInt16: fmi3UInt16, "UInt16";
    fmi3GetUInt32 / fmi3SetUInt32: fmi3UInt32, "UInt32";
    fmi3GetInt64 / fmi3SetInt64: fmi3Int64, "Int64";
    fmi3GetUInt64 / fmi3SetUInt64: fmi3UInt64, "UInt64";
    fmi3GetString / fmi3SetString: fmi3String, "String";
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut fmi3Binary,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3GetBinary", GET, |inst| {
            check_n(nvr, n)?;
            no_such_type(inst, slice(vr, nvr, "valueReferences")?, "Binary")
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `vr` holds `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *const usize,
    _values: *const fmi3Binary,
    n: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SetBinary", SET, |inst| {
            check_n(nvr, n)?;
            no_such_type(inst, slice(vr, nvr, "valueReferences")?, "Binary")
        })
    }
}
