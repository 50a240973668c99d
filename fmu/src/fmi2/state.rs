//! The six FMU-state functions; their bodies are shared with FMI 3.0 in [`crate::ffi`].

use super::*;
use crate::instance::State::{InitializationMode, Instantiated, StepComplete, Terminated};

const STATE_GET: States = States::ANY;
const STATE_SET: States = States::of(&[Instantiated, InitializationMode, StepComplete, Terminated]);

/// # Safety
/// `c` from fmi2Instantiate; `state` points at a slot that is NULL or holds one of our states.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { call(c, "fmi2GetFMUstate", STATE_GET, |inst| ffi::get_state(inst, state)) }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` from fmi2GetFMUstate of this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { call(c, "fmi2SetFMUstate", STATE_SET, |inst| ffi::set_state(inst, state)) }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` points at a slot that is NULL or holds one of our states.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { call(c, "fmi2FreeFMUstate", States::ANY, |inst| ffi::free_state(inst, state)) }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` one of ours; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SerializedFMUstateSize", STATE_GET, |inst| {
            ffi::serialized_size(inst, state, size)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `state` one of ours; `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2SerializeFMUstate", STATE_GET, |inst| {
            ffi::serialize_into(inst, state, bytes as *mut u8, size)
        })
    }
}

/// # Safety
/// `c` from fmi2Instantiate; `bytes` holds `size` bytes; `state` points at a slot.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call(c, "fmi2DeSerializeFMUstate", STATE_SET, |inst| {
            ffi::deserialize_into(inst, bytes as *const u8, size, state)
        })
    }
}
