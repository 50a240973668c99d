//! The exact core against the paper's own numerical method, on the Table 1 sweep
//! (k̂ ∈ {0.4, 2.5, 10, 250} × F̂ from 0 to 10 in steps of 0.1, μ = 0.1, one pulse each).
//!
//! The paper's method: Coulomb friction smoothed as F·erf(a·v) with a = 1000 s/m, integrated by
//! an adaptive explicit Runge–Kutta method (MATLAB ode45 = Dormand–Prince 5(4)). Here that is a
//! Rust Dormand–Prince 5(4) with the standard step control (FSAL, error per component against
//! atol + rtol·|y|, step factor 0.9·err^(−1/5) within [0.2, 5]), steps clipped to the output times.
//!
//! `cargo bench -p benches --bench paper_method` first prints a summary (time per simulation and
//! the maximum error against the exact reference trajectories of host_tests/reference, for
//! each method; the whole Table 1 sweep with each, per k̂ with steps, events and set-up; the
//! speed ratio against SciPy; the scaling of the exact core with grid size and with pulse length
//! in steps), then runs the criterion benchmarks. `PAPER_METHOD_SUMMARY_ONLY=1` skips criterion;
//! `PAPER_METHOD_SKIP_SUMMARY=1` skips the summary. Times are wall times on a shared machine:
//! each figure is the best (and median) of repeated passes.
//!
//! The SciPy side runs in Python: `target/venv/bin/python benches/python/scipy_paper_method.py
//! --sweep-stride 1 --repeat 3 --sweep-repeat 3 --json target/scipy_paper_method.json` (a few
//! minutes); the summary reads that JSON (or `PAPER_METHOD_SCIPY_JSON=PATH`) and prints the
//! ratio of SciPy's time per simulation to the exact core's, one core each, on the lines
//! starting `RATIO`.

use criterion::Criterion;
use isolator_cli::grid::Grid;
use isolator_cli::metrics::{self, Runner};
use isolator_cli::sweep::{run_points, Progress};
use isolator_core::{Params, Simulator};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

const U: f64 = 10.0;
const K_RATIOS: [f64; 4] = [0.4, 2.5, 10.0, 250.0];

/// The four Table 1 reference cases: (id, k̂, F̂).
const CASES: [(&str, f64, f64); 4] = [
    ("tdof_k0.4_F0.6", 0.4, 0.6),
    ("tdof_k2.5_F3.1", 2.5, 3.1),
    ("tdof_k10_F5.3", 10.0, 5.3),
    ("tdof_k250_F4", 250.0, 4.0),
];

fn params(k2: f64, f: f64) -> Params {
    let mut p = Params::default();
    p.set("k2", k2).unwrap();
    p.set("m2", 0.1).unwrap();
    p.set("F", f).unwrap();
    p
}

/// A reference trajectory: times, absolute x1, x2, and the exact peak of |x1|.
struct Reference {
    time: Vec<f64>,
    x1: Vec<f64>,
    x2: Vec<f64>,
    peak_x1: f64,
}

fn reference(id: &str) -> Reference {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../host_tests/reference");
    let csv = std::fs::read_to_string(dir.join(format!("{id}.csv"))).unwrap();
    let mut r = Reference {
        time: vec![],
        x1: vec![],
        x2: vec![],
        peak_x1: 0.0,
    };
    for line in csv.lines().skip(1).filter(|l| !l.is_empty()) {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        r.time.push(v[0]);
        r.x1.push(v[2]);
        r.x2.push(v[4]);
    }
    let json = std::fs::read_to_string(dir.join(format!("{id}.json"))).unwrap();
    let after = json.split("\"peak_x1\":").nth(1).unwrap();
    r.peak_x1 = after.split([',', '}']).next().unwrap().trim().parse().unwrap();
    r
}

