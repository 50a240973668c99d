//! Drives the exported C functions of the FMU's shared library directly (loaded with the
//! `fmi-sys` bindgen binding): every misuse answered with fmi2Error and a log line, FMU state
//! round trips (bit-identical), serialize/deserialize, garbage bytes, a NULL resource location,
//! 100 instances, 8 threads. Needs `cargo xtask fmu` (or ISOLATOR_FMU).

mod fmu_common;

use fmi_sys::fmi2::*;
use friction_isolator::model_description::guid;
use friction_isolator::variables::by_name;
use isolator_core::Params;
use std::ffi::CString;
use std::sync::{Mutex, OnceLock};

/// Log lines by instance name (the importer side's logger; fmi-sys's C shim formats them).
struct Capture(Mutex<Vec<(String, String)>>);

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        self.0
            .lock()
            .unwrap()
            .push((r.target().to_string(), r.args().to_string()));
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture(Mutex::new(Vec::new()));

fn fmi() -> &'static Fmi2Binding {
    static LIB: OnceLock<(tempfile::TempDir, Fmi2Binding)> = OnceLock::new();
    &LIB.get_or_init(|| {
        let _ = log::set_logger(&CAPTURE);
        log::set_max_level(log::LevelFilter::Trace);
        let dir = tempfile::tempdir().unwrap();
        let so = fmu_common::extract_so(dir.path());
        // SAFETY: our FMU's library.
        let lib = unsafe { Fmi2Binding::new(&so) }.expect("cannot load friction_isolator.so");
        (dir, lib)
    })
    .1
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

/// Log lines of instance `name` since the last call.
fn take_log(name: &str) -> Vec<String> {
    let mut all = CAPTURE.0.lock().unwrap();
    let (mine, rest): (Vec<_>, Vec<_>) = all.drain(..).partition(|(n, _)| n == name);
    *all = rest;
    mine.into_iter().map(|(_, m)| m).collect()
}

fn vr(name: &str) -> u32 {
    by_name(name).unwrap().vr
}

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERR: fmi2Status = fmi2Status_fmi2Error;

struct Inst {
    c: fmi2Component,
    name: String,
    _cb: Box<fmi2CallbackFunctions>,
}

impl Inst {
    fn new(name: &str, resources: Option<&str>) -> Inst {
        Inst::of_type(name, resources, fmi2Type_fmi2CoSimulation)
    }
    fn of_type(name: &str, resources: Option<&str>, fmu_type: fmi2Type) -> Inst {
        let cb = Box::new(callbacks());
        let n = CString::new(name).unwrap();
        let g = CString::new(guid()).unwrap();
        let r = resources.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            fmi().fmi2Instantiate(
                n.as_ptr(),
                fmu_type,
                g.as_ptr(),
                r.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "instantiate {name}");
        Inst {
            c,
            name: name.into(),
            _cb: cb,
        }
    }
    fn set(&self, name: &str, v: f64) -> fmi2Status {
        unsafe { fmi().fmi2SetReal(self.c, &vr(name), 1, &v) }
    }
    /// Sets an enumeration (an fmi2Integer).
    fn set_option(&self, name: &str, v: i32) -> fmi2Status {
        unsafe { fmi().fmi2SetInteger(self.c, &vr(name), 1, &v) }
    }
    fn get(&self, name: &str) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { fmi().fmi2GetReal(self.c, &vr(name), 1, &mut v) },
            OK,
            "get {name}"
        );
        v
    }
    fn init(&self) {
        unsafe {
            assert_eq!(fmi().fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi().fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi().fmi2ExitInitializationMode(self.c), OK);
        }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi().fmi2DoStep(self.c, t, h, 1) }
    }
    fn outputs(&self) -> Vec<f64> {
        let vrs: Vec<u32> = isolator_core::OUTPUTS.iter().map(|o| vr(o.name)).collect();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { fmi().fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) },
            OK
        );
        v
    }
    /// Asserts `status` is fmi2Error and the log has a line containing `needle`.
    fn expect_error(&self, status: fmi2Status, needle: &str) {
        assert_eq!(status, ERR, "expected fmi2Error for `{needle}`");
        let log = take_log(&self.name);
        assert!(
            log.iter().any(|l| l.contains(needle)),
            "no log line containing `{needle}` in {log:?}"
        );
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi().fmi2FreeInstance(self.c) };
    }
}

