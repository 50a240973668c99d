//! Target 4: parameter sets and inputs into the core. Any f64 for every parameter (through
//! `Params::set_index`, which checks each value, or written into the fields directly, which
//! only `configure` checks), any step, either scalar, then any sequence of the simulator's
//! calls (`retune` among them). Each configuration is a typed error or a simulator within the
//! work limit, and every output stays finite; a refused call changes nothing.

#![no_main]

use arbitrary::Arbitrary;
use isolator_core::{Params, Real, Simulator, StepError, Work, PARAMETERS};
use libfuzzer_sys::fuzz_target;

/// Work units per call (see `isolator_core::work`).
const LIMIT: f64 = 1e4;

/// Calls per input.
const CALLS: usize = 16;

#[derive(Arbitrary, Debug)]
enum Set {
    /// Each parameter through `set_index` (refused values leave it at its default).
    Checked(Vec<(u8, f64)>),
    /// Every field written directly: only `configure` validates them.
    Raw([f64; 15]),
}

#[derive(Arbitrary, Debug)]
enum Call {
    Step,
    StepInternal,
    Advance {
        dt: f64,
        a_start: f64,
        a_end: f64,
    },
    AdvanceUntilEvent {
        dt: f64,
        a_start: f64,
        a_end: f64,
    },
    SetFriction(f64),
    SetBaseAcceleration(f64),
    /// A state taken now, one component changed, set back.
    SetState {
        index: u8,
        value: f64,
    },
    Reset,
    /// The parameters now, one changed, taken during the run.
    Retune {
        index: u8,
        value: f64,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    set: Set,
    step: f64,
    single: bool,
    calls: Vec<Call>,
}

fn params(set: &Set) -> Params {
    let mut p = Params::default();
    match set {
        Set::Checked(values) => {
            for &(i, v) in values {
                let _ = p.set_index(i as usize % PARAMETERS.len(), v);
            }
        }
        Set::Raw(v) => {
            // The enumerations keep their valid default: the raw fields are the f64 ones.
            (p.m1, p.m2, p.k1, p.k2, p.c1, p.c2, p.F) = (v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
            (p.static_friction_ratio, p.smoothing, p.pulse_amplitude) = (v[7], v[8], v[9]);
            (p.pulse_duration, p.max_internal_step) = (v[10], v[11]);
            p.configuration = if v[12] > 0.0 {
                isolator_core::Configuration::SingleDof
            } else {
                p.configuration
            };
            p.excitation = if v[13] > 0.0 {
                isolator_core::Excitation::External
            } else {
                p.excitation
            };
            p.friction_law = if v[14] > 0.0 {
                isolator_core::FrictionLaw::Erf
            } else {
                p.friction_law
            };
        }
    }
    p
}

fn run<T: Real>(p: &Params, input: &Input) {
    let mut sim = Simulator::<T>::BLANK;
    if sim.configure_within(p, input.step, LIMIT).is_err() {
        return;
    }
    // Accepted: the work model agrees that a step is within the limit.
    let work = Work::of(p, input.step).expect("configure accepted what Work::of refuses");
    assert!(work.per_step() <= LIMIT, "{work}");
    check_outputs(&sim);
    for call in input.calls.iter().take(CALLS) {
        let before = sim.state();
        let refused = |r: Result<(), StepError>, sim: &Simulator<T>| {
            if r.is_err() {
                assert_eq!(sim.state(), before, "a refused call changed the state");
            }
        };
        match *call {
            Call::Step => refused(sim.step(), &sim),
            Call::StepInternal => refused(sim.step_internal(), &sim),
            Call::Advance { dt, a_start, a_end } => {
                let r = sim.advance(T::of(dt), T::of(a_start), T::of(a_end));
                refused(r, &sim);
            }
            Call::AdvanceUntilEvent { dt, a_start, a_end } => {
                let r = sim.advance_until_event(T::of(dt), T::of(a_start), T::of(a_end));
                if let Ok(a) = r {
                    assert!(a.advanced.is_finite() && a.advanced >= T::zero());
                }
                refused(r.map(drop), &sim);
            }
            Call::SetFriction(f) => {
                if sim.set_friction(f).is_err() {
                    assert_eq!(sim.state(), before);
                }
            }
            Call::SetBaseAcceleration(a) => refused(sim.set_base_acceleration(T::of(a)), &sim),
            Call::SetState { index, value } => {
                let mut s = sim.state();
                let n = s.x.len();
                s.x[index as usize % n] = T::of(value);
                refused(sim.set_state(&s), &sim);
            }
            Call::Reset => sim.reset(),
            Call::Retune { index, value } => {
                let mut q = *sim.params();
                let _ = q.set_index(index as usize % PARAMETERS.len(), value);
                match sim.retune(&q) {
                    Err(_) => assert_eq!(sim.state(), before, "a refused retune changed the state"),
                    Ok(()) => {
                        let work = Work::of(sim.params(), input.step).expect("retune accepted what Work::of refuses");
                        assert!(work.per_step() <= LIMIT, "{work}");
                    }
                }
            }
        }
        check_outputs(&sim);
    }
}

fn check_outputs<T: Real>(sim: &Simulator<T>) {
    let o = sim.outputs();
    assert!(o.to_array().iter().all(|v| v.is_finite()), "{:?}", o.to_array());
    assert!(sim.time().is_finite() && sim.time() >= T::zero());
}

fuzz_target!(|input: Input| {
    let p = params(&input.set);
    if input.single {
        run::<f32>(&p, &input);
    } else {
        run::<f64>(&p, &input);
    }
});
