//! A full instantiate–simulate–free cycle through the exported C functions of a built
//! `friction_isolator.so`, for `valgrind --tool=memcheck` (`cargo xtask test` runs it):
//! parameters, steps, an FMU state saved, serialized, restored and freed, a reset, errors.
//!
//! The same for FMI 3.0 through the library of the FMI 3.0 FMU (second argument), with early
//! return at stick-slip transitions, the logger counting through the instanceEnvironment.
//! And a Model Exchange cycle through FMI 2.0: event iteration, Euler steps through the
//! transitions (the FMU's step events), an FMU state, misuse, free.
//!
//! Usage: memcheck PATH/friction_isolator.so [PATH3/friction_isolator.so]

use fmi_sys::fmi2::*;
use friction_isolator::model_description::guid;
use friction_isolator::variables::VR_STATES;
use std::ffi::CString;

/// The value reference of the variable `name` (the FMU's own table, as its XML declares it).
fn vr(name: &str) -> u32 {
    friction_isolator::variables::by_name(name)
        .unwrap_or_else(|| panic!("no variable `{name}`"))
        .vr
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: memcheck PATH/friction_isolator.so");
    // SAFETY: the library is our FMU; every call follows the FMI 2.0 calling sequence.
    unsafe {
        let fmi = Fmi2Binding::new(&path).expect("cannot load the FMU library");
        let functions = fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let name = CString::new("memcheck").unwrap();
        let guid = CString::new(guid()).unwrap();
        let mut peak = 0.0;
        for round in 0..2 {
            let c = fmi.fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &functions,
                0,
                1,
            );
            assert!(!c.is_null());
            assert_eq!(fmi.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), fmi2Status_fmi2OK);
            assert_eq!(fmi.fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
            let (vr_f, vr_k2) = (vr("F"), vr("k2"));
            assert_eq!(fmi.fmi2SetReal(c, &vr_k2, 1, &2.5), fmi2Status_fmi2OK);
            assert_eq!(fmi.fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
            let vr_peak = vr("peak_x1");
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            for k in 0..1000 {
                let t = k as f64 * 0.01;
                assert_eq!(fmi.fmi2DoStep(c, t, 0.01, 1), fmi2Status_fmi2OK);
                if k == 300 {
                    assert_eq!(fmi.fmi2GetFMUstate(c, &mut state), fmi2Status_fmi2OK);
                    assert_eq!(fmi.fmi2SetReal(c, &vr_f, 1, &2.0), fmi2Status_fmi2OK);
                }
                fmi.fmi2GetReal(c, &vr_peak, 1, &mut peak);
            }
            // Serialize, deserialize into a second state, restore it, step again.
            let mut size = 0usize;
            assert_eq!(fmi.fmi2SerializedFMUstateSize(c, state, &mut size), fmi2Status_fmi2OK);
            let mut bytes = vec![0 as fmi2Byte; size];
            assert_eq!(
                fmi.fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
                fmi2Status_fmi2OK
            );
            let mut copy: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(
                fmi.fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy),
                fmi2Status_fmi2OK
            );
            assert_eq!(fmi.fmi2SetFMUstate(c, copy), fmi2Status_fmi2OK);
            assert_eq!(fmi.fmi2DoStep(c, 3.01, 0.01, 1), fmi2Status_fmi2OK);
            // Misuse is answered with errors, and logged.
            assert_eq!(fmi.fmi2DoStep(c, 0.0, 0.01, 1), fmi2Status_fmi2Error);
            assert_eq!(
                fmi.fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size / 2, &mut copy),
                fmi2Status_fmi2Error
            );
            assert_eq!(fmi.fmi2FreeFMUstate(c, &mut state), fmi2Status_fmi2OK);
            if round == 0 {
                // `copy` is left for fmi2FreeInstance to free.
                assert_eq!(fmi.fmi2Reset(c), fmi2Status_fmi2OK);
            } else {
                assert_eq!(fmi.fmi2FreeFMUstate(c, &mut copy), fmi2Status_fmi2OK);
                assert_eq!(fmi.fmi2Terminate(c), fmi2Status_fmi2OK);
            }
            fmi.fmi2FreeInstance(c);
        }
        println!("memcheck: 2 FMI 2.0 instantiate-simulate-free cycles done, peak_x1 = {peak} m");
        model_exchange(&fmi, &functions);
    }
    if let Some(path3) = std::env::args().nth(2) {
        fmi3(&path3);
    }
}

