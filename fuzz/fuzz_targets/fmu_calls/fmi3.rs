//! The FMI 3.0 calls of [`Call`] on the `fmi3*` exports.

use crate::fmu_common::{check3, logger3, Env, Fmi};
use crate::input::{Call, Interface3, Real, Text, Type3};
use crate::{array, array_mut, is, out, time, valid_name, Session};
use fmi_sys::fmi3::*;
use friction_isolator::fmi3 as f;
use friction_isolator::instance::Version;
use std::ffi::c_void;

/// Makes `call` if it is an FMI 3.0 one (or one both versions share); false if it is not.
pub fn call(s: &mut Session, call: &Call) -> bool {
    unsafe {
        match call {
            Call::Instantiate3 {
                interface,
                name,
                token,
                resources,
                visible,
                logging_on,
                event_mode_used,
                early_return_allowed,
                required_intermediate,
                logger,
            } => {
                if !s.room() {
                    return true;
                }
                let env = Env::new();
                let (env_ptr, log) = if *logger {
                    (&*env as *const Env as *mut c_void, Some(logger3 as _))
                } else {
                    (std::ptr::null_mut(), None)
                };
                let name = name.ptr(&mut s.keep);
                let token = token.ptr(Version::Fmi3, &mut s.keep);
                let resources = resources.ptr(&mut s.keep);
                let required: Vec<u32> = required_intermediate.iter().map(|v| v.get()).collect();
                let c = match interface {
                    Interface3::ModelExchange => {
                        f::fmi3InstantiateModelExchange(name, token, resources, *visible, *logging_on, env_ptr, log)
                    }
                    Interface3::CoSimulation => f::fmi3InstantiateCoSimulation(
                        name,
                        token,
                        resources,
                        *visible,
                        *logging_on,
                        *event_mode_used,
                        *early_return_allowed,
                        array(&required),
                        required.len(),
                        env_ptr,
                        log,
                        None,
                    ),
                    Interface3::ScheduledExecution => f::fmi3InstantiateScheduledExecution(
                        name,
                        token,
                        resources,
                        *visible,
                        *logging_on,
                        env_ptr,
                        log,
                        None,
                        None,
                        None,
                    ),
                };
                let me = matches!(interface, Interface3::ModelExchange);
                let cs = matches!(interface, Interface3::CoSimulation) && !event_mode_used && required.is_empty();
                let right = (me || cs) && valid_name(name) && is(token, Version::Fmi3.token());
                s.instantiated(Fmi::V3, c, right, me, env, None);
            }
            Call::EnterInit3 {
                slot,
                tolerance,
                start,
                stop,
            } => {
                check3(f::fmi3EnterInitializationMode(
                    s.instance(*slot),
                    tolerance.is_some(),
                    tolerance.map_or(0.0, |t| t.get()),
                    start.get(),
                    stop.is_some(),
                    stop.map_or(0.0, |t| t.get()),
                ));
            }
            Call::Get3 {
                slot,
                ty,
                vrs,
                n_values,
            } => get(
                s.instance(*slot),
                *ty,
                &vrs.iter().map(|v| v.get()).collect::<Vec<_>>(),
                *n_values as usize,
            ),
            Call::Set3 {
                slot,
                ty,
                vrs,
                values,
                reals,
            } => {
                let vrs: Vec<u32> = vrs.iter().map(|v| v.get()).collect();
                set(s, *slot, *ty, &vrs, values, reals)
            }
            Call::DoStep3 {
                slot,
                t,
                dt,
                no_set_prior,
                null_outputs,
            } => {
                let c = s.instance(*slot);
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
                let null = |k: u8| null_outputs & (1 << k) != 0;
                s.stepping.step(|| {
                    check3(f::fmi3DoStep(
                        c,
                        time(Fmi::V3, c, *t),
                        dt.get(),
                        *no_set_prior,
                        out(&mut event, null(0)),
                        out(&mut terminate, null(1)),
                        out(&mut early, null(2)),
                        out(&mut last, null(3)),
                    ));
                });
            }
            Call::NotApplicable {
                fmi: crate::input::Fmi::V3,
                slot,
                which,
            } => not_applicable(s.instance(*slot), *which, s.is_model_exchange(*slot)),
            _ => return false,
        }
    }
    true
}

