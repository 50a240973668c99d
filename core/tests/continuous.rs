//! Model Exchange (`isolator_core::continuous`) against the exact stepper: an importer's solver
//! (here classical RK4 with a fixed step and the events located by bisection, as fmpy's and
//! fmusim's drivers do) integrates the rates the simulator gives, and the simulator takes the
//! stick–slip decisions at the events. The trajectories, the number and kinds of transitions
//! and their times must agree with the exact stepper's.

use isolator_core::continuous::STATE_COUNT;
use isolator_core::{Configuration, Event, Excitation, FrictionLaw, Mode, Params, Simulator};

/// Cases in every mode family: the paper's two-DOF design (F = Fs: grazing stops), static
/// friction with dampers, the SDOF benchmark, a stuck mass that never breaks loose, a constant
/// external input, and a smoothed law (no modes: the solver does it all).
fn cases() -> Vec<(&'static str, Params)> {
    let tdof = Params {
        F: 0.4,
        ..Default::default()
    };
    vec![
        ("2-DOF, F = Fs", tdof),
        (
            "2-DOF, static friction 1.5, dampers",
            Params {
                c1: 0.05,
                c2: 0.02,
                static_friction_ratio: 1.5,
                ..tdof
            },
        ),
        (
            "SDOF, F = 4",
            Params {
                configuration: Configuration::SingleDof,
                F: 4.0,
                ..Default::default()
            },
        ),
        (
            "SDOF stays stuck, F = 5",
            Params {
                configuration: Configuration::SingleDof,
                F: 5.0,
                ..Default::default()
            },
        ),
        (
            "2-DOF, constant external input",
            Params {
                excitation: Excitation::External,
                pulse_duration: 6.0,
                c1: 0.05,
                ..tdof
            },
        ),
        (
            "2-DOF tanh",
            Params {
                friction_law: FrictionLaw::Tanh,
                smoothing: 50.0,
                ..tdof
            },
        ),
    ]
}

/// The constant base acceleration of the external case, m/s².
const A_IN: f64 = 3.0;

/// The rates at (t, x), as an importer asks for them.
fn rates(sim: &mut Simulator<f64>, t: f64, x: &[f64; STATE_COUNT]) -> [f64; STATE_COUNT] {
    sim.set_time(t).unwrap();
    sim.set_continuous_states(x).unwrap();
    sim.derivatives()
}

