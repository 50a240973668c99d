//! Runs many event-free steps (for instruction counting: `valgrind --tool=callgrind`).
use isolator_core::{Params, Simulator};
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let mut p = Params::default();
    p.set("F", 0.5).unwrap();
    let tp = p.effective_pulse_duration();
    let mut sim = Simulator::<f64>::new(&p, tp / 1000.0).unwrap();
    for _ in 0..1200 {
        sim.step();
    }
    let e0 = sim.outputs().events;
    for _ in 0..n {
        sim.step();
    }
    println!(
        "x1 = {} events in the timed steps: {}",
        sim.outputs().x1,
        sim.outputs().events - e0
    );
}
