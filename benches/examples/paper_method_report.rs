//! The exact core against the paper's own numerical method, on the Table 1 sweep
//! (k̂ ∈ {0.4, 2.5, 10, 250} × F̂ from 0 to 10 in steps of 0.1, μ = 0.1, one pulse each).
//!
//! The paper's method: Coulomb friction smoothed as F·erf(a·v) with a = 1000 s/m, integrated by
//! an adaptive explicit Runge–Kutta method (MATLAB ode45 = Dormand–Prince 5(4)); here the Rust
//! Dormand–Prince of `benches/src/dopri5.rs`, steps clipped to the output times.
//!
//! `cargo run --release -p benches --example paper_method_report [-- SCIPY_JSON]` prints five
//! sections: accuracy and time per simulation against the exact reference trajectories of
//! host_tests/reference, for each method; the whole Table 1 sweep with each, per k̂ with steps,
//! events and set-up; the speed ratio against SciPy; the scaling of the exact core with grid
//! size, and with pulse length in steps. Times are wall times on a shared machine: each figure is
//! the best (and median) of repeated passes.
//!
//! The SciPy side runs in Python (see [`scipy::COMMAND`], a few minutes); the report reads its
//! JSON from SCIPY_JSON [default: target/scipy_paper_method.json] and prints the ratio of SciPy's
//! time per simulation to the exact core's, one core each, on the lines starting `RATIO`.

use benches::dopri5::Dopri5;
use benches::erf_model::{self, ErfModel};
use benches::reference::{Errors, Reference, TABLE1_CASES};
use benches::scipy::{self, Scipy};
use benches::table1_grid;
use benches::timing::{best_median, time_it, Timed};
use isolator_cli::grid::Grid;
use isolator_cli::metrics::{self, Runner};
use isolator_cli::paper::published::{K_RATIOS, PAPER_SMOOTHING, TABLE1_MASS_RATIO, U};
use isolator_cli::sweep::{run_points, Progress};
use isolator_core::{Params, Simulator};
use std::hint::black_box;
use std::path::PathBuf;

/// The paper's method at three tolerances: (label, rtol, atol in m).
const METHODS: [(&str, f64, f64); 3] = [
    ("DP54 erf a=1000 rtol 1e-3", 1e-3, 1e-6),
    ("DP54 erf a=1000 rtol 1e-6", 1e-6, 1e-9),
    ("DP54 erf a=1000 rtol 1e-9", 1e-9, 1e-12),
];

fn main() {
    let scipy_json = std::env::args_os().nth(1).map(PathBuf::from);
    println!("== paper_method summary (2-core shared machine; wall times, best and median of repeated passes)");
    let accuracy = section_accuracy();
    let sweep = section_table1_sweep();
    section_scipy_ratio(&scipy_json.unwrap_or_else(scipy::default_path), &accuracy, &sweep);
    section_grid_scaling();
    section_step_scaling();
}

/// The exact core at the reference output times: absolute (x1, x2), m, and its peak of |x1|.
fn exact(p: &Params, times: &[f64]) -> (Vec<(f64, f64)>, f64) {
    let dt = times[1] - times[0];
    let mut sim = Simulator::<f64>::new(p, dt).unwrap();
    let mut out = vec![];
    let o = sim.outputs();
    out.push((o.x1, o.x2));
    for w in times.windows(2) {
        sim.advance(w[1] - w[0], 0.0, 0.0).unwrap();
        let o = sim.outputs();
        out.push((o.x1, o.x2));
    }
    (out, sim.outputs().peak_x1)
}

