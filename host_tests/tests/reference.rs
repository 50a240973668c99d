//! The exact stepper against an independent reference: an event-driven adaptive DOP853 solver
//! (SciPy, rtol 1e-12, self-checked to 4e-12·U; `reference/generate.py`) on 15 cases covering
//! both configurations, static friction, damping, free vibration after the pulse, grazing
//! restarts with Fs = F and a breakaway at the pulse end.

use host_tests::{cases, Case};
use isolator_core::{Mode, Real, Simulator};

/// Runs a case at step Tp/n and returns the largest deviation from the reference trajectory
/// (x1, x2, v1·T1/2π-scaled not needed: displacements), at every common sample time.
fn max_error<T: Real>(case: &Case, n: usize) -> (f64, Simulator<T>) {
    let p = case.params();
    let r = case.reference();
    let s = case.summary();
    let h = s.tp / n as f64;
    // Reference rows are at Tp/200; compare where both grids meet.
    let (ref_every, sim_every) = if n >= 200 { (1, n / 200) } else { (200 / n, 1) };
    let mut sim = Simulator::<T>::new(&p, h).unwrap();
    let mut err = 0.0f64;
    let mut k = 0;
    for (i, &t) in r.time.iter().enumerate() {
        if i % ref_every != 0 {
            continue;
        }
        while (k as f64) < (t / h - 1e-6).round() {
            for _ in 0..sim_every {
                sim.step().unwrap();
            }
            k += sim_every;
        }
        let o = sim.outputs();
        let (x1, x2) = (o.x1.as_f64(), o.x2.as_f64());
        err = err.max((x1 - r.x1[i]).abs()).max((x2 - r.x2[i]).abs());
        err = err.max((o.x_base.as_f64() - r.x_base[i]).abs());
    }
    (err, sim)
}

#[test]
fn f64_matches_reference_within_1e_9_of_amplitude_for_h_from_tp_over_20_to_tp_over_2000() {
    let mut worst = 0.0f64;
    for case in cases() {
        let u = case.params().pulse_amplitude;
        let s = case.summary();
        for n in [20, 200, 2000] {
            let (err, sim) = max_error::<f64>(&case, n);
            let o = sim.outputs();
            assert!(err < 1e-9 * u, "{} at h = Tp/{n}: max |x - x_ref| = {err:e}", case.id);
            // Peaks are exact (extrema inside steps are located), so they agree as closely.
            assert!(
                (o.peak_x1 - s.peak_x1).abs() < 1e-9 * u,
                "{} Tp/{n}: peak_x1 {} vs {}",
                case.id,
                o.peak_x1,
                s.peak_x1
            );
            assert!(
                (o.peak_x2 - s.peak_x2).abs() < 1e-9 * u,
                "{} Tp/{n}: peak_x2 {} vs {}",
                case.id,
                o.peak_x2,
                s.peak_x2
            );
            let e_tol = 1e-9 * u * case.params().F.max(1.0) * 10.0;
            assert!(
                (o.dissipated_energy - s.dissipated_energy).abs() < e_tol,
                "{} Tp/{n}: dissipated {} vs {}",
                case.id,
                o.dissipated_energy,
                s.dissipated_energy
            );
            // Without friction the reference still counts velocity reversals; the core has no modes.
            if case.params().F > 0.0 {
                assert_eq!(o.events, s.events, "{} at h = Tp/{n}: events", case.id);
                assert_eq!(sim.event_overflows(), 0);
            }
            worst = worst.max(err / u);
        }
    }
    eprintln!("worst f64 deviation over all cases and steps: {worst:e} of pulse_amplitude");
}

#[test]
fn f32_matches_reference_within_1e_4_of_amplitude() {
    let mut worst = 0.0f64;
    for case in cases() {
        let u = case.params().pulse_amplitude;
        for n in [20, 200, 2000] {
            let (err, _) = max_error::<f32>(&case, n);
            assert!(
                err < 1e-4 * u,
                "{} at h = Tp/{n}: f32 max |x - x_ref| = {err:e}",
                case.id
            );
            worst = worst.max(err / u);
        }
    }
    eprintln!("worst f32 deviation: {worst:e} of pulse_amplitude");
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::SlipPos => "slip+",
        Mode::SlipNeg => "slip-",
        Mode::Stick => "stick",
        Mode::Free => "free",
    }
}

#[test]
fn transition_times_and_kinds_match_the_reference() {
    for case in cases().into_iter().filter(|c| c.params().F > 0.0) {
        let s = case.summary();
        let p = case.params();
        let mut sim = Simulator::<f64>::new(&p, s.tp / 100.0).unwrap();
        let mut got = vec![];
        if sim.outputs().events == 1 {
            got.push((0.0, format!("stick->{}", mode_name(sim.mode()))));
        }
        let stop = case.stop_time;
        while sim.time() < stop * (1.0 - 1e-12) {
            let dt = (stop - sim.time()).min(s.tp / 100.0);
            let r = sim.advance_until_event(dt, 0.0, 0.0).unwrap();
            if let Some(e) = r.event {
                got.push((e.time, format!("{}->{}", mode_name(e.from), mode_name(e.to))));
            }
        }
        assert_eq!(
            got.len(),
            s.event_times.len(),
            "{}: {got:?} vs {:?}",
            case.id,
            s.event_times
        );
        for ((t, kind), (t_ref, kind_ref)) in got.iter().zip(s.event_times.iter().zip(&s.event_kinds)) {
            assert!((t - t_ref).abs() < 1e-9, "{}: event at {t} vs {t_ref}", case.id);
            assert_eq!(kind, kind_ref, "{} at {t}", case.id);
        }
    }
}
