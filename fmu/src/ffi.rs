//! What the C layers of both FMI versions share: finding the instance behind a pointer, the
//! one guarded call path (state check, catch_unwind, logging of every failure), array
//! arguments, FMU state snapshots, and the bodies of the functions that are the same in both
//! versions. `fmi2/` and `fmi3/` only convert C arguments and map [`Status`] to their C type.

use crate::instance::State::{
    ContinuousTimeMode, Error, EventMode, InitializationMode, Instantiated, StepComplete, Terminated,
};
use crate::instance::{
    self, CallResult, Instance, Interface, Kind, Saved, Snapshot, State, States, Status, Version, INSTANCE_TAG,
    SNAPSHOT_TAG,
};
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A C string for the logger (interior NULs replaced).
pub fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "?")).unwrap_or_default()
}

/// A C string argument, or None for NULL / invalid UTF-8.
///
/// # Safety
/// `p` is NULL or NUL-terminated.
pub unsafe fn str_arg<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: FMI strings are NUL-terminated.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// The instance behind `c`, if it looks like one of ours.
///
/// # Safety
/// `c` is NULL or came from an instantiate function of this library.
pub unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    if c.is_null() || !(c as usize).is_multiple_of(std::mem::align_of::<Instance>()) {
        return None;
    }
    // SAFETY: `c` came from fmi2Instantiate / fmi3InstantiateCoSimulation (Box<Instance>); the
    // tag catches freed instances as far as that is possible.
    let inst = unsafe { &mut *(c as *mut Instance) };
    (inst.tag == INSTANCE_TAG).then_some(inst)
}

/// Runs `f` on the instance after the version and state checks; logs failures; no unwind
/// escapes. `None`: no instance behind `c` (nothing can be logged).
///
/// # Safety
/// As [`instance()`].
pub unsafe fn guarded(
    c: *mut c_void, version: Version, function: &str, allowed: States, f: impl FnOnce(&mut Instance) -> CallResult,
) -> Option<Status> {
    let inst = unsafe { instance(c) }?;
    if inst.logging("logCalls") {
        inst.log(Status::Ok, "logCalls", function);
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        if inst.version != version {
            return instance::error(format!(
                "the instance was made through the {:?} interface; it cannot be used through this one",
                inst.version
            ));
        }
        inst.check_state(function, allowed)?;
        f(inst)
    }));
    Some(match result {
        Ok(Ok(())) => Status::Ok,
        Ok(Err((s, msg))) => {
            let category = if s == Status::Warning {
                "logStatusWarning"
            } else {
                "logStatusError"
            };
            inst.log(s, category, &format!("{function}: {msg}"));
            s
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            inst.state = State::Error;
            inst.log(
                Status::Error,
                "logStatusError",
                &format!("{function}: internal error ({what}); the instance is now in the Error state"),
            );
            Status::Error
        }
    })
}

/// A slice from an FMI array argument (`n` = 0 allows NULL).
///
/// # Safety
/// `p` is NULL or holds `n` elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return instance::error(format!("{what} is NULL but {n} values were announced"));
    }
    // SAFETY: the importer passes n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from an FMI array argument (`n` = 0 allows NULL).
///
/// # Safety
/// `p` is NULL or holds `n` writable elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return instance::error(format!("{what} is NULL but {n} values were announced"));
    }
    // SAFETY: the importer passes n valid elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Stores `saved` in `*slot`: into the snapshot already there (if it is ours) or a new one.
pub fn store(inst: &mut Instance, slot: &mut *mut c_void, saved: Saved) -> CallResult {
    let p = *slot as *mut Snapshot;
    if p.is_null() {
        let b = Box::into_raw(Box::new(Snapshot {
            tag: SNAPSHOT_TAG,
            saved,
        }));
        inst.snapshots.push(b);
        *slot = b as *mut c_void;
        return Ok(());
    }
    if !inst.owns(p) {
        return instance::error(format!(
            "FMUstate {p:?} was not made by this instance (or was freed): pass NULL to get a new one"
        ));
    }
    // SAFETY: owned, live snapshot.
    unsafe { (*p).saved = saved };
    Ok(())
}