/// The two-DOF model with the paper's smoothed friction, in base-relative coordinates
/// y = [z1, z2, v1, v2] (m, m/s).
#[derive(Clone, Copy)]
struct ErfModel {
    m1: f64,
    m2: f64,
    k1: f64,
    k2: f64,
    f: f64,
    a: f64,
    /// Pulse: Ω (rad/s), acceleration amplitude (U/2)Ω² (m/s²), length T_p (s).
    omega: f64,
    amp: f64,
    tp: f64,
}

impl ErfModel {
    fn new(p: &Params, a: f64) -> Self {
        let tp = p.effective_pulse_duration();
        let omega = 2.0 * std::f64::consts::PI / tp;
        ErfModel {
            m1: p.m1,
            m2: p.m2,
            k1: p.k1,
            k2: p.k2,
            f: p.F,
            a,
            omega,
            amp: 0.5 * p.pulse_amplitude * omega * omega,
            tp,
        }
    }

    fn base(&self, t: f64) -> f64 {
        if t < self.tp {
            0.5 * U * (1.0 - (self.omega * t).cos())
        } else {
            0.0
        }
    }

    /// Derivative; `active`: inside the pulse (steps are clipped to its end, so a step's stages
    /// all see one side of the input's jump).
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; 4], active: bool) -> [f64; 4] {
        let ab = if active { self.amp * (self.omega * t).cos() } else { 0.0 };
        let spring = self.k2 * (y[0] - y[1]);
        let fr = self.f * libm::erf(self.a * y[3]);
        [
            y[2],
            y[3],
            -(self.k1 * y[0] + spring) / self.m1 - ab,
            (spring - fr) / self.m2 - ab,
        ]
    }
}

/// Counts of one adaptive integration.
#[derive(Clone, Copy, Default, Debug)]
struct Stats {
    accepted: u64,
    rejected: u64,
}

/// Dormand–Prince 5(4) from rest over [0, T_p]; returns the absolute (x1, x2) at `times` and the
/// largest |x1| over the accepted steps and outputs (what an ode45 user sees).
fn dp54(m: &ErfModel, times: &[f64], rtol: f64, atol: f64) -> (Vec<(f64, f64)>, f64, Stats) {
    const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    // 5th-order weights are the last row of A (FSAL); E = b5 − b4.
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    let mut y = [0.0f64; 4];
    let mut t = 0.0;
    let t_end = *times.last().unwrap();
    let mut h = 1e-5;
    let mut k = [[0.0f64; 4]; 7];
    k[0] = m.rhs(t, &y, true);
    let mut out = Vec::with_capacity(times.len());
    let mut next = 0;
    let mut peak: f64 = 0.0;
    let mut st = Stats::default();
    while next < times.len() && times[next] <= 0.0 {
        out.push((y[0] + m.base(0.0), y[1] + m.base(0.0)));
        next += 1;
    }
    // The pulse end is a kink of the input: land on it exactly, as on the output times.
    while t < t_end * (1.0 - 1e-15) {
        let active = t < m.tp;
        let target = times[next].min(if active { m.tp } else { t_end });
        let clipped = t + h >= target;
        let hs = if clipped { target - t } else { h };
        for s in 1..7 {
            let mut ys = y;
            for (j, kj) in k.iter().enumerate().take(s) {
                let a = A[s][j];
                if a != 0.0 {
                    for i in 0..4 {
                        ys[i] += hs * a * kj[i];
                    }
                }
            }
            k[s] = m.rhs(t + C[s] * hs, &ys, active);
        }
        let mut yn = y;
        for (j, kj) in k.iter().enumerate().take(6) {
            let b = A[6][j];
            if b != 0.0 {
                for i in 0..4 {
                    yn[i] += hs * b * kj[i];
                }
            }
        }
        // k[6] = f(t + h, yn) was computed as the 7th stage (FSAL).
        let mut err = 0.0f64;
        for i in 0..4 {
            let mut e = 0.0;
            for (j, kj) in k.iter().enumerate() {
                e += E[j] * kj[i];
            }
            let sc = atol + rtol * y[i].abs().max(yn[i].abs());
            err += (hs * e / sc).powi(2);
        }
        let err = (err / 4.0).sqrt();
        if err <= 1.0 {
            t = if clipped { target } else { t + hs };
            y = yn;
            k[0] = k[6];
            st.accepted += 1;
            let x1 = y[0] + m.base(t);
            peak = peak.max(x1.abs());
            if clipped && next < times.len() && target == times[next] {
                out.push((x1, y[1] + m.base(t)));
                next += 1;
            }
            if active && t >= m.tp {
                // The base acceleration jumps at the pulse end: restart the stages after it.
                k[0] = m.rhs(t, &y, false);
            }
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            // A step shortened to land on an output time does not shrink the next one.
            h = if clipped && hs < h { h.max(hs * fac) } else { hs * fac };
        } else {
            st.rejected += 1;
            h = hs * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
        }
    }
    (out, peak, st)
}

