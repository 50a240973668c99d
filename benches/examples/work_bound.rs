//! The work bound in seconds (#21): one call at the host's limit of `MAX_WORK_PER_CALL` units
//! for the costliest kinds of set, and how long a refusal takes. Wall-clock times on this
//! machine; run with `cargo run --release -p benches --example work_bound`.

use isolator_core::{Params, Simulator, Work, MAX_WORK_PER_CALL};
use std::time::Instant;

fn params(sets: &[(&str, f64)]) -> Params {
    let mut p = Params::default();
    for &(name, value) in sets {
        p.set(name, value).unwrap();
    }
    p
}

/// Times one advance of the longest step the limit allows, after a first step of `h` (s).
fn call_at_the_limit(label: &str, p: &Params, h: f64, a: (f64, f64)) {
    let work = Work::of(p, h).unwrap();
    // The longest step within the limit, in whole steps of h.
    let steps = (MAX_WORK_PER_CALL / work.per_step()).floor();
    let dt = steps * h;
    let mut sim = Simulator::<f64>::new(p, h).unwrap();
    sim.advance(h, a.0, a.0).unwrap();
    let events = sim.state().events;
    let start = Instant::now();
    sim.advance(dt, a.0, a.1).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let units = steps * work.per_step();
    println!(
        "{label:<44} {units:>9.2e} units {:>8} events {seconds:>7.3} s  {:>6.1} ns/unit",
        sim.state().events - events,
        seconds / units * 1e9
    );
}

fn main() {
    println!("one call at MAX_WORK_PER_CALL = {MAX_WORK_PER_CALL:e} units:");
    let tp = Params::default().effective_pulse_duration();
    // Event-free: the headline two-DOF set after its pulse.
    call_at_the_limit(
        "two-DOF, pulse (mostly free ringing)",
        &Params::default(),
        tp / 1000.0,
        (0.0, 0.0),
    );
    // Stick-slip at the fastest rate: a light, stiff friction mass under a strong ramp.
    let chatter = params(&[("excitation", 0.0), ("m2", 1e-3), ("k2", 1e3), ("F", 0.05)]);
    call_at_the_limit(
        "two-DOF stick-slip chatter (m2 1e-3, k2 1e3)",
        &chatter,
        1e-3,
        (50.0, -50.0),
    );
    // A smoothed law at many sub-steps per internal step.
    let smooth = params(&[("friction_law", 1.0), ("smoothing", 1e4), ("F", 1.0)]);
    call_at_the_limit("erf law, smoothing 1e4", &smooth, tp / 1000.0, (0.0, 0.0));

    // A refusal: issue 21's stiff set, configure to error.
    let stiff = params(&[
        ("configuration", 1.0),
        ("m1", 1e-9),
        ("k1", 1e12),
        ("pulse_duration", 1.0),
    ]);
    let n = 10_000;
    let start = Instant::now();
    for _ in 0..n {
        assert!(Simulator::<f64>::new(std::hint::black_box(&stiff), 0.1).is_err());
    }
    println!(
        "refusing issue 21's stiff set (configure to TooMuchWork): {:.2} µs",
        start.elapsed().as_secs_f64() / n as f64 * 1e6
    );
}
