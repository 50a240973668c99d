//! The spectra's CSV and their log–log plot.

use super::{Point, COLUMNS};
use crate::plot::{draw_curve, draw_legend, COLORS, PLOT_SIZE};
use crate::trajectory::push_number;
use anyhow::{anyhow, bail, Context, Result};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// Writes `frequency_hz` and, per spectrum, the [`COLUMNS`] with the spectrum's prefix
/// (`""` for none, else e.g. `"base_"`). All spectra share the same frequencies. Numbers
/// are round-trip exact (`{:?}`); the file is a header line and rows of numbers.
pub fn write_csv(path: &Path, spectra: &[(&str, &[Point])]) -> Result<()> {
    std::fs::write(path, csv_text(spectra)).with_context(|| format!("cannot write {}", path.display()))
}

/// The text [`write_csv`] writes.
pub fn csv_text(spectra: &[(&str, &[Point])]) -> String {
    let mut text = String::from("frequency_hz");
    for (prefix, _) in spectra {
        for c in COLUMNS {
            let _ = write!(text, ",{prefix}{c}");
        }
    }
    text.push('\n');
    let rows = spectra.first().map_or(0, |s| s.1.len());
    for i in 0..rows {
        push_number(&mut text, spectra[0].1[i].frequency_hz);
        for (_, points) in spectra {
            for v in points[i].values() {
                text.push(',');
                push_number(&mut text, v);
            }
        }
        text.push('\n');
    }
    text
}

/// One curve of an SRS plot: its label, the spectrum, which value of each point to draw,
/// its color (an index into the palette) and whether it is dashed (the secondary curves).
pub struct Curve<'a> {
    pub label: String,
    pub points: &'a [Point],
    pub value: fn(&Point) -> f64,
    pub color: usize,
    pub dashed: bool,
}

/// The curves of one spectrum in color `color`: maximax, and with `parts` also primary and
/// residual (each the larger of its positive and negative peaks), dashed, in the next colors.
pub fn curves<'a>(name: &str, points: &'a [Point], color: usize, parts: bool) -> Vec<Curve<'a>> {
    let curve = |label: &str, value: fn(&Point) -> f64, shift: usize| Curve {
        label: format!("{name}{label}"),
        points,
        value,
        color: color + shift,
        dashed: shift > 0,
    };
    let mut c = vec![curve("maximax", Point::maximax, 0)];
    if parts {
        c.push(curve("primary", |p| p.primary_positive.max(p.primary_negative), 1));
        c.push(curve("residual", |p| p.residual_positive.max(p.residual_negative), 2));
    }
    c
}

/// Draws the curves on log–log axes (natural frequency in Hz, peak absolute acceleration in
/// m/s²) into an SVG, or PNG when the path ends in `.png`.
pub fn plot(path: &Path, title: &str, curves: &[Curve]) -> Result<()> {
    let svg = plot_svg(title, curves).map_err(|e| anyhow!("plot {}: {e}", path.display()))?;
    crate::plot::write_figure(path, &svg)
}

/// A log axis' tick label: plain with at most 3 significant digits from 0.001 to 99999, else
/// in e-notation (`1e-5`).
fn tick(v: f64) -> String {
    if (1e-3..1e5).contains(&v.abs()) {
        let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.0e}")
    }
}

/// The SVG text of [`plot`].
pub fn plot_svg(title: &str, curves: &[Curve]) -> Result<String> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for c in curves {
        for p in c.points {
            let y = (c.value)(p);
            if p.frequency_hz > 0.0 && y > 0.0 && y.is_finite() {
                (x0, x1) = (x0.min(p.frequency_hz), x1.max(p.frequency_hz));
                (y0, y1) = (y0.min(y), y1.max(y));
            }
        }
    }
    if x0 > x1 {
        bail!("nothing to plot (no positive values)");
    }
    if x1 <= x0 * 1.0001 {
        (x0, x1) = (x0 / 2.0, x1 * 2.0);
    }
    // At most 8 decades of acceleration below the top: residuals of tiny oscillators go far down.
    y0 = y0.max(y1 * 1e-8);
    let (y0, y1) = (y0 / 1.3, y1 * 1.3);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("natural frequency [Hz]")
            .y_desc("peak absolute acceleration [m/s²]")
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(|e| err(&e))?;
        for c in curves {
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .map(|p| (p.frequency_hz, (c.value)(p).max(y0)))
                .collect();
            draw_curve(
                &mut chart,
                pts,
                COLORS[c.color % COLORS.len()],
                c.dashed,
                Some(&c.label),
            )?;
        }
        draw_legend(&mut chart)?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
