//! `isolator identify frf`: round trips with known truth (the paper's thin T-beam: natural
//! frequencies 55 and 108 Hz, modal damping ratios 0.08 and 0.06, k2 = k1/2, m1 = 1) through
//! multiplicative complex noise, the command end to end, and bad input.
//!
//! Measured over 8 seeds, 259 points from 1 to 130 Hz (worst parameter of all seeds):
//! two-DOF, 1 % noise: 0.84 % off (bound 2 %); 5 %: 4.2 % (bound 10 %); single-DOF 0.30 % and
//! 1.5 %. The worst |error| is 4.3–4.5 σ for σ²(JᵀJ)⁻¹ (bound 6: that σ assumes one noise level,
//! and multiplicative noise is largest at the resonances, where the data weigh most) and 2.1–2.4
//! σ for the robust (sandwich) σ (bound 4).

use isolator_cli::identify::frf::{fit, model, FrfData, NAMES};
use isolator_core::frequency::{modes, Hysteretic};
use isolator_core::{Configuration, Params};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;

/// m1 = 1, k2 = k1/2 with undamped natural frequencies 55 and 108 Hz, and η1, η2 that give
/// modal damping ratios 0.08 and 0.06 (by Newton on the core's modes).
fn truth() -> [f64; 6] {
    let (w1, w2) = (2.0 * PI * 55.0, 2.0 * PI * 108.0);
    let (s, p) = (w1 * w1 + w2 * w2, w1 * w1 * w2 * w2);
    // a = k1/m1: 1.5a² − S a + P = 0 (sum and product of the eigenvalues with k2 = a/2).
    let a = (s + (s * s - 6.0 * p).sqrt()) / 3.0;
    let (k1, k2) = (a, 0.5 * a);
    let m2 = k2 / (p / a);
    let p = Params {
        configuration: Configuration::TwoDof,
        m1: 1.0,
        m2,
        k1,
        k2,
        ..Params::default()
    };
    let zeta = |e: [f64; 2]| {
        let m = modes(&p, &Hysteretic { eta1: e[0], eta2: e[1] });
        [m[0].damping_ratio, m[1].damping_ratio]
    };
    let mut e = [0.16, 0.12];
    for _ in 0..20 {
        let z = zeta(e);
        let r = [z[0] - 0.08, z[1] - 0.06];
        let h = 1e-6;
        let (za, zb) = (zeta([e[0] + h, e[1]]), zeta([e[0], e[1] + h]));
        let j = [
            [(za[0] - z[0]) / h, (zb[0] - z[0]) / h],
            [(za[1] - z[1]) / h, (zb[1] - z[1]) / h],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        e[0] -= (j[1][1] * r[0] - j[0][1] * r[1]) / det;
        e[1] -= (-j[1][0] * r[0] + j[0][0] * r[1]) / det;
    }
    let z = zeta(e);
    assert!((z[0] - 0.08).abs() < 1e-12 && (z[1] - 0.06).abs() < 1e-12);
    [1.0, m2, k1, k2, e[0], e[1]]
}

/// A fixed-seed generator of standard normal numbers (64-bit LCG, Box–Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
    /// 1 + level·(g1 + j g2): each part of the relative error normal with σ = level.
    fn factor(&mut self, level: f64) -> Complex64 {
        Complex64::new(1.0 + level * self.normal(), level * self.normal())
    }
}

/// The model's FRF of `v` at 1, 1.5, …, 130 Hz (the paper's 0–130 Hz band), with noise.
fn measured(v: &[f64; 6], two: bool, level: f64, seed: u64) -> FrfData {
    let mut noise = Noise(seed);
    let f: Vec<f64> = (2..=260).map(|i| 0.5 * i as f64).collect();
    let mut d = FrfData {
        name: format!("noise {level} seed {seed}"),
        frequency_hz: f.clone(),
        t1: vec![],
        t2: two.then(Vec::new),
    };
    for &hz in &f {
        let (t1, t2) = model(v, two, hz);
        d.t1.push(t1 * noise.factor(level));
        if let Some(t) = d.t2.as_mut() {
            t.push(t2 * noise.factor(level));
        }
    }
    d
}

