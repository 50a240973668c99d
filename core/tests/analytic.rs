//! Analytic oracles: closed-form solutions the exact stepper must reproduce to rounding.

use isolator_core::{Mode, Params, Simulator};
use std::f64::consts::PI;

fn params(set: &[(&str, f64)]) -> Params {
    let mut p = Params::default();
    for (k, v) in set {
        p.set(k, *v).unwrap();
    }
    p
}

#[test]
fn undamped_resonance_matches_closed_form_everywhere() {
    // Configuration 1, m = k = 1, U = 10, T_p = 2π, F = 0: x1 = 5(1 − cos t) − 2.5 t sin t.
    let p = params(&[("configuration", 1.0), ("F", 0.0)]);
    for n in [20, 200, 2000] {
        let h = 2.0 * PI / n as f64;
        let mut sim = Simulator::<f64>::new(&p, h).unwrap();
        let mut worst = 0.0f64;
        for k in 0..=n {
            let t = k as f64 * h;
            let exact = 5.0 * (1.0 - t.cos()) - 2.5 * t * t.sin();
            let exact_v = 5.0 * t.sin() - 2.5 * t.sin() - 2.5 * t * t.cos();
            let o = sim.outputs();
            worst = worst.max((o.x1 - exact).abs()).max((o.v1 - exact_v).abs());
            sim.step().unwrap();
        }
        assert!(worst < 1e-11, "h = 2π/{n}: {worst:e}");
        // Peak at tan t = t (t = 4.4934…): 10 × 1.7051431192…
        let mut sim = Simulator::<f64>::new(&p, h).unwrap();
        for _ in 0..n {
            sim.step().unwrap();
        }
        assert!(
            (sim.outputs().peak_x1 - 17.051431192407).abs() < 1e-10,
            "{}",
            sim.outputs().peak_x1
        );
    }
}

/// A simulator of configuration 1 without base motion, released from z0 at rest.
fn released(set: &[(&str, f64)], z0: f64, h: f64) -> Simulator<f64> {
    let mut all = vec![("configuration", 1.0), ("excitation", 0.0)];
    all.extend_from_slice(set);
    let p = params(&all);
    let mut sim = Simulator::<f64>::new(&p, h).unwrap();
    let mut s = sim.state();
    s.x[0] = z0;
    s.mode = if z0 > 0.0 { Mode::SlipNeg } else { Mode::SlipPos };
    s.just_switched = true;
    sim.set_state(&s).unwrap();
    sim
}

#[test]
fn coulomb_free_vibration_loses_2f_over_k_per_half_cycle_and_stops_within_fs_over_k() {
    // k = m = 1, F = 0.1, Fs = 0.15, z0 = 1.05: turning points nπ at (−1)ⁿ(1.05 − 0.2n);
    // |z5| = 0.05 ≤ Fs/k is the first within the stick band, so it rests from t = 5π.
    let (f, fs_ratio, z0) = (0.1, 1.5, 1.05);
    for h in [0.05, 0.3, 0.77] {
        let mut sim = released(&[("F", f), ("static_friction_ratio", fs_ratio)], z0, h);
        let mut turns = vec![];
        while sim.time() < 20.0 {
            let r = sim.advance_until_event(h.min(20.0 - sim.time()), 0.0, 0.0).unwrap();
            if let Some(e) = r.event {
                turns.push((e.time, sim.outputs().x1, e.to));
            }
        }
        assert_eq!(turns.len(), 5, "h = {h}: {turns:?}");
        for (n, (t, z, to)) in turns.iter().enumerate() {
            let n1 = (n + 1) as f64;
            let expected = (-1f64).powi(n as i32 + 1) * (z0 - 2.0 * n1 * f);
            assert!((t - n1 * PI).abs() < 1e-9, "h = {h}: turn {n1} at {t}");
            assert!(
                (z - expected).abs() < 1e-11,
                "h = {h}: turn {n1} at z = {z}, expected {expected}"
            );
            let want = if n == 4 {
                Mode::Stick
            } else if n % 2 == 0 {
                Mode::SlipPos
            } else {
                Mode::SlipNeg
            };
            assert_eq!(*to, want, "h = {h}: turn {n1}");
        }
        let o = sim.outputs();
        assert!(o.stuck && (o.x1 + 0.05).abs() < 1e-11, "rests at −0.05: {}", o.x1);
        // Friction work = potential energy lost: ½k(z0² − z_end²).
        assert!((o.dissipated_energy - 0.5 * (z0 * z0 - 0.05 * 0.05)).abs() < 1e-11);
    }
}

#[test]
fn constant_base_acceleration_step_slides_for_half_a_period_then_sticks() {
    // a_b = 2 from t = 0 on m = k = 1, F = 0.5, Fs = 1.1: slides back with
    // z = −(a − F)/k (1 − cos t) until t = π, where z = −3 and |k z + m a| = 1 ≤ Fs.
    let p = params(&[
        ("configuration", 1.0),
        ("excitation", 0.0),
        ("F", 0.5),
        ("static_friction_ratio", 2.2),
    ]);
    let a = 2.0;
    let h = 0.1;
    let mut sim = Simulator::<f64>::new(&p, h).unwrap();
    sim.set_base_acceleration(a).unwrap();
    assert_eq!(sim.mode(), Mode::SlipNeg);
    for k in 1..=60 {
        sim.advance(h, a, a).unwrap();
        let t = k as f64 * h;
        let o = sim.outputs();
        let z = o.x1 - o.x_base;
        let v = o.v1 - o.v_base;
        if t < PI {
            assert!((z + 1.5 * (1.0 - t.cos())).abs() < 1e-12, "t = {t}: z = {z}");
            assert!((v + 1.5 * t.sin()).abs() < 1e-12, "t = {t}: v = {v}");
            assert!(!o.stuck);
        } else {
            assert!(
                (z + 3.0).abs() < 1e-12 && v.abs() < 1e-12 && o.stuck,
                "t = {t}: z = {z}, v = {v}"
            );
            // Needed stick force f_req = −k z − m a = 3 − 2 = 1 N; the interface pushes the mass with −f_req.
            assert!((o.friction_force + 1.0).abs() < 1e-12, "{}", o.friction_force);
            // The base moves on: x_base = a t²/2.
            assert!((o.x_base - 0.5 * a * t * t).abs() < 1e-9 * o.x_base);
        }
    }
    assert_eq!(sim.outputs().events, 2);
}
