//! The FMI 3.0 interface of the FMU, driven through its exported C functions (the `fmi-sys`
//! bindgen binding of the library inside FrictionIsolator-fmi3.fmu): the 75 exports, every
//! misuse answered with fmi3Error and a log message delivered with the importer's
//! instanceEnvironment, FMU state round trips, corrupt bytes, a NULL resource path, 100
//! instances, 8 threads; outputs equal to the FMI 2.0 interface's and the native core's for
//! the paper cases, early return at every stick-slip transition at the native event times.
//! Needs `cargo xtask fmu` (or ISOLATOR_FMU / ISOLATOR_FMU3).

mod fmu_common;

use fmi_sys::fmi3::*;
use fmu_common::*;
use friction_isolator::model_description::instantiation_token;
use friction_isolator::variables::by_name;
use isolator_core::{Params, OUTPUTS};
use std::ffi::CString;
use std::sync::{Mutex, OnceLock};

/// Agreement asked for by the issue: outputs (relative to each column's peak) and event times (s).
const TOL: f64 = 1e-12;
const EVENT_TOL: f64 = 1e-9;

const OK: fmi3Status = fmi3Status_fmi3OK;
const ERR: fmi3Status = fmi3Status_fmi3Error;

fn fmi() -> &'static Fmi3Binding {
    static LIB: OnceLock<(tempfile::TempDir, Fmi3Binding)> = OnceLock::new();
    &LIB.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let so = extract_so3(dir.path());
        // SAFETY: our FMU's library.
        let lib = unsafe { Fmi3Binding::new(&so) }.expect("cannot load friction_isolator.so");
        (dir, lib)
    })
    .1
}

/// The importer side's log: what the FMU sent to one instanceEnvironment.
type Log = Mutex<Vec<String>>;

unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: every environment in these tests is a live `Log`.
    let log = unsafe { &*(env as *const Log) };
    let c = unsafe { std::ffi::CStr::from_ptr(category) }.to_string_lossy();
    let m = unsafe { std::ffi::CStr::from_ptr(message) }.to_string_lossy();
    log.lock().unwrap().push(format!("[{c}] {m}"));
}

fn vr(name: &str) -> u32 {
    by_name(name).unwrap().vr
}

struct Inst {
    c: fmi3Instance,
    log: Box<Log>,
}

/// The arguments of fmi3InstantiateCoSimulation these tests vary; the others are always the
/// same (not visible, no required intermediate variables, no intermediate-update callback).
struct Instantiation<'a> {
    name: &'a str,
    /// None: a NULL instantiationToken.
    token: Option<String>,
    /// None: a NULL resource path.
    resource_path: Option<&'a str>,
    logging_on: bool,
    event_mode_used: bool,
    early_return_allowed: bool,
    /// fmi3InstantiateModelExchange (its arguments are the above less the co-simulation ones).
    model_exchange: bool,
    /// The instanceEnvironment the [`logger`] writes to; None: no logger, a NULL environment.
    log: Option<&'a Log>,
}

impl<'a> Instantiation<'a> {
    /// `name` with the FMU's instantiationToken, logging to `log`, every option off.
    fn new(name: &'a str, log: Option<&'a Log>) -> Self {
        Instantiation {
            name,
            token: Some(instantiation_token()),
            resource_path: None,
            logging_on: false,
            event_mode_used: false,
            early_return_allowed: false,
            model_exchange: false,
            log,
        }
    }

    fn create(&self) -> fmi3Instance {
        let c_string = |s: &str| CString::new(s).unwrap();
        let (n, t, r) = (
            c_string(self.name),
            self.token.as_deref().map(c_string),
            self.resource_path.map(c_string),
        );
        let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
        let env = self
            .log
            .map_or(std::ptr::null_mut(), |l| l as *const Log as fmi3InstanceEnvironment);
        let logger = self.log.map(|_| logger as _);
        if self.model_exchange {
            return unsafe {
                fmi().fmi3InstantiateModelExchange(n.as_ptr(), ptr(&t), ptr(&r), false, self.logging_on, env, logger)
            };
        }
        unsafe {
            fmi().fmi3InstantiateCoSimulation(
                n.as_ptr(),
                ptr(&t),
                ptr(&r),
                false,
                self.logging_on,
                self.event_mode_used,
                self.early_return_allowed,
                std::ptr::null(),
                0,
                env,
                logger,
                None,
            )
        }
    }
}