/// Max |x1 − ref|/U and |x2 − ref|/U over the reference grid, and |peak − ref peak|/U.
fn errors(r: &Reference, xs: &[(f64, f64)], peak: f64) -> (f64, f64) {
    let e =
        r.x1.iter()
            .zip(&r.x2)
            .zip(xs)
            .map(|((a, b), (x1, x2))| (x1 - a).abs().max((x2 - b).abs()))
            .fold(0.0, f64::max);
    (e / U, (peak - r.peak_x1).abs() / U)
}

/// The exact core at the reference output times.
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

fn table1_grid() -> Grid {
    Grid::new(
        &["m2=0.1".to_string()],
        &["k2=0.4,2.5,10,250".to_string(), "F=0:10:0.1".to_string()],
    )
    .unwrap()
}

fn time_it<R>(f: impl FnOnce() -> R) -> (R, f64) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64())
}

/// Best and median wall time (s) of `passes` calls of `f` (the machine is shared: the best is
/// the cost, the median shows the noise), and the last result.
fn best_median<R>(passes: usize, mut f: impl FnMut() -> R) -> (R, f64, f64) {
    let mut ts = Vec::with_capacity(passes);
    let mut last = None;
    for _ in 0..passes.max(1) {
        let (r, t) = time_it(&mut f);
        ts.push(t);
        last = Some(r);
    }
    ts.sort_by(f64::total_cmp);
    (last.unwrap(), ts[0], ts[ts.len() / 2])
}

/// The SciPy side, from the JSON of `benches/python/scipy_paper_method.py --json PATH`.
struct Scipy {
    path: PathBuf,
    /// (case, method, time s, max err/U, peak err/U).
    cases: Vec<(String, String, f64, f64, f64)>,
    sweep: Option<ScipySweep>,
}

/// SciPy's Table 1 sweep.
struct ScipySweep {
    method: String,
    runs: usize,
    /// Each point timed as the best of this many runs.
    repeat: usize,
    /// Mean time per simulation, s, overall and per k2.
    per_sim: f64,
    per_k2: Vec<(String, f64)>,
}

/// The value after `"key":` in a flat JSON object's text (a number or a string).
fn json_field<'a>(obj: &'a str, key: &str) -> Option<&'a str> {
    let rest = obj.split(&format!("\"{key}\":")).nth(1)?.trim_start();
    if let Some(r) = rest.strip_prefix('"') {
        return r.split('"').next();
    }
    rest.split([',', '}', '\n']).next().map(str::trim)
}