/// An FMI 2.0 Model Exchange cycle: fmpy's way with forward Euler steps of 1 ms over 8 s, the
/// events the FMU asks for at the accepted points taken as they come, and a directional
/// derivative every second.
///
/// # Safety
/// `fmi` is our FMU's library.
unsafe fn model_exchange(fmi: &Fmi2Binding, functions: &fmi2CallbackFunctions) {
    use isolator_core::continuous::STATE_COUNT;
    const OK: fmi2Status = fmi2Status_fmi2OK;
    let name = CString::new("memcheck-me").unwrap();
    let guid = CString::new(guid()).unwrap();
    unsafe {
        let c = fmi.fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2ModelExchange,
            guid.as_ptr(),
            std::ptr::null(),
            functions,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 8.0), OK);
        assert_eq!(fmi.fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi.fmi2SetReal(c, &vr("F"), 1, &0.4), OK);
        assert_eq!(fmi.fmi2ExitInitializationMode(c), OK);
        let mut info: fmi2EventInfo = std::mem::zeroed();
        assert_eq!(fmi.fmi2NewDiscreteStates(c, &mut info), OK);
        assert_eq!(fmi.fmi2EnterContinuousTimeMode(c), OK);
        let (mut x, mut dx) = ([0.0; STATE_COUNT], [0.0; STATE_COUNT]);
        let (mut enter, mut terminate, mut events) = (0, 0, 0);
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        let h = 1e-3;
        for k in 1..=8000 {
            assert_eq!(fmi.fmi2GetContinuousStates(c, x.as_mut_ptr(), STATE_COUNT), OK);
            assert_eq!(fmi.fmi2GetDerivatives(c, dx.as_mut_ptr(), STATE_COUNT), OK);
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += h * d;
            }
            let t = (k as f64 * h).min(if info.nextEventTimeDefined != 0 {
                info.nextEventTime
            } else {
                f64::MAX
            });
            assert_eq!(fmi.fmi2SetTime(c, t), OK);
            assert_eq!(fmi.fmi2SetContinuousStates(c, x.as_ptr(), STATE_COUNT), OK);
            assert_eq!(fmi.fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut terminate), OK);
            if enter != 0 || (info.nextEventTimeDefined != 0 && t >= info.nextEventTime) {
                assert_eq!(fmi.fmi2EnterEventMode(c), OK);
                assert_eq!(fmi.fmi2NewDiscreteStates(c, &mut info), OK);
                assert_eq!(fmi.fmi2EnterContinuousTimeMode(c), OK);
                events += 1;
            }
            if k == 4000 {
                assert_eq!(fmi.fmi2GetFMUstate(c, &mut state), OK);
            }
            if k % 1000 == 0 {
                // The Jacobian of the rates with respect to the states.
                let (rates, states): (Vec<u32>, Vec<u32>) = (0..STATE_COUNT as u32)
                    .map(|s| (VR_STATES + STATE_COUNT as u32 + s, VR_STATES + s))
                    .unzip();
                let (seed, mut column) = ([1.0; STATE_COUNT], [0.0; STATE_COUNT]);
                let s = fmi.fmi2GetDirectionalDerivative(
                    c,
                    rates.as_ptr(),
                    STATE_COUNT,
                    states.as_ptr(),
                    STATE_COUNT,
                    seed.as_ptr(),
                    column.as_mut_ptr(),
                );
                assert_eq!(s, OK);
            }
        }
        assert_eq!(fmi.fmi2SetFMUstate(c, state), OK);
        assert_eq!(fmi.fmi2FreeFMUstate(c, &mut state), OK);
        // Misuse is answered with errors, and logged.
        assert_eq!(fmi.fmi2SetContinuousStates(c, x.as_ptr(), 3), fmi2Status_fmi2Error);
        assert_eq!(fmi.fmi2DoStep(c, 0.0, 0.01, 1), fmi2Status_fmi2Error);
        assert_eq!(fmi.fmi2Terminate(c), OK);
        fmi.fmi2FreeInstance(c);
        assert!(events > 0, "the run has events");
        println!("memcheck: 1 FMI 2.0 Model Exchange cycle done, {events} events");
    }
}

