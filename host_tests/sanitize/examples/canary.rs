//! Two deliberate importer errors that `cargo xtask sanitize` expects its sanitizers to report
//! inside the FMU's own code: the proof, on every run, that the sanitizer sees into a library
//! loaded with dlopen (without it, clean runs would prove nothing).
//!
//! - `overflow` (AddressSanitizer): fmi2GetReal announces 2 value references in an array of 1,
//!   so the FMU reads past the importer's heap block.
//! - `race` (ThreadSanitizer): two threads set and get values of the same instance at once,
//!   which FMI forbids.
//!
//! Usage: canary PATH/friction_isolator.so overflow|race

use fmi_sys::fmi2::*;
use std::ffi::CString;

/// An instance pointer handed to another thread (the race is the point).
struct Shared(fmi2Component);
// SAFETY: none; the canary's race is intended.
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

fn main() {
    let usage = "usage: canary PATH/friction_isolator.so overflow|race";
    let so = std::env::args().nth(1).expect(usage);
    let what = std::env::args().nth(2).expect(usage);
    // SAFETY: our FMU's library, called in its calling sequence except for the one error.
    unsafe {
        let fmi: &'static Fmi2Binding =
            Box::leak(Box::new(Fmi2Binding::new(&so).expect("cannot load the FMU library")));
        let functions = fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let name = CString::new("canary").unwrap();
        let guid = CString::new(friction_isolator::model_description::guid()).unwrap();
        let c = fmi.fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &functions,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Status_fmi2OK);
        assert_eq!(fmi.fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        assert_eq!(fmi.fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
        match what.as_str() {
            "overflow" => {
                // A heap block on purpose: the allocator's redzone behind it is what ASan checks.
                #[allow(clippy::useless_vec)]
                let vr = vec![friction_isolator::variables::by_name("F").unwrap().vr];
                let mut values = [0.0; 2];
                fmi.fmi2GetReal(c, vr.as_ptr(), 2, values.as_mut_ptr());
            }
            "race" => {
                // Both threads alive and writing the instance all along (F is tunable, so
                // every set is accepted): ThreadSanitizer can miss a race with a thread that
                // has ended (its slot is reused), and two threads stepping from the same time
                // write only until the first refusal, which on a busy machine sometimes came
                // before the other thread had started.
                let shared = Shared(c);
                let start = std::sync::Barrier::new(2);
                let by_name = |n| friction_isolator::variables::by_name(n).unwrap().vr;
                let (f, x1) = ([by_name("F")], [by_name("x1")]);
                std::thread::scope(|s| {
                    for _ in 0..2 {
                        s.spawn(|| {
                            let c = &shared;
                            start.wait();
                            let mut value = [0.0];
                            for k in 0..2000 {
                                let force = [3.0 + (k % 2) as f64 * 0.1];
                                fmi.fmi2SetReal(c.0, f.as_ptr(), 1, force.as_ptr());
                                fmi.fmi2GetReal(c.0, x1.as_ptr(), 1, value.as_mut_ptr());
                            }
                        });
                    }
                });
            }
            _ => panic!("{usage}"),
        }
        fmi.fmi2FreeInstance(c);
    }
    eprintln!("canary: {what} done without a sanitizer report");
}
