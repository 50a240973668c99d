//! Physical and numerical invariants.

#[cfg(feature = "sweep")]
use isolator_core::SweepStepper;
use isolator_core::{Params, Simulator};

fn params(set: &[(&str, f64)]) -> Params {
    let mut p = Params::default();
    for (k, v) in set {
        p.set(k, *v).unwrap();
    }
    p
}

/// Damped, static friction, both configurations, three pulse lengths of run (free vibration
/// after the pulse and a final stick included).
fn cases() -> Vec<Params> {
    vec![
        params(&[
            ("configuration", 1.0),
            ("c1", 0.05),
            ("F", 2.0),
            ("static_friction_ratio", 1.4),
        ]),
        params(&[("c1", 0.03), ("c2", 0.02), ("F", 1.2), ("static_friction_ratio", 1.3)]),
        params(&[("F", 2.0)]),
        params(&[("k2", 250.0), ("F", 4.0), ("c2", 0.5)]),
    ]
}

#[test]
fn energy_balance_base_work_equals_kinetic_potential_friction_and_damping() {
    // In the base frame: −∫ a_b Σ m v dt = ½ Σ m v² + ½ k1 z1² + ½ k2 (z1 − z2)² + W_friction
    // + ∫ c1 v1² + c2 (v1 − v2)² dt. The integrals are by composite Simpson on a grid of 6·10⁴
    // points that has the pulse end as a node; the kinks at transitions make it O(h²) there.
    for p in cases() {
        let tp = p.effective_pulse_duration();
        let n = 20_000;
        let h = tp / n as f64;
        let mut sim = Simulator::<f64>::new(&p, h).unwrap();
        let two = p.dofs() == 2;
        let (mut base_work, mut damping) = (0.0, 0.0);
        let sample = |sim: &Simulator<f64>| {
            let o = sim.outputs();
            let (v1, v2) = (o.v1 - o.v_base, if two { o.v2 - o.v_base } else { 0.0 });
            let power_base = -o.a_base * (p.m1 * v1 + if two { p.m2 * v2 } else { 0.0 });
            let power_damp = p.c1 * v1 * v1 + if two { p.c2 * (v1 - v2) * (v1 - v2) } else { 0.0 };
            (power_base, power_damp)
        };
        for segment in 0..3 {
            // Simpson per pair of steps; the pulse end lies on a segment boundary, where a_b jumps:
            // take a_b from inside the segment at its ends.
            let mut prev = sample(&sim);
            if segment == 1 {
                prev.0 = 0.0; // a_b = 0 just after the pulse
            }
            for _ in 0..n / 2 {
                sim.step().unwrap();
                let mid = sample(&sim);
                sim.step().unwrap();
                let mut end = sample(&sim);
                if segment == 0 && (sim.time() - tp).abs() < 1e-9 {
                    // Last node of the pulse: the base acceleration just before T_p is amp·1.
                    let o = sim.outputs();
                    let (v1, v2) = (o.v1, if two { o.v2 } else { 0.0 });
                    end.0 = -(0.5 * p.pulse_amplitude * (2.0 * std::f64::consts::PI / tp).powi(2))
                        * (p.m1 * v1 + if two { p.m2 * v2 } else { 0.0 });
                }
                base_work += h / 3.0 * (prev.0 + 4.0 * mid.0 + end.0);
                damping += h / 3.0 * (prev.1 + 4.0 * mid.1 + end.1);
                prev = end;
            }
        }
        let o = sim.outputs();
        let (z1, v1) = (o.x1 - o.x_base, o.v1 - o.v_base);
        let (z2, v2) = if two {
            (o.x2 - o.x_base, o.v2 - o.v_base)
        } else {
            (0.0, 0.0)
        };
        let kinetic = 0.5 * (p.m1 * v1 * v1 + if two { p.m2 * v2 * v2 } else { 0.0 });
        let potential = 0.5 * p.k1 * z1 * z1 + if two { 0.5 * p.k2 * (z1 - z2) * (z1 - z2) } else { 0.0 };
        let balance = kinetic + potential + o.dissipated_energy + damping;
        let rel = (base_work - balance).abs() / base_work.abs();
        assert!(
            rel < 1e-6,
            "{p:?}\nbase work {base_work} vs {balance}: relative {rel:e}"
        );
        assert!(o.dissipated_energy > 0.0 && damping >= 0.0);
    }
}

