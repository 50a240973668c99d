//! Soak: CYCLES instantiate–simulate–free cycles through the exported C functions of a built
//! `friction_isolator.so`, each cycle one FMI 2.0 and one FMI 3.0 instance (`cargo xtask
//! sanitize` runs a fixed count; `cargo xtask sanitize soak N` any other). A cycle touches every
//! path that allocates: instantiation, a parameter set, the pulse in 50 communication steps,
//! an FMU state got, serialized, deserialized, restored and freed, a refused call (its log
//! message), reset or terminate (alternately), free.
//!
//! valgrind (`fmu::memcheck`) proves two such cycles free every block; what it cannot see is
//! memory that stays reachable and grows (a registry, a cache, a log kept per process), nor
//! the allocator's own growth. So after a warm-up this checks, from inside the process:
//! - heap bytes in use (glibc `mallinfo2`: every arena plus mmapped blocks, the FMU's Rust
//!   allocations included, since its global allocator is malloc) are exactly those after the
//!   warm-up at the end of every cycle: any block kept per cycle shows, 0 bytes tolerance;
//! - resident memory (`/proc/self/statm`) stays within [`RSS_TOLERANCE_PAGES`] of its value
//!   after the warm-up.
//!
//! Usage: soak PATH/friction_isolator.so PATH3/friction_isolator.so CYCLES

use fmi_sys::fmi2::*;
use fmi_sys::fmi3::*;
use friction_isolator::model_description::{guid, instantiation_token};
use std::ffi::CString;
use std::time::Instant;

/// How far resident memory may move above its value after the warm-up, in pages. With a
/// constant heap (checked exactly) the resident set still moves by a few pages: glibc trims and
/// regrows the top of the heap, and the kernel counts a page once it is touched. 64 pages
/// (256 KiB of 4 KiB pages) is far above what that did here (10^6 cycles, Dec 2026 on the
/// project's machine: 3752 KiB after the warm-up and at the end, not one page of difference;
/// heap 82 320 B at every cycle's end; 0.83 ms of CPU per cycle) and far below what a leak the
/// heap check could miss would grow to.
const RSS_TOLERANCE_PAGES: usize = 64;

/// The communication steps of a cycle (the pulse and as long again after it).
const STEPS: usize = 50;

/// glibc's `struct mallinfo2` (glibc ≥ 2.33).
#[repr(C)]
#[derive(Default)]
struct Mallinfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

extern "C" {
    fn mallinfo2() -> Mallinfo2;
    fn sysconf(name: i32) -> i64;
}

/// The page size in KiB (`sysconf(_SC_PAGESIZE)`; `_SC_PAGESIZE` is 30 in glibc).
fn page_kib() -> usize {
    // SAFETY: a plain query.
    (unsafe { sysconf(30) } / 1024) as usize
}

/// Heap bytes in use: allocated chunks of every arena and mmapped blocks.
fn heap_in_use() -> usize {
    // SAFETY: a plain query of glibc's allocator.
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

/// Resident pages of this process (the second field of /proc/self/statm).
fn resident_pages() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    statm
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("statm's resident field")
}

/// The value reference of the variable `name` (the FMU's own table, as its XML declares it).
fn vr(name: &str) -> u32 {
    friction_isolator::variables::by_name(name)
        .unwrap_or_else(|| panic!("no variable `{name}`"))
        .vr
}

/// The importer's FMI 3.0 logger: counts the messages in the instanceEnvironment (a `usize`).
unsafe extern "C" fn count_log(
    env: fmi3InstanceEnvironment, _status: fmi3Status, _category: fmi3String, _message: fmi3String,
) {
    // SAFETY: the environment is the &mut usize passed at instantiation.
    unsafe { *(env as *mut usize) += 1 };
}

struct Fmus {
    fmi2: Fmi2Binding,
    fmi3: Fmi3Binding,
    name: CString,
    guid: CString,
    token: CString,
    functions: fmi2CallbackFunctions,
    /// FMI 3.0 log messages received.
    messages: usize,
    /// The communication step (s) and value references.
    h: f64,
    vr_f: u32,
    vr_peak: u32,
}

