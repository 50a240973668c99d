//! Getting and setting values: Float64, Int32 and Boolean variables (every other type, and
//! Binary, has none in this FMU), and the partial derivatives of the Float64s.

use super::*;
use crate::ffi::{no_such_type, GET, SET};

/// Checks that `n_values` matches the scalar value references.
fn check_n(nvr: usize, n_values: usize) -> CallResult {
    if nvr != n_values {
        return instance::error(format!(
            "nValues = {n_values} but {nvr} value references were passed (every variable of this FMU is a scalar)"
        ));
    }
    Ok(())
}

/// The arguments of a typed get after the `nValues` check: value references and values.
unsafe fn get<'a, T>(
    vr: *const fmi3ValueReference, nvr: usize, values: *mut T, n: usize,
) -> CallResult<(&'a [u32], &'a mut [T])> {
    check_n(nvr, n)?;
    unsafe { Ok((slice(vr, nvr, "valueReferences")?, slice_mut(values, n, "values")?)) }
}

/// The arguments of a typed set after the `nValues` check: value references and values.
unsafe fn set<'a, T>(
    vr: *const fmi3ValueReference, nvr: usize, values: *const T, n: usize,
) -> CallResult<(&'a [u32], &'a [T])> {
    check_n(nvr, n)?;
    unsafe { Ok((slice(vr, nvr, "valueReferences")?, slice(values, n, "values")?)) }
}

/// Reads Boolean variables (0.0 / 1.0 in the layer).
fn get_booleans(inst: &mut Instance, vr: &[u32], values: &mut [bool]) -> CallResult {
    let mut f = vec![0.0; vr.len()];
    inst.get_many(vr, &mut f, Kind::Boolean)?;
    for (v, x) in values.iter_mut().zip(f) {
        *v = x != 0.0;
    }
    Ok(())
}

/// Writes Boolean variables, read as bytes: a C importer may pass any non-zero value for true.
fn set_booleans(inst: &mut Instance, vr: &[u32], values: &[u8]) -> CallResult {
    let values: Vec<f64> = values.iter().map(|v| (*v != 0) as u8 as f64).collect();
    inst.set_many(vr, &values, Kind::Boolean)
}

guarded_fns! {
    fn fmi3GetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, n: usize)
        -> fmi3Status [GET] |i| { let (vr, v) = get(vr, nvr, values, n)?; i.get_many(vr, v, Kind::Real) };
    fn fmi3GetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, n: usize)
        -> fmi3Status [GET] |i| { let (vr, v) = get(vr, nvr, values, n)?; ffi::get_integers(i, vr, v) };
    fn fmi3GetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, n: usize)
        -> fmi3Status [GET] |i| { let (vr, v) = get(vr, nvr, values, n)?; get_booleans(i, vr, v) };
    fn fmi3SetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64,
        n: usize) -> fmi3Status [SET] |i| { let (vr, v) = set(vr, nvr, values, n)?; i.set_many(vr, v, Kind::Real) };
    fn fmi3SetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, n: usize)
        -> fmi3Status [SET] |i| { let (vr, v) = set(vr, nvr, values, n)?; ffi::set_integers(i, vr, v) };
    fn fmi3SetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean,
        n: usize) -> fmi3Status [SET] |i| {
        let (vr, v) = set(vr, nvr, values as *const u8, n)?;
        set_booleans(i, vr, v)
    };

    // The partial derivatives of the Float64 outputs and the state derivatives with respect to
    // the continuous states and the inputs, exact in the current mode: J·seed and seedᵀ·J.
    fn fmi3GetDirectionalDerivative(c: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize,
        knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize,
        sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status [GET] |i| i.directional_derivative(
            slice(unknowns, n_unknowns, "unknowns")?, slice(knowns, n_knowns, "knowns")?,
            slice(seed, n_seed, "seed")?, slice_mut(sensitivity, n_sensitivity, "sensitivity")?);
    fn fmi3GetAdjointDerivative(c: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize,
        knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize,
        sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status [GET] |i| i.adjoint_derivative(
            slice(unknowns, n_unknowns, "unknowns")?, slice(knowns, n_knowns, "knowns")?,
            slice(seed, n_seed, "seed")?, slice_mut(sensitivity, n_sensitivity, "sensitivity")?);
}

/// Get and set of the types this FMU has no variables of: any value reference is an error.
macro_rules! no_such_type_fns {
    ($($get:ident / $set:ident: $t:ty, $name:literal;)*) => { guarded_fns! {$(
        fn $get(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut $t, n: usize) -> fmi3Status
            [GET] |i| { check_n(nvr, n)?; no_such_type(i, slice(vr, nvr, "valueReferences")?, $name) };
        fn $set(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const $t, n: usize) -> fmi3Status
            [SET] |i| { check_n(nvr, n)?; no_such_type(i, slice(vr, nvr, "valueReferences")?, $name) };
    )*}};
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

guarded_fns! {
    fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *mut usize,
        _values: *mut fmi3Binary, n: usize) -> fmi3Status
        [GET] |i| { check_n(nvr, n)?; no_such_type(i, slice(vr, nvr, "valueReferences")?, "Binary") };
    fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *const usize,
        _values: *const fmi3Binary, n: usize) -> fmi3Status
        [SET] |i| { check_n(nvr, n)?; no_such_type(i, slice(vr, nvr, "valueReferences")?, "Binary") };
}
