//! Shock response spectra against references computed independently of the filter: the
//! exact solution of the oscillator for an input linear between samples (closed form per
//! segment, in trigonometric functions, not the filter's series), the undamped closed-form
//! responses to a half-sine and a haversine, and RK4; and `isolator srs` / `simulate --srs`
//! end to end. Run with `--nocapture` to see the measured errors.

mod common;

use common::{isolator, tmp};
use isolator_cli::srs::{Oscillator, Point, Record};
use std::f64::consts::PI;
use std::path::PathBuf;

/// The exact response of z'' + 2σz' + ω²z = −a(t), a linear between samples `h` apart, from
/// rest at the first sample: (absolute acceleration, z) at `sub` points per interval (sample
/// k at index k·sub), then the free decay after the record (a = 0) for `tail` s at the same
/// spacing. Per segment: the particular solution of a ramp plus the homogeneous solution in
/// closed form (e^(−σt) cos/sin).
fn exact(f: f64, q: f64, h: f64, a: &[f64], sub: usize, tail: f64) -> (Vec<f64>, Vec<f64>) {
    let w = 2.0 * PI * f;
    let s = w / (2.0 * q);
    let wd = (w * w - s * s).sqrt();
    let hom = |t: f64| {
        let (e, c, sn) = ((-s * t).exp(), (wd * t).cos(), (wd * t).sin());
        // w(t) (z0 = 1, z0' = 0), v(t) (z0 = 0, z0' = 1) and their derivatives.
        let wv = e * (c + s / wd * sn);
        let vv = e * sn / wd;
        (wv, vv, -w * w * vv, wv - 2.0 * s * vv)
    };
    let (mut z, mut dz) = (0.0, 0.0);
    let (mut ys, mut zs) = (vec![0.0], vec![0.0]);
    let mut segment = |a0: f64, a1: f64, dt: f64, n: usize, z: &mut f64, dz: &mut f64| {
        // a = α + βt: z_p = −(α + βt)/ω² + 2σβ/ω⁴.
        let (al, be) = (a0, (a1 - a0) / dt);
        let zp = |t: f64| -(al + be * t) / (w * w) + 2.0 * s * be / w.powi(4);
        let dzp = -be / (w * w);
        let (c0, c1) = (*z - zp(0.0), *dz - dzp);
        for i in 1..=n {
            let t = dt * i as f64 / n as f64;
            let (wv, vv, dwv, dvv) = hom(t);
            let (zt, dzt) = (zp(t) + wv * c0 + vv * c1, dzp + dwv * c0 + dvv * c1);
            let acc = -(w * w * zt + 2.0 * s * dzt);
            ys.push(acc);
            zs.push(zt);
            if i == n {
                (*z, *dz) = (zt, dzt);
            }
        }
    };
    for p in a.windows(2) {
        segment(p[0], p[1], h, sub, &mut z, &mut dz);
    }
    let n = (tail / h * sub as f64).ceil() as usize;
    if n > 0 {
        segment(0.0, 0.0, tail, n, &mut z, &mut dz);
    }
    (ys, zs)
}

fn max_min(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::MIN, f64::MAX), |(h, l), &x| (h.max(x), l.min(x)))
}