impl Fmus {
    /// One FMI 2.0 cycle; returns peak_x1.
    unsafe fn fmi2_cycle(&mut self, friction: f64, reset: bool) -> f64 {
        const OK: fmi2Status = fmi2Status_fmi2OK;
        let f = &self.fmi2;
        // SAFETY (whole body): every call follows the FMI 2.0 calling sequence.
        unsafe {
            let c = f.fmi2Instantiate(
                self.name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                self.guid.as_ptr(),
                std::ptr::null(),
                &self.functions,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(f.fmi2EnterInitializationMode(c), OK);
            assert_eq!(f.fmi2SetReal(c, &self.vr_f, 1, &friction), OK);
            assert_eq!(f.fmi2ExitInitializationMode(c), OK);
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            for k in 0..STEPS {
                assert_eq!(f.fmi2DoStep(c, k as f64 * self.h, self.h, 1), OK);
                if k == STEPS / 2 {
                    assert_eq!(f.fmi2GetFMUstate(c, &mut state), OK);
                }
            }
            let mut size = 0usize;
            assert_eq!(f.fmi2SerializedFMUstateSize(c, state, &mut size), OK);
            let mut bytes = vec![0 as fmi2Byte; size];
            assert_eq!(f.fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), OK);
            let mut copy: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(f.fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy), OK);
            assert_eq!(f.fmi2SetFMUstate(c, copy), OK);
            // A refused call: its message is formatted and logged.
            assert_eq!(f.fmi2DoStep(c, 0.0, self.h, 1), fmi2Status_fmi2Error);
            assert_eq!(f.fmi2FreeFMUstate(c, &mut state), OK);
            assert_eq!(f.fmi2FreeFMUstate(c, &mut copy), OK);
            let mut peak = 0.0;
            assert_eq!(f.fmi2GetReal(c, &self.vr_peak, 1, &mut peak), OK);
            // Half the cycles end in a reset, half in terminate: both are followed by free.
            assert_eq!(if reset { f.fmi2Reset(c) } else { f.fmi2Terminate(c) }, OK);
            f.fmi2FreeInstance(c);
            peak
        }
    }

    /// One FMI 3.0 cycle with early return at stick–slip transitions; returns peak_x1.
    unsafe fn fmi3_cycle(&mut self, friction: f64, reset: bool) -> f64 {
        const OK: fmi3Status = fmi3Status_fmi3OK;
        let f = &self.fmi3;
        // SAFETY (whole body): every call follows the FMI 3.0 calling sequence.
        unsafe {
            let c = f.fmi3InstantiateCoSimulation(
                self.name.as_ptr(),
                self.token.as_ptr(),
                std::ptr::null(),
                false,
                true,
                false,
                true,
                std::ptr::null(),
                0,
                &mut self.messages as *mut usize as fmi3InstanceEnvironment,
                Some(count_log),
                None,
            );
            assert!(!c.is_null());
            assert_eq!(f.fmi3SetBoolean(c, &vr("early_return_at_events"), 1, &true, 1), OK);
            assert_eq!(f.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), OK);
            assert_eq!(f.fmi3SetFloat64(c, &self.vr_f, 1, &friction, 1), OK);
            assert_eq!(f.fmi3ExitInitializationMode(c), OK);
            let mut state: fmi3FMUState = std::ptr::null_mut();
            let (mut t, mut k) = (0.0, 0);
            let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
            while k < STEPS {
                let next = (k + 1) as f64 * self.h;
                assert_eq!(
                    f.fmi3DoStep(c, t, next - t, true, &mut ev, &mut term, &mut early, &mut last),
                    OK
                );
                t = last;
                if !early {
                    k += 1;
                }
                if k == STEPS / 2 && state.is_null() {
                    assert_eq!(f.fmi3GetFMUState(c, &mut state), OK);
                }
            }
            let mut size = 0usize;
            assert_eq!(f.fmi3SerializedFMUStateSize(c, state, &mut size), OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(f.fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size), OK);
            let mut copy: fmi3FMUState = std::ptr::null_mut();
            assert_eq!(f.fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut copy), OK);
            assert_eq!(f.fmi3SetFMUState(c, copy), OK);
            // A refused call: its message reaches the logger.
            assert_eq!(f.fmi3EnterEventMode(c), fmi3Status_fmi3Error);
            assert_eq!(f.fmi3FreeFMUState(c, &mut state), OK);
            assert_eq!(f.fmi3FreeFMUState(c, &mut copy), OK);
            let mut peak = 0.0;
            assert_eq!(f.fmi3GetFloat64(c, &self.vr_peak, 1, &mut peak, 1), OK);
            assert_eq!(if reset { f.fmi3Reset(c) } else { f.fmi3Terminate(c) }, OK);
            f.fmi3FreeInstance(c);
            peak
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let usage = "usage: soak PATH/friction_isolator.so PATH3/friction_isolator.so CYCLES";
    let (so2, so3) = (args.next().expect(usage), args.next().expect(usage));
    let cycles: usize = args.next().and_then(|s| s.parse().ok()).expect(usage);
    // The allocator's and the loader's one-time growth (arenas, the libraries' TLS, the first
    // FMU states) happens in the first cycles; 1000 of them, or a tenth of a short run.
    let warmup = (cycles / 10).clamp(1, 1000);
    let pulse = isolator_core::Params::default().effective_pulse_duration();
    // SAFETY: both libraries are our FMU's.
    let mut fmus = unsafe {
        Fmus {
            fmi2: Fmi2Binding::new(&so2).expect("cannot load the FMI 2.0 library"),
            fmi3: Fmi3Binding::new(&so3).expect("cannot load the FMI 3.0 library"),
            name: CString::new("soak").unwrap(),
            guid: CString::new(guid()).unwrap(),
            token: CString::new(instantiation_token()).unwrap(),
            functions: fmi2CallbackFunctions {
                logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            },
            messages: 0,
            h: 2.0 * pulse / STEPS as f64,
            vr_f: vr("F"),
            vr_peak: vr("peak_x1"),
        }
    };
    let start = Instant::now();
    let (mut heap0, mut rss0, mut rss_max) = (0, 0, 0);
    // peak_x1 of the first cycle with each friction, per version: every later cycle must repeat
    // it bit for bit (a fresh instance owes nothing to the ones before it).
    let mut first: [Option<(f64, f64)>; 12] = [None; 12];
    for n in 0..cycles {
        // Frictions across stuck, stick–slip and sliding runs, so each path allocates.
        let friction = 0.5 * (n % 12) as f64;
        // SAFETY: see the cycles.
        let peaks = unsafe {
            (
                fmus.fmi2_cycle(friction, n % 2 == 0),
                fmus.fmi3_cycle(friction, n % 2 == 0),
            )
        };
        let seen = *first[n % 12].get_or_insert(peaks);
        assert_eq!(
            peaks, seen,
            "cycle {n}: (FMI 2.0, FMI 3.0) peak_x1 at F = {friction} differ from the first"
        );
        if n + 1 == warmup {
            (heap0, rss0) = (heap_in_use(), resident_pages());
            rss_max = rss0;
        } else if n + 1 > warmup {
            let heap = heap_in_use();
            assert_eq!(
                heap, heap0,
                "cycle {n}: {heap} heap bytes in use, {heap0} after the warm-up: the FMU keeps memory per cycle"
            );
            if n % 1000 == 0 || n + 1 == cycles {
                rss_max = rss_max.max(resident_pages());
                assert!(
                    rss_max <= rss0 + RSS_TOLERANCE_PAGES,
                    "cycle {n}: resident {rss_max} pages, {rss0} after the warm-up"
                );
            }
        }
    }
    let secs = start.elapsed().as_secs_f64();
    let rss_end = resident_pages();
    let kib = |pages: usize| pages * page_kib();
    assert!(fmus.messages >= cycles, "every FMI 3.0 cycle logs its refused call");
    println!(
        "soak: {cycles} cycles (FMI 2.0 + FMI 3.0 each, {STEPS} steps) in {secs:.1} s ({:.1} µs per cycle); \
         after {warmup} warm-up cycles: heap in use {heap0} B at every cycle's end, \
         resident {} KiB -> {} KiB (max {} KiB, tolerance {} KiB); peak_x1 {:.4} m to {:.4} m over F = 0 to 5.5 N",
        secs / cycles as f64 * 1e6,
        kib(rss0),
        kib(rss_end),
        kib(rss_max),
        kib(RSS_TOLERANCE_PAGES),
        first.iter().flatten().map(|p| p.0).fold(f64::INFINITY, f64::min),
        first.iter().flatten().map(|p| p.0).fold(0.0, f64::max),
    );
}
