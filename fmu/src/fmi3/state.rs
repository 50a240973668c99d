//! The six FMU-state functions; their bodies are shared with FMI 2.0 in [`crate::ffi`].

use super::*;
use crate::instance::State::{InitializationMode, Instantiated, StepComplete, Terminated};

const STATE_GET: States = States::ANY;
const STATE_SET: States = States::of(&[Instantiated, InitializationMode, StepComplete, Terminated]);

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` points at a slot (NULL or one of our states).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { call(c, "fmi3GetFMUState", STATE_GET, |inst| ffi::get_state(inst, state)) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` from fmi3GetFMUState of this instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe { call(c, "fmi3SetFMUState", STATE_SET, |inst| ffi::set_state(inst, state)) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` points at a slot (NULL or one of our states).
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { call(c, "fmi3FreeFMUState", States::ANY, |inst| ffi::free_state(inst, state)) }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` one of ours; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SerializedFMUStateSize", STATE_GET, |inst| {
            ffi::serialized_size(inst, state, size)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `state` one of ours; `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3SerializeFMUState", STATE_GET, |inst| {
            ffi::serialize_into(inst, state, bytes, size)
        })
    }
}

/// # Safety
/// `c` from fmi3InstantiateCoSimulation; `bytes` holds `size` bytes; `state` points at a slot.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        call(c, "fmi3DeserializeFMUState", STATE_SET, |inst| {
            ffi::deserialize_into(inst, bytes, size, state)
        })
    }
}