/// Writes `values` into a new buffer of `n` elements of type `T` (zeros past the input).
fn buffer<T: Copy + Default, const B: usize>(bytes: &[u8], n: usize, from: fn([u8; B]) -> T) -> Vec<T> {
    (0..n)
        .map(|k| {
            bytes
                .get(k * B..(k + 1) * B)
                .map_or_else(T::default, |b| from(b.try_into().expect("B bytes")))
        })
        .collect()
}

/// fmi3Get{ty} of `vrs` into `n` values.
unsafe fn get(c: *mut c_void, ty: Type3, vrs: &[u32], n: usize) {
    let (vr, nvr) = (array(vrs), vrs.len());
    macro_rules! get {
        ($f:ident, $zero:expr) => {
            f::$f(c, vr, nvr, array_mut(&mut vec![$zero; n]), n)
        };
    }
    let s = unsafe {
        match ty {
            Type3::Float32 => get!(fmi3GetFloat32, 0.0f32),
            Type3::Float64 => get!(fmi3GetFloat64, 0.0f64),
            Type3::Int8 => get!(fmi3GetInt8, 0i8),
            Type3::UInt8 => get!(fmi3GetUInt8, 0u8),
            Type3::Int16 => get!(fmi3GetInt16, 0i16),
            Type3::UInt16 => get!(fmi3GetUInt16, 0u16),
            Type3::Int32 => get!(fmi3GetInt32, 0i32),
            Type3::UInt32 => get!(fmi3GetUInt32, 0u32),
            Type3::Int64 => get!(fmi3GetInt64, 0i64),
            Type3::UInt64 => get!(fmi3GetUInt64, 0u64),
            Type3::Boolean => get!(fmi3GetBoolean, false),
            Type3::String => get!(fmi3GetString, std::ptr::null()),
            Type3::Binary => {
                let mut sizes = vec![0usize; n];
                let mut values: Vec<fmi3Binary> = vec![std::ptr::null(); n];
                f::fmi3GetBinary(c, vr, nvr, array_mut(&mut sizes), array_mut(&mut values), n)
            }
            // fmi3GetClock has no count of values: one per value reference.
            Type3::Clock => f::fmi3GetClock(c, vr, nvr, array_mut(&mut vec![false; nvr])),
        }
    };
    check3(s);
}

/// fmi3Set{ty} of `vrs` with values made from `bytes` (Float64: `reals`), as many as there are.
unsafe fn set(s: &mut Session, slot: crate::input::Slot, ty: Type3, vrs: &[u32], bytes: &[u8], reals: &[Real]) {
    let c = s.instance(slot);
    let (vr, nvr) = (array(vrs), vrs.len());
    macro_rules! set {
        ($f:ident, $t:ty, $b:literal) => {{
            let v = buffer::<$t, $b>(bytes, bytes.len() / $b, <$t>::from_le_bytes);
            f::$f(c, vr, nvr, array(&v), v.len())
        }};
    }
    let status = unsafe {
        match ty {
            Type3::Float32 => set!(fmi3SetFloat32, f32, 4),
            Type3::Float64 => {
                let v: Vec<f64> = reals.iter().map(|r| r.get()).collect();
                f::fmi3SetFloat64(c, vr, nvr, array(&v), v.len())
            }
            Type3::Int8 => set!(fmi3SetInt8, i8, 1),
            Type3::UInt8 => set!(fmi3SetUInt8, u8, 1),
            Type3::Int16 => set!(fmi3SetInt16, i16, 2),
            Type3::UInt16 => set!(fmi3SetUInt16, u16, 2),
            Type3::Int32 => set!(fmi3SetInt32, i32, 4),
            Type3::UInt32 => set!(fmi3SetUInt32, u32, 4),
            Type3::Int64 => set!(fmi3SetInt64, i64, 8),
            Type3::UInt64 => set!(fmi3SetUInt64, u64, 8),
            // Any byte, as a C importer may pass any non-zero value for true (never a Rust bool).
            Type3::Boolean => f::fmi3SetBoolean(c, vr, nvr, array(bytes).cast(), bytes.len()),
            Type3::String => {
                let v: Vec<_> = bytes.iter().map(|b| Text::Known(*b).ptr(&mut s.keep)).collect();
                f::fmi3SetString(c, vr, nvr, array(&v), v.len())
            }
            Type3::Binary => {
                // Value k: the k-th byte on, as a binary of its own length.
                let sizes: Vec<usize> = (0..bytes.len()).map(|k| bytes.len() - k).collect();
                let values: Vec<fmi3Binary> = (0..bytes.len()).map(|k| bytes[k..].as_ptr()).collect();
                f::fmi3SetBinary(c, vr, nvr, array(&sizes), array(&values), values.len())
            }
            Type3::Clock => {
                let v: Vec<fmi3Clock> = (0..nvr).map(|k| bytes.get(k).is_some_and(|b| b & 1 != 0)).collect();
                f::fmi3SetClock(c, vr, nvr, array(&v))
            }
        }
    };
    check3(status);
}