/// What the accuracy section measured for the SciPy comparison.
struct Accuracy {
    /// The exact core's worst errors over the cases.
    worst_exact: Errors,
    /// Per case: the exact core's time per simulation with the sweep's metrics, s.
    exact_time: Vec<(&'static str, f64)>,
}

fn section_accuracy() -> Accuracy {
    println!("-- accuracy and cost per simulation on the four Table 1 reference cases");
    println!(
        "{:<16} {:<26} {:>12} {:>12} {:>12} {:>10} {:>8}",
        "case", "method", "time/sim", "max err/U", "peak err/U", "steps", "rejects"
    );
    let mut worst_exact = Errors::default();
    let mut worst_dp = [Errors::default(); 3];
    let mut exact_time = vec![];
    // Runs per timed pass of the exact core (one is too short to time).
    let reps = 50;
    for id in TABLE1_CASES {
        let r = Reference::load(id);
        let p = r.params;
        let outputs = best_median(5, || {
            let mut last = None;
            for _ in 0..reps {
                last = Some(exact(black_box(&p), &r.time));
            }
            last.unwrap()
        });
        let (xs, peak) = &outputs.result;
        let e = r.errors(xs, *peak);
        worst_exact = worst_exact.max(e);
        let sweep_metrics = best_median(5, || {
            let mut m = None;
            for _ in 0..reps {
                m = Some(metrics::run(black_box(&p), None).unwrap());
            }
            m.unwrap()
        });
        let m1 = sweep_metrics.result;
        exact_time.push((id, sweep_metrics.best / reps as f64));
        println!(
            "{id:<16} {:<26} {:>9.1} us {:>12.2e} {:>12.2e} {:>10} {:>8}",
            "exact core, 200 outputs",
            outputs.best / reps as f64 * 1e6,
            e.trajectory,
            e.peak,
            xs.len() - 1,
            0
        );
        println!(
            "{id:<16} {:<26} {:>9.1} us {:>12} {:>12.2e} {:>10} {:>8}",
            "exact core, sweep metrics",
            sweep_metrics.best / reps as f64 * 1e6,
            "-",
            (m1.peak_x1 - r.peak_x1).abs() / U,
            (p.effective_pulse_duration() / m1.internal_step).round(),
            0
        );
        let m = ErfModel::new(&p, PAPER_SMOOTHING);
        for (worst, (name, rtol, atol)) in worst_dp.iter_mut().zip(METHODS) {
            let run = best_median(3, || erf_model::run(&m, &r.time, Dopri5 { rtol, atol }));
            let e = r.errors(&run.result.samples, run.result.peak_x1);
            *worst = worst.max(e);
            println!(
                "{id:<16} {name:<26} {:>9.1} us {:>12.2e} {:>12.2e} {:>10} {:>8}",
                run.best * 1e6,
                e.trajectory,
                e.peak,
                run.result.stats.accepted,
                run.result.stats.rejected
            );
        }
    }
    println!(
        "worst over the cases: exact core max err/U {:.2e}, peak err/U {:.2e}",
        worst_exact.trajectory, worst_exact.peak
    );
    for (worst, (name, _, _)) in worst_dp.iter().zip(METHODS) {
        println!(
            "worst over the cases: {name}: max err/U {:.2e}, peak err/U {:.2e}",
            worst.trajectory, worst.peak
        );
    }
    Accuracy {
        worst_exact,
        exact_time,
    }
}

/// What the Table 1 sweep section measured for the SciPy comparison.
struct SweepTiming {
    /// Points of the sweep.
    n: usize,
    /// Per k̂: the exact core's time per simulation, s (sequential, one reused simulator).
    per_k2: Vec<(f64, f64)>,
    /// The whole sweep, s: sequential with one reused simulator, and parallel.
    sequential: Timed<()>,
    parallel: Timed<()>,
}

impl SweepTiming {
    /// Time per simulation, us, of a whole-sweep time (s).
    fn us(&self, t: f64) -> f64 {
        t / self.n as f64 * 1e6
    }
}

fn section_table1_sweep() -> SweepTiming {
    let g = table1_grid();
    let n = g.len();
    println!("-- the whole Table 1 sweep ({n} simulations, in-process; best / median of the passes)");
    let ps: Vec<Params> = (0..n).map(|k| g.params(k).unwrap()).collect();
    // The grid's last axis (F) varies fastest: one chunk of its values per k̂.
    let frictions_per_k2 = g.axes[1].values.len();
    let passes = 21;
    // Set-ups timed per pass.
    let setups = 20;
    println!(
        "{:<8} {:>7} {:>9} {:>11} {:>15} {:>9}",
        "k2", "steps", "events", "set-up us", "us/sim best/med", "ns/step"
    );
    let mut seq_sum = 0.0;
    let mut per_k2 = vec![];
    for (k2, part) in K_RATIOS.iter().zip(ps.chunks(frictions_per_k2)) {
        let setup = best_median(passes, || {
            for p in part.iter().take(setups) {
                black_box(Simulator::<f64>::new(black_box(p), p.effective_pulse_duration()).unwrap());
            }
        });
        let runs = best_median(passes, || {
            let mut runner = Runner::new();
            part.iter()
                .map(|p| runner.run(black_box(p), None).unwrap())
                .collect::<Vec<_>>()
        });
        let ms = &runs.result;
        let steps = ms
            .iter()
            .zip(part)
            .map(|(m, p)| (p.effective_pulse_duration() / m.internal_step).round())
            .sum::<f64>()
            / part.len() as f64;
        let events = ms.iter().map(|m| m.events as f64).sum::<f64>() / part.len() as f64;
        let per = runs.best / part.len() as f64;
        seq_sum += runs.best;
        per_k2.push((*k2, per));
        println!(
            "{k2:<8} {steps:>7.0} {events:>9.2} {:>11.2} {:>7.1} / {:<6.1} {:>9.1}",
            setup.best / setups as f64 * 1e6,
            per * 1e6,
            runs.median / part.len() as f64 * 1e6,
            per / steps * 1e9,
        );
    }
    println!("(set-up: Simulator::new alone, its two matrix exponentials; the sweep pays it once per k2 and thread)");
    let sequential = best_median(passes, || {
        let mut runner = Runner::new();
        for p in &ps {
            black_box(runner.run(black_box(p), None).unwrap());
        }
    });
    let fresh = best_median(passes, || {
        for p in &ps {
            black_box(metrics::run(black_box(p), None).unwrap());
        }
    });
    let parallel = best_median(passes, || {
        black_box(run_points(&g, 0, n, None, &Progress::hidden()).unwrap());
    });
    let s = SweepTiming {
        n,
        per_k2,
        sequential,
        parallel,
    };
    for (how, runs, t, per_sim) in [
        (
            "sequential, one reused simulator (a sweep worker)",
            format!(" {n} runs"),
            sequential,
            "us/sim",
        ),
        (
            "sequential, a fresh simulator per run (metrics::run)",
            String::new(),
            fresh,
            "us/sim",
        ),
        (
            "parallel (run_points, rayon, all cores)",
            String::new(),
            parallel,
            "us/sim of wall time",
        ),
    ] {
        println!(
            "exact core, {how}:{runs} {:.4} s best, {:.4} s median: {:.1} {per_sim} best, {:.1} median",
            t.best,
            t.median,
            s.us(t.best),
            s.us(t.median)
        );
    }
    println!("(the per-k2 rows sum to {seq_sum:.4} s)");
    for (name, rtol, atol) in METHODS.iter().take(2) {
        let (steps, t) = time_it(|| {
            ps.iter()
                .map(|p| {
                    let m = ErfModel::new(p, PAPER_SMOOTHING);
                    let dp = Dopri5 {
                        rtol: *rtol,
                        atol: *atol,
                    };
                    erf_model::run(&m, &m.output_times(200), dp).stats.accepted
                })
                .sum::<u64>()
        });
        println!(
            "{name}: {n} runs sequential {t:.3} s ({:.1} us/sim, {} steps/sim on average), {:.0}x the exact core's time",
            t / n as f64 * 1e6,
            steps / n as u64,
            t / sequential.best
        );
    }
    s
}

fn section_scipy_ratio(path: &std::path::Path, accuracy: &Accuracy, sweep: &SweepTiming) {
    println!("-- speed ratio against SciPy (the paper's method: erf a = 1000, solve_ivp), per simulation");
    let sc = match Scipy::read(path) {
        Ok(sc) => sc,
        Err(e) => {
            println!(
                "no SciPy results ({e:#}): run `{}` (or give the JSON's path as the first argument)",
                scipy::COMMAND
            );
            return;
        }
    };
    println!("from {}", path.display());
    let worst = accuracy.worst_exact.trajectory;
    let ours = accuracy.exact_time.iter().map(|c| c.1).sum::<f64>() / accuracy.exact_time.len() as f64;
    // Accuracy on the reference cases: the exact core against every SciPy method.
    for label in sc.methods() {
        let rows: Vec<_> = sc.cases.iter().filter(|c| c.method == label).collect();
        let err = rows.iter().map(|c| c.max_err).fold(0.0, f64::max);
        let mean = rows.iter().map(|c| c.time).sum::<f64>() / rows.len() as f64;
        println!(
            "  {label:<32} max err/U {err:.2e} (exact core {worst:.2e}: {}), mean {mean:.4} s/sim on the 4 cases = {:.0}x the exact core's {:.1} us",
            if worst <= err { "more accurate" } else { "LESS accurate" },
            mean / ours,
            ours * 1e6
        );
    }
    for (id, ours) in &accuracy.exact_time {
        if let Some(c) = sc.cases.iter().find(|c| c.case == *id && c.method == "LSODA rtol 1e-6") {
            println!(
                "  {id:<16} LSODA rtol 1e-6 {:.4} s / exact core {:.1} us = {:.0}x",
                c.time,
                ours * 1e6,
                c.time / ours
            );
        }
    }
    let Some(sw) = &sc.sweep else {
        println!("  (no sweep in the SciPy JSON)");
        return;
    };
    for (k2, ours) in &sweep.per_k2 {
        if let Some(theirs) = sw.per_sim_at(*k2) {
            println!(
                "  Table 1 sweep k2 = {k2:<5} {} {theirs:.4} s/sim / exact core {:.1} us/sim = {:.0}x",
                sw.method,
                ours * 1e6,
                theirs / ours
            );
        }
    }
    let (seq, n) = (sweep.sequential, sweep.n as f64);
    println!(
        "RATIO, Table 1 sweep, one core each: {} {:.2} ms/sim (mean of {} runs, each the best of {}) / exact core {:.1} us/sim (best pass; median {:.1}) = {:.0}x (median {:.0}x); target 1000x",
        sw.method,
        sw.per_sim * 1e3,
        sw.runs,
        sw.repeat,
        sweep.us(seq.best),
        sweep.us(seq.median),
        sw.per_sim / (seq.best / n),
        sw.per_sim / (seq.median / n)
    );
    println!(
        "RATIO, Table 1 sweep, SciPy on one core / the exact core's parallel sweep on all cores: {:.0}x (wall time per simulation {:.1} us)",
        sw.per_sim / (sweep.parallel.best / n),
        sweep.us(sweep.parallel.best)
    );
}

fn section_grid_scaling() {
    println!("-- scaling of the exact core with grid size (the Table 1 mix, parallel, in-process)");
    println!("{:>8} {:>12} {:>14}", "points", "wall s", "us/sim");
    for pts in [1usize, 10, 100, 1000, 10_000, 100_000] {
        // k̂ cycles through the four values, F over 0..10: the same mix at every size.
        let nf = (pts / K_RATIOS.len()).max(1);
        let spec = if pts < K_RATIOS.len() {
            vec![format!("k2={}", K_RATIOS[1]), "F=3.1".to_string()]
        } else {
            let k2: Vec<String> = K_RATIOS.iter().map(f64::to_string).collect();
            vec![
                format!("k2={}", k2.join(",")),
                format!("F=0:10:{}", 10.0 / (nf - 1).max(1) as f64),
            ]
        };
        let g = Grid::new(&[format!("m2={TABLE1_MASS_RATIO}")], &spec).unwrap();
        let len = g.len().min(pts.max(1));
        let (_, t) = time_it(|| run_points(&g, 0, len, None, &Progress::hidden()).unwrap());
        println!("{len:>8} {t:>12.4} {:>14.2}", t / len as f64 * 1e6);
    }
}

fn section_step_scaling() {
    println!("-- scaling with pulse length in steps (max_internal_step = T_p / N, one simulation)");
    println!("{:<18} {:>8} {:>12} {:>12}", "case", "steps", "us/sim", "ns/step");
    for (label, configuration, k2, f) in [("SDOF F=4", 1.0, 2.5, 4.0), ("2DOF k2.5 F3.1", 2.0, 2.5, 3.1)] {
        for n in [100usize, 1000, 10_000, 100_000] {
            let mut p = Params::default();
            for (name, v) in [
                ("k2", k2),
                ("m2", TABLE1_MASS_RATIO),
                ("F", f),
                ("configuration", configuration),
            ] {
                p.set(name, v).unwrap();
            }
            let tp = p.effective_pulse_duration();
            p.set("max_internal_step", tp / n as f64 * (1.0 + 1e-12)).unwrap();
            let reps = (200_000 / n).max(3);
            let (m, t) = time_it(|| {
                let mut m = None;
                for _ in 0..reps {
                    m = Some(metrics::run(black_box(&p), None).unwrap());
                }
                m.unwrap()
            });
            let steps = (tp / m.internal_step).round();
            let per = t / reps as f64;
            println!("{label:<18} {steps:>8} {:>12.1} {:>12.1}", per * 1e6, per / steps * 1e9);
        }
    }
}
