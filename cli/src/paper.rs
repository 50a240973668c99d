//! `isolator paper --out DIR`: the paper's figures 2, 3, 5, 6, 7, 8 and Table 1 regenerated
//! with the exact core (CSV + SVG + PNG), and `DIR/report.md` putting every published number
//! beside ours with the difference explained.
//!
//! Defaults m1 = k1 = 1 make the physical values equal to the paper's nondimensional ones
//! (F̂ = F, k̂ = k2, μ = m2, U = pulse_amplitude = 10, τ = t); displacements in the figures and
//! tables are normalised by U as in the paper, the CSV columns are SI.

use crate::backend::native::Native;
use crate::backend::Backend;
use crate::grid::Grid;
use crate::metrics::{self, RunMetrics};
use crate::optimize::{minimize, Optimum};
use crate::plot::{line_plot, Series};
use crate::scenario::Scenario;
use crate::sweep::{progress, run_points};
use crate::trajectory::{format_number, Trajectory};
use anyhow::{anyhow, Context, Result};
use isolator_core::Params;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug, Clone)]
pub struct PaperArgs {
    /// Output directory (created): figN*.csv/.svg/.png, table1.csv and report.md.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Spacing of the friction values in the peak-versus-friction maps (figures 3, 5, 8), N
    /// (= the paper's F̂ with m1 = 1, g = 1).
    #[arg(long, default_value_t = 0.05, value_name = "NEWTONS")]
    pub df: f64,
    /// Write SVG only (no PNG renderings).
    #[arg(long)]
    pub no_png: bool,
}

/// The paper's amplitude U (nondimensional base input magnitude), m.
pub const U: f64 = 10.0;
/// Stiffness ratios k̂ of figures 5, 8 and Table 1.
pub const K_RATIOS: [f64; 4] = [0.4, 2.5, 10.0, 250.0];
/// Mass ratios μ of figure 8.
pub const MASS_RATIOS: [f64; 3] = [0.1, 0.32, 1.0];

/// Table 1 as published: (k̂, F_opt, peak y1/U at F_opt); `None` where the text gives no number.
pub const TABLE1_PUBLISHED: [(f64, Option<f64>, Option<f64>); 4] = [
    (0.4, Some(0.6), Some(1.56)),
    (2.5, Some(3.1), None),
    (10.0, Some(5.3), None),
    (250.0, None, Some(0.99)),
];

/// Published friction for full stick of the secondary mass: (k̂, μ, F̂).
pub const STICK_PUBLISHED: [(f64, f64, f64); 6] = [
    (0.4, 0.1, 3.5),
    (0.4, 0.32, 2.3),
    (0.4, 1.0, 2.1),
    (2.5, 0.1, 9.0),
    (10.0, 0.1, 9.0),
    (250.0, 0.1, 9.0),
];

/// Parameters from `(name, value)` pairs over the defaults.
pub fn params(sets: &[(&str, f64)]) -> Result<Params> {
    let mut p = Params::default();
    for (n, v) in sets {
        p.set(n, *v).map_err(|e| anyhow!("{n} = {v}: {e}"))?;
    }
    p.validate().map_err(|e| anyhow!("{e}"))?;
    Ok(p)
}

/// The single-DOF benchmark with friction F.
pub fn sdof(f: f64) -> Result<Params> {
    params(&[("configuration", 1.0), ("F", f)])
}

/// The two-DOF design: stiffness ratio k̂, mass ratio μ, friction F.
pub fn tdof(k: f64, mu: f64, f: f64) -> Result<Params> {
    params(&[("configuration", 2.0), ("k2", k), ("m2", mu), ("F", f)])
}

/// Values lo, lo + d, … up to hi (inclusive when on the grid), tidied to 12 digits.
pub fn range(lo: f64, hi: f64, d: f64) -> Vec<f64> {
    let n = ((hi - lo) / d + 1e-9).floor() as usize + 1;
    (0..n)
        .map(|i| format!("{:.11e}", lo + i as f64 * d).parse().unwrap_or(lo))
        .collect()
}