/// The snapshot `p` if this instance made it and has not freed it.
pub fn owned<'a>(inst: &Instance, p: *mut c_void) -> CallResult<&'a Snapshot> {
    let p = p as *mut Snapshot;
    if p.is_null() {
        return instance::error("FMUstate is NULL");
    }
    if !inst.owns(p) {
        return instance::error(format!(
            "FMUstate {p:?} was not made by this instance or was already freed"
        ));
    }
    // SAFETY: owned, live snapshot.
    Ok(unsafe { &*p })
}

/// Frees the snapshot in `*state` (NULL: nothing) and sets it to NULL.
///
/// # Safety
/// `state` is NULL or points at a slot.
pub unsafe fn free_state(inst: &mut Instance, state: *mut *mut c_void) -> CallResult {
    if state.is_null() {
        return instance::error("the FMUstate pointer is NULL");
    }
    let p = unsafe { *state } as *mut Snapshot;
    if p.is_null() {
        return Ok(());
    }
    owned(inst, p as *mut c_void)?;
    inst.snapshots.retain(|q| *q != p);
    // SAFETY: an owned Box<Snapshot>, removed from the list.
    drop(unsafe { Box::from_raw(p) });
    unsafe { *state = std::ptr::null_mut() };
    Ok(())
}

/// Frees an instance and its snapshots.
///
/// # Safety
/// `c` is NULL or an instance of this library not used afterwards.
pub unsafe fn free_instance(c: *mut c_void) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(inst) = unsafe { instance(c) } {
            for p in inst.snapshots.drain(..) {
                // SAFETY: every pointer in `snapshots` is a live Box<Snapshot> of ours.
                drop(unsafe { Box::from_raw(p) });
            }
            inst.tag = 0;
            // SAFETY: `c` is the Box<Instance> made at instantiation.
            drop(unsafe { Box::from_raw(c as *mut Instance) });
        }
    }));
}

/// A get/set of a type this FMU has no variables of: any value reference is an error.
pub fn no_such_type(inst: &Instance, vr: &[u32], ty: &str) -> CallResult {
    match vr.first() {
        None => Ok(()),
        Some(v) => {
            let var = inst.var(*v)?;
            instance::error(format!(
                "variable `{}` (value reference {v}) is not a {ty}: this FMU has no {ty} variables",
                var.name
            ))
        }
    }
}

/// The failure of a function that does not apply to this FMU.
pub fn not_supported(why: &str) -> CallResult {
    instance::error(format!("not supported: {why}"))
}

/// The states the value and FMU-state functions are allowed in (the same in FMI 2.0 and 3.0).
pub const GET: States = States::of(&[
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
pub const SET: States = States::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
]);
pub const STATE_SET: States = States::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
    Terminated,
]);
/// Where a run may end (fmiXTerminate).
pub const RUNNING: States = States::of(&[StepComplete, EventMode, ContinuousTimeMode]);
/// Model Exchange: where the states, derivatives and indicators may be read, the time and the
/// states set, and an event entered (as FMI 2.0 and 3.0 allow them).
pub const ME_GET: States = States::of(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]);
pub const ME_TIME: States = States::of(&[EventMode, ContinuousTimeMode]);
pub const ME_STATES: States = States::of(&[ContinuousTimeMode]);
pub const ME_EVENT: States = States::of(&[EventMode, ContinuousTimeMode]);

// ---------------------------------------------------------------------------------------------
// Bodies shared by both versions (each export calls one of these through its `call`)

/// Writes `v` to `*p`, refusing NULL.
///
/// # Safety
/// `p` is NULL or writable.
pub unsafe fn put<T>(p: *mut T, v: T, what: &str) -> CallResult {
    if p.is_null() {
        return instance::error(format!("{what} is NULL"));
    }
    unsafe { *p = v };
    Ok(())
}