/// One classical RK4 step of `dt` from (t, x).
fn rk4(sim: &mut Simulator<f64>, t: f64, x: &[f64; STATE_COUNT], dt: f64) -> [f64; STATE_COUNT] {
    let along = |x: &[f64; STATE_COUNT], k: &[f64; STATE_COUNT], c: f64| -> [f64; STATE_COUNT] {
        core::array::from_fn(|i| x[i] + c * k[i])
    };
    let k1 = rates(sim, t, x);
    let k2 = rates(sim, t + dt / 2.0, &along(x, &k1, dt / 2.0));
    let k3 = rates(sim, t + dt / 2.0, &along(x, &k2, dt / 2.0));
    let k4 = rates(sim, t + dt, &along(x, &k3, dt));
    core::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// The indicators at (t, x); with `peaks`, the absolute velocities v1, v2 (outputs) after the
/// FMU's: an importer that locates their zeros too has an event at every extremum of x1, x2.
fn indicators(sim: &mut Simulator<f64>, t: f64, x: &[f64; STATE_COUNT], peaks: bool) -> Vec<f64> {
    sim.set_time(t).unwrap();
    sim.set_continuous_states(x).unwrap();
    let mut z = sim.event_indicators().to_vec();
    if peaks {
        let o = sim.outputs();
        z.extend([o.v1, o.v2]);
    }
    z
}

/// Runs `p` to `t_end` as a Model Exchange importer with RK4 steps of `h`: state events (the
/// stick–slip indicator falling through 0; with `peaks`, also either mass's velocity changing
/// sign) located by bisection to 1e-13 s, the pulse end as a time event. Returns the
/// simulator at `t_end` and the transitions.
fn model_exchange(p: &Params, t_end: f64, h: f64, peaks: bool) -> (Simulator<f64>, Vec<Event<f64>>) {
    let mut sim = Simulator::<f64>::new(p, 0.01).unwrap();
    if p.excitation == Excitation::External {
        sim.set_base_acceleration(A_IN).unwrap();
    }
    let crossed = |z0: &[f64], z1: &[f64]| {
        (z0[0] > 0.0 && z1[0] <= 0.0) || (1..z0.len()).any(|k| z0[k] != 0.0 && z0[k].signum() != z1[k].signum())
    };
    let mut events = breakaway_at_start(&sim);
    let mut t = 0.0;
    let mut x = sim.continuous_states();
    while t < t_end {
        let mut dt = h.min(t_end - t);
        let time_event = sim.next_time_event().filter(|&te| te <= t + dt);
        if let Some(te) = time_event {
            dt = te - t;
        }
        let z0 = indicators(&mut sim, t, &x, peaks);
        let mut x1 = rk4(&mut sim, t, &x, dt);
        let mut state_event = crossed(&z0, &indicators(&mut sim, t + dt, &x1, peaks));
        if state_event {
            // The first point at which an indicator has crossed, within 1e-13 s.
            let (mut lo, mut hi) = (0.0, dt);
            while hi - lo > 1e-13 {
                let mid = 0.5 * (lo + hi);
                let xm = rk4(&mut sim, t, &x, mid);
                if !crossed(&z0, &indicators(&mut sim, t + mid, &xm, peaks)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            dt = hi;
            x1 = rk4(&mut sim, t, &x, dt);
        }
        t = match time_event {
            Some(te) if !state_event => te,
            _ => t + dt,
        };
        sim.set_time(t).unwrap();
        sim.set_continuous_states(&x1).unwrap();
        let step_event = sim.completed_integrator_step();
        state_event |= time_event.is_some() || step_event;
        if state_event {
            events.extend(sim.update_at_event());
        }
        x = sim.continuous_states();
    }
    (sim, events)
}

/// The breakaway at t = 0, decided at set-up (the mass rests on the base before it).
fn breakaway_at_start(sim: &Simulator<f64>) -> Vec<Event<f64>> {
    let to = sim.mode();
    let broke = sim.state().events > 0;
    broke
        .then_some(Event {
            time: 0.0,
            from: Mode::Stick,
            to,
        })
        .into_iter()
        .collect()
}

/// The exact stepper's run to `t_end` in steps of `h`, stopping at every transition.
fn exact(p: &Params, t_end: f64, h: f64) -> (Simulator<f64>, Vec<Event<f64>>) {
    let mut sim = Simulator::<f64>::new(p, h).unwrap();
    let a = if p.excitation == Excitation::External {
        A_IN
    } else {
        0.0
    };
    if p.excitation == Excitation::External {
        sim.set_base_acceleration(a).unwrap();
    }
    let mut events = breakaway_at_start(&sim);
    while sim.time() < t_end - 1e-12 {
        let adv = sim.advance_until_event((t_end - sim.time()).min(h), a, a).unwrap();
        events.extend(adv.event);
    }
    (sim, events)
}

#[test]
fn model_exchange_takes_the_exact_steppers_transitions_and_path() {
    let t_end = 4.0;
    for (name, p) in cases() {
        let (me, me_events) = model_exchange(&p, t_end, 1e-3, false);
        let (cs, cs_events) = exact(&p, t_end, 1e-3);
        let scale = p.pulse_amplitude;
        let (a, b) = (me.outputs(), cs.outputs());
        for (what, x, y) in [
            ("x1", a.x1, b.x1),
            ("x2", a.x2, b.x2),
            ("v1", a.v1, b.v1),
            ("v2", a.v2, b.v2),
            ("dissipated_energy", a.dissipated_energy, b.dissipated_energy),
        ] {
            assert!((x - y).abs() <= 1e-9 * scale.max(y.abs()), "{name}: {what} {x} vs {y}");
        }
        assert_eq!(
            me_events.iter().map(|e| (e.from, e.to)).collect::<Vec<_>>(),
            cs_events.iter().map(|e| (e.from, e.to)).collect::<Vec<_>>(),
            "{name}: the same transitions"
        );
        for (e, f) in me_events.iter().zip(&cs_events) {
            assert!(
                (e.time - f.time).abs() <= 1e-9,
                "{name}: transition at {} vs {}",
                e.time,
                f.time
            );
        }
        assert_eq!(a.events, b.events, "{name}");
        // Peaks of the accepted points: within what the points miss of a smooth extremum,
        // (v·dt)²·ω²/8 ≈ 1e-7 of the amplitude for dt = 1 ms.
        assert!((a.peak_x1 - b.peak_x1).abs() <= 1e-6 * scale, "{name}: peak_x1");
        assert!(
            a.peak_x1 <= b.peak_x1 + 1e-9 * scale,
            "{name}: a point's |x1| cannot pass the true peak by more than the solver's error"
        );
        println!(
            "{name}: {} transitions, x1 {:.3e} off, peak_x1 {:.3e} off",
            me_events.len(),
            (a.x1 - b.x1).abs(),
            a.peak_x1 - b.peak_x1
        );
    }
}

/// With the masses' velocity zeros located too, an event sits on every extremum of x1 and
/// x2, and the running peaks are the exact stepper's (within the path's 1e-9 of the
/// amplitude), the transitions unchanged. Such events land where a stuck mass's needed force
/// peaks (its velocity is the base's, zero where the base acceleration is extreme): with
/// F = Fs grazing there ("SDOF stays stuck"), the decision at the event must keep it stuck.
#[test]
fn velocity_events_make_the_model_exchange_peaks_exact() {
    let t_end = 4.0;
    for (name, p) in cases() {
        let (me, me_events) = model_exchange(&p, t_end, 1e-3, true);
        let (cs, cs_events) = exact(&p, t_end, 1e-3);
        let (a, b) = (me.outputs(), cs.outputs());
        assert_eq!(
            me_events.len(),
            cs_events.len(),
            "{name}: the same transitions: {me_events:?}"
        );
        for (what, x, y) in [("peak_x1", a.peak_x1, b.peak_x1), ("peak_x2", a.peak_x2, b.peak_x2)] {
            assert!(
                (x - y).abs() <= 1e-9 * p.pulse_amplitude,
                "{name}: {what} {x} vs the exact {y}"
            );
        }
        let (without, _) = model_exchange(&p, t_end, 1e-3, false);
        println!(
            "{name}: peak_x1 {:.1e} off with the velocity events, {:.1e} without",
            (a.peak_x1 - b.peak_x1).abs(),
            (without.outputs().peak_x1 - b.peak_x1).abs()
        );
    }
}