/// One run per friction value, in parallel, in order.
pub fn sweep_friction(base: &Params, fs: &[f64]) -> Result<Vec<RunMetrics>> {
    let mut grid = Grid::new(&[], &["F=0".to_string()])?;
    grid.base = *base;
    grid.axes[0].values = fs.to_vec();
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

/// Smallest F (to `tol`) at which the friction mass stays stuck for the whole pulse (no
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

/// Where the peak-versus-friction curves of the 2-DOF (k̂, μ) stop changing on a plot: the
/// smallest F on the grid 0, df, … below the full-stick friction `f_stick` beyond which
/// peak_x1 (first value), and all of peak_x1, peak_x2, peak_rel (second), stay within
/// [`SETTLE_TOL`] of their fully stuck values.
pub fn settle_friction(k: f64, mu: f64, f_stick: f64, df: f64) -> Result<(f64, f64)> {
    let stuck = metrics::run(&tdof(k, mu, f_stick + 1.0)?, None)?;
    let mut fs = range(0.0, f_stick, df);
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
    let s1 = first_settled(&|m: &RunMetrics| near(m.peak_x1, stuck.peak_x1));
    let s3 = first_settled(&|m: &RunMetrics| {
        near(m.peak_x1, stuck.peak_x1) && near(m.peak_x2, stuck.peak_x2) && near(m.peak_rel, stuck.peak_rel)
    });
    Ok((s1, s3))
}

/// Writes a CSV of numbers.
fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.iter().map(|v| format_number(*v)).collect::<Vec<_>>().join(","));
        s.push('\n');
    }
    std::fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))
}

/// What `paper` produced: files and the report's figures (also used by the tests).
#[derive(Clone, Debug, Default)]
pub struct PaperResults {
    pub files: Vec<PathBuf>,
    /// SDOF: peak/U at F = 0 and F = 4, and the full-stick friction.
    pub sdof_peak_f0: f64,
    pub sdof_peak_f4: f64,
    pub sdof_stick: f64,
    pub sdof_opt: (f64, f64),
    /// Table 1: (k̂, F_opt, peak/U at F_opt, peak/U at the published F_opt).
    pub table1: Vec<(f64, f64, f64, Option<f64>)>,
    /// (k̂, μ, full-stick F, F from which peak_x1 stays within 0.1 % of its stuck value, the
    /// same for all three peaks).
    pub stick: Vec<(f64, f64, f64, f64, f64)>,
    /// Section 4.2: (k̂, F_opt, 2-DOF jump, SDOF jump at its F_opt, at dt and dt/4).
    pub jumps: Vec<(f64, f64, [f64; 2], [f64; 2])>,
}

struct Out<'a> {
    dir: &'a Path,
    png: bool,
    files: Vec<PathBuf>,
}

impl Out<'_> {
    fn csv(&mut self, name: &str, header: &[&str], rows: &[Vec<f64>]) -> Result<()> {
        let p = self.dir.join(name);
        write_csv(&p, header, rows)?;
        self.files.push(p);
        Ok(())
    }

    fn plot(&mut self, stem: &str, title: &str, xl: &str, yl: &str, series: &[Series]) -> Result<()> {
        let svg = self.dir.join(format!("{stem}.svg"));
        line_plot(&svg, title, xl, yl, series)?;
        self.files.push(svg);
        if self.png {
            let png = self.dir.join(format!("{stem}.png"));
            line_plot(&png, title, xl, yl, series)?;
            self.files.push(png);
        }
        Ok(())
    }
}

fn col(t: &Trajectory, name: &str) -> Vec<f64> {
    t.series(name).unwrap_or_default()
}

fn scaled(v: &[f64], s: f64) -> Vec<f64> {
    v.iter().map(|x| x * s).collect()
}

/// Figure 2: SDOF displacement and acceleration histories for F̂ = 0, 1.5, 3.
fn figure2(o: &mut Out) -> Result<()> {
    let fs = [0.0, 1.5, 3.0];
    let hs: Vec<Trajectory> = fs.iter().map(|&f| history(&sdof(f)?, 1000)).collect::<Result<_>>()?;
    let t = col(&hs[0], "time");
    let mut rows = vec![];
    for (i, ti) in t.iter().enumerate() {
        let mut r = vec![*ti, hs[0].rows[i][1]];
        r.extend(hs.iter().map(|h| h.rows[i][Trajectory::column("x1").unwrap_or(4)]));
        r.extend(hs.iter().map(|h| h.rows[i][Trajectory::column("a1").unwrap_or(6)]));
        rows.push(r);
    }
    o.csv(
        "fig2.csv",
        &[
            "time", "x_base", "x1_F0", "x1_F1.5", "x1_F3", "a1_F0", "a1_F1.5", "a1_F3",
        ],
        &rows,
    )?;
    let xb = scaled(&col(&hs[0], "x_base"), 1.0 / U);
    let x: Vec<Vec<f64>> = hs.iter().map(|h| scaled(&col(h, "x1"), 1.0 / U)).collect();
    let a: Vec<Vec<f64>> = hs.iter().map(|h| col(h, "a1")).collect();
    let mut s = vec![Series {
        label: "base U(τ)/U".into(),
        x: &t,
        y: &xb,
    }];
    for (f, y) in fs.iter().zip(&x) {
        s.push(Series {
            label: format!("F̂ = {f}"),
            x: &t,
            y,
        });
    }
    o.plot(
        "fig2a",
        "Fig. 2(a) SDOF displacement, U = 10, Tp = T",
        "τ = ω t",
        "y / U",
        &s,
    )?;
    let s: Vec<Series> = fs
        .iter()
        .zip(&a)
        .map(|(f, y)| Series {
            label: format!("F̂ = {f}"),
            x: &t,
            y,
        })
        .collect();
    o.plot("fig2b", "Fig. 2(b) SDOF acceleration", "τ = ω t", "y''", &s)
}

