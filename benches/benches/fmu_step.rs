//! Cost of one FMI 2.0 communication step through the FMU's C exports (fmi2DoStep + fmi2GetReal
//! of all 16 outputs) against the native core's step + outputs, one internal step per
//! communication step, sliding in the free-vibration phase (no transition nearby).
//! The same through the FMI 3.0 exports (fmi3DoStep + fmi3GetFloat64), which share the layer.
//! Each iteration is 100 round trips: divide the times by 100.

use criterion::{criterion_group, criterion_main, Criterion};
use fmi_sys::fmi2::*;
use friction_isolator::fmi2 as fmu;
use friction_isolator::model_description::guid;
use friction_isolator::variables::by_name;
use isolator_core::{Params, Simulator, OUTPUTS};
use std::ffi::CString;
use std::hint::black_box;

/// The friction force of every benched instance, native and FMU alike (N).
const F: f64 = 0.5;

/// Communication steps before the measured ones: past the pulse, into the free vibration.
const WARM_UP_STEPS: usize = 1200;

fn params() -> Params {
    let mut p = Params::default();
    p.set("F", F).unwrap();
    p
}

/// Communication step = the nominal step of the core bench: T_p / 1000.
fn step() -> f64 {
    params().effective_pulse_duration() / 1000.0
}

fn native(c: &mut Criterion) {
    let h = step();
    c.bench_function("round_trip_x100/native_advance_outputs", |b| {
        b.iter_batched_ref(
            || {
                let mut sim = Simulator::<f64>::new(&params(), h).unwrap();
                for _ in 0..WARM_UP_STEPS {
                    sim.advance(h, 0.0, 0.0).unwrap();
                }
                sim
            },
            |sim| {
                let mut out = [0.0; OUTPUTS.len()];
                for _ in 0..100 {
                    sim.advance(black_box(h), 0.0, 0.0).unwrap();
                    out = black_box(sim.outputs().to_array());
                }
                out
            },
            criterion::BatchSize::SmallInput,
        )
    });
}

struct Instance {
    c: fmi2Component,
    t: f64,
    _cb: Box<fmi2CallbackFunctions>,
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { fmu::fmi2FreeInstance(self.c) };
    }
}

fn instance(h: f64) -> Instance {
    let cb = Box::new(fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    });
    let name = CString::new("bench").unwrap();
    let g = CString::new(guid()).unwrap();
    unsafe {
        let c = fmu::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            &*cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmu::fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        assert_eq!(fmu::fmi2SetReal(c, &by_name("F").unwrap().vr, 1, &F), fmi2Status_fmi2OK);
        assert_eq!(fmu::fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
        let mut t = 0.0;
        for _ in 0..WARM_UP_STEPS {
            assert_eq!(fmu::fmi2DoStep(c, t, h, 1), fmi2Status_fmi2OK);
            t += h;
        }
        Instance { c, t, _cb: cb }
    }
}

fn fmi2(c: &mut Criterion) {
    let h = step();
    let vrs: Vec<u32> = OUTPUTS.iter().map(|o| by_name(o.name).unwrap().vr).collect();
    c.bench_function("round_trip_x100/fmi2DoStep_fmi2GetReal", |b| {
        b.iter_batched_ref(
            || instance(h),
            |i| {
                let mut out = [0.0; OUTPUTS.len()];
                for _ in 0..100 {
                    unsafe {
                        fmu::fmi2DoStep(i.c, i.t, black_box(h), 1);
                        fmu::fmi2GetReal(i.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
                    }
                    i.t += h;
                    black_box(&out);
                }
                out
            },
            criterion::BatchSize::SmallInput,
        )
    });
}

struct Instance3(fmi_sys::fmi3::fmi3Instance, f64);

impl Drop for Instance3 {
    fn drop(&mut self) {
        unsafe { friction_isolator::fmi3::fmi3FreeInstance(self.0) };
    }
}

fn instance3(h: f64) -> Instance3 {
    use friction_isolator::fmi3 as f3;
    let name = CString::new("bench3").unwrap();
    let t = CString::new(friction_isolator::model_description::instantiation_token()).unwrap();
    let ok = fmi_sys::fmi3::fmi3Status_fmi3OK;
    unsafe {
        let c = f3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            t.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(f3::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), ok);
        assert_eq!(f3::fmi3SetFloat64(c, &by_name("F").unwrap().vr, 1, &F, 1), ok);
        assert_eq!(f3::fmi3ExitInitializationMode(c), ok);
        let mut t = 0.0;
        let (mut a, mut b, mut e, mut l) = (false, false, false, 0.0);
        for _ in 0..WARM_UP_STEPS {
            assert_eq!(f3::fmi3DoStep(c, t, h, true, &mut a, &mut b, &mut e, &mut l), ok);
            t += h;
        }
        Instance3(c, t)
    }
}

fn fmi3(c: &mut Criterion) {
    use friction_isolator::fmi3 as f3;
    let h = step();
    let vrs: Vec<u32> = OUTPUTS.iter().map(|o| by_name(o.name).unwrap().vr).collect();
    c.bench_function("round_trip_x100/fmi3DoStep_fmi3GetFloat64", |b| {
        b.iter_batched_ref(
            || instance3(h),
            |i| {
                let mut out = [0.0; OUTPUTS.len()];
                let (mut a, mut b, mut e, mut l) = (false, false, false, 0.0);
                for _ in 0..100 {
                    unsafe {
                        f3::fmi3DoStep(i.0, i.1, black_box(h), true, &mut a, &mut b, &mut e, &mut l);
                        f3::fmi3GetFloat64(i.0, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len());
                    }
                    i.1 += h;
                    black_box(&out);
                }
                out
            },
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(fmu_benches, native, fmi2, fmi3);
criterion_main!(fmu_benches);
