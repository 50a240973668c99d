//! The sweep's shortcuts change no result beyond rounding. A simulator reused across points that
//! differ in F alone (`set_friction` + `reset` instead of `Simulator::new`) and a1 computed
//! without the other outputs change nothing: the parallel sweep, one runner and `metrics::run`
//! agree bit for bit. Runs of quiet steps (one product for up to seven internal steps, with a1
//! after each from the same product) round differently: against a fresh simulator per point
//! taking one internal step at a time and reading `outputs().a1` after each (the sweep as it
//! was first written), every metric column agrees within 1e-10 of its magnitude, the event
//! counts exactly.

use isolator_cli::grid::Grid;
use isolator_cli::metrics::{self, RunMetrics, Runner};
use isolator_cli::sweep::{run_points, Progress};
use isolator_core::{Params, Simulator};

/// The first implementation of one sweep point, kept as the reference.
fn fresh(params: &Params, stop_time: Option<f64>) -> RunMetrics {
    let duration = stop_time.unwrap_or_else(|| params.effective_pulse_duration());
    let mut sim = Simulator::<f64>::new(params, duration).unwrap();
    let h = sim.internal_step();
    let steps = (duration / h).round().max(1.0) as u64;
    let mut a_prev = sim.outputs().a1;
    let mut peak_a1 = a_prev.abs();
    let mut jump: f64 = 0.0;
    for k in 0..steps {
        if k + 1 == steps {
            let rest = duration - sim.time();
            if rest > 0.0 {
                sim.advance(rest, 0.0, 0.0).unwrap();
            }
        } else {
            sim.advance(h, 0.0, 0.0).unwrap();
        }
        let a = sim.outputs().a1;
        peak_a1 = peak_a1.max(a.abs());
        jump = jump.max((a - a_prev).abs());
        a_prev = a;
    }
    metrics::finished(&sim, duration, peak_a1, jump)
}

/// `got` and `want` agree in every column within `tolerance` of its magnitude (0: bit for bit).
fn assert_agree(what: &str, k: usize, grid: &Grid, got: &RunMetrics, want: &RunMetrics, tolerance: f64) {
    for (i, (a, b)) in got.to_array().iter().zip(want.to_array()).enumerate() {
        let same = if tolerance == 0.0 {
            a.to_bits() == b.to_bits()
        } else {
            (a - b).abs() <= tolerance * b.abs().max(1.0)
        };
        assert!(
            same,
            "{what}, point {k} ({}): column {} is {a:e}, the reference gives {b:e}",
            grid.describe_point(k),
            metrics::METRICS[i].name
        );
    }
    assert_eq!(got.events, want.events, "{what}, point {k}: events");
}

/// Every point two or three ways: the parallel sweep (per-thread reused simulators), one runner
/// over the grid in order, and (`each_alone`) `metrics::run`: bit for bit the same, and within
/// 1e-10 of a fresh simulator stepped one internal step at a time.
fn check(sets: &[&str], sweeps: &[&str], stop_time: Option<f64>, each_alone: bool) -> usize {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let sweeps: Vec<String> = sweeps.iter().map(|s| s.to_string()).collect();
    let grid = Grid::new(&sets, &sweeps).unwrap();
    let n = grid.len();
    let parallel = run_points(&grid, 0, n, stop_time, &Progress::hidden()).unwrap();
    let mut runner = Runner::new();
    for (k, par) in parallel.iter().enumerate() {
        let p = grid.params(k).unwrap();
        assert_agree(
            "run_points against a fresh simulator",
            k,
            &grid,
            par,
            &fresh(&p, stop_time),
            1e-10,
        );
        assert_agree("Runner", k, &grid, &runner.run(&p, stop_time).unwrap(), par, 0.0);
        if each_alone {
            assert_agree(
                "metrics::run",
                k,
                &grid,
                &metrics::run(&p, stop_time).unwrap(),
                par,
                0.0,
            );
        }
    }
    n
}

#[test]
fn the_table1_sweep_agrees_with_fresh_simulators() {
    // k̂ ∈ {0.4, 2.5, 10, 250} × F from 0 to 10 step 0.1, μ = 0.1: 404 runs, stick, slip and
    // full stick; F = 0 has no friction modes at all.
    let n = check(&["m2=0.1"], &["k2=0.4,2.5,10,250", "F=0:10:0.1"], None, false);
    assert_eq!(n, 404);
}

#[test]
fn other_sweeps_agree_too() {
    // One DOF (friction on mass 1: a1 has the slip term and is the base's alone while stuck).
    check(&["configuration=1"], &["F=0:10:0.25"], None, true);
    // Damping, another static ratio, and a stop time past the pulse (free vibration after it).
    check(
        &["m2=0.32", "c1=0.05", "c2=0.02", "static_friction_ratio=1.2"],
        &["k2=0.4,10", "F=0:6:0.5"],
        Some(12.0),
        true,
    );
    // F varies slowest: consecutive points differ in k2, so every point is configured afresh,
    // and the runner's reuse is tested again after each change back.
    check(&["m2=0.1"], &["F=0,0.6,3.1", "k2=0.4,2.5,250"], None, true);
    // The smoothed law (its internal step depends on F: never reused) and external excitation
    // (a1 from the outputs).
    check(
        &["m2=0.1", "friction_law=erf", "smoothing=50"],
        &["F=0:2:0.5"],
        None,
        true,
    );
    check(&["m2=0.1", "excitation=external"], &["F=0:2:0.5"], Some(3.0), true);
}