impl Inst {
    fn new(name: &str, early: bool) -> Inst {
        Self::with_resources(name, None, early)
    }
    fn with_resources(name: &str, resources: Option<&str>, early: bool) -> Inst {
        Self::of(name, resources, early, false)
    }
    fn model_exchange(name: &str) -> Inst {
        Self::of(name, None, false, true)
    }
    /// An instance made as [`Instantiation::new`] with these options, logging to its own log.
    fn of(name: &str, resources: Option<&str>, early: bool, model_exchange: bool) -> Inst {
        let log = Box::new(Mutex::new(vec![]));
        let c = Instantiation {
            resource_path: resources,
            early_return_allowed: early,
            model_exchange,
            ..Instantiation::new(name, Some(&log))
        }
        .create();
        assert!(!c.is_null(), "instantiate {name}: {:?}", log.lock().unwrap());
        Inst { c, log }
    }
    fn set(&self, name: &str, v: f64) -> fmi3Status {
        unsafe { fmi().fmi3SetFloat64(self.c, &vr(name), 1, &v, 1) }
    }
    fn set_param(&self, name: &str, v: f64) {
        let var = by_name(name).unwrap();
        let st = unsafe {
            match var.ty {
                friction_isolator::variables::Type::Real => fmi().fmi3SetFloat64(self.c, &var.vr, 1, &v, 1),
                friction_isolator::variables::Type::Integer(_) => {
                    fmi().fmi3SetInt32(self.c, &var.vr, 1, &(v as i32), 1)
                }
                friction_isolator::variables::Type::Boolean => fmi().fmi3SetBoolean(self.c, &var.vr, 1, &(v != 0.0), 1),
            }
        };
        assert_eq!(st, OK, "set {name} = {v}: {:?}", self.take_log());
    }
    fn get(&self, name: &str) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { fmi().fmi3GetFloat64(self.c, &vr(name), 1, &mut v, 1) },
            OK,
            "get {name}"
        );
        v
    }
    fn enter_init(&self, stop: Option<f64>) {
        let st =
            unsafe { fmi().fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, stop.is_some(), stop.unwrap_or(0.0)) };
        assert_eq!(st, OK);
    }
    fn init(&self) {
        self.enter_init(None);
        assert_eq!(unsafe { fmi().fmi3ExitInitializationMode(self.c) }, OK);
    }
    /// fmi3DoStep: (status, earlyReturn, lastSuccessfulTime).
    fn step(&self, t: f64, h: f64) -> (fmi3Status, bool, f64) {
        let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        let st = unsafe { fmi().fmi3DoStep(self.c, t, h, true, &mut ev, &mut term, &mut early, &mut last) };
        if st == OK {
            assert!(!ev && !term, "no event mode, never terminates");
        }
        (st, early, last)
    }
    fn outputs(&self) -> Vec<f64> {
        let vrs: Vec<u32> = OUTPUTS.iter().map(|o| vr(o.name)).collect();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { fmi().fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) },
            OK
        );
        v
    }
    fn take_log(&self) -> Vec<String> {
        std::mem::take(&mut *self.log.lock().unwrap())
    }
    /// Asserts `status` is fmi3Error and the instance's log has a line containing `needle`.
    fn expect_error(&self, status: fmi3Status, needle: &str) {
        assert_eq!(status, ERR, "expected fmi3Error for `{needle}`");
        let log = self.take_log();
        assert!(
            log.iter().any(|l| l.contains(needle)),
            "no log line containing `{needle}` in {log:?}"
        );
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi().fmi3FreeInstance(self.c) };
    }
}

/// Runs `p` over `times` through FMI 3.0; with `early`, also asks for early return and returns
/// the early-return times. Rows are those at the communication points.
fn run(p: &Params, times: &[f64], allowed: bool, param: bool) -> (Vec<f64>, Vec<Vec<f64>>) {
    let i = Inst::new("run", allowed);
    i.enter_init(Some(*times.last().unwrap()));
    let d = Params::default();
    for (k, info) in isolator_core::PARAMETERS.iter().enumerate() {
        if p.get_index(k) != d.get_index(k) {
            i.set_param(info.name, p.get_index(k).unwrap());
        }
    }
    i.set_param("early_return_at_events", param as u8 as f64);
    assert_eq!(unsafe { fmi().fmi3ExitInitializationMode(i.c) }, OK);
    let row = |t: f64| std::iter::once(t).chain(i.outputs()).collect::<Vec<f64>>();
    let mut rows = vec![row(0.0)];
    let mut events = vec![];
    let mut t = times[0];
    for &t1 in &times[1..] {
        loop {
            let (st, early, last) = i.step(t, t1 - t);
            assert_eq!(st, OK, "step at {t}: {:?}", i.take_log());
            t = last;
            if !early {
                break;
            }
            assert!(last < t1, "early return at {last} past the communication point {t1}");
            events.push(last);
        }
        rows.push(row(t1));
    }
    (events, rows)
}

#[test]
fn all_75_functions_are_exported_and_the_44_of_fmi2_beside_them() {
    let dir = tempfile::tempdir().unwrap();
    let so = extract_so3(dir.path());
    let out = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .expect("nm");
    let syms = String::from_utf8_lossy(&out.stdout);
    // Each version's exports are exactly its list.
    for (prefix, list) in [
        ("fmi3", &friction_isolator::fmi3::EXPORTS[..]),
        ("fmi2", &friction_isolator::fmi2::EXPORTS[..]),
    ] {
        let exported: Vec<&str> = syms
            .lines()
            .filter_map(|l| l.split_whitespace().last())
            .filter(|s| s.starts_with(prefix))
            .collect();
        for f in list {
            assert!(exported.contains(f), "{f} is not exported");
        }
        assert_eq!(exported.len(), list.len(), "{exported:?}");
    }
    assert_eq!(
        (
            friction_isolator::fmi3::EXPORTS.len(),
            friction_isolator::fmi2::EXPORTS.len()
        ),
        (75, 44)
    );
    let ver = unsafe { std::ffi::CStr::from_ptr(fmi().fmi3GetVersion()) };
    assert_eq!(ver.to_str().unwrap(), "3.0");
}

