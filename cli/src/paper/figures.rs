//! The paper's figures and Table 1 as files: CSVs of numbers (SI columns) and line plots
//! (SVG, and PNG unless asked not to), displacements on the plots normalised by [`U`].

use super::analysis::{frictions, history, sdof, sweep_friction, tdof, Table1Row};
use super::published::{K_RATIOS, MASS_RATIOS, TABLE1_MASS_RATIO, U};
use crate::metrics::RunMetrics;
use crate::plot::{line_plot, Series};
use crate::trajectory::{format_number, header, Trajectory};
use anyhow::{anyhow, Context, Result};
use isolator_core::Params;
use std::path::{Path, PathBuf};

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

/// Where the figures go, and every file written so far.
pub struct Out<'a> {
    pub dir: &'a Path,
    /// Also render each plot to PNG.
    pub png: bool,
    pub files: Vec<PathBuf>,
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

    /// Writes a text file (no plot, no CSV).
    pub fn text(&mut self, name: &str, text: &str) -> Result<()> {
        let p = self.dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        self.files.push(p);
        Ok(())
    }
}

/// The index of the trajectory column `name`; a misspelt name is an error, not another column.
fn column_index(name: &str) -> Result<usize> {
    Trajectory::column(name).ok_or_else(|| anyhow!("no trajectory column `{name}`; columns: {}", header().join(", ")))
}

/// The trajectory column `name`, every row.
fn column(t: &Trajectory, name: &str) -> Result<Vec<f64>> {
    let i = column_index(name)?;
    Ok(t.rows.iter().map(|r| r[i]).collect())
}

fn scaled(v: &[f64], s: f64) -> Vec<f64> {
    v.iter().map(|x| x * s).collect()
}