/// The spectrum point of the reference: peaks at the samples, residual from a dense scan of
/// the free decay (`sub` points an interval), pvss over both.
fn reference(f: f64, q: f64, h: f64, a: &[f64], sub: usize) -> Point {
    let periods = 3.0 + q / PI; // until the decay has shrunk the peaks below the first ones
    let (y, z) = exact(f, q, h, a, sub, periods / f);
    let n = (a.len() - 1) * sub;
    let samples: Vec<f64> = (0..a.len()).map(|k| y[k * sub]).collect();
    let (hi, lo) = max_min(&samples);
    let (rhi, rlo) = max_min(&y[n..]);
    let zp = (0..a.len()).map(|k| z[k * sub].abs()).fold(0.0, f64::max);
    let zr = z[n..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let w = 2.0 * PI * f;
    Point {
        frequency_hz: f,
        primary_positive: hi,
        primary_negative: -lo,
        residual_positive: rhi,
        residual_negative: -rlo,
        pvss: w * zp.max(zr),
        pvss_primary: w * zp,
    }
}

/// Largest |difference| of the point's values relative to the reference's maximax.
fn rel_error(p: &Point, r: &Point) -> [f64; 2] {
    let m = r.maximax();
    let (pv, rv) = (p.values(), r.values());
    let acc = (0..5).map(|i| (pv[i] - rv[i]).abs() / m).fold(0.0, f64::max);
    let vel = (5..7).map(|i| (pv[i] - rv[i]).abs() / r.pvss).fold(0.0, f64::max);
    [acc, vel]
}

/// A deterministic pseudo-random sequence in [−1, 1).
fn noise(n: usize) -> Vec<f64> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

#[test]
fn filter_equals_the_exact_solution_of_the_sampled_input() {
    // A random piecewise-linear input (3000 samples at 10 kHz, mean-free pulse then zeros):
    // primary peaks at the samples against the closed-form solution, 1e-9 of the maximax;
    // residual peaks and pvss against a scan of 2000 points a sample interval of the
    // closed-form free decay, 1e-6 (the scan's own error is ≤ (2π f h/2000)²/2 < 1e-9).
    // Measured: ≤ 2e-11 for all of them, over f h from 5e-4 to 0.25 and Q from 0.7 to 50.
    let h = 1e-4;
    let mut a = noise(3000);
    for v in &mut a[2000..] {
        *v = 0.0;
    }
    let mut worst = [0.0f64; 2];
    for (f, q) in [
        (5.0, 10.0),
        (50.0, 2.0),
        (137.0, 10.0),
        (500.0, 50.0),
        (1000.0, 10.0),
        (2500.0, 0.7),
    ] {
        let p = Oscillator::new(f, q, h).response(&a);
        let r = reference(f, q, h, &a, 2000);
        let e = rel_error(&p, &r);
        println!(
            "random input f {f} Hz Q {q}: relative errors acceleration {:.1e}, pvss {:.1e}",
            e[0], e[1]
        );
        let prim = (p.primary_positive - r.primary_positive)
            .abs()
            .max((p.primary_negative - r.primary_negative).abs())
            / r.maximax();
        assert!(prim <= 1e-9, "f {f} q {q}: primary {p:?} vs {r:?}");
        assert!(e[0] <= 1e-6 && e[1] <= 1e-6, "f {f} q {q}: {p:?} vs {r:?}");
        worst = [worst[0].max(e[0]), worst[1].max(e[1])];
    }
    println!("worst: {worst:?}");
}

/// Samples of a pulse `shape(t)` on [0, duration], zero after it until `length`, `h` apart.
fn sampled(shape: impl Fn(f64) -> f64, duration: f64, length: f64, h: f64) -> Vec<f64> {
    let n = (length / h).round() as usize;
    (0..=n)
        .map(|k| {
            let t = k as f64 * h;
            if t <= duration {
                shape(t)
            } else {
                0.0
            }
        })
        .collect()
}

#[test]
fn piecewise_linear_pulses_against_their_exact_continuous_response() {
    // Terminal-peak sawtooth and trapezoid (11 ms, 500 m/s², corners on samples at 100 kHz):
    // the sampled input is the pulse itself, so the closed-form solution is the true response.
    // Filter against it: 1e-6 of the maximax (measured ≤ 5e-10, and 2.2e-8 at 2 kHz, the
    // reference scan's own error there, (ωh/200)²/2 = 2e-7). The true continuous peak (a
    // scan of 200 points an interval) exceeds the sampled one by 1 − cos(π f h) at the most
    // where the response is locally a sinusoid; at the sawtooth's drop (500 m/s² within one
    // sample) the damping term follows the input's slope and the peak falls between samples:
    // measured 5e-5 at 90 Hz (f h = 9e-4). Asserted: ≤ 1 − cos(π f h) + 2ζ ω h (a slope
    // bound: |y'| ≤ 2ζω |a'| + ..., over one sample), printed.
    let (h, amp, dur) = (1e-5, 500.0, 0.011);
    let sawtooth = |t: f64| amp * t / dur;
    let trapezoid = |t: f64| amp * (t / 0.001).min(1.0).min((dur - t) / 0.001);
    for (name, shape) in [
        ("sawtooth", &sawtooth as &dyn Fn(f64) -> f64),
        ("trapezoid", &trapezoid),
    ] {
        let a = sampled(shape, dur, 0.012, h);
        for f in [10.0, 45.0, 90.0, 400.0, 2000.0] {
            let p = Oscillator::new(f, 10.0, h).response(&a);
            let r = reference(f, 10.0, h, &a, 200);
            let e = rel_error(&p, &r);
            let (y, _) = exact(f, 10.0, h, &a, 200, 0.0);
            let (hi, lo) = max_min(&y);
            let true_primary = hi.max(-lo);
            let sampled_primary = p.primary_positive.max(p.primary_negative);
            let shortfall = (true_primary - sampled_primary) / true_primary;
            println!(
                "{name} f {f} Hz: relative errors {:.1e} {:.1e}; sampled primary peak short of the true one by {shortfall:.1e} \
                 (bound {:.1e})",
                e[0],
                e[1],
                1.0 - (PI * f * h).cos() + 2.0 * 0.05 * 2.0 * PI * f * h
            );
            assert!(e[0] <= 1e-6 && e[1] <= 1e-6, "{name} f {f}: {p:?} vs {r:?}");
            let bound = 1.0 - (PI * f * h).cos() + 2.0 * 0.05 * 2.0 * PI * f * h;
            assert!(
                shortfall >= -1e-12 && shortfall <= bound,
                "{name} f {f}: {shortfall} > {bound}"
            );
        }
    }
}

/// Undamped response to a half-sine A sin(Ωt), Ω = π/T: the absolute acceleration on [0, T]
/// is A ω²/(ω² − Ω²)(sin Ωt − (Ω/ω) sin ωt); after it a free vibration of the state at T.
/// Returns (primary max, primary min, residual amplitude) by a scan of 2e5 points of the pulse.
fn half_sine_undamped(f: f64, amp: f64, dur: f64) -> (f64, f64, f64) {
    let (w, om) = (2.0 * PI * f, PI / dur);
    let g = amp * w * w / (w * w - om * om);
    let x = |t: f64| g * ((om * t).sin() - om / w * (w * t).sin());
    let n = 200_000;
    let (hi, lo) = max_min(&(0..=n).map(|i| x(dur * i as f64 / n as f64)).collect::<Vec<_>>());
    let dx = g * om * ((om * dur).cos() - (w * dur).cos());
    let residual = (x(dur).powi(2) + (dx / w).powi(2)).sqrt();
    (hi, lo, residual)
}

#[test]
fn half_sine_undamped_matches_its_closed_form_and_the_known_spectrum() {
    // A = 1 m/s², T = 11 ms at 1 MHz (11000 samples): the linear interpolation between samples
    // is within (Ωh)²/8 = 1e-8 of the sine, and the sampled primary peak within 1 − cos(π f h)
    // of the true one. Tolerances: residual 1e-6, primary 1e-6 + 1 − cos(π f h) of the peak.
    let (amp, dur, h) = (1.0, 0.011, 1e-6);
    let a = sampled(|t| amp * (PI * t / dur).sin(), dur, dur, h);
    let mut best = (0.0, 0.0);
    let mut worst = 0.0f64;
    for k in 0..=96 {
        let ft = 0.05 * 2f64.powf(k as f64 / 16.0); // fT from 0.05 to 3.2
        let f = ft / dur;
        let p = Oscillator::new(f, f64::INFINITY, h).response(&a);
        let (hi, lo, res) = half_sine_undamped(f, amp, dur);
        let er = (p.residual_positive - res).abs().max((p.residual_negative - res).abs());
        let ep = (p.primary_positive - hi)
            .abs()
            .max((p.primary_negative + lo.min(0.0)).abs());
        worst = worst.max(er.max(ep) / hi);
        assert!(er <= 1e-6 * res.max(hi), "fT {ft}: residual {p:?} vs {res}");
        assert!(
            ep <= (1e-6 + 1.0 - (PI * f * h).cos()) * hi,
            "fT {ft}: primary {p:?} vs {hi} {lo}"
        );
        if p.maximax() > best.0 {
            best = (p.maximax(), ft);
        }
        if ft <= 0.06 {
            // Low frequency: the residual of the velocity change 2AT/π: ≈ ω·2AT/π = 4A fT.
            let r = p.maximax() / (4.0 * amp * ft);
            println!("fT {ft}: maximax / (4 A f T) = {r}");
            assert!((r - 1.0).abs() < 0.01, "{r}");
        }
    }
    println!(
        "half-sine: largest maximax {} A at fT = {}; worst error {worst:.1e}",
        best.0, best.1
    );
    // The known undamped half-sine spectrum: a maximum of about 1.77 A near fT ≈ 0.8.
    assert!(
        (best.0 - 1.768).abs() < 0.005 && (best.1 - 0.8).abs() < 0.05,
        "{best:?}"
    );
    // High frequency: maximax → A (1/(1 − 1/(2fT)) at the most, undamped; 1 % at fT = 50).
    let f = 50.0 / dur;
    let hi = Oscillator::new(f, f64::INFINITY, h).response(&a).maximax();
    assert!((hi - amp).abs() < 0.011 * amp, "{hi}");
    let damped = Oscillator::new(f, 10.0, h).response(&a).maximax();
    assert!((damped - amp).abs() < 0.01 * amp, "{damped}");
}

#[test]
fn haversine_against_closed_form_undamped_and_rk4_damped() {
    // Haversine A sin²(πt/T) = A/2 (1 − cos Ω2 t), Ω2 = 2π/T, T = 11 ms at 1 MHz. Undamped:
    // x = ω²[A/(2ω²)(1 − cos ωt) − A/2 (cos Ω2 t − cos ωt)/(ω² − Ω2²)], compared at the
    // samples to 1e-6 (interpolation error (Ω2 h)²/8 = 4e-8). Q = 10: RK4 of the continuous
    // pulse at 1/10 of a sample (error ~ (ωh/10)⁴, < 1e-12 here), compared at the samples, 1e-6.
    let (amp, dur, h) = (1.0, 0.011, 1e-6);
    let hav = |t: f64| amp * (PI * t / dur).sin().powi(2);
    let a = sampled(hav, dur, dur, h);
    let o2 = 2.0 * PI / dur;
    for ft in [0.1, 0.5, 0.93, 1.3, 3.0, 10.0] {
        let f = ft / dur;
        let w = 2.0 * PI * f;
        let x = |t: f64| {
            w * w
                * (amp / (2.0 * w * w) * (1.0 - (w * t).cos())
                    - amp / 2.0 * ((o2 * t).cos() - (w * t).cos()) / (w * w - o2 * o2))
        };
        let xs: Vec<f64> = (0..a.len()).map(|k| x(k as f64 * h)).collect();
        let (hi, lo) = max_min(&xs);
        let p = Oscillator::new(f, f64::INFINITY, h).response(&a);
        let e = (p.primary_positive - hi)
            .abs()
            .max((p.primary_negative + lo.min(0.0)).abs())
            / hi.abs();
        println!("haversine undamped fT {ft}: primary relative error {e:.1e}");
        assert!(e <= 1e-6, "fT {ft}: {p:?} vs {hi} {lo}");

        // Q = 10 by RK4 of z'' = −2σz' − ω²z − hav(t).
        let s = w / 20.0;
        let rhs = |t: f64, z: f64, v: f64| (v, -2.0 * s * v - w * w * z - hav(t));
        let (mut z, mut v, mut t) = (0.0, 0.0, 0.0);
        let (mut hi, mut lo) = (0.0f64, 0.0f64);
        let dt = h / 10.0;
        for _ in 1..a.len() {
            for _ in 0..10 {
                let k1 = rhs(t, z, v);
                let k2 = rhs(t + dt / 2.0, z + dt / 2.0 * k1.0, v + dt / 2.0 * k1.1);
                let k3 = rhs(t + dt / 2.0, z + dt / 2.0 * k2.0, v + dt / 2.0 * k2.1);
                let k4 = rhs(t + dt, z + dt * k3.0, v + dt * k3.1);
                z += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                v += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
                t += dt;
            }
            let y = -(w * w * z + 2.0 * s * v);
            (hi, lo) = (hi.max(y), lo.min(y));
        }
        let p = Oscillator::new(f, 10.0, h).response(&a);
        let e = (p.primary_positive - hi).abs().max((p.primary_negative + lo).abs()) / hi.max(-lo);
        println!("haversine Q 10 fT {ft}: primary relative error against RK4 {e:.1e}");
        assert!(e <= 1e-6, "fT {ft}: {p:?} vs {hi} {lo}");
    }
}

#[test]
fn srs_command_writes_the_documented_csv_and_plots() {
    let input = tmp("half_sine.csv");
    let (dur, h) = (0.011, 1e-5);
    let mut text = String::from("time,a,other\n");
    for k in 0..=1100 {
        let t = k as f64 * h;
        text.push_str(&format!("{t:?},{:?},7\n", 490.3325 * (PI * t / dur).sin().max(0.0)));
    }
    std::fs::write(&input, text).unwrap();
    let (csv, png) = (tmp("srs.csv"), tmp("srs.png"));
    let (code, out, err) = isolator(&[
        "srs",
        "--input",
        input.to_str().unwrap(),
        "--fmin",
        "10",
        "--fmax",
        "5000",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--plot-parts",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("largest maximax"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frequency_hz,maximax,primary_positive,primary_negative,residual_positive,residual_negative,pvss,pvss_primary"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // 10 Hz to 5 kHz at 12 per octave: floor(12 log2(500)) + 1 rows.
    assert_eq!(rows.len(), 108);
    // The same numbers as the library, to the last bit.
    let rec = Record::parse_csv(&std::fs::read_to_string(&input).unwrap(), "x", None).unwrap();
    for r in &rows {
        let p = Oscillator::new(r[0], 10.0, rec.step).response(&rec.a);
        assert_eq!(&r[1..], &p.values()[..], "{r:?}");
    }
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    // Without --csv: the CSV on standard output.
    let (code, out, _) = isolator(&["srs", "--input", input.to_str().unwrap(), "--per-octave", "3"]);
    assert_eq!(code, Some(0));
    assert!(out.starts_with("frequency_hz,maximax,"), "{out}");
}

#[test]
fn srs_command_refuses_bad_input_with_a_clear_message_and_exit_code_2() {
    let cases: [(&str, &str, &[&str]); 9] = [
        (
            "missing_time.csv",
            "t,a\n0,0\n1,0\n",
            &["missing_time.csv:1: no column `time`"],
        ),
        (
            "missing_a.csv",
            "time,b\n0,0\n1,0\n",
            &["missing_a.csv:1: no column `a` (nor `a_in`)"],
        ),
        (
            "word.csv",
            "time,a\n0,0\n0.001,x\n",
            &["word.csv:3: a `x` is not a number"],
        ),
        (
            "nan.csv",
            "time,a\n0,0\n0.001,NaN\n",
            &["nan.csv:3: a `NaN` is not a finite number"],
        ),
        (
            "empty_field.csv",
            "time,a\n0,0\n0.001\n",
            &["empty_field.csv:3: a `` is not a number"],
        ),
        (
            "back.csv",
            "time,a\n0,0\n0.002,0\n0.001,0\n",
            &["back.csv:4: time 0.001 does not increase"],
        ),
        (
            "one.csv",
            "time,a\n0,0\n",
            &["one.csv: 1 sample(s); a record needs at least 2"],
        ),
        ("empty.csv", "", &["empty.csv: empty file"]),
        (
            "gap.csv",
            "time,a\n0,0\n0.001,0\n0.002,0\n0.0031,0\n",
            &["gap.csv:5: nonuniform sampling", "0.1%"],
        ),
    ];
    for (name, text, want) in cases {
        let p = tmp(name);
        std::fs::write(&p, text).unwrap();
        let (code, _, err) = isolator(&["srs", "--input", p.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {err}");
        for w in want {
            assert!(err.contains(w), "{name}: {err:?} should contain {w:?}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    let ok = tmp("ok.csv");
    std::fs::write(&ok, "time,a\n0,0\n0.001,1\n0.002,0\n").unwrap();
    let ok = ok.to_str().unwrap();
    for (args, want) in [
        (&["--fmax", "500"][..], "is not below the Nyquist frequency 500 Hz"),
        (&["--fmax", "900"], "--fmax 900 Hz is not below the Nyquist frequency"),
        (&["--q", "0.5"], "--q must be a finite number > 0.5"),
        (&["--q=-3"], "--q must be a finite number > 0.5"),
        (&["--fmin", "0"], "--fmin must be a positive number"),
        (&["--fmin", "90", "--fmax", "80"], "--fmin 90 Hz is above --fmax 80 Hz"),
        (&["--per-octave", "0"], "--per-octave must be at least 1"),
        (&["--fmin", "1e-300", "--per-octave", "1000"], "more than 100000"),
    ] {
        let mut a = vec!["srs", "--input", ok];
        a.extend(args);
        let (code, _, err) = isolator(&a);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err:?} should contain {want:?}");
    }
    let (code, _, err) = isolator(&["srs", "--input", "/nonexistent/a.csv"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("cannot read /nonexistent/a.csv"), "{err}");
    // A high fmax is allowed below Nyquist, with a note on the sampling error.
    let (code, _, err) = isolator(&["srs", "--input", ok, "--fmax", "400", "--fmin", "100"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("note: --fmax 400 Hz is above a tenth of the sample rate"),
        "{err}"
    );
}

#[test]
fn simulate_srs_of_the_paper_case_isolates_at_high_frequency() {
    // The default (paper) parameters for 10 s, rows every 0.5 ms (2000 samples/s).
    let (traj, srs, svg, base_csv, base_srs) = (
        tmp("sim.csv"),
        tmp("sim_srs.csv"),
        tmp("sim_srs.svg"),
        tmp("base.csv"),
        tmp("base_srs.csv"),
    );
    let (code, out, err) = isolator(&[
        "simulate",
        "--stop-time",
        "10",
        "--output-interval",
        "5e-4",
        "--csv",
        traj.to_str().unwrap(),
        "--srs",
        srs.to_str().unwrap(),
        "--srs-plot",
        svg.to_str().unwrap(),
        "--fmin",
        "0.01",
        "--fmax",
        "100",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("wrote the SRS of a_base and a1"), "{out}");
    let text = std::fs::read_to_string(&srs).unwrap();
    let mut lines = text.lines();
    let per = "maximax,{p}primary_positive,{p}primary_negative,{p}residual_positive,{p}residual_negative,{p}pvss,{p}pvss_primary";
    let want = format!(
        "frequency_hz,base_{},mass1_{}",
        per.replace("{p}", "base_"),
        per.replace("{p}", "mass1_")
    );
    assert_eq!(lines.next().unwrap(), want);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));

    // The base's spectrum equals `isolator srs` of the a_base column, to the last bit.
    let t = std::fs::read_to_string(&traj).unwrap();
    let mut tl = t.lines();
    let h: Vec<&str> = tl.next().unwrap().split(',').collect();
    let (it, ia) = (
        h.iter().position(|c| *c == "time").unwrap(),
        h.iter().position(|c| *c == "a_base").unwrap(),
    );
    let mut b = String::from("time,a\n");
    for l in tl {
        let f: Vec<&str> = l.split(',').collect();
        b.push_str(&format!("{},{}\n", f[it], f[ia]));
    }
    std::fs::write(&base_csv, b).unwrap();
    let spectrum_of = |input: &PathBuf, column: &[&str]| -> Vec<Vec<f64>> {
        let mut args = vec![
            "srs",
            "--input",
            input.to_str().unwrap(),
            "--fmin",
            "0.01",
            "--fmax",
            "100",
        ];
        args.extend(column);
        args.extend(["--csv", base_srs.to_str().unwrap()]);
        let (code, _, err) = isolator(&args);
        assert_eq!(code, Some(0), "{err}");
        std::fs::read_to_string(&base_srs)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let base = spectrum_of(&base_csv, &[]);
    assert_eq!(base.len(), rows.len());
    for (r, b) in rows.iter().zip(&base) {
        assert_eq!(&r[..8], &b[..], "{r:?}");
    }
    // Mass 1's equals `isolator srs --column a1` of the trajectory CSV.
    let mass1 = spectrum_of(&traj, &["--column", "a1"]);
    for (r, m) in rows.iter().zip(&mass1) {
        assert_eq!((r[0], &r[8..]), (m[0], &m[1..]), "{r:?}");
    }
    // The isolator isolates at high frequency: from 3 Hz up (20 times the first natural
    // frequency, 0.16 Hz) mass 1's maximax is below the base's (in this displacement-oriented
    // paper case by about 2.4 %, while it amplifies up to 1.9x near mass 2's 0.8 Hz). Up there
    // the base's maximax is that of its jump at t = 0 (the versed-sine displacement starts
    // with its largest acceleration; the oscillators start at rest): a_base(0)·(1 + e^(−πζ/√(1−ζ²)))
    // for the step's overshoot, within 1.5 % (the rows' sampling, 1 − cos(π/20)).
    let high: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] >= 3.0).collect();
    assert!(high.len() > 20);
    for r in &high {
        assert!(r[8] < r[1], "f {} Hz: mass 1 {} vs base {}", r[0], r[8], r[1]);
    }
    let peak = |name: &str| {
        let i = h.iter().position(|c| *c == name).unwrap();
        t.lines()
            .skip(1)
            .map(|l| l.split(',').nth(i).unwrap().parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max)
    };
    let top = high.last().unwrap();
    let zeta: f64 = 0.05;
    let step = peak("a_base") * (1.0 + (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp());
    assert!(
        (top[1] / step - 1.0).abs() < 0.015,
        "maximax {} at {} Hz vs {step}",
        top[1],
        top[0]
    );
    // The SRS options need --srs.
    let (code, _, err) = isolator(&["simulate", "--csv", traj.to_str().unwrap(), "--q", "5"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--srs, which was not given"), "{err}");
    // fmax beyond what the output interval supports is refused, naming it.
    let (code, _, err) = isolator(&[
        "simulate",
        "--csv",
        traj.to_str().unwrap(),
        "--srs",
        srs.to_str().unwrap(),
        "--fmax",
        "100",
    ]);
    assert_eq!(code, Some(2));
    assert!(err.contains("Nyquist") && err.contains("--output-interval"), "{err}");
    // A stop time that is not a multiple of the interval: the shorter last row is left out.
    let (code, _, err) = isolator(&[
        "simulate",
        "--stop-time",
        "1.055",
        "--output-interval",
        "0.01",
        "--csv",
        traj.to_str().unwrap(),
        "--srs",
        srs.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
}