#[test]
fn instantiate_checks_token_and_options_and_accepts_null_resources_and_logger() {
    let log: Log = Mutex::new(vec![]);
    let take = || std::mem::take(&mut *log.lock().unwrap());
    let bad = "{00000000-0000-0000-0000-000000000000}";
    let checks = || Instantiation::new("checks", Some(&log));
    assert!(Instantiation {
        token: Some(bad.into()),
        ..checks()
    }
    .create()
    .is_null());
    assert!(
        take().iter().any(|l| l.contains("does not match")),
        "token mismatch logged to the environment"
    );
    assert!(Instantiation::new("", Some(&log)).create().is_null());
    assert!(take().iter().any(|l| l.contains("instanceName")));
    let n = CString::new("checks").unwrap();
    let t = CString::new(instantiation_token()).unwrap();
    let env = &log as *const Log as fmi3InstanceEnvironment;
    unsafe {
        let f = fmi();
        assert!(Instantiation {
            token: None,
            ..checks()
        }
        .create()
        .is_null());
        assert!(take().iter().any(|l| l.contains("instantiationToken is NULL")));
        assert!(Instantiation {
            event_mode_used: true,
            ..checks()
        }
        .create()
        .is_null());
        assert!(take().iter().any(|l| l.contains("eventModeUsed")));
        let me = Instantiation {
            model_exchange: true,
            ..checks()
        }
        .create();
        assert!(!me.is_null(), "Model Exchange is provided");
        f.fmi3FreeInstance(me);
        let se = f.fmi3InstantiateScheduledExecution(
            n.as_ptr(),
            t.as_ptr(),
            std::ptr::null(),
            false,
            false,
            env,
            Some(logger),
            None,
            None,
            None,
        );
        assert!(se.is_null());
        assert!(take().iter().any(|l| l.contains("ScheduledExecution")));
        // No logger at all: works, and misuse is still an error.
        let quiet = Instantiation {
            logging_on: true,
            ..Instantiation::new("checks", None)
        }
        .create();
        assert!(!quiet.is_null());
        assert_eq!(f.fmi3ExitInitializationMode(quiet), ERR);
        f.fmi3FreeInstance(quiet);
        // NULL instance pointers never crash.
        let (mut a, mut b, mut e, mut l) = (false, false, false, 0.0);
        assert_eq!(
            f.fmi3DoStep(std::ptr::null_mut(), 0.0, 0.1, true, &mut a, &mut b, &mut e, &mut l),
            ERR
        );
        assert_eq!(
            f.fmi3GetFloat64(std::ptr::null_mut(), std::ptr::null(), 1, std::ptr::null_mut(), 1),
            ERR
        );
        f.fmi3FreeInstance(std::ptr::null_mut());
    }
    // NULL and a missing directory both work as the resource path.
    for r in [None, Some("/does/not/exist/")] {
        let i = Inst::with_resources("res", r, false);
        i.init();
        assert_eq!(i.step(0.0, 0.01).0, OK);
    }
}