#[test]
fn event_count_and_exact_peaks_are_independent_of_the_step() {
    for p in cases() {
        let tp = p.effective_pulse_duration();
        let count = |n: usize| {
            let mut sim = Simulator::<f64>::new(&p, 3.0 * tp / n as f64).unwrap();
            for _ in 0..n {
                sim.step().unwrap();
            }
            (
                sim.outputs().events,
                [sim.outputs().peak_x1, sim.outputs().peak_x2, sim.peak_relative()],
            )
        };
        let (events, peak) = count(3000);
        assert!(events > 0);
        for n in [7, 60, 333, 1001, 9000] {
            let (e, pk) = count(n);
            assert_eq!(e, events, "{p:?} with {n} steps");
            for i in 0..3 {
                assert!(
                    (pk[i] - peak[i]).abs() < 1e-9 * p.pulse_amplitude,
                    "peak {i}: {pk:?} vs {peak:?}"
                );
            }
        }
    }
}

#[test]
fn f32_agrees_with_f64() {
    for p in cases() {
        let tp = p.effective_pulse_duration();
        let mut a = Simulator::<f64>::new(&p, tp / 500.0).unwrap();
        let mut b = Simulator::<f32>::new(&p, tp / 500.0).unwrap();
        let mut worst = 0.0f64;
        for _ in 0..1500 {
            a.step().unwrap();
            b.step().unwrap();
            let (oa, ob) = (a.outputs().to_array(), b.outputs().to_array());
            // displacements x_base, x1, x2 and the peaks
            for i in [0, 3, 6, 11, 12] {
                worst = worst.max((oa[i] - ob[i] as f64).abs());
            }
        }
        assert!(worst < 1e-4 * p.pulse_amplitude, "{p:?}: {worst:e}");
        assert_eq!(a.outputs().events, b.outputs().events, "{p:?}");
    }
}

#[test]
fn any_step_sequence_gives_the_same_trajectory() {
    // The flow is exact: 1000 steps of h, or irregular steps, or one long step, meet at 3 T_p.
    for p in cases() {
        let tp = p.effective_pulse_duration();
        let mut a = Simulator::<f64>::new(&p, tp / 1000.0).unwrap();
        for _ in 0..3000 {
            a.step().unwrap();
        }
        let mut b = Simulator::<f64>::new(&p, tp / 37.0).unwrap();
        let mut t = 0.0;
        let mut k = 0u32;
        while t < 3.0 * tp {
            let dt = (tp / 37.0 * (0.3 + (k % 7) as f64 * 0.25)).min(3.0 * tp - t);
            b.advance(dt, 0.0, 0.0).unwrap();
            t += dt;
            k += 1;
        }
        let mut c = Simulator::<f64>::new(&p, 3.0 * tp).unwrap();
        c.step().unwrap();
        let (oa, ob, oc) = (a.outputs().to_array(), b.outputs().to_array(), c.outputs().to_array());
        for i in 0..oa.len() {
            let tol = 1e-9 * (1.0 + oa[i].abs());
            assert!(
                (oa[i] - ob[i]).abs() < tol && (oa[i] - oc[i]).abs() < tol,
                "{p:?} output {i}: {} {} {}",
                oa[i],
                ob[i],
                oc[i]
            );
        }
    }
}

#[test]
fn a1_alone_equals_the_a1_output_bit_for_bit() {
    for (conf, law) in [(1.0, 0.0), (2.0, 0.0), (1.0, 1.0), (2.0, 2.0)] {
        let mut p = Params::default();
        p.set("configuration", conf).unwrap();
        p.set("friction_law", law).unwrap();
        p.set("F", 0.8).unwrap();
        let tp = p.effective_pulse_duration();
        let mut sim = Simulator::<f64>::new(&p, tp / 200.0).unwrap();
        for _ in 0..400 {
            assert_eq!(
                sim.a1().to_bits(),
                sim.outputs().a1.to_bits(),
                "{conf} {law} {:?}",
                sim.mode()
            );
            sim.step().unwrap();
        }
    }
}

