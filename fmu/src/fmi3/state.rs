//! The six FMU-state functions; their bodies are shared with FMI 2.0 in [`crate::ffi`].

use super::*;
use crate::ffi::STATE_SET;

guarded_fns! {
    fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status
        [States::ANY] |i| ffi::get_state(i, state);
    fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status [STATE_SET] |i| ffi::set_state(i, state);
    fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status
        [States::ANY] |i| ffi::free_state(i, state);
    fn fmi3SerializedFMUStateSize(c: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status
        [States::ANY] |i| ffi::serialized_size(i, state, size);
    fn fmi3SerializeFMUState(c: fmi3Instance, state: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status
        [States::ANY] |i| ffi::serialize_into(i, state, bytes, size);
    fn fmi3DeserializeFMUState(c: fmi3Instance, bytes: *const fmi3Byte, size: usize, state: *mut fmi3FMUState)
        -> fmi3Status [STATE_SET] |i| ffi::deserialize_into(i, bytes, size, state);
}