#[test]
fn every_misuse_is_an_error_with_a_log_message() {
    let f = fmi();
    let i = Inst::new("misuse", true);
    let mut x = 0.0;
    let mut b = false;
    unsafe {
        // Wrong state.
        i.expect_error(i.step(0.0, 0.1).0, "illegal call sequence");
        i.expect_error(f.fmi3ExitInitializationMode(i.c), "illegal call sequence");
        i.expect_error(f.fmi3Terminate(i.c), "illegal call sequence");
        i.expect_error(f.fmi3GetFloat64(i.c, &vr("x1"), 1, &mut x, 1), "illegal call sequence");
        // Bad values and types before initialization.
        i.expect_error(i.set("m1", 0.0), "m1");
        i.expect_error(i.set("m1", f64::NAN), "finite");
        i.expect_error(i.set("x1", 1.0), "output");
        i.expect_error(i.set("time", 1.0), "independent");
        i.expect_error(i.set("first_natural_period", 1.0), "calculated parameter");
        i.expect_error(f.fmi3SetFloat64(i.c, &999, 1, &1.0, 1), "unknown value reference 999");
        i.expect_error(f.fmi3SetFloat64(i.c, std::ptr::null(), 1, &1.0, 1), "NULL");
        i.expect_error(f.fmi3SetFloat64(i.c, &vr("m1"), 1, &1.0, 2), "nValues");
        i.expect_error(f.fmi3SetInt32(i.c, &vr("m1"), 1, &1, 1), "Float64");
        i.expect_error(f.fmi3SetInt32(i.c, &vr("configuration"), 1, &3, 1), "configuration");
        i.expect_error(f.fmi3SetFloat64(i.c, &vr("configuration"), 1, &1.0, 1), "Int32");
        i.expect_error(f.fmi3SetBoolean(i.c, &vr("m1"), 1, &true, 1), "Float64");
        i.expect_error(
            f.fmi3SetFloat64(i.c, &vr("early_return_at_events"), 1, &1.0, 1),
            "Boolean",
        );
        i.expect_error(f.fmi3SetFloat32(i.c, &vr("m1"), 1, &1.0, 1), "no Float32 variables");
        i.expect_error(f.fmi3SetUInt64(i.c, &vr("m1"), 1, &1, 1), "no UInt64 variables");
        let bad_cat = CString::new("logNothing").unwrap();
        i.expect_error(f.fmi3SetDebugLogging(i.c, true, 1, &bad_cat.as_ptr()), "logNothing");
        // All or nothing.
        let vrs = [vr("k2"), vr("m1")];
        i.expect_error(f.fmi3SetFloat64(i.c, vrs.as_ptr(), 2, [4.0, -1.0].as_ptr(), 2), "m1");
        // Stop time before start time.
        i.expect_error(
            f.fmi3EnterInitializationMode(i.c, false, 0.0, 1.0, true, 0.5),
            "stopTime",
        );
        i.enter_init(Some(1.0));
        assert_eq!(i.get("k2"), 2.5);
        assert_eq!(f.fmi3SetBoolean(i.c, &vr("early_return_at_events"), 1, &true, 1), OK);
        // A combination only checked when initialization ends.
        assert_eq!(i.set("k1", 0.0), OK);
        assert_eq!(i.set("k2", 0.0), OK);
        i.expect_error(f.fmi3ExitInitializationMode(i.c), "pulse_duration");
        assert_eq!(i.set("k1", 1.0), OK);
        assert_eq!(i.set("k2", 2.5), OK);
        assert_eq!(f.fmi3ExitInitializationMode(i.c), OK);
        // After initialization: fixed parameters refused, the physical ones tunable.
        i.expect_error(i.set("pulse_amplitude", 2.0), "fixed");
        assert_eq!(i.set("m1", 1.0), OK);
        i.expect_error(
            f.fmi3SetBoolean(i.c, &vr("early_return_at_events"), 1, &false, 1),
            "fixed",
        );
        assert_eq!(f.fmi3GetBoolean(i.c, &vr("early_return_at_events"), 1, &mut b, 1), OK);
        assert!(b);
        assert_eq!(i.set("F", 2.0), OK);
        i.expect_error(i.set("F", -1.0), "F");
        // Steps: non-positive, NaN, wrong communication point, past the stop time, NULL results.
        i.expect_error(i.step(0.0, 0.0).0, "communicationStepSize");
        i.expect_error(i.step(0.0, -0.1).0, "communicationStepSize");
        i.expect_error(i.step(0.0, f64::NAN).0, "communicationStepSize");
        i.expect_error(i.step(0.5, 0.1).0, "currentCommunicationPoint = 0.5");
        i.expect_error(i.step(0.0, 1.5).0, "past the stop time 1");
        let (mut a, mut c, mut e, mut l) = (false, false, false, 0.0);
        i.expect_error(
            f.fmi3DoStep(i.c, 0.0, 0.1, true, &mut a, &mut c, std::ptr::null_mut(), &mut l),
            "earlyReturn is NULL",
        );
        i.expect_error(
            f.fmi3DoStep(i.c, 0.0, 0.1, true, &mut a, &mut c, &mut e, std::ptr::null_mut()),
            "lastSuccessfulTime is NULL",
        );
        let mut t = 0.0;
        while t < 1.0 - 1e-12 {
            let (st, _, last) = i.step(t, 1.0 - t);
            assert_eq!(st, OK);
            t = last;
        }
        assert!((i.get("time") - 1.0).abs() < 1e-12);
        i.expect_error(i.step(1.0, 0.01).0, "past the stop time");
        // Functions that do not apply.
        i.expect_error(
            f.fmi3EnterEventMode(i.c),
            "a Model Exchange function; this instance is a co-simulation one",
        );
        i.expect_error(f.fmi3EnterStepMode(i.c), "hasEventMode is false");
        i.expect_error(f.fmi3EnterConfigurationMode(i.c), "structural");
        i.expect_error(f.fmi3GetClock(i.c, &vr("x1"), 1, &mut b), "no clocks");
        i.expect_error(
            f.fmi3GetContinuousStates(i.c, &mut x, 1),
            "a Model Exchange function; this instance is a co-simulation one",
        );
        i.expect_error(
            f.fmi3GetOutputDerivatives(i.c, &vr("x1"), 1, &1, &mut x, 1),
            "maxOutputDerivativeOrder",
        );
        let mut n = 0usize;
        i.expect_error(
            f.fmi3GetNumberOfVariableDependencies(i.c, vr("x1"), &mut n),
            "not supported",
        );
        assert_eq!(f.fmi3Terminate(i.c), OK);
        i.expect_error(i.step(1.0, 0.01).0, "illegal call sequence");
        // Reset: back to instantiated with defaults.
        assert_eq!(f.fmi3Reset(i.c), OK);
        i.expect_error(i.step(0.0, 0.01).0, "illegal call sequence");
        i.init();
        assert_eq!(i.get("F"), Params::default().F);
        assert_eq!(i.get("x1"), 0.0);
        assert_eq!(f.fmi3GetBoolean(i.c, &vr("early_return_at_events"), 1, &mut b, 1), OK);
        assert!(!b, "reset restores the default");
    }
}

