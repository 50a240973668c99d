//! The analyses behind the paper's numbers: the models it runs, friction sweeps, optima,
//! full-stick thresholds, acceleration jumps and the smoothed law, each returning a named row.
//! Peaks are in m (SI) unless a field says `_over_u` (normalised by [`U`], as the paper).

use super::published::{StickPublished, Table1Published, PAPER_SMOOTHING, TABLE1_MASS_RATIO, U};
use crate::backend::native::Native;
use crate::backend::Backend;
use crate::grid::{self, Grid};
use crate::metrics::{self, RunMetrics};
use crate::optimize::{minimize, Optimum};
use crate::scenario::Scenario;
use crate::sweep::run_points;
use crate::trajectory::Trajectory;
use anyhow::{anyhow, Context, Result};
use isolator_core::{param_index, Params};

/// Parameters from `(name, value)` pairs over the defaults.
pub fn params(sets: &[(&str, f64)]) -> Result<Params> {
    let mut p = Params::default();
    for (n, v) in sets {
        p.set(n, *v).with_context(|| format!("{n} = {v}"))?;
    }
    p.validate()?;
    Ok(p)
}

/// The single-DOF benchmark with friction F (N).
pub fn sdof(f: f64) -> Result<Params> {
    params(&[("configuration", 1.0), ("F", f)])
}

/// The two-DOF design: stiffness ratio k̂, mass ratio μ, friction F (N).
pub fn tdof(k: f64, mu: f64, f: f64) -> Result<Params> {
    params(&[("configuration", 2.0), ("k2", k), ("m2", mu), ("F", f)])
}

/// The friction values 0, df, … up to `hi` (N), as `--sweep F=0:HI:DF` gives them.
pub fn frictions(hi: f64, df: f64) -> Vec<f64> {
    grid::range(0.0, hi, df)
}

/// One run per friction value (N), in parallel, in order.
pub fn sweep_friction(base: &Params, fs: &[f64]) -> Result<Vec<RunMetrics>> {
    let f = param_index("F").ok_or_else(|| anyhow!("the core has no parameter `F`"))?;
    let grid = Grid::single_axis(base, f, fs.to_vec());
    run_points(&grid, 0, fs.len(), None, &indicatif::ProgressBar::hidden())
}

/// The time history of one pulse, `n` output intervals.
pub fn history(p: &Params, n: usize) -> Result<Trajectory> {
    let tp = p.effective_pulse_duration();
    let sc = Scenario {
        params: *p,
        stop_time: tp,
        output_interval: tp / n as f64,
        input: None,
    };
    sc.check()?;
    Native.run(&sc)
}

/// Smallest F (N, to `tol`) at which the friction mass stays stuck for the whole pulse (no
/// transition at all), by bisection: the stuck motion does not depend on F, so this is a
/// threshold (the largest friction force the stuck mass needs).
pub fn full_stick_friction(make: &dyn Fn(f64) -> Result<Params>, tol: f64) -> Result<f64> {
    let stuck = |f: f64| -> Result<bool> { Ok(metrics::run(&make(f)?, None)?.events == 0) };
    let (mut a, mut b) = (0.0, 1.0);
    while !stuck(b)? {
        a = b;
        b *= 2.0;
        if b > 1e6 {
            return Err(anyhow!("the mass never sticks for F up to 1e6"));
        }
    }
    while b - a > tol {
        let c = 0.5 * (a + b);
        if stuck(c)? {
            b = c;
        } else {
            a = c;
        }
    }
    Ok(b)
}

/// Relative tolerance at which a peak curve reads as flat on the paper's plots.
pub const SETTLE_TOL: f64 = 1e-3;

/// Where the peak-versus-friction curves of one 2-DOF design stop changing on a plot (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settled {
    /// From here on peak_x1 stays within [`SETTLE_TOL`] of its fully stuck value.
    pub primary: f64,
    /// From here on all of peak_x1, peak_x2 and peak_rel do.
    pub all: f64,
}

/// [`Settled`] for the 2-DOF (k̂, μ): the smallest F on the grid 0, df, … below the full-stick
/// friction `f_stick` (N) from which the peaks stay within [`SETTLE_TOL`] of their values when
/// fully stuck.
pub fn settle_friction(k: f64, mu: f64, f_stick: f64, df: f64) -> Result<Settled> {
    let stuck = metrics::run(&tdof(k, mu, f_stick + 1.0)?, None)?;
    let mut fs = frictions(f_stick, df);
    fs.push(f_stick);
    let ms = sweep_friction(&tdof(k, mu, 0.0)?, &fs)?;
    let near = |a: f64, b: f64| (a - b).abs() <= SETTLE_TOL * b.abs();
    let first_settled = |ok: &dyn Fn(&RunMetrics) -> bool| -> f64 {
        let mut i = ms.len();
        while i > 0 && ok(&ms[i - 1]) {
            i -= 1;
        }
        fs[i.min(fs.len() - 1)]
    };
    Ok(Settled {
        primary: first_settled(&|m: &RunMetrics| near(m.peak_x1, stuck.peak_x1)),
        all: first_settled(&|m: &RunMetrics| {
            near(m.peak_x1, stuck.peak_x1) && near(m.peak_x2, stuck.peak_x2) && near(m.peak_rel, stuck.peak_rel)
        }),
    })
}

/// The friction that minimises the primary peak: the Table 1 scan (F̂ from 0 to 10 in steps
/// of 0.1), then golden section to 1e-4.
pub fn optimum(p: &Params) -> Result<Optimum> {
    minimize(p, "F", 0.0, 10.0, "peak_x1", 101, Some(1e-4), None)
}

