//! What the C layers of both FMI versions share: finding the instance behind a pointer, the
//! one guarded call path (state check, catch_unwind, logging of every failure), array
//! arguments, FMU state snapshots. `fmi2.rs` and `fmi3.rs` only map [`Status`] to their C type.

use crate::instance::{
    self, states, CallResult, Instance, Saved, Snapshot, Status, Version, INSTANCE_TAG, SNAPSHOT_TAG,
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
/// As [`instance`].
pub unsafe fn guarded(
    c: *mut c_void,
    version: Version,
    function: &str,
    allowed: u32,
    f: impl FnOnce(&mut Instance) -> CallResult,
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
            inst.state = states::ERROR;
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