/// Checks the guid (FMI 2.0) / instantiationToken (FMI 3.0) an importer instantiates with.
///
/// # Safety
/// `token` is NULL or NUL-terminated.
pub unsafe fn check_token(token: *const c_char, version: Version) -> Result<(), String> {
    let what = match version {
        Version::Fmi2 => "fmuGUID",
        Version::Fmi3 => "instantiationToken",
    };
    let expected = version.token();
    match unsafe { str_arg(token) } {
        Some(g) if g == expected => Ok(()),
        Some(g) => Err(format!(
            "{what} {g} does not match this FMU's {expected}: the modelDescription.xml is from another build"
        )),
        None => Err(format!("{what} is NULL; expected {expected}")),
    }
}

/// A new instance, with all debug logging on if the importer asked for it at instantiation.
pub fn new_instance(
    name: &str, log: instance::LogFn, version: Version, interface: Interface, logging_on: bool,
) -> Box<Instance> {
    let mut inst = Box::new(Instance::new(name.to_string(), log, version, interface));
    if logging_on {
        let _ = inst.set_debug_logging(true, &[]);
    }
    inst
}

/// fmiXSetDebugLogging: the `n` category names in `categories`.
///
/// # Safety
/// `categories` is NULL or holds `n` C strings.
pub unsafe fn set_debug_logging(
    inst: &mut Instance, on: bool, n: usize, categories: *const *const c_char,
) -> CallResult {
    let list = unsafe { slice(categories, n, "categories") }?;
    let mut names = vec![];
    for (i, p) in list.iter().enumerate() {
        match unsafe { str_arg(*p) } {
            Some(s) => names.push(s.to_string()),
            None => return instance::error(format!("category {i} is NULL or not UTF-8")),
        }
    }
    inst.set_debug_logging(on, &names)
}

/// fmiXTerminate.
pub fn terminate(inst: &mut Instance) -> CallResult {
    inst.state = State::Terminated;
    Ok(())
}

/// fmiXReset.
pub fn reset(inst: &mut Instance) -> CallResult {
    inst.reset();
    Ok(())
}

/// Gets the Integer (Int32) variables `vr` into `values`.
pub fn get_integers(inst: &mut Instance, vr: &[u32], values: &mut [i32]) -> CallResult {
    let mut f = vec![0.0; vr.len()];
    inst.get_many(vr, &mut f, Kind::Integer)?;
    for (v, x) in values.iter_mut().zip(f) {
        *v = x as i32;
    }
    Ok(())
}

/// Sets the Integer (Int32) variables `vr` from `values`.
pub fn set_integers(inst: &mut Instance, vr: &[u32], values: &[i32]) -> CallResult {
    let values: Vec<f64> = values.iter().map(|v| *v as f64).collect();
    inst.set_many(vr, &values, Kind::Integer)
}

/// Logs the stick-slip transitions of a communication step that began at `from` (logEvents).
pub fn log_step_events(inst: &Instance, from: f64, events: u32, early_return: bool) {
    if events > 0 && inst.logging("logEvents") {
        let msg = format!(
            "{events} stick-slip transition(s) in ({from}, {}] s{}",
            inst.time(),
            if early_return { ": early return" } else { "" }
        );
        inst.log(Status::Ok, "logEvents", &msg);
    }
}

/// How the standard spells the FMU state type in this version's names.
fn state_word(inst: &Instance) -> &'static str {
    match inst.version {
        Version::Fmi2 => "FMUstate",
        Version::Fmi3 => "FMUState",
    }
}

/// fmiXGetFMUstate: a snapshot into `*state` (a new one if it is NULL).
///
/// # Safety
/// `state` is NULL or points at a slot that is NULL or holds one of our snapshots.
pub unsafe fn get_state(inst: &mut Instance, state: *mut *mut c_void) -> CallResult {
    if state.is_null() {
        return instance::error(format!("the {} pointer is NULL", state_word(inst)));
    }
    let saved = inst.save();
    store(inst, unsafe { &mut *state }, saved)
}

/// fmiXSetFMUstate: restores the snapshot `state`.
pub fn set_state(inst: &mut Instance, state: *mut c_void) -> CallResult {
    let saved = owned(inst, state)?.saved.clone();
    inst.restore(&saved)
}

