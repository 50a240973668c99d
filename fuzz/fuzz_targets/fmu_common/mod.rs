//! What both FMU targets share: the importer side of the real C exports of the
//! `friction_isolator` rlib (loggers that only check what they are given, status checks, the
//! usual instantiate + initialize sequence, reading every variable).
//!
//! A finding is signalled by a panic here (libFuzzer reports it as a crash with the input):
//! a status outside OK/Warning/Discard/Error/Fatal, a logger called with a foreign environment
//! or an invalid string. Crashes, undefined behaviour and leaks are found by AddressSanitizer
//! and LeakSanitizer, hangs by libFuzzer's `-timeout`.
#![allow(dead_code)] // each target uses its own part

use fmi_sys::{fmi2::*, fmi3::*};
use friction_isolator::instance::Version;
use friction_isolator::variables::{Type, Variable, VARIABLES, VR_TIME};
use std::ffi::{c_char, c_void, CStr, CString};
use std::time::{Duration, Instant};

/// The importer's environment pointer: the loggers check that the FMU hands back exactly
/// this (a live one), which catches a logger called after free or with another's pointer.
pub struct Env {
    tag: u64,
}

const ENV_TAG: u64 = 0x1A57_E3E1_0F00_5EED;

impl Env {
    pub fn new() -> Box<Env> {
        Box::new(Env { tag: ENV_TAG })
    }
    fn check(p: *mut c_void) {
        assert!(!p.is_null(), "logger called with a NULL environment");
        // SAFETY: every environment handed to the FMU is a live Box<Env>; ASan reports a freed one.
        assert_eq!(
            unsafe { (*(p as *const Env)).tag },
            ENV_TAG,
            "logger called with a foreign environment"
        );
    }
}

/// Time an input may spend in doStep calls (later ones are skipped). One call may take up to
/// 13 s of CPU under ASan and coverage (the core accepts 1e7 internal steps per call: 0.7 s
/// natively, measured), so without this an input of several such calls would run into
/// `-timeout` (wall clock, on a loaded machine) although every call is bounded. The skipping
/// depends on the clock only for inputs that long.
pub const STEP_BUDGET: Duration = Duration::from_secs(10);

/// The doStep time an input has used (see [`STEP_BUDGET`]).
#[derive(Default)]
pub struct Stepping(Duration);

impl Stepping {
    /// Runs the doStep `f` unless the input has used up [`STEP_BUDGET`]; its result, if run.
    pub fn step<T>(&mut self, f: impl FnOnce() -> T) -> Option<T> {
        if self.0 >= STEP_BUDGET {
            return None;
        }
        let t = Instant::now();
        let r = f();
        self.0 += t.elapsed();
        Some(r)
    }
}

/// Whether `FMU_FUZZ_TRACE` is set: then the loggers print what the FMU says and the call
/// sequence target prints each call, to read what an input does (`cargo fuzz run TARGET FILE`).
pub fn tracing() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("FMU_FUZZ_TRACE").is_some())
}

/// Prints the message at `p` (already checked) when [`tracing`].
fn trace(status: u32, p: *const c_char) {
    if tracing() {
        // SAFETY: checked to be a C string by the caller.
        eprintln!("  [{status}] {}", unsafe { CStr::from_ptr(p) }.to_string_lossy());
    }
}

/// The length of the C string at `p`: reading it to its NUL is the check (ASan reports a read
/// past its allocation).
fn c_str(p: *const c_char, what: &str) -> usize {
    assert!(!p.is_null(), "logger called with a NULL {what}");
    // SAFETY: the FMU promises a NUL-terminated string; that is what is being checked.
    std::hint::black_box(unsafe { CStr::from_ptr(p) }.to_bytes().len())
}

/// The FMI 2.0 logger: checks the environment, every string and that the message is passed as
/// the argument of a constant "%s" (a message used as the format would be a format-string bug).
///
/// # Safety
/// Called by the FMU as `fmi2CallbackLogger`.
pub unsafe extern "C" fn logger2(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    mut args: ...
) {
    Env::check(env);
    check2(status);
    c_str(name, "instance name");
    c_str(category, "category");
    c_str(format, "format");
    // SAFETY: checked to be a C string just above.
    let fmt = unsafe { CStr::from_ptr(format) }.to_bytes();
    assert_eq!(fmt, b"%s", "the format must be a constant \"%s\"");
    // SAFETY: a "%s" format has one C string argument.
    let message = unsafe { args.next_arg::<*const c_char>() };
    c_str(message, "message");
    trace(status, message);
}