/// The importer's logger: counts the messages in the instanceEnvironment (a `usize`).
unsafe extern "C" fn count_log(
    env: fmi_sys::fmi3::fmi3InstanceEnvironment, _status: fmi_sys::fmi3::fmi3Status,
    _category: fmi_sys::fmi3::fmi3String, _message: fmi_sys::fmi3::fmi3String,
) {
    // SAFETY: the environment is the &mut usize passed at instantiation.
    unsafe { *(env as *mut usize) += 1 };
}

fn fmi3(path: &str) {
    use fmi_sys::fmi3::*;
    const OK: fmi3Status = fmi3Status_fmi3OK;
    const ERR: fmi3Status = fmi3Status_fmi3Error;
    let mut messages = 0usize;
    let mut events = 0usize;
    // SAFETY: the library is our FMU; every call follows the FMI 3.0 calling sequence.
    unsafe {
        let fmi = Fmi3Binding::new(path).expect("cannot load the FMU library");
        let name = CString::new("memcheck3").unwrap();
        let token = CString::new(friction_isolator::model_description::instantiation_token()).unwrap();
        for round in 0..2 {
            let c = fmi.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                true,
                false,
                true,
                std::ptr::null(),
                0,
                &mut messages as *mut usize as fmi3InstanceEnvironment,
                Some(count_log),
                None,
            );
            assert!(!c.is_null());
            assert_eq!(fmi.fmi3SetBoolean(c, &vr("early_return_at_events"), 1, &true, 1), OK);
            assert_eq!(fmi.fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 10.0), OK);
            assert_eq!(fmi.fmi3SetFloat64(c, &vr("k2"), 1, &2.5, 1), OK);
            assert_eq!(fmi.fmi3ExitInitializationMode(c), OK);
            let mut state: fmi3FMUState = std::ptr::null_mut();
            let (mut t, mut k) = (0.0, 0);
            let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
            while k < 1000 {
                let next = (k + 1) as f64 * 0.01;
                assert_eq!(
                    fmi.fmi3DoStep(c, t, next - t, true, &mut ev, &mut term, &mut early, &mut last),
                    OK
                );
                t = last;
                if early {
                    events += 1;
                } else {
                    k += 1;
                }
                if k == 300 && state.is_null() {
                    assert_eq!(fmi.fmi3GetFMUState(c, &mut state), OK);
                }
            }
            let mut size = 0usize;
            assert_eq!(fmi.fmi3SerializedFMUStateSize(c, state, &mut size), OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(fmi.fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size), OK);
            let mut copy: fmi3FMUState = std::ptr::null_mut();
            assert_eq!(fmi.fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut copy), OK);
            assert_eq!(fmi.fmi3SetFMUState(c, copy), OK);
            assert_eq!(
                fmi.fmi3DoStep(c, 3.0, 0.01, true, &mut ev, &mut term, &mut early, &mut last),
                OK
            );
            assert_eq!(
                fmi.fmi3DoStep(c, 0.5, 0.01, true, &mut ev, &mut term, &mut early, &mut last),
                ERR
            );
            assert_eq!(fmi.fmi3DeserializeFMUState(c, bytes.as_ptr(), size / 2, &mut copy), ERR);
            assert_eq!(fmi.fmi3EnterEventMode(c), ERR);
            assert_eq!(fmi.fmi3FreeFMUState(c, &mut state), OK);
            if round == 0 {
                assert_eq!(fmi.fmi3Reset(c), OK);
            } else {
                assert_eq!(fmi.fmi3FreeFMUState(c, &mut copy), OK);
                assert_eq!(fmi.fmi3Terminate(c), OK);
            }
            fmi.fmi3FreeInstance(c);
        }
    }
    assert!(messages > 0, "no log message reached the instanceEnvironment");
    println!("memcheck: 2 FMI 3.0 cycles done, {events} early returns, {messages} log messages");
}