#[test]
fn fmu_state_round_trips_are_bit_identical() {
    let f = fmi();
    let i = Inst::new("states", false);
    i.init();
    let h = 0.013;
    let mut t = 0.0;
    for _ in 0..200 {
        assert_eq!(i.step(t, h).0, OK);
        t += h;
    }
    let mut s: fmi3FMUState = std::ptr::null_mut();
    unsafe {
        assert_eq!(f.fmi3GetFMUState(i.c, &mut s), OK);
        let run = |inst: &Inst, t0: f64| {
            let mut t = t0;
            let mut rows = vec![];
            for _ in 0..300 {
                assert_eq!(inst.step(t, h).0, OK);
                t += h;
                rows.push(inst.outputs());
            }
            rows
        };
        let a = run(&i, t);
        assert_eq!(f.fmi3SetFMUState(i.c, s), OK);
        let b = run(&i, t);
        assert_eq!(a, b, "restore + step is bit-identical");
        let mut size = 0;
        assert_eq!(f.fmi3SerializedFMUStateSize(i.c, s, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(f.fmi3SerializeFMUState(i.c, s, bytes.as_mut_ptr(), size), OK);
        i.expect_error(f.fmi3SerializeFMUState(i.c, s, bytes.as_mut_ptr(), size - 1), "needs");
        let j = Inst::new("states2", false);
        j.init();
        let mut s2: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(f.fmi3DeserializeFMUState(j.c, bytes.as_ptr(), size, &mut s2), OK);
        assert_eq!(f.fmi3SetFMUState(j.c, s2), OK);
        assert_eq!(a, run(&j, t), "deserialized in another instance: bit-identical");
        // Garbage, truncated, corrupted, longer bytes, and a state of the FMI 2.0 interface.
        let fmi2_bytes = {
            let mut k = friction_isolator::instance::Instance::new(
                "k".into(),
                Box::new(|_, _, _| {}),
                friction_isolator::instance::Version::Fmi2,
                friction_isolator::instance::Interface::CoSimulation,
            );
            k.enter_initialization().unwrap();
            k.exit_initialization().unwrap();
            friction_isolator::instance::serialize(&k.save(), &friction_isolator::model_description::guid()).unwrap()
        };
        let mut junk: fmi3FMUState = std::ptr::null_mut();
        for (what, b, needle) in [
            ("truncated", bytes[..size / 2].to_vec(), "rejected"),
            ("empty", vec![], "rejected"),
            ("garbage", (0..size).map(|k| (k * 7 % 251) as u8).collect(), "rejected"),
            (
                "one bit flipped",
                {
                    let mut x = bytes.clone();
                    x[size / 2] ^= 4;
                    x
                },
                "rejected",
            ),
            (
                "longer",
                {
                    let mut x = bytes.clone();
                    x.push(0);
                    x
                },
                "rejected",
            ),
            ("FMI 2.0 state", fmi2_bytes, "token"),
        ] {
            let st = f.fmi3DeserializeFMUState(j.c, b.as_ptr(), b.len(), &mut junk);
            j.expect_error(st, needle);
            assert!(junk.is_null(), "{what}");
        }
        j.expect_error(f.fmi3SetFMUState(j.c, s), "not made by this instance");
        assert_eq!(f.fmi3FreeFMUState(i.c, &mut s), OK);
        assert!(s.is_null());
        assert_eq!(f.fmi3FreeFMUState(j.c, &mut s2), OK);
        j.expect_error(f.fmi3SetFMUState(j.c, s2), "NULL");
        j.expect_error(f.fmi3GetFMUState(j.c, std::ptr::null_mut()), "NULL");
    }
}

/// The FMI 2.0 interface of the library inside the FMI 2.0 FMU, for the comparison.
fn fmi2_rows(p: &Params, times: &[f64]) -> Vec<Vec<f64>> {
    use fmi_sys::fmi2::*;
    static LIB: OnceLock<(tempfile::TempDir, Fmi2Binding)> = OnceLock::new();
    let lib = &LIB
        .get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let so = extract_so(dir.path());
            (dir, unsafe { Fmi2Binding::new(&so) }.unwrap())
        })
        .1;
    let cb = fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let n = CString::new("fmi2").unwrap();
    let g = CString::new(friction_isolator::model_description::guid()).unwrap();
    let vrs: Vec<u32> = OUTPUTS.iter().map(|o| vr(o.name)).collect();
    unsafe {
        let c = lib.fmi2Instantiate(
            n.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(lib.fmi2EnterInitializationMode(c), 0);
        let d = Params::default();
        for (k, info) in isolator_core::PARAMETERS.iter().enumerate() {
            let v = p.get_index(k).unwrap();
            if Some(v) != d.get_index(k) {
                let var = by_name(info.name).unwrap();
                let st = match var.ty {
                    friction_isolator::variables::Type::Integer(_) => lib.fmi2SetInteger(c, &var.vr, 1, &(v as i32)),
                    _ => lib.fmi2SetReal(c, &var.vr, 1, &v),
                };
                assert_eq!(st, 0);
            }
        }
        assert_eq!(lib.fmi2ExitInitializationMode(c), 0);
        let mut out = vec![0.0; vrs.len()];
        let mut rows = vec![];
        lib.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
        rows.push(std::iter::once(0.0).chain(out.iter().copied()).collect());
        for w in times.windows(2) {
            assert_eq!(lib.fmi2DoStep(c, w[0], w[1] - w[0], 1), 0);
            lib.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
            rows.push(std::iter::once(w[1]).chain(out.iter().copied()).collect());
        }
        lib.fmi2FreeInstance(c);
        rows
    }
}

#[test]
fn paper_cases_equal_fmi2_and_native_and_early_return_finds_every_transition() {
    let mut worst = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut n_events = 0;
    let mut at_points = 0;
    for c in host_tests::cases() {
        let p = c.params();
        let times = grid(c.stop_time, c.output_interval);
        let native_rows = native(&p, &times, |_, _| (0.0, 0.0));
        let fmi2 = fmi2_rows(&p, &times);
        // Without early return (not allowed, or allowed but not asked for): no early return.
        for (allowed, param) in [(false, false), (false, true), (true, false)] {
            let (ev, rows) = run(&p, &times, allowed, param);
            assert!(ev.is_empty(), "{}: early return without being asked", c.id);
            let (dn, d2) = (max_rel_diff(&rows, &native_rows), max_rel_diff(&rows, &fmi2));
            assert!(dn <= TOL && d2 <= TOL, "{}: vs native {dn:e}, vs FMI 2.0 {d2:e}", c.id);
            worst.0 = worst.0.max(dn);
            worst.1 = worst.1.max(d2);
        }
        // Early return: every transition, at the native time; the rows still agree.
        let (ev, rows) = run(&p, &times, true, true);
        let (native_ev, native_early_rows) = native_events(&p, &times);
        // Every transition inside a step is an early return at the native time; the others fall
        // on communication points (the importer is there anyway).
        let inside: Vec<f64> = native_ev.iter().filter(|e| e.1).map(|e| e.0).collect();
        assert_eq!(ev.len(), inside.len(), "{}: {ev:?} vs native {native_ev:?}", c.id);
        for (a, b) in ev.iter().zip(&inside) {
            assert!((a - b).abs() <= EVENT_TOL, "{}: event at {a} vs native {b}", c.id);
            worst.2 = worst.2.max((a - b).abs());
        }
        for (t, _) in native_ev.iter().filter(|e| !e.1) {
            assert!(
                times.iter().any(|x| (x - t).abs() <= EVENT_TOL),
                "{}: transition at {t} neither an early return nor at a communication point",
                c.id
            );
        }
        let last = rows.last().unwrap();
        let events_out = OUTPUTS.iter().position(|o| o.name == "events").unwrap() + 1;
        // A breakaway at t = 0 is decided at initialization, before any step.
        let at_start = rows[0][events_out];
        assert_eq!(
            native_ev.len() as f64 + at_start,
            last[events_out],
            "{}: every transition seen",
            c.id
        );
        at_points += native_ev.len() - inside.len() + at_start as usize;
        // The same rows as the core stepped to the same early-return points.
        let de = max_rel_diff(&rows, &native_early_rows);
        assert!(
            de <= TOL,
            "{}: early-return rows differ from the native early-return loop by {de:e}",
            c.id
        );
        // And as the core stepped straight through (a step that ends within rounding of T_p
        // after an early return ends the pulse too, so even a_base agrees there).
        let dp = max_rel_diff(&rows, &native_rows);
        assert!(dp <= TOL, "{}: early-return rows differ from native by {dp:e}", c.id);
        worst.3 = worst.3.max(de).max(dp);
        n_events += ev.len();
        eprintln!("fmi3 {:<18} {} early returns", c.id, ev.len());
    }
    eprintln!(
        "fmi3 paper cases: max rel diff vs native {:.2e}, vs FMI 2.0 {:.2e}; {n_events} early returns \
         ({at_points} more transitions on communication points), max |event time - native| {:.2e} s; \
         early-return rows vs native {:.2e}",
        worst.0, worst.1, worst.2, worst.3
    );
}

impl harness::Instance for Inst {
    fn create(name: &str, early_return: bool) -> Self {
        Inst::new(name, early_return)
    }
    fn enter_initialization(&self) {
        self.enter_init(None);
    }
    fn exit_initialization(&self) {
        assert_eq!(unsafe { fmi().fmi3ExitInitializationMode(self.c) }, OK);
    }
    fn set(&self, name: &str, value: f64) -> bool {
        Inst::set(self, name, value) == OK
    }
    fn get(&self, name: &str) -> f64 {
        Inst::get(self, name)
    }
    fn step(&self, t: f64, h: f64) -> bool {
        Inst::step(self, t, h).0 == OK
    }
    fn log_category(&self, category: &str) {
        let cat = CString::new(category).unwrap();
        unsafe { assert_eq!(fmi().fmi3SetDebugLogging(self.c, true, 1, &cat.as_ptr()), OK) };
    }
    fn take_log(&self) -> Vec<String> {
        Inst::take_log(self)
    }
}

#[test]
fn hundred_instances_and_eight_threads() {
    harness::hundred_instances_and_eight_threads::<Inst>();
}

#[test]
fn costly_steps_are_refused_naming_the_work() {
    harness::costly_steps_are_refused_naming_the_work::<Inst>();
}

/// The category reaches the importer's instanceEnvironment as the message's category too.
#[test]
fn debug_logging_is_per_category_and_reaches_the_environment() {
    let log = harness::debug_logging_is_per_category::<Inst>();
    assert!(log.iter().all(|l| l.starts_with("[logEvents]")), "{log:?}");
}

#[test]
fn packaged_model_description_is_the_generated_one() {
    harness::packaged_model_description_is(
        &fmu3(),
        &friction_isolator::model_description::fmi3_model_description(),
        &format!("instantiationToken=\"{}\"", instantiation_token()),
        &[
            "binaries/x86_64-linux/friction_isolator.so",
            "documentation/index.html",
            "extra/org.fmi-standard.fmi-ls-ref/FrictionIsolator_ref.csv",
            "extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml",
        ],
    );
    assert!(friction_isolator::model_description::fmi3_model_description().contains("fmiVersion=\"3.0\""));
}

/// fmi3UpdateDiscreteStates: (status, discreteStatesNeedUpdate, terminateSimulation,
/// valuesOfContinuousStatesChanged, the next time event if defined).
fn update_discrete_states(c: fmi3Instance) -> (fmi3Status, bool, bool, bool, Option<f64>) {
    let (mut need, mut term, mut nominals, mut values, mut defined, mut next) = (true, true, true, true, false, 0.0);
    let st = unsafe {
        fmi().fmi3UpdateDiscreteStates(
            c,
            &mut need,
            &mut term,
            &mut nominals,
            &mut values,
            &mut defined,
            &mut next,
        )
    };
    (st, need, term, values, defined.then_some(next))
}

/// Model Exchange through the FMI 3.0 C API: the counts, the event iteration
/// (fmi3UpdateDiscreteStates with the pulse end as the next time event), continuous-time mode,
/// and the calls out of order or with wrong lengths or NULL, each an error naming it.
#[test]
fn model_exchange_calls_in_order_and_their_misuse() {
    use isolator_core::continuous::STATE_COUNT;
    let f = fmi();
    let i = Inst::model_exchange("me3");
    let (mut nx, mut nz) = (0, 0);
    let mut x = [0.0; STATE_COUNT];
    let mut dx = [0.0; STATE_COUNT];
    let (mut enter, mut stop) = (true, true);
    let tp = Params::default().effective_pulse_duration();
    unsafe {
        assert_eq!(f.fmi3GetNumberOfContinuousStates(i.c, &mut nx), OK);
        assert_eq!(f.fmi3GetNumberOfEventIndicators(i.c, &mut nz), OK);
        assert_eq!((nx, nz), (STATE_COUNT, 1));
        i.expect_error(f.fmi3GetNumberOfContinuousStates(i.c, std::ptr::null_mut()), "NULL");
        i.expect_error(f.fmi3EnterContinuousTimeMode(i.c), "illegal call sequence");
        i.init();
        i.expect_error(
            i.step(0.0, 0.1).0,
            "a co-simulation function; this instance is a Model Exchange one",
        );
        assert_eq!(update_discrete_states(i.c), (OK, false, false, false, Some(tp)));
        let (mut b, mut next) = (false, 0.0);
        i.expect_error(
            f.fmi3UpdateDiscreteStates(i.c, std::ptr::null_mut(), &mut b, &mut b, &mut b, &mut b, &mut next),
            "discreteStatesNeedUpdate is NULL",
        );
        assert_eq!(f.fmi3EnterContinuousTimeMode(i.c), OK);
        i.expect_error(update_discrete_states(i.c).0, "illegal call sequence");
        i.expect_error(
            f.fmi3GetContinuousStates(i.c, x.as_mut_ptr(), 2),
            "2 continuous states passed",
        );
        let h = 1e-3;
        for k in 1..=50 {
            assert_eq!(
                f.fmi3GetContinuousStateDerivatives(i.c, dx.as_mut_ptr(), STATE_COUNT),
                OK
            );
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += h * d;
            }
            assert_eq!(f.fmi3SetTime(i.c, k as f64 * h), OK);
            assert_eq!(f.fmi3SetContinuousStates(i.c, x.as_ptr(), STATE_COUNT), OK);
            assert_eq!(f.fmi3CompletedIntegratorStep(i.c, true, &mut enter, &mut stop), OK);
            assert!(!stop);
        }
        assert_eq!(i.get("w1"), x[2]);
        assert_eq!(i.get("time"), 50.0 * h);
        assert_eq!(f.fmi3EnterEventMode(i.c), OK);
        assert_eq!(update_discrete_states(i.c).0, OK);
        assert_eq!(f.fmi3EnterContinuousTimeMode(i.c), OK);
        assert_eq!(f.fmi3Terminate(i.c), OK);
    }
}