/// One of the FMI 3.0 functions this FMU does not provide, a directional or adjoint derivative
/// of a parameter (`which` 14, 15), or (0, 1 and 19 to 28) a Model Exchange function, with
/// valid arguments: never OK, but a Model Exchange function on a Model Exchange instance
/// (`me`), which may be OK in its state.
unsafe fn not_applicable(c: *mut c_void, which: u8, me: bool) {
    use std::ptr::{null, null_mut};
    let (mut b, mut x, mut n, mut q) = ([false; 6], 0.0, 0usize, 0 as fmi3IntervalQualifier);
    let (mut u1, mut u2) = (0u64, 0u64);
    let s = unsafe {
        match which % 31 {
            0 => f::fmi3EnterEventMode(c),
            1 => {
                let [b0, b1, b2, b3, b4, _] = &mut b;
                f::fmi3UpdateDiscreteStates(c, b0, b1, b2, b3, b4, &mut x)
            }
            2 => f::fmi3EnterStepMode(c),
            3 => f::fmi3EvaluateDiscreteStates(c),
            4 => f::fmi3GetIntervalDecimal(c, &0, 1, &mut x, &mut q),
            5 => f::fmi3GetIntervalFraction(c, &0, 1, &mut u1, &mut u2, &mut q),
            6 => f::fmi3GetShiftDecimal(c, &0, 1, &mut x),
            7 => f::fmi3GetShiftFraction(c, &0, 1, &mut u1, &mut u2),
            8 => f::fmi3SetIntervalDecimal(c, &0, 1, &x),
            9 => f::fmi3SetIntervalFraction(c, &0, 1, &u1, &u2),
            10 => f::fmi3SetShiftDecimal(c, &0, 1, &x),
            11 => f::fmi3SetShiftFraction(c, &0, 1, &u1, &u2),
            12 => f::fmi3GetNumberOfVariableDependencies(c, 0, &mut n),
            13 => f::fmi3GetVariableDependencies(c, 0, null_mut(), null_mut(), null_mut(), null_mut(), 0),
            // Value reference 0 is a parameter: neither an unknown nor a known.
            14 => f::fmi3GetDirectionalDerivative(c, &0, 1, &0, 1, &1.0, 1, &mut x, 1),
            15 => f::fmi3GetAdjointDerivative(c, &0, 1, &0, 1, &1.0, 1, &mut x, 1),
            16 => f::fmi3GetOutputDerivatives(c, null(), 0, null(), null_mut(), 0),
            17 => f::fmi3EnterConfigurationMode(c),
            18 => f::fmi3ExitConfigurationMode(c),
            19 => f::fmi3EnterContinuousTimeMode(c),
            20 => {
                let [b0, b1, ..] = &mut b;
                f::fmi3CompletedIntegratorStep(c, true, b0, b1)
            }
            21 => f::fmi3SetTime(c, 0.0),
            22 => f::fmi3SetContinuousStates(c, &x, 1),
            23 => f::fmi3GetContinuousStateDerivatives(c, &mut x, 1),
            24 => f::fmi3GetEventIndicators(c, &mut x, 1),
            25 => f::fmi3GetContinuousStates(c, &mut x, 1),
            26 => f::fmi3GetNominalsOfContinuousStates(c, &mut x, 1),
            27 => f::fmi3GetNumberOfEventIndicators(c, &mut n),
            28 => f::fmi3GetNumberOfContinuousStates(c, &mut n),
            29 => f::fmi3ActivateModelPartition(c, 0, 0.0),
            _ => f::fmi3EnterEventMode(c),
        }
    };
    let status = check3(s);
    let exchange = matches!(which % 31, 0 | 1 | 19..=28 | 30);
    if !(me && exchange) {
        assert_ne!(
            status, fmi3Status_fmi3OK,
            "a function this FMU does not provide returned OK"
        );
    }
}