fn csv_of(d: &FrfData) -> String {
    let mut s = String::from(if d.t2.is_some() {
        "frequency_hz,re_t1,im_t1,re_t2,im_t2\n"
    } else {
        "frequency_hz,re_t1,im_t1\n"
    });
    for (k, hz) in d.frequency_hz.iter().enumerate() {
        s += &format!("{hz},{},{}", d.t1[k].re, d.t1[k].im);
        if let Some(t2) = &d.t2 {
            s += &format!(",{},{}", t2[k].re, t2[k].im);
        }
        s += "\n";
    }
    s
}

/// Fits noisy FRFs of the truth for several seeds: the largest relative error of any
/// parameter, and the largest |error|/σ for σ²(JᵀJ)⁻¹ and for the robust σ.
fn round_trip(two: bool, level: f64) -> (f64, f64, f64) {
    let v = truth();
    let (mut worst, mut worst_sigmas, mut worst_robust) = (0.0f64, 0.0f64, 0.0f64);
    for seed in 1..=8 {
        let d = measured(&v, two, level, seed);
        let f = fit(&d, &[]).unwrap_or_else(|e| panic!("{e:#}"));
        for ((&i, &se), &robust) in f.free.iter().zip(&f.std_err).zip(&f.std_err_robust) {
            let err = f.values[i] - v[i];
            worst = worst.max((err / v[i]).abs());
            worst_sigmas = worst_sigmas.max(err.abs() / se);
            worst_robust = worst_robust.max(err.abs() / robust);
        }
    }
    eprintln!(
        "two = {two}, noise {level}: worst relative error {worst:.2e}, worst |error|/σ {worst_sigmas:.2}, robust {worst_robust:.2}"
    );
    (worst, worst_sigmas, worst_robust)
}

/// The round trip within `bound` (relative) at noise `level`, in both configurations, with
/// the errors within 6 σ of σ²(JᵀJ)⁻¹ and 4 σ of the robust σ.
fn within(level: f64, bound: f64) {
    for two in [true, false] {
        let (rel, sigmas, robust) = round_trip(two, level);
        assert!(
            rel < bound && sigmas < 6.0 && robust < 4.0,
            "{two}: {rel} {sigmas} {robust}"
        );
    }
}

#[test]
fn one_percent_noise_gives_the_parameters_within_two_percent() {
    within(0.01, 0.02);
}

#[test]
fn five_percent_noise_gives_the_parameters_within_ten_percent() {
    within(0.05, 0.10);
}

#[test]
fn the_modes_of_the_fit_are_the_papers() {
    let f = fit(&measured(&truth(), true, 0.01, 7), &[]).unwrap();
    let hz = |w: f64| w / (2.0 * PI);
    assert!((hz(f.modes[0].omega_undamped) - 55.0).abs() < 0.3, "{:?}", f.modes);
    assert!((hz(f.modes[1].omega_undamped) - 108.0).abs() < 0.5, "{:?}", f.modes);
    assert!((f.modes[0].damping_ratio - 0.08).abs() < 0.004 && (f.modes[1].damping_ratio - 0.06).abs() < 0.003);
}