/// fmi3GetDirectionalDerivative against central finite differences of the state derivatives
/// and the outputs, through the C API alone (`fmu_common::jacobian`), stuck and sliding (external input, friction from
/// F_command); fmi3GetAdjointDerivative is its transpose bit for bit; then their misuse.
#[test]
fn directional_and_adjoint_derivatives_are_the_finite_differences_and_their_transpose() {
    use fmu_common::jacobian::{check_columns, unknowns_and_knowns, Access};
    use friction_isolator::variables::{Source, VARIABLES};
    let f = fmi();
    let (unknowns, knowns) = unknowns_and_knowns(VARIABLES.iter());
    let (nu, nk) = (unknowns.len(), knowns.len());
    let i = Inst::model_exchange("jacobian3");
    let get = |vrs: &[u32]| {
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { f.fmi3GetFloat64(i.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) },
            OK
        );
        v
    };
    // J by columns (directional, seed e_k) and by rows (adjoint, seed e_r): the two functions
    // have one signature, the seed's and the sensitivity's lengths swapped.
    type Partials = unsafe fn(
        &Fmi3Binding,
        fmi3Instance,
        *const u32,
        usize,
        *const u32,
        usize,
        *const f64,
        usize,
        *mut f64,
        usize,
    ) -> fmi3Status;
    let partials = |function: Partials, at: usize, (n_seed, n_out): (usize, usize)| {
        let seed: Vec<f64> = (0..n_seed).map(|j| (j == at) as u8 as f64).collect();
        let mut out = vec![f64::NAN; n_out];
        let s = unsafe {
            function(
                f,
                i.c,
                unknowns.as_ptr(),
                nu,
                knowns.as_ptr(),
                nk,
                seed.as_ptr(),
                n_seed,
                out.as_mut_ptr(),
                n_out,
            )
        };
        assert_eq!(s, OK);
        out
    };
    let directional = |k: usize| partials(Fmi3Binding::fmi3GetDirectionalDerivative, k, (nk, nu));
    let adjoint = |r: usize| partials(Fmi3Binding::fmi3GetAdjointDerivative, r, (nu, nk));
    let mut modes = Vec::new();
    unsafe {
        // The external input (excitation 0), the friction force from F_command.
        for (name, v) in [
            ("excitation", 0.0),
            ("friction_source", 1.0),
            ("F_command", 0.8),
            ("c1", 0.05),
        ] {
            i.set_param(name, v);
        }
        assert_eq!(i.set("a_in", 3.0), OK);
        i.init();
        assert_eq!(update_discrete_states(i.c).0, OK);
        assert_eq!(f.fmi3EnterContinuousTimeMode(i.c), OK);
        let (h, mut x, mut dx) = (1e-3, [0.0; 7], [0.0; 7]);
        let (mut enter, mut stop) = (false, false);
        for k in 1..=1500 {
            let t = k as f64 * h;
            assert_eq!(f.fmi3GetContinuousStateDerivatives(i.c, dx.as_mut_ptr(), 7), OK);
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += h * d;
            }
            assert_eq!(f.fmi3SetTime(i.c, t), OK);
            assert_eq!(i.set("a_in", 3.0 * (3.0 * t).cos()), OK);
            assert_eq!(f.fmi3SetContinuousStates(i.c, x.as_ptr(), 7), OK);
            assert_eq!(f.fmi3CompletedIntegratorStep(i.c, true, &mut enter, &mut stop), OK);
            if enter {
                assert_eq!(f.fmi3EnterEventMode(i.c), OK);
                assert_eq!(update_discrete_states(i.c).0, OK);
                assert_eq!(f.fmi3EnterContinuousTimeMode(i.c), OK);
                assert_eq!(f.fmi3GetContinuousStates(i.c, x.as_mut_ptr(), 7), OK);
            }
            if k % 50 != 0 {
                continue;
            }
            modes.push(i.get("stuck"));
            let set = |known: u32, v: f64| match VARIABLES[known as usize].source {
                Source::ContinuousState(state) => {
                    let mut y = x;
                    y[state] = v;
                    assert_eq!(f.fmi3SetContinuousStates(i.c, y.as_ptr(), 7), OK);
                }
                _ => assert_eq!(f.fmi3SetFloat64(i.c, &known, 1, &v, 1), OK),
            };
            let columns: Vec<Vec<f64>> = (0..nk).map(directional).collect();
            for r in 0..nu {
                let row: Vec<f64> = columns.iter().map(|c| c[r]).collect();
                assert_eq!(adjoint(r), row, "t = {t}: the adjoint's row {r} is the transpose");
            }
            let access = Access {
                unknowns: &|| get(&unknowns),
                set: &set,
            };
            check_columns(t, &unknowns, &knowns, &get(&knowns), &columns, access);
        }
        assert!(
            modes.contains(&0.0) && modes.contains(&1.0),
            "stuck and sliding: {modes:?}"
        );

        // Misuse: lengths that do not match, the wrong kinds of variable, NULL arrays.
        let (der_w1, w1, mut out) = (vr("der(w1)"), vr("w1"), [0.0; 2]);
        i.expect_error(
            f.fmi3GetDirectionalDerivative(i.c, &der_w1, 1, &w1, 1, [1.0; 2].as_ptr(), 2, out.as_mut_ptr(), 1),
            "2 seed and 1 sensitivity values passed, but the call needs 1 and 1",
        );
        i.expect_error(
            f.fmi3GetAdjointDerivative(i.c, &der_w1, 1, &w1, 1, &1.0, 1, out.as_mut_ptr(), 2),
            "1 seed and 2 sensitivity values passed, but the call needs 1 and 1",
        );
        i.expect_error(
            f.fmi3GetDirectionalDerivative(
                i.c,
                &vr("early_return_at_events"),
                1,
                &w1,
                1,
                &1.0,
                1,
                out.as_mut_ptr(),
                1,
            ),
            "unknown `early_return_at_events` (value reference",
        );
        i.expect_error(
            f.fmi3GetAdjointDerivative(i.c, &der_w1, 1, &vr("time"), 1, &1.0, 1, out.as_mut_ptr(), 1),
            "known `time` (value reference",
        );
        i.expect_error(
            f.fmi3GetDirectionalDerivative(i.c, std::ptr::null(), 1, &w1, 1, &1.0, 1, out.as_mut_ptr(), 1),
            "unknowns is NULL",
        );
    }
}