/// The FMI 3.0 logMessage callback: checks the environment and the strings.
///
/// # Safety
/// Called by the FMU as `fmi3LogMessageCallback`.
pub unsafe extern "C" fn logger3(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    Env::check(env);
    check3(status);
    c_str(category, "category");
    c_str(message, "message");
    trace(status, message);
}

/// `s` if it is one of the statuses a co-simulation FMU may return (fmi2Pending is only for
/// an asynchronous doStep, which this FMU does not do).
pub fn check2(s: fmi2Status) -> fmi2Status {
    assert!(
        s <= fmi2Status_fmi2Fatal,
        "fmi2 status {s} is not OK/Warning/Discard/Error/Fatal"
    );
    s
}

/// `s` if it is an FMI 3.0 status.
pub fn check3(s: fmi3Status) -> fmi3Status {
    assert!(
        s <= fmi3Status_fmi3Fatal,
        "fmi3 status {s} is not OK/Warning/Discard/Error/Fatal"
    );
    s
}

/// The callbacks of an FMI 2.0 importer with the checking logger and `env`.
pub fn callbacks2(env: &Env) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger2),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env as *const Env as *mut c_void,
    }
}

/// The FMI version of an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

/// A live instance with what its loggers were given; freed on drop.
pub struct Instance {
    pub fmi: Fmi,
    pub c: *mut c_void,
    /// The environment the FMU hands back to the logger, and (FMI 2.0) the callback struct.
    pub env: Box<Env>,
    pub callbacks: Option<Box<fmi2CallbackFunctions>>,
}

impl Instance {
    /// A new instance of `fmi` made as an importer does (FMI 3.0 with early return allowed),
    /// initialized unless `stay_instantiated` (FMI 2.0: setup, enter, exit; FMI 3.0: enter, exit).
    pub fn initialized(fmi: Fmi, stay_instantiated: bool) -> Instance {
        let env = Env::new();
        let cb = Box::new(callbacks2(&env));
        let name = c"fuzz";
        let c = unsafe {
            match fmi {
                Fmi::V2 => {
                    let g = CString::new(Version::Fmi2.token()).unwrap();
                    friction_isolator::fmi2::fmi2Instantiate(
                        name.as_ptr(),
                        fmi2Type_fmi2CoSimulation,
                        g.as_ptr(),
                        std::ptr::null(),
                        &*cb,
                        0,
                        0,
                    )
                }
                Fmi::V3 => {
                    let t = CString::new(Version::Fmi3.token()).unwrap();
                    friction_isolator::fmi3::fmi3InstantiateCoSimulation(
                        name.as_ptr(),
                        t.as_ptr(),
                        std::ptr::null(),
                        false,
                        false,
                        false,
                        true,
                        std::ptr::null(),
                        0,
                        &*env as *const Env as *mut c_void,
                        Some(logger3),
                        None,
                    )
                }
            }
        };
        assert!(!c.is_null(), "a correct instantiation failed");
        let inst = Instance {
            fmi,
            c,
            env,
            callbacks: Some(cb),
        };
        if !stay_instantiated {
            assert_eq!(inst.initialize(), 0, "the default initialization failed");
        }
        inst
    }

    /// Setup (FMI 2.0), enter and exit initialization mode with the defaults; the first
    /// status that is not OK, else OK.
    pub fn initialize(&self) -> u32 {
        unsafe {
            match self.fmi {
                Fmi::V2 => {
                    use friction_isolator::fmi2::*;
                    let s = check2(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0));
                    if s != fmi2Status_fmi2OK {
                        return s;
                    }
                    let s = check2(fmi2EnterInitializationMode(self.c));
                    if s != fmi2Status_fmi2OK {
                        return s;
                    }
                    check2(fmi2ExitInitializationMode(self.c))
                }
                Fmi::V3 => {
                    use friction_isolator::fmi3::*;
                    let s = check3(fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0));
                    if s != fmi3Status_fmi3OK {
                        return s;
                    }
                    check3(fmi3ExitInitializationMode(self.c))
                }
            }
        }
    }

    /// The instance's time (s), see [`time`].
    pub fn time(&self) -> Option<f64> {
        time(self.fmi, self.c)
    }

    /// One communication step of `dt` from `t`; its status.
    pub fn step(&self, t: f64, dt: f64) -> u32 {
        unsafe {
            match self.fmi {
                Fmi::V2 => check2(friction_isolator::fmi2::fmi2DoStep(self.c, t, dt, 0)),
                Fmi::V3 => {
                    let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
                    check3(friction_isolator::fmi3::fmi3DoStep(
                        self.c,
                        t,
                        dt,
                        false,
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    ))
                }
            }
        }
    }

    /// Reads every variable of this interface: each type's variables in one call, then each
    /// variable alone (a failing one does not hide the others); returns the statuses' sum so
    /// that nothing is optimised away.
    pub fn get_every_variable(&self) -> u32 {
        get_every_variable(self.fmi, self.c)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { free_instance(self.fmi, self.c) };
    }
}

