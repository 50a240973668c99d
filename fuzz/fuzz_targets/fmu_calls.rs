//! FMI call sequences: the input decoded (with `arbitrary`) as up to [`MAX_CALLS`] FMI 2.0 and
//! FMI 3.0 calls with their arguments ([`input::Call`]), made on the real C exports of the
//! `friction_isolator` rlib as an importer, careless or malicious, would make them: any order,
//! either version's function on either version's instance, NULL and foreign pointers the
//! FMU is documented to check, any value references and counts, any floats.
//!
//! Arrays are always valid buffers of their stated length, or NULL with a count of 0: a NULL
//! array with a nonzero count is the caller's undefined behaviour by the standard, so the
//! FMU cannot be blamed for it. Instance pointers are live or NULL for the same reason; FMU
//! state pointers may be freed or another instance's, since the FMU only compares them.
//!
//! A finding: a crash, undefined behaviour (AddressSanitizer), a leak (every instance is freed
//! at the end of each input, so LeakSanitizer sees real ones only), a hang (`-timeout`), a
//! status outside OK/Warning/Discard/Error/Fatal, or a broken promise checked in the calls
//! (an instantiation accepted with wrong arguments or refused with right ones, a state slot
//! written by a failed call, a serialization refused with the size the FMU asked for).
#![no_main]

#[path = "fmu_calls/both.rs"]
mod both;
#[path = "fmu_calls/fmi2.rs"]
mod fmi2;
#[path = "fmu_calls/fmi3.rs"]
mod fmi3;
mod fmu_common;
#[path = "fmu_calls/input.rs"]
mod input;

use fmi_sys::fmi2::fmi2CallbackFunctions;
use fmu_common::Instance;
use fmu_common::{Env, Fmi, Stepping};
use input::{Call, Slot, StateRef, Time};
use libfuzzer_sys::fuzz_target;
use std::ffi::{c_char, c_void, CStr, CString};

/// Calls per input: enough for any life cycle, few enough that an input stays fast.
const MAX_CALLS: usize = 96;
/// Live instances at once (instantiations beyond are skipped).
const MAX_INSTANCES: usize = 6;
/// FMU states and serialized states remembered for later calls.
const MAX_REMEMBERED: usize = 32;

fuzz_target!(|calls: Vec<Call>| {
    let mut s = Session::default();
    for call in calls.iter().take(MAX_CALLS) {
        s.call(call);
    }
    // Dropping the session frees every live instance (and with them their FMU states).
});

/// What a sequence has made so far.
#[derive(Default)]
pub struct Session {
    pub live: Vec<Instance>,
    /// The live instances made for Model Exchange (the others are co-simulation ones).
    pub model_exchange: Vec<*mut c_void>,
    /// Every FMU state pointer the FMU handed out (also after it was freed).
    pub states: Vec<*mut c_void>,
    /// States serialized by the FMU, for deserialization with or without changes.
    pub serialized: Vec<Vec<u8>>,
    /// C strings of the call under way.
    pub keep: Vec<CString>,
    /// Time spent in doStep so far (see [`fmu_common::STEP_BUDGET`]).
    pub stepping: Stepping,
}

impl Session {
    fn call(&mut self, call: &Call) {
        self.keep.clear();
        if fmu_common::tracing() {
            eprintln!("{call:?}");
        }
        if !(fmi2::call(self, call) || fmi3::call(self, call) || both::call(self, call)) {
            unreachable!("no version handles {call:?}");
        }
    }

    /// The instance `slot` picks: a live one, or NULL.
    pub fn instance(&self, slot: Slot) -> *mut c_void {
        self.live
            .get(slot.0 as usize % (self.live.len() + 1))
            .map_or(std::ptr::null_mut(), |i| i.c)
    }

    /// Removes the instance `slot` picks (None: it picked NULL); the caller frees it.
    pub fn take(&mut self, slot: Slot) -> Option<Instance> {
        let k = slot.0 as usize % (self.live.len() + 1);
        let inst = (k < self.live.len()).then(|| self.live.remove(k))?;
        self.model_exchange.retain(|&c| c != inst.c);
        Some(inst)
    }

    /// Is the instance `slot` picks a Model Exchange one?
    pub fn is_model_exchange(&self, slot: Slot) -> bool {
        let c = self.instance(slot);
        !c.is_null() && self.model_exchange.contains(&c)
    }

    /// The state pointer `r` picks (NULL for a new one).
    pub fn state(&self, r: StateRef) -> *mut c_void {
        match r {
            StateRef::Null => std::ptr::null_mut(),
            StateRef::Seen(k) if !self.states.is_empty() => self.states[k as usize % self.states.len()],
            StateRef::Seen(_) => std::ptr::null_mut(),
        }
    }

    /// Remembers a state pointer the FMU returned.
    pub fn saw(&mut self, p: *mut c_void) {
        if !p.is_null() && !self.states.contains(&p) && self.states.len() < MAX_REMEMBERED {
            self.states.push(p);
        }
    }

    /// Remembers bytes the FMU serialized.
    pub fn serialized(&mut self, bytes: Vec<u8>) {
        if self.serialized.len() < MAX_REMEMBERED {
            self.serialized.push(bytes);
        }
    }

    /// Checks an instantiation's result `c` (it must succeed iff its arguments were `right`)
    /// and keeps the instance with what its logger was given.
    pub fn instantiated(
        &mut self,
        fmi: Fmi,
        c: *mut c_void,
        right: bool,
        model_exchange: bool,
        env: Box<Env>,
        callbacks: Option<Box<fmi2CallbackFunctions>>,
    ) {
        assert_eq!(
            !c.is_null(),
            right,
            "{fmi:?}: an instantiation must succeed iff its arguments are right"
        );
        if !c.is_null() {
            if model_exchange {
                self.model_exchange.push(c);
            }
            self.live.push(Instance { fmi, c, env, callbacks });
        }
    }

    /// Whether another instance may be made.
    pub fn room(&self) -> bool {
        self.live.len() < MAX_INSTANCES
    }
}

/// The array argument for `v`: NULL when empty (the standard allows NULL only then).
pub fn array<T>(v: &[T]) -> *const T {
    if v.is_empty() {
        std::ptr::null()
    } else {
        v.as_ptr()
    }
}

/// The writable array argument for `v`: NULL when empty.
pub fn array_mut<T>(v: &mut [T]) -> *mut T {
    if v.is_empty() {
        std::ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

/// The result argument `p`, or NULL if `null` (the FMU checks result pointers).
pub fn out<T>(p: &mut T, null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        p
    }
}

/// The `currentCommunicationPoint` `t` picks for instance `c` (its time as version `fmi` tells it).
pub fn time(fmi: Fmi, c: *mut c_void, t: Time) -> f64 {
    let now = || fmu_common::time(fmi, c).unwrap_or(0.0);
    match t {
        Time::Now => now(),
        Time::Near(k) => now() + k as f64 * 1e-12,
        Time::Any(r) => r.get(),
    }
}

/// The string at `p`, if it is one.
fn text<'a>(p: *const c_char) -> Option<&'a [u8]> {
    // SAFETY: `p` is NULL or one of the session's C strings.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_bytes())
}

/// An instance name the FMU must accept: non-empty UTF-8.
pub fn valid_name(p: *const c_char) -> bool {
    text(p).is_some_and(|b| !b.is_empty() && std::str::from_utf8(b).is_ok())
}

/// Whether the string at `p` is `expected`.
pub fn is(p: *const c_char, expected: &str) -> bool {
    text(p) == Some(expected.as_bytes())
}