/// fmiXSerializedFMUstateSize: the size of `state` serialized, into `*size`.
///
/// # Safety
/// `size` is NULL or writable.
pub unsafe fn serialized_size(inst: &mut Instance, state: *mut c_void, size: *mut usize) -> CallResult {
    if size.is_null() {
        return instance::error("the size pointer is NULL");
    }
    let n = instance::serialize(&owned(inst, state)?.saved, inst.token())?.len();
    unsafe { *size = n };
    Ok(())
}

/// fmiXSerializeFMUstate: `state` serialized into the `size` bytes at `bytes`.
///
/// # Safety
/// `bytes` is NULL or holds `size` writable bytes.
pub unsafe fn serialize_into(inst: &mut Instance, state: *mut c_void, bytes: *mut u8, size: usize) -> CallResult {
    let data = instance::serialize(&owned(inst, state)?.saved, inst.token())?;
    if size < data.len() {
        let ask = match inst.version {
            Version::Fmi2 => "fmi2SerializedFMUstateSize",
            Version::Fmi3 => "fmi3SerializedFMUStateSize",
        };
        return instance::error(format!(
            "the buffer has {size} bytes, the state needs {} (ask {ask})",
            data.len()
        ));
    }
    let out = unsafe { slice_mut(bytes, size, "serializedState") }?;
    out[..data.len()].copy_from_slice(&data);
    Ok(())
}

/// fmiXDeSerializeFMUstate: the `size` bytes at `bytes` as a snapshot into `*state`.
///
/// # Safety
/// `bytes` is NULL or holds `size` bytes; `state` as in [`get_state`].
pub unsafe fn deserialize_into(
    inst: &mut Instance, bytes: *const u8, size: usize, state: *mut *mut c_void,
) -> CallResult {
    if state.is_null() {
        return instance::error(format!("the {} pointer is NULL", state_word(inst)));
    }
    let data = unsafe { slice(bytes, size, "serializedState") }?;
    let saved = instance::deserialize(data, inst.token())?;
    store(inst, unsafe { &mut *state }, saved)
}

/// Writes the exports list `EXPORTS` of one version and checks each export's signature against
/// the header's function type at compile time: `exports! { fmi3GetVersion: fmi3GetVersionTYPE, … }`.
macro_rules! exports {
    ($($f:ident: $ty:ident,)*) => {
        /// Names of every export, for tests and the documentation.
        pub const EXPORTS: [&str; [$(stringify!($f)),*].len()] = [$(stringify!($f)),*];
        $(const _: $ty = Some($f);)*
    };
}
pub(crate) use exports;

/// Guarded exports, each written with its C name and signature, the states it is allowed in and its body (a
/// function or closure of the instance, run through the module's `call`):
/// `fn fmi3Reset(c: fmi3Instance) -> fmi3Status [States::ANY] ffi::reset;`
macro_rules! guarded_fns {
    ($(fn $f:ident($c:ident: $ct:ty $(, $a:ident: $at:ty)* $(,)?) -> $ret:ident [$allowed:expr] $body:expr;)*) => {$(
        /// # Safety
        /// As the FMI standard says: `c` from this version's instantiate function, array arguments NULL (when
        /// empty) or of the announced length, result pointers writable. Each pointer is checked as far as possible.
        #[no_mangle]
        pub unsafe extern "C" fn $f($c: $ct $(, $a: $at)*) -> $ret {
            unsafe { call($c, stringify!($f), $allowed, $body) }
        }
    )*};
}
pub(crate) use guarded_fns;

/// Exports that do not apply to this FMU: each logs why and returns the version's Error status, in any state.
/// `fn fmi3SetTime(c: fmi3Instance, _time: fmi3Float64) -> fmi3Status => NOT_ME;`
macro_rules! not_applicable_fns {
    ($(fn $f:ident($($a:ident: $at:ty),* $(,)?) -> $ret:ident => $why:expr;)*) => {
        $crate::ffi::guarded_fns! {$(fn $f($($a: $at),*) -> $ret [$crate::instance::States::ANY] |_| $crate::ffi::not_supported($why);)*}
    };
}
pub(crate) use not_applicable_fns;
