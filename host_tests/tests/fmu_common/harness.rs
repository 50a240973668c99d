//! The C-API tests both FMI versions share, written once against [`Instance`]: each version's
//! test file implements it on its own instance type (the C calls stay there, under their
//! names) and runs these.

use std::path::Path;

/// One co-simulation instance of the FMU, driven through one FMI version's C API.
pub trait Instance: Sized {
    /// A new instance named `name`, logging to a log of its own; with `early_return`, one
    /// that may return early at transitions (FMI 3.0; FMI 2.0 has none and ignores it).
    fn create(name: &str, early_return: bool) -> Self;
    /// Into initialization mode (FMI 2.0: after fmi2SetupExperiment), and out of it.
    fn enter_initialization(&self);
    fn exit_initialization(&self);
    /// Sets and gets a Real / Float64 variable by name; the setter says whether it was OK.
    fn set(&self, name: &str, value: f64) -> bool;
    fn get(&self, name: &str) -> f64;
    /// One communication step from `t` (s) by `h` (s); says whether it was OK.
    fn step(&self, t: f64, h: f64) -> bool;
    /// Debug logging on for one category.
    fn log_category(&self, category: &str);
    /// The instance's log lines since the last call.
    fn take_log(&self) -> Vec<String>;
}

fn initialized<I: Instance>(name: &str, early_return: bool, friction: f64) -> I {
    let i = I::create(name, early_return);
    i.enter_initialization();
    assert!(i.set("F", friction), "{name}: set F");
    i.exit_initialization();
    i
}

/// 100 instances side by side, then 8 threads each with its own: every thread's result equals
/// the instance's with the same F (no shared state between instances).
pub fn hundred_instances_and_eight_threads<I: Instance>() {
    let friction = |k: usize| 0.03 * k as f64;
    let many: Vec<I> = (0..100)
        .map(|k| initialized(&format!("many{k}"), k % 2 == 0, friction(k)))
        .collect();
    for s in 0..100 {
        for i in &many {
            assert!(i.step(s as f64 * 0.05, 0.05));
        }
    }
    let peaks: Vec<f64> = many.iter().map(|i| i.get("peak_x1")).collect();
    drop(many);
    let threads: Vec<_> = (0..8)
        .map(|k| {
            std::thread::spawn(move || {
                let i: I = initialized(&format!("thread{k}"), true, friction(k * 10));
                for s in 0..100 {
                    assert!(i.step(s as f64 * 0.05, 0.05));
                }
                i.get("peak_x1")
            })
        })
        .collect();
    for (k, t) in threads.into_iter().enumerate() {
        assert_eq!(
            t.join().unwrap(),
            peaks[k * 10],
            "thread {k} equals instance {}",
            k * 10
        );
    }
}

/// With only `logEvents` on, the log holds the transitions (at most one line per event) and
/// nothing else; returns it.
pub fn debug_logging_is_per_category<I: Instance>() -> Vec<String> {
    let i = I::create("events_log", true);
    i.log_category("logEvents");
    i.enter_initialization();
    i.exit_initialization();
    for k in 0..700 {
        assert!(i.step(k as f64 * 0.01, 0.01));
    }
    let log = i.take_log();
    let events = log.iter().filter(|l| l.contains("stick-slip transition")).count();
    assert!(events > 0, "no logEvents line in {log:?}");
    assert!(
        log.iter().all(|l| l.contains("stick-slip")),
        "only logEvents is on: {log:?}"
    );
    let n = i.get("events") as usize;
    assert!(events <= n, "{events} log lines for {n} events");
    log
}

/// Issue 21's stiff set on the friction mass (m2 = 1e-9 kg, k2 = 1e12 N/m: ρ ≈ 3.2e10 1/s; the
/// single-DOF configuration is an integer, which [`Instance::set`] does not set) initializes,
/// then its first step is
/// refused at once naming the step, the parameters and the work, and so is a later step too
/// long for the work limit of a cheap set; the instance answers on after each.
pub fn costly_steps_are_refused_naming_the_work<I: Instance>() {
    let i = I::create("stiff", false);
    i.enter_initialization();
    for (name, value) in [("m2", 1e-9), ("k2", 1e12), ("pulse_duration", 1.0)] {
        assert!(i.set(name, value), "set {name}");
    }
    i.exit_initialization();
    assert!(!i.step(0.0, 0.1), "a step of 6.3e9 internal steps accepted");
    let log = i.take_log().join("\n");
    for part in [
        "communicationStepSize = 0.1 s",
        "too much work",
        "k1, k2, m1 and m2",
        "e9 internal steps",
    ] {
        assert!(log.contains(part), "`{part}` not in the log: {log}");
    }
    // A step the limit allows is taken.
    assert!(i.step(0.0, 1e-5), "{:?}", i.take_log());

    let i = initialized::<I>("long", false, 1.0);
    assert!(i.step(0.0, 0.01));
    // 1e9 s at the default set's internal step of about 0.05 s: 2e10 units > 1e7.
    assert!(!i.step(0.01, 1e9), "a step of 1e9 s accepted");
    let log = i.take_log().join("\n");
    assert!(log.contains("work limit") && log.contains("internal steps"), "{log}");
    assert!(i.step(0.01, 0.01), "the instance steps on after the refusal");
}

/// The FMU at `fmu` holds `generated` as its modelDescription.xml, with `identity` (the
/// guid or instantiationToken attribute) in it, and the `files`.
pub fn packaged_model_description_is(fmu: &Path, generated: &str, identity: &str, files: &[&str]) {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml).unwrap();
    assert_eq!(xml, generated);
    assert!(xml.contains(identity), "{identity} not in the packaged description");
    for name in files {
        assert!(zip.by_name(name).is_ok(), "{name} missing from {}", fmu.display());
    }
}