fn isolator(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_isolator"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn the_command_ends_with_name_value_lines_that_parse_back() {
    let dir = tempfile::tempdir().unwrap();
    let v = truth();
    let input = write(dir.path(), "FRF.csv", &csv_of(&measured(&v, true, 0.01, 3)));
    let (fit_csv, plot) = (dir.path().join("FIT.csv"), dir.path().join("P.svg"));
    let (code, out, err) = isolator(&[
        "identify",
        "frf",
        "--input",
        &input,
        "--csv",
        fit_csv.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("fixed: m1 = 1 (by default"), "{out}");
    assert!(out.contains("mode 1: natural frequency") && out.contains("mode 2:") && out.contains("residual norm"));
    assert!(out.contains("standard errors"), "{out}");
    let lines: Vec<&str> = out.lines().collect();
    let last = &lines[lines.len() - 5..];
    for (line, name) in last.iter().zip(["m2", "k1", "k2", "eta1", "eta2"]) {
        let (n, value) = line.split_once('=').unwrap_or_else(|| panic!("{line}"));
        assert_eq!(n, name);
        assert!(!line.contains(' '));
        let value: f64 = value.parse().unwrap();
        let i = NAMES.iter().position(|x| *x == name).unwrap();
        assert!((value / v[i] - 1.0).abs() < 0.02, "{line}");
    }
    let csv = std::fs::read_to_string(&fit_csv).unwrap();
    assert!(csv.starts_with("frequency_hz,re_t1,im_t1,re_t2,im_t2,re_t1_fit,im_t1_fit,re_t2_fit,im_t2_fit\n"));
    assert_eq!(csv.lines().count(), 260);
    assert!(std::fs::read_to_string(&plot).unwrap().starts_with("<svg"));

    // --fix k1 sets the scale instead: the masses follow.
    let (code, out, err) = isolator(&["identify", "frf", "--input", &input, "--fix", "k1=1e6"]);
    assert_eq!(code, 0, "{err}");
    let m1: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("m1="))
        .unwrap()
        .parse()
        .unwrap();
    assert!((m1 / (1e6 / v[2]) - 1.0).abs() < 0.02, "{out}");

    // Configuration-1 data (no t2 columns): m1, k1, eta1 only.
    let single = write(dir.path(), "one.csv", &csv_of(&measured(&v, false, 0.01, 3)));
    let (code, out, err) = isolator(&["identify", "frf", "--input", &single]);
    assert_eq!(code, 0, "{err}");
    let names: Vec<&str> = out
        .lines()
        .rev()
        .take(2)
        .filter_map(|l| l.split_once('=').map(|x| x.0))
        .collect();
    assert_eq!(names, ["eta1", "k1"], "{out}");

    let (_, help, _) = isolator(&["identify", "frf", "--help"]);
    let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(help.contains("cannot be identified") && help.contains("m1=1"), "{help}");
}

#[test]
fn bad_input_is_refused_with_file_line_and_problem() {
    let dir = tempfile::tempdir().unwrap();
    let h = "frequency_hz,re_t1,im_t1,re_t2,im_t2\n";
    let good = csv_of(&measured(&truth(), true, 0.0, 1));
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        (
            "missing.csv",
            "frequency_hz,re_t1,re_t2,im_t2\n1,1,1,0\n".into(),
            vec![],
            ":1: no column `im_t1`",
        ),
        (
            "order.csv",
            format!("{h}2,1,0,1,0\n1,1,0,1,0\n"),
            vec![],
            ":3: frequency_hz 1 does not increase",
        ),
        (
            "nan.csv",
            format!("{h}1,1,0,1,0\n2,1,NaN,1,0\n"),
            vec![],
            ":3: im_t1 `NaN` is not a finite number",
        ),
        (
            "few.csv",
            format!("{h}1,1,0,1,0\n2,1,0,1,0\n3,1,0,1,0\n"),
            vec![],
            "3 frequency point(s), fewer than the 5",
        ),
        (
            "fix.csv",
            good.clone(),
            vec!["--fix", "mass=2"],
            "unknown parameter `mass`",
        ),
        // Transmissibilities of zero everywhere: no positive parameters fit them.
        (
            "zero.csv",
            format!("{h}{}", (1..40).map(|i| format!("{i},0,0,0,0\n")).collect::<String>()),
            vec![],
            "the fit did not converge",
        ),
    ];
    for (name, text, extra, want) in cases {
        let path = write(dir.path(), name, &text);
        let mut args = vec!["identify", "frf", "--input", &path];
        args.extend(extra);
        let (code, out, err) = isolator(&args);
        assert_eq!(code, 2, "{name}: {out}{err}");
        assert!(err.contains(want), "{name}: {err}");
        if !name.starts_with("fix") {
            assert!(err.contains(name), "{name}: {err}");
        }
        assert!(!out.contains('='), "{name}: {out}");
    }
}