fn read_scipy() -> Option<Scipy> {
    let path = std::env::var_os("PAPER_METHOD_SCIPY_JSON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/scipy_paper_method.json"));
    let text = std::fs::read_to_string(&path).ok()?;
    let num = |o: &str, k: &str| json_field(o, k).and_then(|v| v.parse::<f64>().ok());
    let mut cases = vec![];
    let cases_text = text.split("\"cases\":").nth(1)?.split(']').next()?;
    for obj in cases_text.split('{').skip(1) {
        let get = || -> Option<_> {
            Some((
                json_field(obj, "case")?.to_string(),
                json_field(obj, "method")?.to_string(),
                num(obj, "time")?,
                num(obj, "max_err")?,
                num(obj, "peak_err")?,
            ))
        };
        cases.extend(get());
    }
    let sweep = text.split("\"sweep\":").nth(1).and_then(|sw| {
        let per_k2 = sw
            .split("\"per_k2\":")
            .nth(1)?
            .split('}')
            .next()?
            .split(',')
            .filter_map(|kv| {
                let (k, v) = kv.split_once(':')?;
                Some((
                    k.trim().trim_start_matches('{').trim().trim_matches('"').to_string(),
                    v.trim().parse().ok()?,
                ))
            })
            .collect();
        Some(ScipySweep {
            method: json_field(sw, "method")?.to_string(),
            runs: num(sw, "runs")? as usize,
            repeat: num(sw, "repeat").unwrap_or(1.0) as usize,
            per_sim: num(sw, "per_sim")?,
            per_k2,
        })
    });
    Some(Scipy { path, cases, sweep })
}

