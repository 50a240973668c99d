//! `isolator optimize`: the parameter value in [LO, HI] that minimises a run metric (the
//! paper's optimum friction F_opt of Table 1).
//!
//! The objective has kinks (a transition appears or vanishes) and flat floors (the mass
//! stuck throughout), so no derivatives are used: a uniform scan of `--scan` points (in
//! parallel) picks the best point, then a golden-section search in the bracket formed by its
//! two scan neighbours narrows it to `--tol`. Golden section needs only that the objective is
//! unimodal inside that bracket (kinks are fine); the best value ever evaluated is returned,
//! so refinement can never make the answer worse than the scan. When the smallest value is a
//! floor (several scan points equal within 1e-12 relative), the lowest parameter value on the
//! floor is returned, its left edge refined by bisection to `--tol`, and the floor reported.

use crate::grid::Grid;
use crate::metrics::{self, is_displacement, RunMetrics};
use crate::scenario::{apply_sets, param_by_name};
use crate::sweep::{check_backend, progress, run_points};
use anyhow::{anyhow, bail, Result};
use isolator_core::{param_index, Params, PARAMETERS};

#[derive(clap::Args, Debug, Clone)]
pub struct OptimizeArgs {
    /// Implementation to run; only `native` is supported.
    #[arg(long, default_value = "native", value_name = "BACKEND")]
    pub backend: String,
    /// Set a fixed parameter by its shared name (SI units; see `isolator params`). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// The metric to minimise (SI units), e.g. peak_x1 [m]; see the list below.
    #[arg(long, value_name = "METRIC")]
    pub minimize: String,
    /// The parameter to vary and its interval (SI units), e.g. --over F=0:10 [N].
    #[arg(long, value_name = "NAME=LO:HI")]
    pub over: String,
    /// Points of the initial uniform scan over [LO, HI] (>= 3).
    #[arg(long, default_value_t = 101, value_name = "N")]
    pub scan: usize,
    /// Tolerance of the refined parameter value, in its unit [default: (HI - LO) * 1e-5].
    #[arg(long, value_name = "DELTA")]
    pub tol: Option<f64>,
    /// End time of every run, s [default: the end of the pulse, T_p].
    #[arg(long, value_name = "SECONDS")]
    pub stop_time: Option<f64>,
}

/// Result of a minimisation.
#[derive(Clone, Debug)]
pub struct Optimum {
    pub name: String,
    /// The minimiser, in the parameter's unit.
    pub value: f64,
    /// The objective there, in the metric's unit.
    pub objective: f64,
    pub metrics: RunMetrics,
    /// The scan: (parameter value, objective).
    pub scan: Vec<(f64, f64)>,
    /// When the minimum is a flat floor: its extent on the scan grid.
    pub floor: Option<(f64, f64)>,
    /// Bracket refined, and the tolerance reached.
    pub bracket: (f64, f64),
    pub tol: f64,
    pub evaluations: usize,
}

