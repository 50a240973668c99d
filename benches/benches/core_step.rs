//! Cost of the exact stepper: one event-free step, and one whole pulse (set-up included).

use criterion::{criterion_group, criterion_main, Criterion};
use isolator_core::{Params, Real, Simulator};
use std::hint::black_box;

fn params(configuration: f64) -> Params {
    let mut p = Params::default();
    p.set("configuration", configuration).unwrap();
    if configuration == 1.0 {
        p.set("F", 4.0).unwrap();
    }
    p
}

/// Steps measured per iteration of the per-step benchmark.
const STEPS: usize = 100;

/// A simulator parked in the free-vibration phase, sliding, with no transition in the next
/// [`STEPS`] steps (checked here: the first transitions fall at steps 1269 and 1271 (two-DOF),
/// 1238 (one-DOF), the next ones after 1700).
fn sliding<T: Real>(configuration: f64) -> Simulator<T> {
    let mut p = params(configuration);
    p.set("F", 0.5).unwrap();
    let tp = p.effective_pulse_duration();
    let mut sim = Simulator::<T>::new(&p, tp / 1000.0).unwrap();
    for _ in 0..1300 {
        sim.step().unwrap();
    }
    let mut probe = sim.clone();
    let before = probe.outputs().events;
    for _ in 0..STEPS {
        probe.step().unwrap();
    }
    assert_eq!(
        probe.outputs().events,
        before,
        "the parked stretch must be free of transitions"
    );
    sim
}

fn step<T: Real>(c: &mut Criterion, label: &str, configuration: f64) {
    c.bench_function(&format!("step/{label}"), |b| {
        b.iter_batched_ref(
            || sliding::<T>(configuration),
            |sim| {
                for _ in 0..STEPS {
                    sim.step().unwrap();
                }
                black_box(sim.outputs().x1)
            },
            criterion::BatchSize::SmallInput,
        )
    });
}

fn pulse<T: Real>(c: &mut Criterion, label: &str, configuration: f64) {
    let p = params(configuration);
    let tp = p.effective_pulse_duration();
    c.bench_function(&format!("pulse_1000_steps/{label}"), |b| {
        b.iter(|| {
            let mut sim = Simulator::<T>::new(black_box(&p), tp / 1000.0).unwrap();
            for _ in 0..1000 {
                sim.step().unwrap();
            }
            black_box(sim.outputs().peak_x1)
        })
    });
}

fn benches(c: &mut Criterion) {
    // Per-step figures are for 100 steps per iteration: divide by 100.
    step::<f64>(c, "2dof_f64_x100", 2.0);
    step::<f32>(c, "2dof_f32_x100", 2.0);
    step::<f64>(c, "1dof_f64_x100", 1.0);
    step::<f32>(c, "1dof_f32_x100", 1.0);
    pulse::<f64>(c, "2dof_f64", 2.0);
    pulse::<f32>(c, "2dof_f32", 2.0);
    pulse::<f64>(c, "1dof_f64", 1.0);
}

criterion_group!(core_benches, benches);
criterion_main!(core_benches);