fn summary() {
    println!("== paper_method summary (2-core shared machine; wall times, best and median of repeated passes)");
    println!("-- accuracy and cost per simulation on the four Table 1 reference cases");
    println!(
        "{:<16} {:<26} {:>12} {:>12} {:>12} {:>10} {:>8}",
        "case", "method", "time/sim", "max err/U", "peak err/U", "steps", "rejects"
    );
    let methods: [(&str, f64, f64); 3] = [
        ("DP54 erf a=1000 rtol 1e-3", 1e-3, 1e-6),
        ("DP54 erf a=1000 rtol 1e-6", 1e-6, 1e-9),
        ("DP54 erf a=1000 rtol 1e-9", 1e-9, 1e-12),
    ];
    let mut worst_exact: (f64, f64) = (0.0, 0.0);
    let mut worst_dp = [(0.0f64, 0.0f64); 3];
    // Per case: the exact core's time per simulation with the sweep's metrics, s.
    let mut exact_case_time = vec![];
    for (id, k, f) in CASES {
        let r = reference(id);
        let p = params(k, f);
        let reps = 50;
        let ((xs, peak), t, _) = best_median(5, || {
            let mut last = None;
            for _ in 0..reps {
                last = Some(exact(black_box(&p), &r.time));
            }
            last.unwrap()
        });
        let (e, pe) = errors(&r, &xs, peak);
        worst_exact = (worst_exact.0.max(e), worst_exact.1.max(pe));
        let (m1, t1, _) = best_median(5, || {
            let mut m = None;
            for _ in 0..reps {
                m = Some(metrics::run(black_box(&p), None).unwrap());
            }
            m.unwrap()
        });
        exact_case_time.push((id, t1 / reps as f64, e));
        println!(
            "{id:<16} {:<26} {:>9.1} us {e:>12.2e} {pe:>12.2e} {:>10} {:>8}",
            "exact core, 200 outputs",
            t / reps as f64 * 1e6,
            xs.len() - 1,
            0
        );
        println!(
            "{id:<16} {:<26} {:>9.1} us {:>12} {:>12.2e} {:>10} {:>8}",
            "exact core, sweep metrics",
            t1 / reps as f64 * 1e6,
            "-",
            (m1.peak_x1 - r.peak_x1).abs() / U,
            (p.effective_pulse_duration() / m1.internal_step).round(),
            0
        );
        for (i, (name, rtol, atol)) in methods.iter().enumerate() {
            let m = ErfModel::new(&p, 1000.0);
            let ((xs, peak, st), t, _) = best_median(3, || dp54(&m, &r.time, *rtol, *atol));
            let (e, pe) = errors(&r, &xs, peak);
            worst_dp[i] = (worst_dp[i].0.max(e), worst_dp[i].1.max(pe));
            println!(
                "{id:<16} {name:<26} {:>9.1} us {e:>12.2e} {pe:>12.2e} {:>10} {:>8}",
                t * 1e6,
                st.accepted,
                st.rejected
            );
        }
    }
    println!(
        "worst over the cases: exact core max err/U {:.2e}, peak err/U {:.2e}",
        worst_exact.0, worst_exact.1
    );
    for (i, (name, _, _)) in methods.iter().enumerate() {
        println!(
            "worst over the cases: {name}: max err/U {:.2e}, peak err/U {:.2e}",
            worst_dp[i].0, worst_dp[i].1
        );
    }

    println!("-- the whole Table 1 sweep (404 simulations, in-process; best / median of the passes)");
    let g = table1_grid();
    let n = g.len();
    let ps: Vec<Params> = (0..n).map(|k| g.params(k).unwrap()).collect();
    let passes = 21;
    println!(
        "{:<8} {:>7} {:>9} {:>11} {:>15} {:>9}",
        "k2", "steps", "events", "set-up us", "us/sim best/med", "ns/step"
    );
    let mut seq_sum = 0.0;
    let mut per_k2 = vec![];
    for (i, k2) in K_RATIOS.iter().enumerate() {
        let part = &ps[i * 101..(i + 1) * 101];
        let (_, setup, _) = best_median(passes, || {
            for p in part.iter().take(20) {
                black_box(Simulator::<f64>::new(black_box(p), p.effective_pulse_duration()).unwrap());
            }
        });
        let (ms, t, tm) = best_median(passes, || {
            let mut runner = Runner::new();
            part.iter()
                .map(|p| runner.run(black_box(p), None).unwrap())
                .collect::<Vec<_>>()
        });
        let steps = ms
            .iter()
            .zip(part)
            .map(|(m, p)| (p.effective_pulse_duration() / m.internal_step).round())
            .sum::<f64>()
            / part.len() as f64;
        let events = ms.iter().map(|m| m.events as f64).sum::<f64>() / part.len() as f64;
        let per = t / part.len() as f64;
        seq_sum += t;
        per_k2.push((*k2, per));
        println!(
            "{k2:<8} {steps:>7.0} {events:>9.2} {:>11.2} {:>7.1} / {:<6.1} {:>9.1}",
            setup / 20.0 * 1e6,
            per * 1e6,
            tm / part.len() as f64 * 1e6,
            per / steps * 1e9,
        );
    }
    println!("(set-up: Simulator::new alone, its two matrix exponentials; the sweep pays it once per k2 and thread)");
    let (_, t_seq, t_seq_med) = best_median(passes, || {
        let mut runner = Runner::new();
        for p in &ps {
            black_box(runner.run(black_box(p), None).unwrap());
        }
    });
    let (_, t_fresh, t_fresh_med) = best_median(passes, || {
        for p in &ps {
            black_box(metrics::run(black_box(p), None).unwrap());
        }
    });
    let (_, t_par, t_par_med) = best_median(passes, || run_points(&g, 0, n, None, &Progress::hidden()).unwrap());
    let us = |t: f64| t / n as f64 * 1e6;
    println!(
        "exact core, sequential, one reused simulator (a sweep worker): {n} runs {:.4} s best, {:.4} s median: {:.1} us/sim best, {:.1} median",
        t_seq,
        t_seq_med,
        us(t_seq),
        us(t_seq_med)
    );
    println!(
        "exact core, sequential, a fresh simulator per run (metrics::run): {:.4} s best, {:.4} s median: {:.1} us/sim best, {:.1} median",
        t_fresh,
        t_fresh_med,
        us(t_fresh),
        us(t_fresh_med)
    );
    println!(
        "exact core, parallel (run_points, rayon, all cores): {:.4} s best, {:.4} s median: {:.1} us/sim of wall time best, {:.1} median",
        t_par,
        t_par_med,
        us(t_par),
        us(t_par_med)
    );
    println!("(the per-k2 rows sum to {:.4} s)", seq_sum);
    for (name, rtol, atol) in methods.iter().take(2) {
        let (steps, t) = time_it(|| {
            let mut steps = 0;
            for k in 0..n {
                let p = g.params(k).unwrap();
                let m = ErfModel::new(&p, 1000.0);
                let times: Vec<f64> = (0..=200).map(|i| m.tp * i as f64 / 200.0).collect();
                steps += dp54(&m, &times, *rtol, *atol).2.accepted;
            }
            steps
        });
        println!(
            "{name}: {n} runs sequential {t:.3} s ({:.1} us/sim, {} steps/sim on average), {:.0}x the exact core's time",
            t / n as f64 * 1e6,
            steps / n as u64,
            t / t_seq
        );
    }

    println!("-- speed ratio against SciPy (the paper's method: erf a = 1000, solve_ivp), per simulation");
    match read_scipy() {
        None => println!(
            "no SciPy results: run `target/venv/bin/python benches/python/scipy_paper_method.py --sweep-stride 1 --repeat 3 --sweep-repeat 3 --json target/scipy_paper_method.json` (or set PAPER_METHOD_SCIPY_JSON)"
        ),
        Some(sc) => {
            println!("from {}", sc.path.display());
            // Accuracy on the reference cases: the exact core against every SciPy method.
            let mut labels: Vec<&str> = vec![];
            for c in &sc.cases {
                if !labels.contains(&c.1.as_str()) {
                    labels.push(&c.1);
                }
            }
            for label in &labels {
                let rows: Vec<_> = sc.cases.iter().filter(|c| c.1 == *label).collect();
                let err = rows.iter().map(|c| c.3).fold(0.0, f64::max);
                let mean = rows.iter().map(|c| c.2).sum::<f64>() / rows.len() as f64;
                let ours = exact_case_time.iter().map(|c| c.1).sum::<f64>() / exact_case_time.len() as f64;
                println!(
                    "  {label:<32} max err/U {err:.2e} (exact core {:.2e}: {}), mean {:.4} s/sim on the 4 cases = {:.0}x the exact core's {:.1} us",
                    worst_exact.0,
                    if worst_exact.0 <= err { "more accurate" } else { "LESS accurate" },
                    mean,
                    mean / ours,
                    ours * 1e6
                );
            }
            for (id, ours, _) in &exact_case_time {
                if let Some(c) = sc.cases.iter().find(|c| c.0 == *id && c.1 == "LSODA rtol 1e-6") {
                    println!(
                        "  {id:<16} LSODA rtol 1e-6 {:.4} s / exact core {:.1} us = {:.0}x",
                        c.2,
                        ours * 1e6,
                        c.2 / ours
                    );
                }
            }
            match &sc.sweep {
                Some(ScipySweep {
                    method,
                    runs,
                    repeat,
                    per_sim: per,
                    per_k2: per_k2_sc,
                }) => {
                    for (k2, ours) in &per_k2 {
                        if let Some((_, theirs)) = per_k2_sc.iter().find(|(k, _)| k.parse::<f64>().ok() == Some(*k2)) {
                            println!(
                                "  Table 1 sweep k2 = {k2:<5} {method} {theirs:.4} s/sim / exact core {:.1} us/sim = {:.0}x",
                                ours * 1e6,
                                theirs / ours
                            );
                        }
                    }
                    println!(
                        "RATIO, Table 1 sweep, one core each: {method} {:.2} ms/sim (mean of {runs} runs, each the best of {repeat}) / exact core {:.1} us/sim (best pass; median {:.1}) = {:.0}x (median {:.0}x); target 1000x",
                        per * 1e3,
                        us(t_seq),
                        us(t_seq_med),
                        per / (t_seq / n as f64),
                        per / (t_seq_med / n as f64)
                    );
                    println!(
                        "RATIO, Table 1 sweep, SciPy on one core / the exact core's parallel sweep on all cores: {:.0}x (wall time per simulation {:.1} us)",
                        per / (t_par / n as f64),
                        us(t_par)
                    );
                }
                None => println!("  (no sweep in the SciPy JSON)"),
            }
        }
    }

    println!("-- scaling of the exact core with grid size (the Table 1 mix, parallel, in-process)");
    println!("{:>8} {:>12} {:>14}", "points", "wall s", "us/sim");
    for pts in [1usize, 10, 100, 1000, 10_000, 100_000] {
        // k̂ cycles through the four values, F over 0..10: the same mix at every size.
        let nf = (pts / 4).max(1);
        let spec = if pts < 4 {
            vec![format!("k2={}", K_RATIOS[1]), "F=3.1".to_string()]
        } else {
            vec![
                "k2=0.4,2.5,10,250".to_string(),
                format!("F=0:10:{}", 10.0 / (nf - 1).max(1) as f64),
            ]
        };
        let g = Grid::new(&["m2=0.1".to_string()], &spec).unwrap();
        let len = g.len().min(pts.max(1));
        let (_, t) = time_it(|| run_points(&g, 0, len, None, &Progress::hidden()).unwrap());
        println!("{len:>8} {t:>12.4} {:>14.2}", t / len as f64 * 1e6);
    }
    println!("-- scaling with pulse length in steps (max_internal_step = T_p / N, one simulation)");
    println!("{:<18} {:>8} {:>12} {:>12}", "case", "steps", "us/sim", "ns/step");
    for (label, conf, k2, f) in [("SDOF F=4", 1.0, 2.5, 4.0), ("2DOF k2.5 F3.1", 2.0, 2.5, 3.1)] {
        for n in [100usize, 1000, 10_000, 100_000] {
            let mut p = params(k2, f);
            p.set("configuration", conf).unwrap();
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

fn benches(c: &mut Criterion) {
    let g = table1_grid();
    let n = g.len();
    let ps: Vec<Params> = (0..n).map(|k| g.params(k).unwrap()).collect();
    let mut group = c.benchmark_group("paper_method");
    group.sample_size(10);
    group.bench_function("exact_table1_sweep_404_sequential", |b| {
        b.iter(|| {
            for p in &ps {
                black_box(metrics::run(black_box(p), None).unwrap());
            }
        })
    });
    group.bench_function("exact_table1_sweep_404_sequential_reused", |b| {
        b.iter(|| {
            let mut runner = Runner::new();
            for p in &ps {
                black_box(runner.run(black_box(p), None).unwrap());
            }
        })
    });
    group.bench_function("exact_table1_sweep_404_parallel", |b| {
        b.iter(|| black_box(run_points(&g, 0, n, None, &Progress::hidden()).unwrap()))
    });
    for (id, k, f) in CASES {
        let p = params(k, f);
        group.bench_function(format!("exact_one_sim/{id}"), |b| {
            b.iter(|| black_box(metrics::run(black_box(&p), None).unwrap()))
        });
        let m = ErfModel::new(&p, 1000.0);
        let times: Vec<f64> = (0..=200).map(|i| m.tp * i as f64 / 200.0).collect();
        group.bench_function(format!("dp54_erf_a1000_rtol1e-6/{id}"), |b| {
            b.iter(|| black_box(dp54(black_box(&m), &times, 1e-6, 1e-9)))
        });
    }
    group.finish();
}

fn main() {
    if std::env::var_os("PAPER_METHOD_SKIP_SUMMARY").is_none() {
        summary();
    }
    if std::env::var_os("PAPER_METHOD_SUMMARY_ONLY").is_some() {
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c);
    c.final_summary();
}