/// Peak-versus-friction map rows: (F, metrics).
fn map_rows(fs: &[f64], ms: &[RunMetrics], extra: &[f64]) -> Vec<Vec<f64>> {
    fs.iter()
        .zip(ms)
        .map(|(f, m)| {
            let mut r = extra.to_vec();
            r.extend([
                *f,
                m.peak_x1,
                m.peak_x2,
                m.peak_rel,
                m.peak_x1 / U,
                m.peak_x2 / U,
                m.peak_rel / U,
                m.stick_fraction,
                m.events as f64,
            ]);
            r
        })
        .collect()
}

const MAP_HEADER: [&str; 9] = [
    "F",
    "peak_x1",
    "peak_x2",
    "peak_rel",
    "peak_x1_over_U",
    "peak_x2_over_U",
    "peak_rel_over_U",
    "stick_fraction",
    "events",
];

/// Figure 3: SDOF peak/U against F̂.
fn figure3(o: &mut Out, fs: &[f64]) -> Result<()> {
    let ms = sweep_friction(&sdof(0.0)?, fs)?;
    o.csv("fig3.csv", &MAP_HEADER, &map_rows(fs, &ms, &[]))?;
    let y: Vec<f64> = ms.iter().map(|m| m.peak_x1 / U).collect();
    o.plot(
        "fig3",
        "Fig. 3 SDOF maximum displacement against friction",
        "F̂",
        "max |y| / U",
        &[Series {
            label: "SDOF".into(),
            x: fs,
            y: &y,
        }],
    )
}

/// Figures 5 and 8: 2-DOF peaks against F̂ for every k̂ (and μ).
fn figures5_8(o: &mut Out, fs: &[f64]) -> Result<()> {
    let mut rows5 = vec![];
    let mut rows8 = vec![];
    for (n, &k) in K_RATIOS.iter().enumerate() {
        let letter = (b'a' + n as u8) as char;
        let mut by_mu = vec![];
        for &mu in &MASS_RATIOS {
            let ms = sweep_friction(&tdof(k, mu, 0.0)?, fs)?;
            rows8.extend(map_rows(fs, &ms, &[k, mu]));
            if mu == 0.1 {
                rows5.extend(map_rows(fs, &ms, &[k]));
                let y1: Vec<f64> = ms.iter().map(|m| m.peak_x1 / U).collect();
                let y2: Vec<f64> = ms.iter().map(|m| m.peak_x2 / U).collect();
                let yr: Vec<f64> = ms.iter().map(|m| m.peak_rel / U).collect();
                o.plot(
                    &format!("fig5{letter}"),
                    &format!("Fig. 5({letter}) 2-DOF maximum displacements, μ = 0.1, k̂ = {k}"),
                    "F̂",
                    "max / U",
                    &[
                        Series {
                            label: "primary mass y1".into(),
                            x: fs,
                            y: &y1,
                        },
                        Series {
                            label: "secondary mass y2".into(),
                            x: fs,
                            y: &y2,
                        },
                        Series {
                            label: "relative y1 - y2".into(),
                            x: fs,
                            y: &yr,
                        },
                    ],
                )?;
            }
            by_mu.push(ms.iter().map(|m| m.peak_x1 / U).collect::<Vec<f64>>());
        }
        let s: Vec<Series> = MASS_RATIOS
            .iter()
            .zip(&by_mu)
            .map(|(mu, y)| Series {
                label: format!("μ = {mu}"),
                x: fs,
                y,
            })
            .collect();
        o.plot(
            &format!("fig8{letter}"),
            &format!("Fig. 8({letter}) primary mass maximum displacement, k̂ = {k}"),
            "F̂",
            "max |y1| / U",
            &s,
        )?;
    }
    let mut h5 = vec!["k2"];
    h5.extend(MAP_HEADER);
    o.csv("fig5.csv", &h5, &rows5)?;
    let mut h8 = vec!["k2", "m2"];
    h8.extend(MAP_HEADER);
    o.csv("fig8.csv", &h8, &rows8)
}

