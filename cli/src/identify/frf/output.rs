//! The report, the CSV of measured and fitted values, and the magnitude/phase plot.

use super::*;
use anyhow::{anyhow, bail, Result};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// The report printed by `identify frf`: modes, residual, standard errors, then one
/// `NAME=VALUE` line per fitted parameter.
pub fn report(d: &FrfData, fit: &Fit) -> String {
    let mut s = String::new();
    let n = d.frequency_hz.len();
    let (f0, f1) = (d.frequency_hz[0], d.frequency_hz[n - 1]);
    let _ = writeln!(
        s,
        "{}: {n} frequencies from {f0} to {f1} Hz, {}",
        d.name,
        if d.two() {
            "t1 and t2 (two-DOF model)"
        } else {
            "t1 only (single-DOF model, configuration 1)"
        }
    );
    for &(i, v) in &fit.fixed {
        let why = if fit.default_scale && i == M1 {
            " (by default: transmissibilities fix only ratios, so one of m1 or k1 must be fixed; --fix m1=... or --fix k1=... sets the scale)"
        } else {
            ""
        };
        let _ = writeln!(s, "fixed: {} = {v}{why}", NAMES[i]);
    }
    let count = if d.two() { 2 } else { 1 };
    for (r, m) in fit.modes.iter().take(count).enumerate() {
        let _ = writeln!(
            s,
            "mode {}: natural frequency {:.4} Hz, modal damping ratio {:.5} (loss factor {:.5}; undamped {:.4} Hz)",
            r + 1,
            m.omega / (2.0 * PI),
            m.damping_ratio,
            m.loss_factor,
            m.omega_undamped / (2.0 * PI)
        );
    }
    let _ = writeln!(
        s,
        "residual norm: {:.6e} (sqrt of the sum of squares of {} real and imaginary parts; rms {:.3e})",
        fit.residual_norm,
        fit.residuals,
        fit.residual_norm / (fit.residuals as f64).sqrt()
    );
    let _ = writeln!(
        s,
        "levenberg-marquardt: {} after {} evaluations",
        fit.termination, fit.evaluations
    );
    let _ = writeln!(
        s,
        "standard errors (sigma^2 (J^T J)^-1 at the solution, sigma^2 = RSS/(n - p), n = {}, p = {}; from the log-parameters by the delta method):",
        fit.residuals,
        fit.free.len()
    );
    for ((&i, &e), &r) in fit.free.iter().zip(&fit.std_err).zip(&fit.std_err_robust) {
        let v = fit.values[i];
        let _ = writeln!(
            s,
            "  {:<5} {v:.6e} +- {e:.3e} ({:.3} %; robust {r:.3e}, {:.3} %)",
            NAMES[i],
            100.0 * e / v,
            100.0 * r / v
        );
    }
    let _ = writeln!(
        s,
        "  (robust: the sandwich (J^T J)^-1 J^T diag(r^2) J (J^T J)^-1, for noise that differs between frequencies)"
    );
    for &i in &fit.free {
        let _ = writeln!(s, "{}={}", NAMES[i], fit.values[i]);
    }
    s
}

/// The fit's CSV text: frequency_hz, the measured then the fitted re/im of t1 (and t2).
pub fn csv_text(d: &FrfData, fit: &Fit) -> String {
    let two = d.two();
    let mut s = String::from(if two {
        "frequency_hz,re_t1,im_t1,re_t2,im_t2,re_t1_fit,im_t1_fit,re_t2_fit,im_t2_fit\n"
    } else {
        "frequency_hz,re_t1,im_t1,re_t1_fit,im_t1_fit\n"
    });
    for (k, &hz) in d.frequency_hz.iter().enumerate() {
        let (t1, t2) = model(&fit.values, two, hz);
        let m1 = d.t1[k];
        let _ = match &d.t2 {
            Some(m2) => writeln!(
                s,
                "{hz},{},{},{},{},{},{},{},{}",
                m1.re, m1.im, m2[k].re, m2[k].im, t1.re, t1.im, t2.re, t2.im
            ),
            None => writeln!(s, "{hz},{},{},{},{}", m1.re, m1.im, t1.re, t1.im),
        };
    }
    s
}

/// The plot's SVG: |t| on a log axis above, the phase (degrees) below; measured solid,
/// fitted dashed, t1 and t2 in the palette's first two colours.
pub fn plot_svg(d: &FrfData, fit: &Fit) -> Result<String> {
    use crate::plot::{draw_curve, draw_legend, COLORS, PLOT_SIZE};
    use plotters::prelude::*;
    let two = d.two();
    let f = &d.frequency_hz;
    let fitted: Vec<(Complex64, Complex64)> = f.iter().map(|&hz| model(&fit.values, two, hz)).collect();
    let mut curves: Vec<(String, Vec<Complex64>, bool, usize)> = vec![
        ("t1 measured".into(), d.t1.clone(), false, 1),
        ("t1 fitted".into(), fitted.iter().map(|t| t.0).collect(), true, 1),
    ];
    if let Some(t2) = &d.t2 {
        curves.push(("t2 measured".into(), t2.clone(), false, 2));
        curves.push(("t2 fitted".into(), fitted.iter().map(|t| t.1).collect(), true, 2));
    }
    let mags = curves
        .iter()
        .flat_map(|c| c.1.iter().map(|z| z.norm()))
        .filter(|m| *m > 0.0 && m.is_finite());
    let (lo, hi) = mags.fold((f64::MAX, f64::MIN), |(a, b), m| (a.min(m), b.max(m)));
    if lo > hi {
        bail!("nothing to plot (no positive magnitudes)");
    }
    let (y0, y1) = ((lo / 1.5).max(hi * 1e-8), hi * 1.5);
    let (x0, mut x1) = (f[0], f[f.len() - 1]);
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let mut svg = String::new();
    {
        let size = (PLOT_SIZE.0, PLOT_SIZE.1 * 3 / 2);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (top, bottom) = root.split_vertically(size.1 * 3 / 5);
        let mut mag = ChartBuilder::on(&top)
            .caption("acceleration transmissibility: measured and fitted", ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(|e| err(&e))?;
        mag.configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc("|ẍ/ü|")
            .draw()
            .map_err(|e| err(&e))?;
        let mut phase = ChartBuilder::on(&bottom)
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, -360.0..20.0)
            .map_err(|e| err(&e))?;
        phase
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc("phase [deg]")
            .draw()
            .map_err(|e| err(&e))?;
        for (label, t, dashed, color) in &curves {
            let col = COLORS[*color % COLORS.len()];
            let m: Vec<(f64, f64)> = f.iter().zip(t).map(|(&x, z)| (x, z.norm().max(y0))).collect();
            // The phase unwrapped from 0 downwards (a lag grows through the resonances).
            let mut last = 0.0;
            let p: Vec<(f64, f64)> = f
                .iter()
                .zip(t)
                .map(|(&x, z)| {
                    let mut a = z.arg().to_degrees();
                    while a - last > 180.0 {
                        a -= 360.0;
                    }
                    while last - a > 180.0 {
                        a += 360.0;
                    }
                    last = a;
                    (x, a)
                })
                .collect();
            draw_curve(&mut mag, m, col, *dashed, None)?;
            draw_curve(&mut phase, p, col, *dashed, Some(label))?;
        }
        draw_legend(&mut phase)?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
