//! The FMI 2.0 calls of [`Call`] on the `fmi2*` exports.

use crate::fmu_common::{callbacks2, check2, Env, Fmi};
use crate::input::{Call, Callbacks, Type2, Values2};
use crate::{array, array_mut, is, out, time, valid_name, Session};
use fmi_sys::fmi2::*;
use friction_isolator::fmi2 as f;
use friction_isolator::instance::Version;
use std::ffi::{c_void, CStr};

/// Makes `call` if it is an FMI 2.0 one; false if it is not.
pub fn call(s: &mut Session, call: &Call) -> bool {
    unsafe {
        match call {
            Call::Instantiate2 {
                name,
                fmu_type,
                guid,
                resources,
                callbacks,
                visible,
                logging_on,
            } => {
                if !s.room() {
                    return true;
                }
                let env = Env::new();
                let mut cb = Box::new(callbacks2(&env));
                if let Callbacks::NoLogger = callbacks {
                    // The standard requires a logger; the FMU must refuse, not call NULL.
                    cb.logger = None;
                }
                let cb_ptr: *const fmi2CallbackFunctions = match callbacks {
                    Callbacks::Null => std::ptr::null(),
                    _ => &*cb,
                };
                let name = name.ptr(&mut s.keep);
                let guid = guid.ptr(Version::Fmi2, &mut s.keep);
                let resources = resources.ptr(&mut s.keep);
                let c = f::fmi2Instantiate(
                    name,
                    *fmu_type as fmi2Type,
                    guid,
                    resources,
                    cb_ptr,
                    *visible as fmi2Boolean,
                    *logging_on as fmi2Boolean,
                );
                let me = *fmu_type as fmi2Type == fmi2Type_fmi2ModelExchange;
                let right = valid_name(name)
                    && (me || *fmu_type as fmi2Type == fmi2Type_fmi2CoSimulation)
                    && is(guid, Version::Fmi2.token())
                    && matches!(callbacks, Callbacks::Logger);
                s.instantiated(Fmi::V2, c, right, me, env, Some(cb));
            }
            Call::Setup2 {
                slot,
                tolerance,
                start,
                stop,
            } => {
                check2(f::fmi2SetupExperiment(
                    s.instance(*slot),
                    tolerance.is_some() as fmi2Boolean,
                    tolerance.map_or(0.0, |t| t.get()),
                    start.get(),
                    stop.is_some() as fmi2Boolean,
                    stop.map_or(0.0, |t| t.get()),
                ));
            }
            Call::EnterInit2(slot) => {
                check2(f::fmi2EnterInitializationMode(s.instance(*slot)));
            }
            Call::Get2 { slot, ty, vrs } => {
                let c = s.instance(*slot);
                let vrs: Vec<u32> = vrs.iter().map(|v| v.get()).collect();
                let (vr, n) = (array(&vrs), vrs.len());
                check2(match ty {
                    Type2::Real => f::fmi2GetReal(c, vr, n, array_mut(&mut vec![0.0; n])),
                    Type2::Integer => f::fmi2GetInteger(c, vr, n, array_mut(&mut vec![0; n])),
                    Type2::Boolean => f::fmi2GetBoolean(c, vr, n, array_mut(&mut vec![0; n])),
                    Type2::String => f::fmi2GetString(c, vr, n, array_mut(&mut vec![std::ptr::null(); n])),
                });
            }
            Call::Set2 { slot, values } => {
                let c = s.instance(*slot);
                let vr_of = |v: &[crate::input::Vr]| -> Vec<u32> { v.iter().map(|v| v.get()).collect() };
                check2(match values {
                    Values2::Real(p) => {
                        let (vrs, x): (Vec<_>, Vec<_>) = p.iter().map(|(v, x)| (*v, x.get())).unzip();
                        f::fmi2SetReal(c, array(&vr_of(&vrs)), x.len(), array(&x))
                    }
                    Values2::Integer(p) | Values2::Boolean(p) => {
                        let (vrs, x): (Vec<_>, Vec<i32>) = p.iter().copied().unzip();
                        let set = if matches!(values, Values2::Integer(_)) {
                            f::fmi2SetInteger
                        } else {
                            f::fmi2SetBoolean
                        };
                        set(c, array(&vr_of(&vrs)), x.len(), array(&x))
                    }
                    Values2::String(p) => {
                        let vrs: Vec<_> = p.iter().map(|(v, _)| *v).collect();
                        let x: Vec<_> = p.iter().map(|(_, t)| t.ptr(&mut s.keep)).collect();
                        f::fmi2SetString(c, array(&vr_of(&vrs)), x.len(), array(&x))
                    }
                });
            }
            Call::InputDerivatives2 { slot, derivatives } => {
                let vrs: Vec<u32> = derivatives.iter().map(|d| d.0.get()).collect();
                let orders: Vec<i32> = derivatives.iter().map(|d| d.1).collect();
                let values: Vec<f64> = derivatives.iter().map(|d| d.2.get()).collect();
                check2(f::fmi2SetRealInputDerivatives(
                    s.instance(*slot),
                    array(&vrs),
                    vrs.len(),
                    array(&orders),
                    array(&values),
                ));
            }
            Call::DoStep2 {
                slot,
                t,
                dt,
                no_set_prior,
            } => {
                let c = s.instance(*slot);
                s.stepping.step(|| {
                    check2(f::fmi2DoStep(
                        c,
                        time(Fmi::V2, c, *t),
                        dt.get(),
                        *no_set_prior as fmi2Boolean,
                    ));
                });
            }
            Call::Status2 {
                slot,
                which,
                kind,
                null_value,
            } => {
                let c = s.instance(*slot);
                let kind = *kind as fmi2StatusKind;
                let null = *null_value;
                let (mut st, mut r, mut i, mut b, mut text) = (0, 0.0, 0, 0, std::ptr::null());
                check2(match which % 5 {
                    0 => f::fmi2GetStatus(c, kind, out(&mut st, null)),
                    1 => f::fmi2GetRealStatus(c, kind, out(&mut r, null)),
                    2 => f::fmi2GetIntegerStatus(c, kind, out(&mut i, null)),
                    3 => f::fmi2GetBooleanStatus(c, kind, out(&mut b, null)),
                    _ => f::fmi2GetStringStatus(c, kind, out(&mut text, null)),
                });
            }
            Call::Versions => {
                assert_eq!(CStr::from_ptr(f::fmi2GetVersion()).to_bytes(), b"2.0");
                assert_eq!(CStr::from_ptr(f::fmi2GetTypesPlatform()).to_bytes(), b"default");
                assert_eq!(
                    CStr::from_ptr(friction_isolator::fmi3::fmi3GetVersion()).to_bytes(),
                    b"3.0"
                );
            }
            Call::NotApplicable {
                fmi: crate::input::Fmi::V2,
                slot,
                which,
            } => not_applicable(s.instance(*slot), *which, s.is_model_exchange(*slot)),
            _ => return false,
        }
    }
    true
}