/// Histories of several cases in one long CSV: case, time, t/Tp and the outputs.
fn histories_csv(o: &mut Out, name: &str, cases: &[(String, Trajectory, f64)]) -> Result<()> {
    let names = ["x_base", "x1", "v1", "a1", "x2", "v2", "a2", "stuck"];
    let mut rows = vec![];
    for (i, (_, t, tp)) in cases.iter().enumerate() {
        for r in &t.rows {
            let mut row = vec![i as f64, r[0], r[0] / tp];
            row.extend(names.iter().map(|n| r[Trajectory::column(n).unwrap_or(0)]));
            rows.push(row);
        }
    }
    let mut h = vec!["case", "time", "t_over_Tp"];
    h.extend(names);
    o.csv(name, &h, &rows)?;
    let legend: Vec<String> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| format!("case {i}: {}", c.0))
        .collect();
    let p = o.dir.join(format!("{}.cases.txt", name.trim_end_matches(".csv")));
    std::fs::write(&p, legend.join("\n") + "\n")?;
    o.files.push(p);
    Ok(())
}

/// Figure 6: 2-DOF histories and phase planes, k̂ = 0.4 and 2.5, μ = 0.1, F̂ = 0 and F̂_opt.
fn figure6(o: &mut Out, fopt: &[(f64, f64)]) -> Result<()> {
    let mut cases = vec![];
    for &(k, f) in fopt {
        for ff in [0.0, f] {
            let p = tdof(k, 0.1, ff)?;
            cases.push((
                format!("k̂ = {k}, F̂ = {ff:.3}"),
                history(&p, 1000)?,
                p.effective_pulse_duration(),
            ));
        }
    }
    histories_csv(o, "fig6.csv", &cases)?;
    let data: Vec<[Vec<f64>; 5]> = cases
        .iter()
        .map(|(_, t, tp)| {
            [
                scaled(&col(t, "time"), 1.0 / tp),
                scaled(&col(t, "x1"), 1.0 / U),
                scaled(&col(t, "v1"), 1.0 / U),
                scaled(&col(t, "x2"), 1.0 / U),
                scaled(&col(t, "v2"), 1.0 / U),
            ]
        })
        .collect();
    let panels: [(&str, &str, usize, usize, &str, &str); 6] = [
        ("fig6a", "(a) primary displacement", 0, 1, "t / Tp", "y1 / U"),
        ("fig6b", "(b) primary velocity", 0, 2, "t / Tp", "y1' / U"),
        ("fig6c", "(c) primary phase plane", 1, 2, "y1 / U", "y1' / U"),
        ("fig6d", "(d) secondary displacement", 0, 3, "t / Tp", "y2 / U"),
        ("fig6e", "(e) secondary velocity", 0, 4, "t / Tp", "y2' / U"),
        ("fig6f", "(f) secondary phase plane", 3, 4, "y2 / U", "y2' / U"),
    ];
    for (stem, title, xi, yi, xl, yl) in panels {
        let s: Vec<Series> = cases
            .iter()
            .zip(&data)
            .map(|((label, _, _), d)| Series {
                label: label.clone(),
                x: &d[xi],
                y: &d[yi],
            })
            .collect();
        o.plot(stem, &format!("Fig. 6{title}, μ = 0.1"), xl, yl, &s)?;
    }
    Ok(())
}

/// Figure 7: primary acceleration at F̂_opt for k̂ = 0.4, 2.5, 10, with the SDOF at its F̂_opt.
fn figure7(o: &mut Out, fopt: &[(f64, f64)], sdof_f: f64) -> Result<()> {
    let mut cases = vec![];
    let ps = sdof(sdof_f)?;
    cases.push((
        format!("SDOF, F̂ = {sdof_f:.3}"),
        history(&ps, 2000)?,
        ps.effective_pulse_duration(),
    ));
    for &(k, f) in fopt {
        let p = tdof(k, 0.1, f)?;
        cases.push((
            format!("k̂ = {k}, F̂opt = {f:.3}"),
            history(&p, 2000)?,
            p.effective_pulse_duration(),
        ));
    }
    histories_csv(o, "fig7.csv", &cases)?;
    let data: Vec<(Vec<f64>, Vec<f64>)> = cases
        .iter()
        .map(|(_, t, tp)| (scaled(&col(t, "time"), 1.0 / tp), col(t, "a1")))
        .collect();
    for (i, letter) in ['a', 'b', 'c'].iter().enumerate().take(fopt.len()) {
        let s = vec![
            Series {
                label: cases[i + 1].0.clone(),
                x: &data[i + 1].0,
                y: &data[i + 1].1,
            },
            Series {
                label: cases[0].0.clone(),
                x: &data[0].0,
                y: &data[0].1,
            },
        ];
        o.plot(
            &format!("fig7{letter}"),
            &format!("Fig. 7({letter}) primary acceleration at F̂opt, μ = 0.1"),
            "t / Tp",
            "y1''",
            &s,
        )?;
    }
    Ok(())
}

fn optimum(p: &Params) -> Result<Optimum> {
    // The Table 1 scan (F̂ from 0 to 10 in steps of 0.1), then golden section to 1e-4.
    minimize(p, "F", 0.0, 10.0, "peak_x1", 101, Some(1e-4), None)
}