#[cfg(feature = "sweep")]
#[test]
fn runs_agree_with_single_steps() {
    // Runs of quiet steps (one product for up to seven internal steps) against one step at a
    // time: a1 after every internal step and every output at 3 T_p, within 1e-9. Halfway
    // through, F changes on both (a sweep's reuse, semi-active friction). The cases slide,
    // stick, move freely (F = 0), hold the single-DOF mass, and hold an external input.
    let mut all = cases();
    all.push(params(&[("k2", 250.0), ("F", 8.0)]));
    all.push(params(&[("k2", 250.0), ("F", 1.0)]));
    all.push(params(&[("k2", 2.5), ("F", 6.0)]));
    all.push(params(&[("k2", 0.4), ("F", 0.0)]));
    all.push(params(&[("configuration", 1.0), ("F", 6.0)]));
    all.push(params(&[("configuration", 1.0), ("F", 0.5)]));
    all.push(params(&[("excitation", 0.0), ("F", 0.5)]));
    let mut modes_in_runs = std::collections::BTreeSet::new();
    for p in all {
        let tp = p.effective_pulse_duration().max(1.0);
        let (mut one, mut runs) = (
            Simulator::<f64>::new(&p, tp).unwrap(),
            SweepStepper::<f64>::new(&p, tp).unwrap(),
        );
        if p.excitation == isolator_core::Excitation::External {
            // A held base acceleration that sticks the mass until it is released.
            one.set_base_acceleration(0.2).unwrap();
            runs.set_base_acceleration(0.2).unwrap();
        }
        let steps = (3.0 * tp / one.internal_step()).round() as usize;
        let change = steps / 2;
        let new_f = 1.5 * p.F + 0.5;
        let mut expected = Vec::with_capacity(steps);
        for k in 0..steps {
            if k == change {
                one.set_friction(new_f).unwrap();
            }
            one.step_internal().unwrap();
            expected.push(one.a1());
        }
        let (mut got, mut runs_taken) = (Vec::with_capacity(steps), 0);
        while got.len() < steps {
            if got.len() == change {
                runs.set_friction(new_f).unwrap();
            }
            let before = got.len();
            let limit = if before < change { change } else { steps };
            let mode = runs.simulator().mode();
            let n = runs.step_internals(limit - before, |a| got.push(a)).unwrap();
            assert_eq!(got.len(), before + n, "{p:?}: one a1 per step");
            if n > 1 {
                runs_taken += 1;
                modes_in_runs.insert(format!("{mode:?}"));
            }
        }
        for (k, (a, b)) in expected.iter().zip(&got).enumerate() {
            assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "{p:?} step {k}: a1 {a} vs {b}");
        }
        let runs = runs.simulator();
        let (oa, ob) = (one.outputs().to_array(), runs.outputs().to_array());
        for i in 0..oa.len() {
            assert!(
                (oa[i] - ob[i]).abs() <= 1e-9 * (1.0 + oa[i].abs()),
                "{p:?} output {i}: {} vs {}",
                oa[i],
                ob[i]
            );
        }
        // Both compensated sums of the same steps: within a few ulps of the time.
        let (ta, tb) = (one.time(), runs.time());
        assert!((ta - tb).abs() <= 4.0 * f64::EPSILON * ta, "{p:?}: time {ta} vs {tb} s");
        let (sa, sb) = (one.stuck_time(), runs.stuck_time());
        assert!((sa - sb).abs() <= 1e-12 * tp, "{p:?}: stuck {sa} vs {sb} s");
        assert!(runs_taken > 0, "{p:?}: no run taken");
    }
    let all_modes = ["Free", "SlipNeg", "SlipPos", "Stick"];
    assert_eq!(modes_in_runs.into_iter().collect::<Vec<_>>(), all_modes);
}