/// One of the FMI 2.0 functions this FMU does not provide, a directional derivative of a
/// parameter (`which` 0), or (1 to 10) a Model Exchange function, with valid arguments: never
/// OK, but a Model Exchange function on a Model Exchange instance (`me`), which may be OK in
/// its state (states of length 1 are not).
unsafe fn not_applicable(c: *mut c_void, which: u8, me: bool) {
    let (mut x, mut b1, mut b2) = (0.0, 0, 0);
    let mut info = fmi2EventInfo::default();
    let s = unsafe {
        match which % 13 {
            // Value reference 0 is a parameter: neither an unknown nor a known.
            0 => f::fmi2GetDirectionalDerivative(c, &0, 1, &0, 1, &1.0, &mut x),
            1 => f::fmi2EnterEventMode(c),
            2 => f::fmi2NewDiscreteStates(c, &mut info),
            3 => f::fmi2EnterContinuousTimeMode(c),
            4 => f::fmi2CompletedIntegratorStep(c, 1, &mut b1, &mut b2),
            5 => f::fmi2SetTime(c, 0.0),
            6 => f::fmi2SetContinuousStates(c, &x, 1),
            7 => f::fmi2GetDerivatives(c, &mut x, 1),
            8 => f::fmi2GetEventIndicators(c, &mut x, 1),
            9 => f::fmi2GetContinuousStates(c, &mut x, 1),
            10 => f::fmi2GetNominalsOfContinuousStates(c, &mut x, 1),
            11 => f::fmi2GetRealOutputDerivatives(c, std::ptr::null(), 0, std::ptr::null(), std::ptr::null_mut()),
            _ => f::fmi2CancelStep(c),
        }
    };
    let status = check2(s);
    if !(me && (1..=10).contains(&(which % 13))) {
        assert_ne!(
            status, fmi2Status_fmi2OK,
            "a function this FMU does not provide returned OK"
        );
    }
}