#[test]
fn instantiate_checks_type_guid_callbacks_and_accepts_null_resources() {
    let f = fmi();
    let cb = callbacks();
    let n = CString::new("inst_checks").unwrap();
    let g = CString::new(guid()).unwrap();
    let bad = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    unsafe {
        let neither = f.fmi2Instantiate(n.as_ptr(), 7, g.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(neither.is_null());
        assert!(take_log("inst_checks")
            .iter()
            .any(|l| l.contains("fmuType = 7 is neither fmi2ModelExchange")));
        let wrong = f.fmi2Instantiate(
            n.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            bad.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(wrong.is_null());
        assert!(take_log("inst_checks").iter().any(|l| l.contains("does not match")));
        let nog = f.fmi2Instantiate(
            n.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            std::ptr::null(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(nog.is_null());
        let nocb = f.fmi2Instantiate(
            n.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(nocb.is_null());
        let noname = f.fmi2Instantiate(
            std::ptr::null(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(noname.is_null());
    }
    // NULL and a missing directory both work.
    for r in [None, Some("file:///does/not/exist")] {
        let i = Inst::new("inst_res", r);
        i.init();
        assert_eq!(i.step(0.0, 0.01), OK);
    }
    // NULL instance pointers never crash.
    unsafe {
        assert_eq!(f.fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 1), ERR);
        assert_eq!(
            f.fmi2GetReal(std::ptr::null_mut(), std::ptr::null(), 1, std::ptr::null_mut()),
            ERR
        );
        f.fmi2FreeInstance(std::ptr::null_mut());
        let ver = std::ffi::CStr::from_ptr(f.fmi2GetVersion());
        assert_eq!(ver.to_str().unwrap(), "2.0");
        assert_eq!(
            std::ffi::CStr::from_ptr(f.fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn every_misuse_is_an_error_with_a_log_line() {
    let f = fmi();
    let i = Inst::new("misuse", None);
    unsafe {
        // Wrong state.
        i.expect_error(i.step(0.0, 0.1), "illegal call sequence");
        i.expect_error(f.fmi2ExitInitializationMode(i.c), "illegal call sequence");
        i.expect_error(f.fmi2Terminate(i.c), "illegal call sequence");
        let mut x = 0.0;
        i.expect_error(f.fmi2GetReal(i.c, &vr("x1"), 1, &mut x), "illegal call sequence");
        // Bad values before initialization.
        i.expect_error(i.set("m1", 0.0), "m1");
        i.expect_error(i.set("m1", f64::NAN), "finite");
        i.expect_error(i.set("static_friction_ratio", 0.5), "static_friction_ratio");
        i.expect_error(i.set("x1", 1.0), "output");
        i.expect_error(i.set("first_natural_period", 1.0), "calculated parameter");
        i.expect_error(f.fmi2SetReal(i.c, &999, 1, &1.0), "unknown value reference 999");
        i.expect_error(f.fmi2SetReal(i.c, std::ptr::null(), 1, &1.0), "NULL");
        i.expect_error(f.fmi2SetReal(i.c, &vr("m1"), 1, std::ptr::null()), "NULL");
        i.expect_error(f.fmi2SetInteger(i.c, &vr("m1"), 1, &1), "Real");
        i.expect_error(f.fmi2SetInteger(i.c, &vr("configuration"), 1, &3), "configuration");
        i.expect_error(f.fmi2SetReal(i.c, &vr("configuration"), 1, &1.0), "Integer");
        i.expect_error(f.fmi2SetBoolean(i.c, &vr("m1"), 1, &1), "Boolean");
        let bad_cat = CString::new("logNothing").unwrap();
        i.expect_error(f.fmi2SetDebugLogging(i.c, 1, 1, &bad_cat.as_ptr()), "logNothing");
        // All or nothing: a bad value in a batch changes nothing.
        let vrs = [vr("k2"), vr("m1")];
        i.expect_error(f.fmi2SetReal(i.c, vrs.as_ptr(), 2, [4.0, -1.0].as_ptr()), "m1");
        assert_eq!(f.fmi2SetupExperiment(i.c, 0, 0.0, 0.0, 1, 1.0), OK);
        assert_eq!(f.fmi2EnterInitializationMode(i.c), OK);
        assert_eq!(i.get("k2"), 2.5);
        // A combination only checked when initialization ends.
        assert_eq!(i.set("k1", 0.0), OK);
        assert_eq!(i.set("k2", 0.0), OK);
        i.expect_error(f.fmi2ExitInitializationMode(i.c), "pulse_duration");
        assert_eq!(i.set("k1", 1.0), OK);
        assert_eq!(i.set("k2", 2.5), OK);
        assert_eq!(f.fmi2ExitInitializationMode(i.c), OK);
        // After initialization: fixed parameters refused, the physical ones tunable.
        i.expect_error(i.set("pulse_amplitude", 2.0), "fixed");
        assert_eq!(i.set("m1", 1.0), OK);
        assert_eq!(i.set("F", 2.0), OK);
        i.expect_error(i.set("F", -1.0), "F");
        // Steps: non-positive, NaN, wrong communication point, past the stop time.
        i.expect_error(i.step(0.0, 0.0), "communicationStepSize");
        i.expect_error(i.step(0.0, -0.1), "communicationStepSize");
        i.expect_error(i.step(0.0, f64::NAN), "communicationStepSize");
        i.expect_error(i.step(0.5, 0.1), "currentCommunicationPoint = 0.5");
        i.expect_error(i.step(0.0, 1.5), "past the stop time 1");
        assert_eq!(i.step(0.0, 0.5), OK);
        assert_eq!(
            i.step(0.5 + 1e-13, 0.5 - 1e-13),
            OK,
            "rounding of the time is tolerated"
        );
        i.expect_error(i.step(1.0, 0.01), "past the stop time");
        // Not applicable functions.
        i.expect_error(
            f.fmi2GetDerivatives(i.c, &mut x, 1),
            "a Model Exchange function; this instance is a co-simulation one",
        );
        i.expect_error(f.fmi2CancelStep(i.c), "not supported");
        let mut t = 0.0;
        assert_eq!(
            f.fmi2GetRealStatus(i.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            OK
        );
        assert!((t - 1.0).abs() < 1e-12);
        assert_eq!(f.fmi2Terminate(i.c), OK);
        i.expect_error(i.step(1.0, 0.01), "illegal call sequence");
        // Reset: back to instantiated with defaults.
        assert_eq!(f.fmi2Reset(i.c), OK);
        i.expect_error(i.step(0.0, 0.01), "illegal call sequence");
        i.init();
        assert_eq!(i.get("F"), Params::default().F);
        assert_eq!(i.get("x1"), 0.0);
    }
}

#[test]
fn fmu_state_round_trips_are_bit_identical() {
    let f = fmi();
    let i = Inst::new("states", None);
    i.init();
    let h = 0.013;
    let mut t = 0.0;
    for _ in 0..200 {
        assert_eq!(i.step(t, h), OK);
        t += h;
    }
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(f.fmi2GetFMUstate(i.c, &mut s), OK);
        let run = |t0: f64| {
            let mut t = t0;
            let mut rows = vec![];
            for _ in 0..300 {
                assert_eq!(i.step(t, h), OK);
                t += h;
                rows.push(i.outputs());
            }
            rows
        };
        let a = run(t);
        assert_eq!(f.fmi2SetFMUstate(i.c, s), OK);
        let b = run(t);
        assert_eq!(a, b, "restore + step is bit-identical");
        // Serialize, deserialize into a new state and into another instance.
        let mut size = 0;
        assert_eq!(f.fmi2SerializedFMUstateSize(i.c, s, &mut size), OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(f.fmi2SerializeFMUstate(i.c, s, bytes.as_mut_ptr(), size), OK);
        i.expect_error(f.fmi2SerializeFMUstate(i.c, s, bytes.as_mut_ptr(), size - 1), "needs");
        let j = Inst::new("states2", None);
        j.init();
        let mut s2: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(f.fmi2DeSerializeFMUstate(j.c, bytes.as_ptr(), size, &mut s2), OK);
        assert_eq!(f.fmi2SetFMUstate(j.c, s2), OK);
        let mut tj = t;
        let mut c = vec![];
        for _ in 0..300 {
            assert_eq!(j.step(tj, h), OK);
            tj += h;
            c.push(j.outputs());
        }
        assert_eq!(a, c, "deserialized in another instance: bit-identical");
        // Garbage, truncated, corrupted and foreign bytes are rejected.
        let mut junk: fmi2FMUstate = std::ptr::null_mut();
        for (what, b) in [
            ("truncated", bytes[..size / 2].to_vec()),
            ("empty", vec![]),
            ("garbage", (0..size).map(|k| (k * 7 % 251) as fmi2Byte).collect()),
            ("one bit flipped", {
                let mut x = bytes.clone();
                x[size / 2] ^= 4;
                x
            }),
            ("longer", {
                let mut x = bytes.clone();
                x.push(0);
                x
            }),
        ] {
            let st = f.fmi2DeSerializeFMUstate(j.c, b.as_ptr(), b.len(), &mut junk);
            j.expect_error(st, "serialized FMU state rejected");
            assert!(junk.is_null(), "{what}");
        }
        // A state of one instance is not accepted by another; a freed one not at all.
        j.expect_error(f.fmi2SetFMUstate(j.c, s), "not made by this instance");
        assert_eq!(f.fmi2FreeFMUstate(i.c, &mut s), OK);
        assert!(s.is_null());
        assert_eq!(f.fmi2FreeFMUstate(j.c, &mut s2), OK);
        j.expect_error(f.fmi2SetFMUstate(j.c, s2), "NULL");
        j.expect_error(f.fmi2GetFMUstate(j.c, std::ptr::null_mut()), "NULL");
    }
}

#[test]
fn dostep_is_exact_for_any_step() {
    // One instance steps 0.01, another irregular steps; they agree at the common points.
    let a = Inst::new("exact_a", None);
    let b = Inst::new("exact_b", None);
    a.init();
    b.init();
    let mut ta = 0.0;
    let mut tb = 0.0;
    let pattern: [f64; 3] = [0.003, 0.0041, 0.0029];
    for k in 1..=600 {
        let target = k as f64 * 0.01;
        assert_eq!(a.step(ta, target - ta), OK);
        ta = target;
        let mut p = 0;
        while target - tb > 1e-12 {
            let h = pattern[p % 3].min(target - tb);
            assert_eq!(b.step(tb, h), OK);
            tb += h;
            p += 1;
        }
        let (oa, ob) = (a.outputs(), b.outputs());
        for (x, y) in oa.iter().zip(&ob) {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "t = {target}: {x} vs {y}");
        }
    }
}

/// Regression (fmu_state fuzzer, F2 in fuzz/README.md): a doStep may take the core's 1e7
/// internal steps per call and no more, so the longest call is bounded (about 0.7 s); a
/// step beyond that is refused at once, with the bound in the message, never worked through.
#[test]
fn a_step_beyond_the_per_call_bound_is_refused_at_once() {
    let i = Inst::new("huge_step", None);
    i.init();
    // The first step sets the nominal step the internal ones divide: 0.01 s.
    assert_eq!(i.step(0.0, 0.01), OK);
    for dt in [1e6, 1e300, f64::MAX] {
        let t = std::time::Instant::now();
        i.expect_error(i.step(0.01, dt), "internal steps");
        assert!(
            t.elapsed().as_millis() < 100,
            "refusing dt = {dt} took {:?}",
            t.elapsed()
        );
    }
    assert_eq!(i.step(0.01, 0.01), OK, "the instance steps on after the refusals");
}

impl fmu_common::harness::Instance for Inst {
    fn create(name: &str, _early_return: bool) -> Self {
        Inst::new(name, None)
    }
    fn enter_initialization(&self) {
        unsafe {
            assert_eq!(fmi().fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi().fmi2EnterInitializationMode(self.c), OK);
        }
    }
    fn exit_initialization(&self) {
        unsafe { assert_eq!(fmi().fmi2ExitInitializationMode(self.c), OK) };
    }
    fn set(&self, name: &str, value: f64) -> bool {
        Inst::set(self, name, value) == OK
    }
    fn get(&self, name: &str) -> f64 {
        Inst::get(self, name)
    }
    fn step(&self, t: f64, h: f64) -> bool {
        Inst::step(self, t, h) == OK
    }
    fn log_category(&self, category: &str) {
        let cat = CString::new(category).unwrap();
        unsafe { assert_eq!(fmi().fmi2SetDebugLogging(self.c, 1, 1, &cat.as_ptr()), OK) };
    }
    fn take_log(&self) -> Vec<String> {
        take_log(&self.name)
    }
}

#[test]
fn hundred_instances_and_eight_threads() {
    fmu_common::harness::hundred_instances_and_eight_threads::<Inst>();
}

#[test]
fn costly_steps_are_refused_naming_the_work() {
    fmu_common::harness::costly_steps_are_refused_naming_the_work::<Inst>();
}

#[test]
fn debug_logging_is_per_category() {
    let _ = fmu_common::harness::debug_logging_is_per_category::<Inst>();
}

#[test]
fn packaged_model_description_is_the_generated_one() {
    fmu_common::harness::packaged_model_description_is(
        &fmu_common::fmu(),
        &friction_isolator::model_description::fmi2_model_description(),
        &format!("guid=\"{}\"", guid()),
        &[
            "documentation/index.html",
            "extra/org.fmi-standard.fmi-ls-ref/FrictionIsolator_ref.csv",
        ],
    );
}

/// Model Exchange through the C API as an importer drives it: initialization ends in event
/// mode, the event iteration, continuous-time mode, the time, states, derivatives and the
/// indicator; every call out of order, wrong length, NULL or non-finite state is an error
/// naming it that leaves the instance as it was; FMU states round-trip the continuous ones.
#[test]
fn model_exchange_calls_in_order_and_their_misuse() {
    use isolator_core::continuous::STATE_COUNT;
    let f = fmi();
    let i = Inst::of_type("me", None, fmi2Type_fmi2ModelExchange);
    let mut x = [0.0; STATE_COUNT];
    let mut dx = [0.0; STATE_COUNT];
    let mut z = [0.0; 1];
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 1,
        terminateSimulation: 1,
        nominalsOfContinuousStatesChanged: 1,
        valuesOfContinuousStatesChanged: 1,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let (mut enter, mut terminate) = (1, 1);
    unsafe {
        // Before initialization ends: no time, states or events.
        i.expect_error(f.fmi2SetTime(i.c, 0.0), "illegal call sequence");
        i.expect_error(f.fmi2NewDiscreteStates(i.c, &mut info), "illegal call sequence");
        assert_eq!(i.set("F", 0.4), OK);
        i.init();
        // Event mode: the initial event iteration; the pulse end is the next time event.
        i.expect_error(
            f.fmi2SetContinuousStates(i.c, x.as_ptr(), STATE_COUNT),
            "illegal call sequence",
        );
        i.expect_error(f.fmi2DoStep(i.c, 0.0, 0.1, 1), "a co-simulation function");
        i.expect_error(f.fmi2NewDiscreteStates(i.c, std::ptr::null_mut()), "NULL");
        assert_eq!(f.fmi2NewDiscreteStates(i.c, &mut info), OK);
        let tp = Params::default().effective_pulse_duration();
        assert_eq!(
            (
                info.newDiscreteStatesNeeded,
                info.terminateSimulation,
                info.nextEventTimeDefined,
                info.nextEventTime
            ),
            (0, 0, 1, tp)
        );
        assert_eq!(f.fmi2EnterContinuousTimeMode(i.c), OK);
        i.expect_error(f.fmi2NewDiscreteStates(i.c, &mut info), "illegal call sequence");
        // Continuous-time mode: lengths, NULL, non-finite states and times are refused.
        assert_eq!(f.fmi2GetContinuousStates(i.c, x.as_mut_ptr(), STATE_COUNT), OK);
        assert_eq!(x, [0.0; STATE_COUNT], "at rest at t = 0");
        i.expect_error(
            f.fmi2GetContinuousStates(i.c, x.as_mut_ptr(), 3),
            "3 continuous states passed, but the model has 7",
        );
        i.expect_error(f.fmi2GetDerivatives(i.c, std::ptr::null_mut(), STATE_COUNT), "NULL");
        i.expect_error(
            f.fmi2GetEventIndicators(i.c, z.as_mut_ptr(), 2),
            "2 event indicators passed, but the model has 1",
        );
        i.expect_error(f.fmi2SetTime(i.c, -1.0), "before the start time");
        i.expect_error(f.fmi2SetTime(i.c, f64::NAN), "time NaN");
        let mut bad = x;
        bad[2] = f64::NAN;
        i.expect_error(f.fmi2SetContinuousStates(i.c, bad.as_ptr(), STATE_COUNT), "refused");
        bad[2] = 1e13;
        i.expect_error(f.fmi2SetContinuousStates(i.c, bad.as_ptr(), STATE_COUNT), "within 1e12");
        assert_eq!(f.fmi2GetContinuousStates(i.c, x.as_mut_ptr(), STATE_COUNT), OK);
        assert_eq!(x, [0.0; STATE_COUNT], "nothing taken from a refused call");
        // The rates are the core's: a few Euler steps, and the outputs follow the states.
        let h = 1e-3;
        for k in 1..=100 {
            assert_eq!(f.fmi2GetDerivatives(i.c, dx.as_mut_ptr(), STATE_COUNT), OK);
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += h * d;
            }
            assert_eq!(f.fmi2SetTime(i.c, k as f64 * h), OK);
            assert_eq!(f.fmi2SetContinuousStates(i.c, x.as_ptr(), STATE_COUNT), OK);
            assert_eq!(f.fmi2GetEventIndicators(i.c, z.as_mut_ptr(), 1), OK);
            assert!(z[0].is_finite());
            assert_eq!(f.fmi2CompletedIntegratorStep(i.c, 1, &mut enter, &mut terminate), OK);
            assert_eq!(terminate, 0);
        }
        assert_eq!(i.get("z1"), x[0]);
        assert_eq!(i.get("x1"), x[0] + i.get("x_base"));
        assert_eq!(i.get("der(z1)"), x[2], "der(z1) = w1");
        i.expect_error(
            f.fmi2CompletedIntegratorStep(i.c, 1, std::ptr::null_mut(), &mut terminate),
            "NULL",
        );
        // An FMU state holds the continuous states and the mode.
        let mut saved: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(f.fmi2GetFMUstate(i.c, &mut saved), OK);
        let before = i.outputs();
        let moved = x.map(|v| v + 0.01);
        assert_eq!(f.fmi2SetContinuousStates(i.c, moved.as_ptr(), STATE_COUNT), OK);
        assert_ne!(i.outputs(), before);
        assert_eq!(f.fmi2SetFMUstate(i.c, saved), OK);
        assert_eq!(i.outputs(), before, "restored bit for bit");
        assert_eq!(f.fmi2FreeFMUstate(i.c, &mut saved), OK);
        // Events again, then the end.
        assert_eq!(f.fmi2EnterEventMode(i.c), OK);
        assert_eq!(f.fmi2NewDiscreteStates(i.c, &mut info), OK);
        assert_eq!(f.fmi2EnterContinuousTimeMode(i.c), OK);
        assert_eq!(f.fmi2Terminate(i.c), OK);
        i.expect_error(f.fmi2SetTime(i.c, 1.0), "illegal call sequence");
    }
}

/// fmi2GetDirectionalDerivative against central finite differences of fmi2GetDerivatives and
/// the outputs, through the C API alone (`fmu_common::jacobian`): every state derivative and
/// real output with respect to every state and both inputs, stuck and sliding (external input,
/// friction from F_command); then its misuse, and the same call on a co-simulation instance.
#[test]
fn directional_derivatives_are_the_finite_differences_of_the_rates_and_outputs() {
    use fmu_common::jacobian::{check_columns, unknowns_and_knowns, Access};
    use friction_isolator::model_description::fmi2_variables;
    use friction_isolator::variables::{Source, VARIABLES};
    let f = fmi();
    let (unknowns, knowns) = unknowns_and_knowns(fmi2_variables());
    assert_eq!(knowns.len(), 9, "7 states, a_in and F_command");
    let i = Inst::of_type("jacobian", None, fmi2Type_fmi2ModelExchange);
    let get = |vrs: &[u32]| {
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { f.fmi2GetReal(i.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) },
            OK
        );
        v
    };
    // The column of known `k`: J·e_k.
    let column = |k: usize| {
        let mut seed = vec![0.0; knowns.len()];
        seed[k] = 1.0;
        let mut out = vec![f64::NAN; unknowns.len()];
        let s = unsafe {
            f.fmi2GetDirectionalDerivative(
                i.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(s, OK);
        out
    };
    let mut modes = Vec::new();
    unsafe {
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, unknowns.as_ptr(), 1, knowns.as_ptr(), 1, &1.0, &mut 0.0),
            "illegal call sequence",
        );
        // The external input (excitation 0), the friction force from F_command.
        for (name, v) in [("excitation", 0), ("friction_source", 1)] {
            assert_eq!(i.set_option(name, v), OK, "{name}");
        }
        for (name, v) in [("F_command", 0.8), ("c1", 0.05), ("c2", 0.02)] {
            assert_eq!(i.set(name, v), OK, "{name}");
        }
        assert_eq!(i.set("a_in", 3.0), OK);
        i.init();
        let mut info = fmi2EventInfo::default();
        assert_eq!(f.fmi2NewDiscreteStates(i.c, &mut info), OK);
        assert_eq!(f.fmi2EnterContinuousTimeMode(i.c), OK);
        // Euler steps of a cosine input; at each 25th point the derivatives are checked.
        let (h, mut x, mut dx) = (1e-3, [0.0; 7], [0.0; 7]);
        let (mut enter, mut terminate) = (0, 0);
        for k in 1..=1500 {
            let t = k as f64 * h;
            assert_eq!(f.fmi2GetDerivatives(i.c, dx.as_mut_ptr(), 7), OK);
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += h * d;
            }
            assert_eq!(f.fmi2SetTime(i.c, t), OK);
            assert_eq!(i.set("a_in", 3.0 * (3.0 * t).cos()), OK);
            assert_eq!(f.fmi2SetContinuousStates(i.c, x.as_ptr(), 7), OK);
            assert_eq!(f.fmi2CompletedIntegratorStep(i.c, 1, &mut enter, &mut terminate), OK);
            if enter != 0 {
                assert_eq!(f.fmi2EnterEventMode(i.c), OK);
                assert_eq!(f.fmi2NewDiscreteStates(i.c, &mut info), OK);
                assert_eq!(f.fmi2EnterContinuousTimeMode(i.c), OK);
                assert_eq!(f.fmi2GetContinuousStates(i.c, x.as_mut_ptr(), 7), OK);
            }
            if k % 25 != 0 {
                continue;
            }
            modes.push(i.get("stuck"));
            let set = |known: u32, v: f64| match VARIABLES[known as usize].source {
                Source::ContinuousState(state) => {
                    let mut y = x;
                    y[state] = v;
                    assert_eq!(f.fmi2SetContinuousStates(i.c, y.as_ptr(), 7), OK);
                }
                _ => assert_eq!(f.fmi2SetReal(i.c, &known, 1, &v), OK),
            };
            let columns: Vec<Vec<f64>> = (0..knowns.len()).map(column).collect();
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

        // Misuse: the wrong kinds of variable, NULL arrays, a seed that is not finite.
        let (der_w1, w1, mut out) = (vr("der(w1)"), vr("w1"), 0.0);
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, &vr("m1"), 1, &w1, 1, &1.0, &mut out),
            "unknown `m1` (value reference",
        );
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, &der_w1, 1, &vr("x1"), 1, &1.0, &mut out),
            "known `x1` (value reference",
        );
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, &der_w1, 1, &w1, 1, std::ptr::null(), &mut out),
            "dvKnown is NULL",
        );
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, &der_w1, 1, &w1, 1, &1.0, std::ptr::null_mut()),
            "dvUnknown is NULL",
        );
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, &der_w1, 1, &w1, 1, &f64::NAN, &mut out),
            "seed[0] = NaN is not finite",
        );
        i.expect_error(
            f.fmi2GetDirectionalDerivative(i.c, &9999, 1, &w1, 1, &1.0, &mut out),
            "9999",
        );
    }
    // Co-simulation: the outputs' direct dependence on the inputs (a1 = a_in while stuck, in
    // configuration 1 with enough friction to hold).
    let cs = Inst::new("jacobian-cs", None);
    for (name, v) in [("configuration", 1), ("excitation", 0)] {
        assert_eq!(cs.set_option(name, v), OK, "{name}");
    }
    assert_eq!(cs.set("F", 50.0), OK);
    cs.init();
    let mut d = f64::NAN;
    let s = unsafe { f.fmi2GetDirectionalDerivative(cs.c, &vr("a1"), 1, &vr("a_in"), 1, &1.0, &mut d) };
    assert_eq!((s, d), (OK, 1.0), "a stuck mass moves with the base");
}