/// One line per (label, y) over the common x.
fn lines<'a>(x: &'a [f64], ys: impl IntoIterator<Item = (String, &'a Vec<f64>)>) -> Vec<Series<'a>> {
    ys.into_iter().map(|(label, y)| Series { label, x, y }).collect()
}

/// Figure 2: SDOF displacement and acceleration histories for F̂ = 0, 1.5, 3.
pub fn figure2(o: &mut Out) -> Result<()> {
    let fs = [0.0, 1.5, 3.0];
    let hs: Vec<Trajectory> = fs.iter().map(|&f| history(&sdof(f)?, 1000)).collect::<Result<_>>()?;
    let t = column(&hs[0], "time")?;
    let (xb, x1, a1) = (column_index("x_base")?, column_index("x1")?, column_index("a1")?);
    let mut rows = vec![];
    for (i, ti) in t.iter().enumerate() {
        let mut r = vec![*ti, hs[0].rows[i][xb]];
        r.extend(hs.iter().map(|h| h.rows[i][x1]));
        r.extend(hs.iter().map(|h| h.rows[i][a1]));
        rows.push(r);
    }
    o.csv(
        "fig2.csv",
        &[
            "time", "x_base", "x1_F0", "x1_F1.5", "x1_F3", "a1_F0", "a1_F1.5", "a1_F3",
        ],
        &rows,
    )?;
    let xb = scaled(&column(&hs[0], "x_base")?, 1.0 / U);
    let x: Vec<Vec<f64>> = hs
        .iter()
        .map(|h| Ok(scaled(&column(h, "x1")?, 1.0 / U)))
        .collect::<Result<_>>()?;
    let a: Vec<Vec<f64>> = hs.iter().map(|h| column(h, "a1")).collect::<Result<_>>()?;
    let mut s = lines(&t, [("base U(τ)/U".to_string(), &xb)]);
    s.extend(lines(&t, fs.iter().map(|f| format!("F̂ = {f}")).zip(&x)));
    o.plot(
        "fig2a",
        "Fig. 2(a) SDOF displacement, U = 10, Tp = T",
        "τ = ω t",
        "y / U",
        &s,
    )?;
    let s = lines(&t, fs.iter().map(|f| format!("F̂ = {f}")).zip(&a));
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
pub fn figure3(o: &mut Out, fs: &[f64]) -> Result<()> {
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
pub fn figures5_8(o: &mut Out, fs: &[f64]) -> Result<()> {
    let mut rows5 = vec![];
    let mut rows8 = vec![];
    for (n, &k) in K_RATIOS.iter().enumerate() {
        let letter = (b'a' + n as u8) as char;
        let mut by_mu = vec![];
        for &mu in &MASS_RATIOS {
            let ms = sweep_friction(&tdof(k, mu, 0.0)?, fs)?;
            rows8.extend(map_rows(fs, &ms, &[k, mu]));
            if mu == TABLE1_MASS_RATIO {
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
        let s = lines(fs, MASS_RATIOS.iter().map(|mu| format!("μ = {mu}")).zip(&by_mu));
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

/// One pulse of one model, for the history figures.
struct Case {
    label: String,
    history: Trajectory,
    /// The pulse length T_p, s.
    tp: f64,
}

impl Case {
    /// `p` over its pulse in `n` output intervals.
    fn run(label: String, p: &Params, n: usize) -> Result<Case> {
        Ok(Case {
            label,
            history: history(p, n)?,
            tp: p.effective_pulse_duration(),
        })
    }
}

/// Histories of several cases in one long CSV: case, time, t/Tp and the outputs.
fn histories_csv(o: &mut Out, name: &str, cases: &[Case]) -> Result<()> {
    let names = ["x_base", "x1", "v1", "a1", "x2", "v2", "a2", "stuck"];
    let columns: Vec<usize> = names.iter().map(|n| column_index(n)).collect::<Result<_>>()?;
    let mut rows = vec![];
    for (i, Case { history, tp, .. }) in cases.iter().enumerate() {
        for r in &history.rows {
            let mut row = vec![i as f64, r[0], r[0] / tp];
            row.extend(columns.iter().map(|&c| r[c]));
            rows.push(row);
        }
    }
    let mut h = vec!["case", "time", "t_over_Tp"];
    h.extend(names);
    o.csv(name, &h, &rows)?;
    let legend: Vec<String> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| format!("case {i}: {}", c.label))
        .collect();
    o.text(
        &format!("{}.cases.txt", name.trim_end_matches(".csv")),
        &(legend.join("\n") + "\n"),
    )
}

/// Figure 6: 2-DOF histories and phase planes, k̂ = 0.4 and 2.5, μ = 0.1, F̂ = 0 and F̂_opt.
pub fn figure6(o: &mut Out, fopt: &[(f64, f64)]) -> Result<()> {
    let mut cases = vec![];
    for &(k, f) in fopt {
        for ff in [0.0, f] {
            let p = tdof(k, TABLE1_MASS_RATIO, ff)?;
            cases.push(Case::run(format!("k̂ = {k}, F̂ = {ff:.3}"), &p, 1000)?);
        }
    }
    histories_csv(o, "fig6.csv", &cases)?;
    let data: Vec<[Vec<f64>; 5]> = cases
        .iter()
        .map(|Case { history: t, tp, .. }| {
            Ok([
                scaled(&column(t, "time")?, 1.0 / tp),
                scaled(&column(t, "x1")?, 1.0 / U),
                scaled(&column(t, "v1")?, 1.0 / U),
                scaled(&column(t, "x2")?, 1.0 / U),
                scaled(&column(t, "v2")?, 1.0 / U),
            ])
        })
        .collect::<Result<_>>()?;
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
            .map(|(c, d)| Series {
                label: c.label.clone(),
                x: &d[xi],
                y: &d[yi],
            })
            .collect();
        o.plot(stem, &format!("Fig. 6{title}, μ = 0.1"), xl, yl, &s)?;
    }
    Ok(())
}

/// Figure 7: primary acceleration at F̂_opt for k̂ = 0.4, 2.5, 10, with the SDOF at its F̂_opt.
pub fn figure7(o: &mut Out, fopt: &[(f64, f64)], sdof_f: f64) -> Result<()> {
    let mut cases = vec![];
    cases.push(Case::run(format!("SDOF, F̂ = {sdof_f:.3}"), &sdof(sdof_f)?, 2000)?);
    for &(k, f) in fopt {
        let p = tdof(k, TABLE1_MASS_RATIO, f)?;
        cases.push(Case::run(format!("k̂ = {k}, F̂opt = {f:.3}"), &p, 2000)?);
    }
    histories_csv(o, "fig7.csv", &cases)?;
    let data: Vec<(Vec<f64>, Vec<f64>)> = cases
        .iter()
        .map(|c| {
            Ok((
                scaled(&column(&c.history, "time")?, 1.0 / c.tp),
                column(&c.history, "a1")?,
            ))
        })
        .collect::<Result<_>>()?;
    for (i, letter) in ['a', 'b', 'c'].iter().enumerate().take(fopt.len()) {
        let s = vec![
            Series {
                label: cases[i + 1].label.clone(),
                x: &data[i + 1].0,
                y: &data[i + 1].1,
            },
            Series {
                label: cases[0].label.clone(),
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

/// Table 1: `table1.csv` (our optima beside the published ones), and the Table 1 sweep they
/// come from (F̂ from 0 to 10 in steps of 0.1, one line per k̂) as `table1.svg`.
pub fn table1(o: &mut Out, rows: &[Table1Row]) -> Result<()> {
    let csv_rows: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            vec![
                r.k2(),
                TABLE1_MASS_RATIO,
                r.f_opt,
                r.peak_x1,
                r.peak_over_u(),
                r.published.f_opt.unwrap_or(f64::NAN),
                r.peak_over_u_at_published.unwrap_or(f64::NAN),
                r.metrics.stick_fraction,
                r.metrics.events as f64,
            ]
        })
        .collect();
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
        &csv_rows,
    )?;
    let f01 = frictions(10.0, 0.1);
    let mut ys = vec![];
    for &k in &K_RATIOS {
        let ms = sweep_friction(&tdof(k, TABLE1_MASS_RATIO, 0.0)?, &f01)?;
        ys.push(ms.iter().map(|m| m.peak_x1 / U).collect::<Vec<f64>>());
    }
    let s = lines(&f01, K_RATIOS.iter().map(|k| format!("k̂ = {k}")).zip(&ys));
    o.plot(
        "table1",
        "Table 1 sweep: primary peak against friction, μ = 0.1 (minimum = F̂opt)",
        "F̂",
        "max |y1| / U",
        &s,
    )
}