/// The largest a1 change per step at a common internal step `dt` (s).
fn jump_at(p: &Params, dt: f64) -> Result<f64> {
    let mut q = *p;
    q.set("max_internal_step", dt).map_err(|e| anyhow!("{e}"))?;
    Ok(metrics::run(&q, None)?.max_a1_jump)
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("not given in the text".into(), |x| format!("{x}"))
}

/// `isolator paper`: writes everything under `--out`; returns the summary it prints.
pub fn paper(a: &PaperArgs) -> Result<String> {
    let r = generate(&a.out, a.df, !a.no_png)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 1 (peak of the primary mass / U at the optimum friction; μ = 0.1):"
    );
    let _ = writeln!(
        s,
        "{:>6} {:>12} {:>10} {:>14} {:>12}",
        "k̂", "F̂opt ours", "paper", "y1/U ours", "paper"
    );
    for ((k, f, y, _), (_, pf, py)) in r.table1.iter().zip(TABLE1_PUBLISHED.iter()) {
        let _ = writeln!(
            s,
            "{k:>6} {f:>12.4} {:>10} {y:>14.5} {:>12}",
            pf.map_or("-".into(), |v| v.to_string()),
            py.map_or("-".into(), |v| v.to_string())
        );
    }
    let _ = writeln!(
        s,
        "SDOF: peak/U {:.5} at F̂ = 0 (paper 1.7), {:.5} at F̂ = 4 (paper 0.99), stuck from F̂ = {:.4} (paper about 5)",
        r.sdof_peak_f0, r.sdof_peak_f4, r.sdof_stick
    );
    let _ = writeln!(
        s,
        "wrote {} files and the report {}",
        r.files.len(),
        a.out.join("report.md").display()
    );
    Ok(s)
}

