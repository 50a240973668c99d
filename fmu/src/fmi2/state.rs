//! The six FMU-state functions; their bodies are shared with FMI 3.0 in [`crate::ffi`].

use super::*;
use crate::ffi::STATE_SET;

guarded_fns! {
    fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status
        [States::ANY] |i| ffi::get_state(i, state);
    fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status [STATE_SET] |i| ffi::set_state(i, state);
    fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status
        [States::ANY] |i| ffi::free_state(i, state);
    fn fmi2SerializedFMUstateSize(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status
        [States::ANY] |i| ffi::serialized_size(i, state, size);
    fn fmi2SerializeFMUstate(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status
        [States::ANY] |i| ffi::serialize_into(i, state, bytes as *mut u8, size);
    fn fmi2DeSerializeFMUstate(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate)
        -> fmi2Status [STATE_SET] |i| ffi::deserialize_into(i, bytes as *const u8, size, state);
}
