//! FMU state bytes: the input as a serialized FMU state, through `fmi2DeSerializeFMUstate` and
//! `fmi3DeserializeFMUState` of the real C exports, then (if accepted) set into instances
//! and stepped, with every variable read after each call.
//!
//! Each input is tried as it is and re-sealed (its last 8 bytes replaced by the checksum of
//! the rest): the as-is bytes test the frame checks, the re-sealed ones reach the decoder and
//! the checks behind it, which a mutated body almost never would otherwise. Every input goes
//! to both versions; a state carries its interface's token, so one of them refuses it.
//!
//! Beyond crashes, leaks and hangs, a finding is: a status outside the standard's, a slot
//! written by a failed deserialization, or a state the FMU accepted and then saved that its
//! own deserialization refuses.
#![no_main]

mod fmu_common;

use fmu_common::{check2, check3, Fmi, Instance, Stepping};
use friction_isolator::instance::checksum;
use libfuzzer_sys::fuzz_target;
use std::ffi::c_void;

/// Communication steps tried after a state is set: a short one and twice the default
/// experiment's (longer ones only cost time: it is the state that is being fuzzed). A state's
/// nominal step may be tiny, so that a step comes close to the longest call the core accepts
/// (1e7 internal steps: 0.7 s natively, 13 s of CPU under ASan and coverage, measured); a
/// step within a factor of 10 of that is slow, and these two differ by a factor of 20, so at
/// most one of them is.
const STEPS: [f64; 2] = [1e-3, 0.02];

fuzz_target!(|data: &[u8]| {
    // Only if it differs: an accepted state costs steps, up to seconds each (below).
    let resealed = reseal(data).filter(|r| r != data);
    let mut stepping = Stepping::default();
    for fmi in [Fmi::V2, Fmi::V3] {
        exercise(fmi, data, &mut stepping);
        if let Some(r) = &resealed {
            exercise(fmi, r, &mut stepping);
        }
    }
});

/// `data` with a valid checksum (None if too short to have one).
fn reseal(data: &[u8]) -> Option<Vec<u8>> {
    let body = data.len().checked_sub(8)?;
    let mut out = data[..body].to_vec();
    out.extend_from_slice(&checksum(&out).to_le_bytes());
    Some(out)
}

/// Deserializes `bytes` into an initialized instance; if accepted, uses the state there and
/// in a fresh instance that is initialized after the state is set.
fn exercise(fmi: Fmi, bytes: &[u8], stepping: &mut Stepping) {
    let inst = Instance::initialized(fmi, false);
    let Some(state) = deserialize(&inst, bytes) else {
        return;
    };
    use_state(&inst, state, stepping);
    let fresh = Instance::initialized(fmi, true);
    if let Some(state) = deserialize(&fresh, bytes) {
        if set_state(&fresh, state) {
            fresh.get_every_variable();
            if fresh.initialize() == 0 {
                steps(&fresh, &STEPS[..1], stepping);
            }
        }
    }
}

/// The state deserialized from `bytes` by `inst`, None if refused (then the slot must be
/// untouched).
fn deserialize(inst: &Instance, bytes: &[u8]) -> Option<*mut c_void> {
    let mut state: *mut c_void = std::ptr::null_mut();
    let s = unsafe {
        match inst.fmi {
            Fmi::V2 => check2(friction_isolator::fmi2::fmi2DeSerializeFMUstate(
                inst.c,
                bytes.as_ptr() as *const _,
                bytes.len(),
                &mut state,
            )),
            Fmi::V3 => check3(friction_isolator::fmi3::fmi3DeserializeFMUState(
                inst.c,
                bytes.as_ptr(),
                bytes.len(),
                &mut state,
            )),
        }
    };
    if s != 0 {
        assert!(state.is_null(), "a refused deserialization wrote the FMU state slot");
        return None;
    }
    assert!(!state.is_null(), "an accepted deserialization returned no FMU state");
    Some(state)
}

/// Sets `state`, reads everything, steps, and checks that the FMU reads back what it saves.
fn use_state(inst: &Instance, state: *mut c_void, stepping: &mut Stepping) {
    if !set_state(inst, state) {
        return;
    }
    inst.get_every_variable();
    steps(inst, &STEPS, stepping);
    let saved = get_state(inst);
    if let Some(bytes) = serialize(inst, saved) {
        let again = deserialize(inst, &bytes);
        assert!(again.is_some(), "the FMU refuses a state it serialized itself");
    }
}

/// Communication steps of `dts` from the instance's time, every variable read after each
/// (within the input's [`fmu_common::STEP_BUDGET`]).
fn steps(inst: &Instance, dts: &[f64], stepping: &mut Stepping) {
    for &dt in dts {
        let Some(t) = inst.time() else { return };
        if stepping.step(|| inst.step(t, dt)).is_none() {
            return;
        }
        inst.get_every_variable();
    }
}

fn set_state(inst: &Instance, state: *mut c_void) -> bool {
    let s = unsafe {
        match inst.fmi {
            Fmi::V2 => check2(friction_isolator::fmi2::fmi2SetFMUstate(inst.c, state)),
            Fmi::V3 => check3(friction_isolator::fmi3::fmi3SetFMUState(inst.c, state)),
        }
    };
    s == 0
}

fn get_state(inst: &Instance) -> *mut c_void {
    let mut state: *mut c_void = std::ptr::null_mut();
    let s = unsafe {
        match inst.fmi {
            Fmi::V2 => check2(friction_isolator::fmi2::fmi2GetFMUstate(inst.c, &mut state)),
            Fmi::V3 => check3(friction_isolator::fmi3::fmi3GetFMUState(inst.c, &mut state)),
        }
    };
    assert_eq!(s, 0, "fmiXGetFMUstate failed on a live instance");
    state
}

/// `state` serialized as an importer does (size, then the bytes).
fn serialize(inst: &Instance, state: *mut c_void) -> Option<Vec<u8>> {
    let mut size = 0usize;
    let s = unsafe {
        match inst.fmi {
            Fmi::V2 => check2(friction_isolator::fmi2::fmi2SerializedFMUstateSize(
                inst.c, state, &mut size,
            )),
            Fmi::V3 => check3(friction_isolator::fmi3::fmi3SerializedFMUStateSize(
                inst.c, state, &mut size,
            )),
        }
    };
    if s != 0 {
        return None;
    }
    let mut bytes = vec![0u8; size];
    let s = unsafe {
        match inst.fmi {
            Fmi::V2 => check2(friction_isolator::fmi2::fmi2SerializeFMUstate(
                inst.c,
                state,
                bytes.as_mut_ptr() as *mut _,
                size,
            )),
            Fmi::V3 => check3(friction_isolator::fmi3::fmi3SerializeFMUState(
                inst.c,
                state,
                bytes.as_mut_ptr(),
                size,
            )),
        }
    };
    assert_eq!(
        s, 0,
        "fmiXSerializeFMUstate failed with the size fmiXSerializedFMUstateSize gave"
    );
    Some(bytes)
}