/// fmi2FreeInstance / fmi3FreeInstance.
///
/// # Safety
/// `c` is NULL or a live instance, not used afterwards.
pub unsafe fn free_instance(fmi: Fmi, c: *mut c_void) {
    unsafe {
        match fmi {
            Fmi::V2 => friction_isolator::fmi2::fmi2FreeInstance(c),
            Fmi::V3 => friction_isolator::fmi3::fmi3FreeInstance(c),
        }
    }
}

/// The time (s) of instance `c` as an importer of `fmi` learns it (FMI 2.0:
/// fmi2LastSuccessfulTime, FMI 3.0: the variable `time`); None if the FMU does not say.
pub fn time(fmi: Fmi, c: *mut c_void) -> Option<f64> {
    let mut t = f64::NAN;
    let ok = unsafe {
        match fmi {
            Fmi::V2 => {
                check2(friction_isolator::fmi2::fmi2GetRealStatus(
                    c,
                    fmi2StatusKind_fmi2LastSuccessfulTime,
                    &mut t,
                )) == fmi2Status_fmi2OK
            }
            Fmi::V3 => check3(friction_isolator::fmi3::fmi3GetFloat64(c, &VR_TIME, 1, &mut t, 1)) == fmi3Status_fmi3OK,
        }
    };
    ok.then_some(t)
}

/// The variables of interface `fmi` whose type is `ty`'s.
fn of_type(fmi: Fmi, same: impl Fn(&Type) -> bool) -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v: &&Variable| (fmi == Fmi::V3 || !v.fmi3_only) && same(&v.ty))
        .map(|v| v.vr)
        .collect()
}

/// See [`Instance::get_every_variable`]; `c` may be any instance pointer the FMU accepts.
pub fn get_every_variable(fmi: Fmi, c: *mut c_void) -> u32 {
    let groups = [
        of_type(fmi, |t| matches!(t, Type::Real)),
        of_type(fmi, |t| matches!(t, Type::Integer(_))),
        of_type(fmi, |t| matches!(t, Type::Boolean)),
    ];
    let mut sum = 0;
    for (kind, vrs) in groups.iter().enumerate() {
        for batch in std::iter::once(&vrs[..]).chain(vrs.chunks(1)) {
            sum += unsafe { get_batch(fmi, c, kind, batch) };
        }
    }
    sum
}

/// One get of `vrs` as Real (0), Integer (1) or Boolean (2); its status.
///
/// # Safety
/// `c` is NULL or a live instance.
unsafe fn get_batch(fmi: Fmi, c: *mut c_void, kind: usize, vrs: &[u32]) -> u32 {
    let n = vrs.len();
    unsafe {
        match (fmi, kind) {
            (Fmi::V2, 0) => check2(friction_isolator::fmi2::fmi2GetReal(
                c,
                vrs.as_ptr(),
                n,
                vec![0.0; n].as_mut_ptr(),
            )),
            (Fmi::V2, 1) => check2(friction_isolator::fmi2::fmi2GetInteger(
                c,
                vrs.as_ptr(),
                n,
                vec![0; n].as_mut_ptr(),
            )),
            (Fmi::V2, _) => check2(friction_isolator::fmi2::fmi2GetBoolean(
                c,
                vrs.as_ptr(),
                n,
                vec![0; n].as_mut_ptr(),
            )),
            (Fmi::V3, 0) => check3(friction_isolator::fmi3::fmi3GetFloat64(
                c,
                vrs.as_ptr(),
                n,
                vec![0.0; n].as_mut_ptr(),
                n,
            )),
            (Fmi::V3, 1) => check3(friction_isolator::fmi3::fmi3GetInt32(
                c,
                vrs.as_ptr(),
                n,
                vec![0; n].as_mut_ptr(),
                n,
            )),
            (Fmi::V3, _) => check3(friction_isolator::fmi3::fmi3GetBoolean(
                c,
                vrs.as_ptr(),
                n,
                vec![false; n].as_mut_ptr(),
                n,
            )),
        }
    }
}