/// The single-DOF benchmark at its optimum friction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SdofOptimum {
    /// F̂_opt, N.
    pub f_opt: f64,
    /// Peak y/U there.
    pub peak_over_u: f64,
}

/// [`optimum`] of the single-DOF benchmark.
pub fn sdof_optimum() -> Result<SdofOptimum> {
    let o = optimum(&sdof(0.0)?)?;
    Ok(SdofOptimum {
        f_opt: o.value,
        peak_over_u: o.objective / U,
    })
}

/// The peak y1/U of one run.
pub fn peak_over_u(p: &Params) -> Result<f64> {
    Ok(metrics::run(p, None)?.peak_x1 / U)
}

/// One row of Table 1: our optimum beside the published one.
#[derive(Clone, Debug)]
pub struct Table1Row {
    pub published: Table1Published,
    /// Our F̂_opt, N.
    pub f_opt: f64,
    /// The primary peak at our F̂_opt, m, and the run's metrics there.
    pub peak_x1: f64,
    pub metrics: RunMetrics,
    /// The primary peak y1/U at the published F̂_opt, where there is one.
    pub peak_over_u_at_published: Option<f64>,
}

impl Table1Row {
    /// Stiffness ratio k̂.
    pub fn k2(&self) -> f64 {
        self.published.k2
    }

    /// The primary peak y1/U at our F̂_opt.
    pub fn peak_over_u(&self) -> f64 {
        self.peak_x1 / U
    }
}

/// Our optimum for the k̂ of a published row (μ = 0.1), and our peak at the published F̂_opt.
pub fn table1_row(published: &Table1Published) -> Result<Table1Row> {
    let k = published.k2;
    let opt = optimum(&tdof(k, TABLE1_MASS_RATIO, 0.0)?)?;
    let peak_over_u_at_published = match published.f_opt {
        Some(f) => Some(peak_over_u(&tdof(k, TABLE1_MASS_RATIO, f)?)?),
        None => None,
    };
    Ok(Table1Row {
        published: *published,
        f_opt: opt.value,
        peak_x1: opt.objective,
        metrics: opt.metrics,
        peak_over_u_at_published,
    })
}

/// Full stick of the secondary mass for one published (k̂, μ), N.
#[derive(Clone, Copy, Debug)]
pub struct StickRow {
    pub published: StickPublished,
    /// The smallest F̂ at which the mass stays stuck for the whole pulse (to 1e-6).
    pub full_stick: f64,
    /// Where the peak curves look flat on a plot (on the `df` grid).
    pub settled: Settled,
}

/// Our full-stick friction for a published (k̂, μ), to 1e-6, and where the curves settle on the
/// `df` grid (N).
pub fn stick_row(published: &StickPublished, df: f64) -> Result<StickRow> {
    let StickPublished { k2, m2, .. } = *published;
    let full_stick = full_stick_friction(&|f| tdof(k2, m2, f), 1e-6)?;
    Ok(StickRow {
        published: *published,
        full_stick,
        settled: settle_friction(k2, m2, full_stick, df)?,
    })
}

/// The largest a1 change per step (m/s²) at a common internal step `dt` (s) and at `dt`/4: a
/// jump that stays as the step shrinks is a discontinuity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jumps {
    pub at_dt: f64,
    pub at_quarter_dt: f64,
}

/// [`Jumps`] of `p` at the internal step `dt` (s) and `dt`/4.
pub fn jumps(p: &Params, dt: f64) -> Result<Jumps> {
    let at = |dt: f64| -> Result<f64> {
        let mut q = *p;
        q.set("max_internal_step", dt)?;
        Ok(metrics::run(&q, None)?.max_a1_jump)
    };
    Ok(Jumps {
        at_dt: at(dt)?,
        at_quarter_dt: at(dt / 4.0)?,
    })
}

/// Section 4.2: the primary acceleration's jumps of the 2-DOF design at its F̂_opt, beside the
/// SDOF benchmark's at its own.
#[derive(Clone, Copy, Debug)]
pub struct JumpRow {
    pub k2: f64,
    /// F̂_opt, N.
    pub f_opt: f64,
    pub two_dof: Jumps,
    pub sdof: Jumps,
}

/// The paper's erf-smoothed law (a = 1000 s/m, the core's RK4) against the exact one, at one
/// 2-DOF optimum (μ = 0.1).
#[derive(Clone, Copy, Debug)]
pub struct SmoothingRow {
    pub k2: f64,
    /// F̂, N.
    pub f: f64,
    pub exact_peak_over_u: f64,
    pub erf_peak_over_u: f64,
    pub exact_stick_fraction: f64,
    pub erf_stick_fraction: f64,
}

/// The 2-DOF (k̂, μ = 0.1) at friction `f` (N), with the exact and the paper's smoothed law.
pub fn smoothing_row(k: f64, f: f64) -> Result<SmoothingRow> {
    let mut p = tdof(k, TABLE1_MASS_RATIO, f)?;
    p.set("friction_law", 1.0)?;
    p.set("smoothing", PAPER_SMOOTHING)?;
    let exact = metrics::run(&tdof(k, TABLE1_MASS_RATIO, f)?, None)?;
    let erf = metrics::run(&p, None)?;
    Ok(SmoothingRow {
        k2: k,
        f,
        exact_peak_over_u: exact.peak_x1 / U,
        erf_peak_over_u: erf.peak_x1 / U,
        exact_stick_fraction: exact.stick_fraction,
        erf_stick_fraction: erf.stick_fraction,
    })
}