/// Parses `NAME=LO:HI`.
pub fn parse_over(s: &str) -> Result<(String, usize, f64, f64)> {
    let (name, range) = s
        .split_once('=')
        .ok_or_else(|| anyhow!("--over `{s}`: expected NAME=LO:HI, for example --over F=0:10"))?;
    let name = name.trim();
    let i = param_by_name(name, &format!("--over {s}"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| anyhow!("--over {s}: bad range, expected LO:HI"))?;
    let num = |v: &str, what: &str| -> Result<f64> {
        let x: f64 = v
            .trim()
            .parse()
            .map_err(|_| anyhow!("--over {s}: bad range, {what} `{v}` is not a number"))?;
        if !x.is_finite() {
            bail!("--over {s}: bad range, {what} `{v}` is not finite");
        }
        Ok(x)
    };
    let (lo, hi) = (num(lo, "LO")?, num(hi, "HI")?);
    if hi <= lo {
        bail!("--over {s}: bad range, HI {hi} must be above LO {lo}");
    }
    Ok((name.to_string(), i, lo, hi))
}

/// Minimises `objective` over parameter `name` in [lo, hi] (see the module doc).
#[allow(clippy::too_many_arguments)]
pub fn minimize(
    base: &Params,
    name: &str,
    lo: f64,
    hi: f64,
    objective: &str,
    scan: usize,
    tol: Option<f64>,
    stop_time: Option<f64>,
) -> Result<Optimum> {
    let index = param_index(name).ok_or_else(|| anyhow!("unknown parameter `{name}`"))?;
    if metrics::metric_index(objective).is_none() {
        bail!(
            "--minimize `{objective}`: unknown metric; known metrics: {}",
            metrics::metric_names()
        );
    }
    if scan < 3 {
        bail!("--scan must be >= 3 (got {scan})");
    }
    let tol = tol.unwrap_or((hi - lo) * 1e-5);
    if !(tol.is_finite() && tol > 0.0) {
        bail!("--tol must be a finite number > 0 (got {tol})");
    }
    for v in [lo, hi] {
        let mut p = *base;
        p.set_index(index, v)
            .map_err(|e| anyhow!("--over {name}={lo}:{hi}: {e}"))?;
    }
    let eval = |x: f64| -> Result<RunMetrics> {
        let mut p = *base;
        p.set_index(index, x).map_err(|e| anyhow!("{name} = {x}: {e}"))?;
        p.validate().map_err(|e| anyhow!("{name} = {x}: {e}"))?;
        metrics::run(&p, stop_time).map_err(|e| anyhow!("{name} = {x}: {e}"))
    };
    let f = |m: &RunMetrics| m.get(objective).unwrap_or(f64::NAN);

    // The scan, in parallel (the grid of one axis whose values are exactly lo + i·step).
    let step = (hi - lo) / (scan - 1) as f64;
    let xs: Vec<f64> = (0..scan)
        .map(|i| if i + 1 == scan { hi } else { lo + i as f64 * step })
        .collect();
    let grid = Grid::single_axis(base, index, xs.clone());
    let pb = progress(scan, "scan");
    let ms = run_points(&grid, 0, scan, stop_time, &pb)?;
    pb.finish_and_clear();
    let fs: Vec<f64> = ms.iter().map(f).collect();
    if let Some(i) = fs.iter().position(|v| !v.is_finite()) {
        bail!("the metric {objective} is not finite at {name} = {}", xs[i]);
    }
    let fmin = fs.iter().copied().fold(f64::INFINITY, f64::min);
    let same = |v: f64| (v - fmin).abs() <= 1e-12 * fmin.abs().max(1e-300);
    let first = fs.iter().position(|&v| same(v)).expect("a minimum exists");
    let last = fs.iter().rposition(|&v| same(v)).expect("a minimum exists");
    let mut evals = scan;
    let mut best = (xs[first], ms[first]);
    let floor = (last > first).then(|| (xs[first], xs[last]));
    let bracket;
    if floor.is_some() {
        // Left edge of the floor: bisection between the last scan point above it and the first on it.
        if first == 0 {
            bracket = (xs[0], xs[0]);
        } else {
            let (mut a, mut b) = (xs[first - 1], xs[first]);
            while b - a > tol {
                let c = 0.5 * (a + b);
                let m = eval(c)?;
                evals += 1;
                if same(f(&m)) || f(&m) < fmin {
                    b = c;
                    if f(&m) <= f(&best.1) {
                        best = (c, m);
                    }
                } else {
                    a = c;
                }
            }
            if best.0 > b {
                best = (b, eval(b)?);
                evals += 1;
            }
            bracket = (a, b);
        }
    } else {
        // Golden-section search in the scan neighbours' bracket.
        let (mut a, mut b) = (xs[first.saturating_sub(1)], xs[(first + 1).min(scan - 1)]);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        let (mut mc, mut md) = (eval(c)?, eval(d)?);
        evals += 2;
        for (x, m) in [(c, mc), (d, md)] {
            if f(&m) < f(&best.1) {
                best = (x, m);
            }
        }
        while b - a > tol {
            if f(&mc) <= f(&md) {
                b = d;
                d = c;
                md = mc;
                c = b - g * (b - a);
                mc = eval(c)?;
            } else {
                a = c;
                c = d;
                mc = md;
                d = a + g * (b - a);
                md = eval(d)?;
            }
            evals += 1;
            for (x, m) in [(c, mc), (d, md)] {
                if f(&m) < f(&best.1) {
                    best = (x, m);
                }
            }
        }
        bracket = (a, b);
    }
    Ok(Optimum {
        name: name.to_string(),
        value: best.0,
        objective: f(&best.1),
        metrics: best.1,
        scan: xs.into_iter().zip(fs).collect(),
        floor,
        bracket,
        tol,
        evaluations: evals,
    })
}

/// Decimals that show a value to `tol`.
pub fn decimals(tol: f64) -> usize {
    (-tol.log10()).ceil().clamp(0.0, 15.0) as usize
}

/// `isolator optimize`: returns the text it prints; the last line is `NAME=VALUE METRIC=VALUE`.
pub fn optimize(a: &OptimizeArgs) -> Result<String> {
    check_backend(&a.backend, "optimize")?;
    let (name, _, lo, hi) = parse_over(&a.over)?;
    let mut base = Params::default();
    apply_sets(&mut base, &a.sets)?;
    a.stop_time.map(metrics::check_stop_time).transpose()?;
    let o = minimize(&base, &name, lo, hi, &a.minimize, a.scan, a.tol, a.stop_time)?;
    let unit = metrics::METRICS[metrics::metric_index(&a.minimize).expect("checked")].unit;
    let punit = PARAMETERS[param_index(&name).expect("checked")].unit;
    let dp = decimals(o.tol);
    let mut s = String::new();
    let (si, sv) = o
        .scan
        .iter()
        .copied()
        .fold((f64::NAN, f64::INFINITY), |b, p| if p.1 < b.1 { p } else { b });
    s.push_str(&format!(
        "scan: {} points of {name} over [{lo}, {hi}] {punit}: best {name}={si} {}={sv:.9} {unit}\n",
        o.scan.len(),
        a.minimize
    ));
    match o.floor {
        Some((f0, f1)) => s.push_str(&format!(
            "flat floor: {} is minimal over {name} in [{f0}, {f1}] on the scan; reporting its left edge, refined by bisection to {:.1e} {punit}\n",
            a.minimize, o.tol
        )),
        None => s.push_str(&format!(
            "refine: golden-section search in [{}, {}] to {:.1e} {punit}, {} runs in all\n",
            o.bracket.0, o.bracket.1, o.tol, o.evaluations
        )),
    }
    let m = &o.metrics;
    s.push_str(&format!(
        "at the optimum: peak_x1={:.9} m peak_x2={:.9} m peak_rel={:.9} m max_a1_jump={:.6} m/s2 stick_fraction={:.4} events={}\n",
        m.peak_x1, m.peak_x2, m.peak_rel, m.max_a1_jump, m.stick_fraction, m.events
    ));
    let u = base.pulse_amplitude;
    if is_displacement(&a.minimize) && u > 0.0 {
        s.push_str(&format!(
            "normalised: {}/pulse_amplitude = {:.6} (the paper's y/U of Table 1; the last line is in SI, {unit})\n",
            a.minimize,
            o.objective / u
        ));
    } else {
        s.push_str(&format!("the last line is in SI units ({punit}, {unit})\n"));
    }
    s.push_str(&format!("{name}={:.dp$} {}={:.9}\n", o.value, a.minimize, o.objective));
    Ok(s)
}