/// Generates every figure, table and the report into `dir`.
pub fn generate(dir: &Path, df: f64, png: bool) -> Result<PaperResults> {
    if !(df.is_finite() && df > 0.0 && df <= 1.0) {
        return Err(anyhow!("--df must be a number of newtons in (0, 1] (got {df})"));
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut o = Out {
        dir,
        png,
        files: vec![],
    };
    let pb = progress(9, "paper");
    let fs = range(0.0, 10.0, df);
    let mut r = PaperResults::default();

    figure2(&mut o)?;
    pb.inc(1);
    figure3(&mut o, &fs)?;
    pb.inc(1);
    figures5_8(&mut o, &fs)?;
    pb.inc(1);

    // Section 3 numbers.
    r.sdof_peak_f0 = metrics::run(&sdof(0.0)?, None)?.peak_x1 / U;
    r.sdof_peak_f4 = metrics::run(&sdof(4.0)?, None)?.peak_x1 / U;
    r.sdof_stick = full_stick_friction(&sdof, 1e-6)?;
    let so = optimum(&sdof(0.0)?)?;
    r.sdof_opt = (so.value, so.objective / U);
    pb.inc(1);

    // Table 1.
    let mut table_rows = vec![];
    for &(k, pf, _) in &TABLE1_PUBLISHED {
        let opt = optimum(&tdof(k, 0.1, 0.0)?)?;
        let at_pub = match pf {
            Some(f) => Some(metrics::run(&tdof(k, 0.1, f)?, None)?.peak_x1 / U),
            None => None,
        };
        r.table1.push((k, opt.value, opt.objective / U, at_pub));
        let m = &opt.metrics;
        table_rows.push(vec![
            k,
            0.1,
            opt.value,
            opt.objective,
            opt.objective / U,
            pf.unwrap_or(f64::NAN),
            at_pub.unwrap_or(f64::NAN),
            m.stick_fraction,
            m.events as f64,
        ]);
    }
    o.csv(
        "table1.csv",
        &[
            "k2",
            "m2",
            "F_opt",
            "peak_x1",
            "peak_x1_over_U",
            "F_opt_published",
            "peak_x1_over_U_at_published_F_opt",
            "stick_fraction",
            "events",
        ],
        &table_rows,
    )?;
    {
        // The Table 1 sweep itself (F̂ from 0 to 10 in steps of 0.1), one line per k̂.
        let f01 = range(0.0, 10.0, 0.1);
        let mut ys = vec![];
        for &k in &K_RATIOS {
            let ms = sweep_friction(&tdof(k, 0.1, 0.0)?, &f01)?;
            ys.push(ms.iter().map(|m| m.peak_x1 / U).collect::<Vec<f64>>());
        }
        let s: Vec<Series> = K_RATIOS
            .iter()
            .zip(&ys)
            .map(|(k, y)| Series {
                label: format!("k̂ = {k}"),
                x: &f01,
                y,
            })
            .collect();
        o.plot(
            "table1",
            "Table 1 sweep: primary peak against friction, μ = 0.1 (minimum = F̂opt)",
            "F̂",
            "max |y1| / U",
            &s,
        )?;
    }
    pb.inc(1);

    // Figures 6 and 7 at our optima.
    let fopt: Vec<(f64, f64)> = r.table1.iter().map(|t| (t.0, t.1)).collect();
    figure6(&mut o, &fopt[..2])?;
    pb.inc(1);
    figure7(&mut o, &fopt[..3], r.sdof_opt.0)?;
    pb.inc(1);

    // Full stick.
    for &(k, mu, _) in &STICK_PUBLISHED {
        let f = full_stick_friction(&|f| tdof(k, mu, f), 1e-6)?;
        let (s1, s3) = settle_friction(k, mu, f, df)?;
        r.stick.push((k, mu, f, s1, s3));
    }
    pb.inc(1);

    // Section 4.2: acceleration jumps at a common internal step.
    let dt = 2.0 * std::f64::consts::PI / 2000.0;
    let sd = sdof(r.sdof_opt.0)?;
    let sj = [jump_at(&sd, dt)?, jump_at(&sd, dt / 4.0)?];
    for &(k, f) in &fopt {
        let p = tdof(k, 0.1, f)?;
        r.jumps.push((k, f, [jump_at(&p, dt)?, jump_at(&p, dt / 4.0)?], sj));
    }
    // The paper's smoothing for comparison: erf law (core RK4) at our optima.
    let mut smooth = vec![];
    for &(k, f) in &fopt {
        let mut p = tdof(k, 0.1, f)?;
        p.set("friction_law", 1.0).map_err(|e| anyhow!("{e}"))?;
        p.set("smoothing", 1000.0).map_err(|e| anyhow!("{e}"))?;
        let exact = metrics::run(&tdof(k, 0.1, f)?, None)?;
        let sm = metrics::run(&p, None)?;
        smooth.push((
            k,
            f,
            exact.peak_x1 / U,
            sm.peak_x1 / U,
            sm.stick_fraction,
            exact.stick_fraction,
        ));
    }
    pb.inc(1);
    pb.finish_and_clear();

    let report = report(&r, &smooth, dt, df);
    let path = dir.join("report.md");
    std::fs::write(&path, report).with_context(|| format!("cannot write {}", path.display()))?;
    o.files.push(path);
    r.files = o.files;
    Ok(r)
}

fn pct(ours: f64, paper: f64) -> String {
    format!("{:+.1} %", (ours - paper) / paper * 100.0)
}

fn report(r: &PaperResults, smooth: &[(f64, f64, f64, f64, f64, f64)], dt: f64, df: f64) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "# The paper reproduced with the exact stick–slip core\n");
    let _ = writeln!(
        w,
        "Ismail & Ferguson, *friction shock isolation, two-DOF*: sections 3 and 4, figures 2, 3, 5–8 and Table 1, \
regenerated by `isolator paper`. Defaults m1 = k1 = 1 make the physical values equal to the paper's \
nondimensional ones (F̂ = F, k̂ = k2, μ = m2, U = pulse_amplitude = {U}); peaks are given as y/U like the paper. \
Every run is one versed-sine pulse, T_p = T_1 (the first natural period of the friction-free system), from rest, \
ending at the end of the pulse (the paper's first phase). Static friction = kinetic friction.\n"
    );
    let _ = writeln!(
        w,
        "**Why the numbers differ.** Ours come from the exact Coulomb law (eqs. 2.1–2.2) advanced by exact per-mode \
flows with every stick/slip transition located inside the step, and peaks that include extrema inside steps: they \
are converged to about 1e-12. The paper's come from MATLAB ode45/ode23s on the erf-smoothed law (a = 1000), read off \
plots: (1) **grid resolution** — the published optima and thresholds are read from curves sampled at about 0.1 in F̂ \
and quoted to one or two digits, so a difference up to ±0.05 in F̂ (and the matching change of the peak) is reading \
resolution; (2) **the paper's smoothing** — erf(a·v) lets a \"stuck\" mass creep and makes the system stiff; it \
changes the peaks by ~1e-4·U (measured below), but it blurs where the mass *fully* sticks, which the paper judged \
from where the peak curves stop changing; (3) the integrator's tolerance — ode45 (Dormand–Prince 5(4)) at its \
default rtol 1e-3 adds trajectory errors up to about 1e-3·U on these cases (measured against the exact references by \
`benches/python/scipy_paper_method.py` and the Rust Dormand–Prince of `benches/benches/paper_method.rs`).\n"
    );

    let _ = writeln!(w, "## Section 3: single-DOF benchmark (figures 2, 3)\n");
    let _ = writeln!(w, "| quantity | published | ours (exact) | difference | why |");
    let _ = writeln!(w, "|---|---|---|---|---|");
    let _ = writeln!(
        w,
        "| peak y/U, undamped (F̂ = 0) | 1.7 | {:.5} | {} | rounding: analytic 1.705143 |",
        r.sdof_peak_f0,
        pct(r.sdof_peak_f0, 1.7)
    );
    let _ = writeln!(
        w,
        "| peak y/U at F̂ = 4 (F_opt) | 0.99 | {:.5} | {} | rounding to two digits |",
        r.sdof_peak_f4,
        pct(r.sdof_peak_f4, 0.99)
    );
    let _ = writeln!(
        w,
        "| F̂_opt (minimum of figure 3) | 4 | {:.4} (peak {:.5}) | {:+.3} | the curve is flat near its minimum; the paper quotes the grid point |",
        r.sdof_opt.0,
        r.sdof_opt.1,
        r.sdof_opt.0 - 4.0
    );
    let _ = writeln!(
        w,
        "| stuck for the whole pulse above F̂ = | about 5 | {:.4} | {:+.4} | exact threshold: the peak inertial load m·(U/2)·Ω² = 5 |",
        r.sdof_stick,
        r.sdof_stick - 5.0
    );

    let _ = writeln!(
        w,
        "\n## Table 1: optimum friction of the two-DOF design (μ = 0.1; figure 5)\n"
    );
    let _ = writeln!(
        w,
        "F̂_opt minimises the primary peak: a scan of F̂ from 0 to 10 in steps of 0.1 (the Table 1 sweep), then \
golden-section refinement to ±1e-4 (`isolator optimize --minimize peak_x1 --over F=0:10 --set k2=K`).\n"
    );
    let _ = writeln!(
        w,
        "| k̂ | F̂_opt published | F̂_opt ours | peak y1/U published | peak y1/U ours at our F̂_opt | ours at the published F̂_opt | why |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|");
    for ((k, f, y, at), (_, pf, py)) in r.table1.iter().zip(TABLE1_PUBLISHED.iter()) {
        let why = match (pf, py) {
            (Some(p), Some(q)) => format!("F̂ {:+.3} (grid resolution 0.1), peak {} (rounding)", f - p, pct(*y, *q)),
            (Some(p), None) => format!("F̂ {:+.3}: grid resolution 0.1 of the paper's curves", f - p),
            (None, Some(q)) => format!("peak {}: rounding; k̂ = 250 behaves as the SDOF (0.9936)", pct(*y, *q)),
            (None, None) => String::new(),
        };
        let _ = writeln!(
            w,
            "| {k} | {} | {f:.4} | {} | {y:.5} | {} | {why} |",
            fmt_opt(*pf),
            fmt_opt(*py),
            at.map_or("–".into(), |v| format!("{v:.5}"))
        );
    }
    let _ = writeln!(
        w,
        "\nThe sdof undamped reference of Table 1 is y/U = 1.7 (ours {:.5}); the reduction at k̂ = 0.4 is {:.1} % \
(paper: about 7 %), at k̂ = 250 {:.1} % (paper: about 42 %).",
        r.sdof_peak_f0,
        (1.0 - r.table1[0].2 / r.sdof_peak_f0) * 100.0,
        (1.0 - r.table1[3].2 / r.sdof_peak_f0) * 100.0
    );

    let _ = writeln!(w, "\n## Full stick of the secondary mass (figures 5, 8)\n");
    let _ = writeln!(
        w,
        "Ours: the smallest F̂ at which the friction mass stays stuck for the whole pulse (no transition at all), by \
bisection to 1e-6; above it the peaks no longer change with F̂, which is the paper's criterion.\n"
    );
    let _ = writeln!(
        w,
        "The paper reads the threshold off its peak-versus-friction plots, where a curve looks flat once it is \
within the line width of its final value; the columns \"flat on a plot\" give the smallest F̂ (on the {df} grid) \
from which the primary peak, and all three peaks (y1, y2, y1 − y2), stay within {} % of their fully stuck values. \
{} of the {} published numbers lie between our y1-flat and exact full-stick values.\n",
        SETTLE_TOL * 100.0,
        r.stick
            .iter()
            .zip(STICK_PUBLISHED.iter())
            .filter(|((_, _, f, s1, _), (_, _, p))| *s1 <= *p && *p <= *f + 0.05)
            .count(),
        r.stick.len()
    );
    let _ = writeln!(
        w,
        "| k̂ | μ | full stick published | ours: stuck for the whole pulse | ours: y1 peak flat on a plot | ours: all peaks flat on a plot | difference (exact) | why |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|---|");
    for ((k, mu, f, s1, s3), (_, _, p)) in r.stick.iter().zip(STICK_PUBLISHED.iter()) {
        let why = if *p == 9.0 {
            "the paper says \"about 9\" for all k̂ ≥ 2.5, read from plots; with erf smoothing the mass creeps and the curves flatten gradually"
        } else {
            "read from the plotted curves (smoothed law: the creeping mass never sticks exactly)"
        };
        let _ = writeln!(
            w,
            "| {k} | {mu} | {} | {f:.4} | {s1:.4} | {s3:.4} | {:+.3} | {why} |",
            if *p == 9.0 {
                "about 9".to_string()
            } else {
                format!("{p}")
            },
            f - p
        );
    }

    let _ = writeln!(
        w,
        "\n## Section 4.2 made measurable: acceleration jumps at F̂_opt (figure 7)\n"
    );
    let _ = writeln!(
        w,
        "`max_a1_jump` is the largest change of the primary acceleration y1'' across one internal step, here a common \
step Δt = 2π/2000 = {dt:.6} s for every model (and Δt/4 to show what is a true discontinuity: a jump that stays \
as Δt shrinks is one, one that shrinks with Δt is a smooth but fast change). The SDOF benchmark is at its own \
F̂_opt = {:.4}; its jumps are the Coulomb discontinuities, the friction force switching between ±F̂ and the \
holding force at every stick/slip transition (at most 2F̂/m = {:.3}).\n",
        r.sdof_opt.0,
        2.0 * r.sdof_opt.0
    );
    let _ = writeln!(
        w,
        "| k̂ | F̂_opt | 2-DOF jump (Δt) | SDOF jump (Δt) | 2-DOF / SDOF | 2-DOF jump (Δt/4) | SDOF jump (Δt/4) | 2-DOF / SDOF (Δt/4) |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|---|");
    for (k, f, j2, j1) in &r.jumps {
        let _ = writeln!(
            w,
            "| {k} | {f:.4} | {:.4} | {:.4} | {:.3} ({:.0} % smaller) | {:.4} | {:.4} | {:.3} |",
            j2[0],
            j1[0],
            j2[0] / j1[0],
            (1.0 - j2[0] / j1[0]) * 100.0,
            j2[1],
            j1[1],
            j2[1] / j1[1]
        );
    }
    let _ = writeln!(
        w,
        "\nThe paper's claim holds for every k̂ where the ratio is below 1; the 2-DOF jump shrinks with Δt (the primary \
acceleration is continuous: friction acts on m2, and m1 feels it only through k2), while the SDOF jump does not. \
The sharper transitions the paper sees as k̂ grows show as a larger per-step change (k2 couples harder).\n"
    );

    let _ = writeln!(w, "## The paper's smoothing, measured\n");
    let _ = writeln!(
        w,
        "The same runs with friction_law = 1 (F·erf(a·v), a = 1000 s/m, advanced by the core's RK4 at the stiffness \
limit) against the exact law, at our F̂_opt:\n"
    );
    let _ = writeln!(
        w,
        "| k̂ | F̂ | peak y1/U exact | peak y1/U erf a = 1000 | difference / U | stuck fraction exact | erf |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|");
    for (k, f, e, sm, ssm, se) in smooth {
        let _ = writeln!(
            w,
            "| {k} | {f:.4} | {e:.6} | {sm:.6} | {:.1e} | {se:.3} | {ssm:.3} |",
            sm - e
        );
    }
    let _ = writeln!(
        w,
        "\n(With the smoothed law a mass is never exactly stuck: the core reports it as sliding, so its stuck fraction \
is 0 — the creep is why the paper's full-stick thresholds can only be read from where the curves flatten.)\n"
    );

    let _ = writeln!(w, "## Files\n");
    let _ = writeln!(
        w,
        "- `fig2.csv`, `fig2a/b.svg|png`: SDOF histories, F̂ = 0, 1.5, 3 (SI columns; plots y/U and y'').\n\
- `fig3.csv`, `fig3.svg|png`: SDOF peak/U against F̂, step {df}.\n\
- `fig5.csv`, `fig5a–d.svg|png`: 2-DOF peaks of y1, y2 and y1 − y2 against F̂, μ = 0.1, k̂ = 0.4, 2.5, 10, 250.\n\
- `fig6.csv` (+ `fig6.cases.txt`), `fig6a–f.svg|png`: histories and phase planes, k̂ = 0.4 and 2.5, F̂ = 0 and our F̂_opt.\n\
- `fig7.csv` (+ `fig7.cases.txt`), `fig7a–c.svg|png`: primary acceleration at our F̂_opt for k̂ = 0.4, 2.5, 10, with the SDOF.\n\
- `fig8.csv`, `fig8a–d.svg|png`: primary peak against F̂ for μ = 0.1, 0.32, 1.\n\
- `table1.csv`, `table1.svg|png`: the optima, and the Table 1 sweep (F̂ 0 to 10 step 0.1) they come from."
    );
    s
}
