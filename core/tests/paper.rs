//! The paper's published numbers (peak |x1| / pulse_amplitude over the pulse).

use isolator_core::{Params, Simulator};

fn peak_over_pulse(set: &[(&str, f64)], steps: usize) -> (f64, u32) {
    let mut p = Params::default();
    for (k, v) in set {
        p.set(k, *v).unwrap();
    }
    let tp = p.effective_pulse_duration();
    let mut sim = Simulator::<f64>::new(&p, tp / steps as f64).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let o = sim.outputs();
    (o.peak_x1 / p.pulse_amplitude, o.events)
}

#[test]
fn single_dof_undamped_peak_is_1_70514() {
    let (peak, events) = peak_over_pulse(&[("configuration", 1.0), ("F", 0.0)], 1000);
    // max of 0.5(1 − cos t) − 0.25 t sin t on [0, 2π].
    assert!((peak - 1.705_14).abs() < 5e-6, "{peak}");
    assert_eq!(events, 0);
}

#[test]
fn single_dof_f4_peak_is_0_9936() {
    let (peak, _) = peak_over_pulse(&[("configuration", 1.0), ("F", 4.0)], 1000);
    assert!((peak - 0.9936).abs() < 5e-5, "{peak}");
}

#[test]
fn single_dof_stuck_throughout_from_f5() {
    for f in [5.0, 6.0, 10.0] {
        let (peak, events) = peak_over_pulse(&[("configuration", 1.0), ("F", f)], 1000);
        assert!((peak - 1.0).abs() < 1e-12, "F = {f}: {peak}");
        assert_eq!(events, 0, "F = {f}");
    }
}

#[test]
fn two_dof_table1_soft_spring() {
    let (peak, _) = peak_over_pulse(&[("m2", 0.1), ("k2", 0.4), ("F", 0.6)], 1000);
    // Published to four decimals.
    assert!((peak - 1.5617).abs() < 1e-4, "{peak}");
}
