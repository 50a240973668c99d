//! The calls both versions have, on the version's export that [`Fmi`] picks: free, debug
//! logging, exit initialization, terminate, reset and the six FMU-state functions.

use crate::fmu_common::{check2, check3, free_instance, Fmi as Version};
use crate::input::{Call, Fmi, Size, StateBytes};
use crate::{array, Session};
use friction_isolator::instance::checksum;
use friction_isolator::{fmi2 as f2, fmi3 as f3};
use std::ffi::c_void;

/// Picks the export of the version `fmi` and checks its status: `both!(fmi, Reset(c))`.
macro_rules! both {
    ($fmi:expr, $f2:ident / $f3:ident ($($a:expr),*)) => {
        match $fmi {
            Fmi::V2 => check2(f2::$f2($($a),*)),
            Fmi::V3 => check3(f3::$f3($($a),*)),
        }
    };
}

/// Makes `call` if it is one both versions have; false if it is not.
pub fn call(s: &mut Session, call: &Call) -> bool {
    unsafe {
        match call {
            Call::Free(fmi, slot) => {
                if let Some(mut inst) = s.take(*slot) {
                    free_instance(version(*fmi), inst.c);
                    // Freed: dropping it must not free it again.
                    inst.c = std::ptr::null_mut();
                }
            }
            Call::DebugLogging {
                fmi,
                slot,
                on,
                categories,
            } => {
                let c = s.instance(*slot);
                let names: Vec<_> = categories.iter().map(|t| t.ptr(&mut s.keep)).collect();
                match fmi {
                    Fmi::V2 => check2(f2::fmi2SetDebugLogging(c, *on as i32, names.len(), array(&names))),
                    Fmi::V3 => check3(f3::fmi3SetDebugLogging(c, *on, names.len(), array(&names))),
                };
            }
            Call::ExitInit(fmi, slot) => {
                both!(
                    fmi,
                    fmi2ExitInitializationMode / fmi3ExitInitializationMode(s.instance(*slot))
                );
            }
            Call::Terminate(fmi, slot) => {
                both!(fmi, fmi2Terminate / fmi3Terminate(s.instance(*slot)));
            }
            Call::Reset(fmi, slot) => {
                both!(fmi, fmi2Reset / fmi3Reset(s.instance(*slot)));
            }
            Call::GetState { fmi, slot, into } => {
                let mut p = s.state(*into);
                let st = both!(fmi, fmi2GetFMUstate / fmi3GetFMUState(s.instance(*slot), &mut p));
                if st == 0 {
                    assert!(!p.is_null(), "fmiXGetFMUstate returned OK and no state");
                    s.saw(p);
                } else {
                    assert_eq!(p, s.state(*into), "a failed fmiXGetFMUstate wrote the state slot");
                }
            }
            Call::SetState { fmi, slot, state } => {
                both!(
                    fmi,
                    fmi2SetFMUstate / fmi3SetFMUState(s.instance(*slot), s.state(*state))
                );
            }
            Call::FreeState { fmi, slot, state } => {
                let mut p = s.state(*state);
                let st = both!(fmi, fmi2FreeFMUstate / fmi3FreeFMUState(s.instance(*slot), &mut p));
                if st == 0 {
                    assert!(p.is_null(), "fmiXFreeFMUstate returned OK and left the slot set");
                }
            }
            Call::Serialize { fmi, slot, state, size } => serialize(s, *fmi, s.instance(*slot), s.state(*state), *size),
            Call::Deserialize { fmi, slot, bytes, into } => {
                let bytes = state_bytes(s, bytes);
                let before = s.state(*into);
                let mut p = before;
                let (c, n) = (s.instance(*slot), bytes.len());
                let st = match fmi {
                    Fmi::V2 => check2(f2::fmi2DeSerializeFMUstate(c, array(&bytes).cast(), n, &mut p)),
                    Fmi::V3 => check3(f3::fmi3DeserializeFMUState(c, array(&bytes), n, &mut p)),
                };
                if st == 0 {
                    assert!(!p.is_null(), "fmiXDeSerializeFMUstate returned OK and no state");
                    s.saw(p);
                } else {
                    assert_eq!(p, before, "a failed fmiXDeSerializeFMUstate wrote the state slot");
                }
            }
            _ => return false,
        }
    }
    true
}

fn version(fmi: Fmi) -> Version {
    match fmi {
        Fmi::V2 => Version::V2,
        Fmi::V3 => Version::V3,
    }
}

/// Size, then serialization into a buffer of that size changed by `size`: with enough room it
/// must succeed (the bytes are remembered), with too little it must fail.
unsafe fn serialize(s: &mut Session, fmi: Fmi, c: *mut c_void, state: *mut c_void, size: Size) {
    let mut n = 0usize;
    if unsafe {
        both!(
            fmi,
            fmi2SerializedFMUstateSize / fmi3SerializedFMUStateSize(c, state, &mut n)
        )
    } != 0
    {
        return;
    }
    let len = match size {
        Size::Exact => n,
        Size::Less(k) => n.saturating_sub(k as usize + 1),
        Size::More(k) => n + k as usize,
    };
    let mut bytes = vec![0u8; len];
    let p = if len == 0 {
        std::ptr::null_mut()
    } else {
        bytes.as_mut_ptr()
    };
    let st = unsafe {
        both!(
            fmi,
            fmi2SerializeFMUstate / fmi3SerializeFMUState(c, state, p.cast(), len)
        )
    };
    if len >= n {
        assert_eq!(st, 0, "serialization into the {len} bytes asked for ({n}) failed");
        bytes.truncate(n);
        s.serialized(bytes);
    } else {
        assert_ne!(st, 0, "serialization of {n} bytes into {len} returned OK");
    }
}

/// The bytes a deserialization is given.
fn state_bytes(s: &Session, b: &StateBytes) -> Vec<u8> {
    match b {
        StateBytes::Raw(v) => v.clone(),
        StateBytes::Serialized { which, change, reseal } => {
            let Some(v) = s.serialized.get(*which as usize % s.serialized.len().max(1)) else {
                return vec![];
            };
            let mut v = v.clone();
            if let (Some((at, xor)), false) = (change, v.is_empty()) {
                let k = *at as usize % v.len();
                v[k] ^= xor;
            }
            if *reseal && v.len() >= 8 {
                let body = v.len() - 8;
                let sum = checksum(&v[..body]).to_le_bytes();
                v[body..].copy_from_slice(&sum);
            }
            v
        }
    }
}
