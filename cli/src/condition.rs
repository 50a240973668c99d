//! `isolator condition`: the paper's conditioning of a measured acceleration (section 5.3):
//! high-pass filter, integrate to velocity, high-pass filter the velocity, integrate to
//! displacement, so that a sensor's offset and low-frequency drift do not grow into the
//! displacement ("the low frequencies were filtered to avoid output drift").
//!
//! The filter is a second-order Butterworth high-pass (the `biquad` crate's coefficients and
//! direct form), run forward and then backward over the record: zero phase, so the pulse is not
//! shifted, and the magnitude squared, 1/(1 + (f_c/f)⁴). Before filtering, the record is
//! extended at each end by its mirror image over up to three time constants of the cut-off
//! (an even reflection keeps an offset continuous, where an odd one would make it a step), and
//! each pass starts at rest on its first value, so that the filter's start-up falls outside
//! the record. The integrals are trapezoidal, from 0 at the first sample.

use crate::srs::Record;
use crate::trajectory::push_number;
use anyhow::{bail, Context, Result};
use biquad::{Biquad, Coefficients, DirectForm2Transposed, ToHertz, Type, Q_BUTTERWORTH_F64};
use std::path::Path;

/// What `isolator condition --help` adds after the options.
pub const HELP: &str = "\
Input CSV: the columns `time` (s, uniformly sampled) and `a` (or `a_in`, or --column), the \
measured base acceleration in m/s²; other columns are ignored, `#` comment lines and blank lines \
skipped.

Steps (the paper's section 5.3): a zero-phase high-pass filter (a second-order Butterworth run \
forward and backward, |H|² = 1/(1 + (f_c/f)⁴), the record extended by its mirror image at both \
ends), trapezoidal integration to the velocity, the same filter on the velocity, integration to \
the displacement; both integrals start at 0 at the first sample.

Output: the peaks of the conditioned acceleration, velocity and displacement; with --csv, the \
columns `time,a_in,v,u` (m/s², m/s, m): the filtered acceleration is `a_in`, so the file is an \
input for `isolator simulate --input`.";

/// The conditioned record: the filtered acceleration (m/s²), the velocity (m/s) and the
/// displacement (m), at the record's sample times.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditioned {
    pub a: Vec<f64>,
    pub v: Vec<f64>,
    pub u: Vec<f64>,
}

/// Conditions `record` with the high-pass cut-off `cutoff` (Hz), which must be positive and
/// below half the sampling rate.
pub fn condition(record: &Record, cutoff: f64) -> Result<Conditioned> {
    let rate = 1.0 / record.step;
    if !(cutoff.is_finite() && cutoff > 0.0 && cutoff < rate / 2.0) {
        bail!(
            "the high-pass cut-off {cutoff} Hz must be positive and below half the sampling rate ({} Hz)",
            rate / 2.0
        );
    }
    let a = high_pass(&record.a, rate, cutoff)?;
    let v = high_pass(&integral(&a, record.step), rate, cutoff)?;
    let u = integral(&v, record.step);
    Ok(Conditioned { a, v, u })
}

/// `x` through the zero-phase high-pass filter (see the module's documentation).
fn high_pass(x: &[f64], rate: f64, cutoff: f64) -> Result<Vec<f64>> {
    let coefficients = Coefficients::<f64>::from_params(Type::HighPass, rate.hz(), cutoff.hz(), Q_BUTTERWORTH_F64)
        .map_err(|e| anyhow::anyhow!("no high-pass filter at {cutoff} Hz for {rate} Hz sampling: {e:?}"))?;
    let n = x.len();
    // Three time constants of the cut-off, as far as the record reaches.
    let pad = ((3.0 * rate / (2.0 * std::f64::consts::PI * cutoff)).ceil() as usize).min(n - 1);
    let mut padded: Vec<f64> = (1..=pad).rev().map(|k| x[k]).collect();
    padded.extend_from_slice(x);
    padded.extend((1..=pad).map(|k| x[n - 1 - k]));
    for pass in 0..2 {
        // Started at rest on the first value (a high-pass filter's output for a constant is 0,
        // which b0 + b1 + b2 = 0 makes the state (−b0·x, b2·x)): no start-up step.
        let mut filter = DirectForm2Transposed::<f64>::new(coefficients);
        (filter.s1, filter.s2) = (-coefficients.b0 * padded[0], coefficients.b2 * padded[0]);
        for v in padded.iter_mut() {
            *v = filter.run(*v);
        }
        if pass == 0 {
            padded.reverse();
        }
    }
    padded.reverse();
    Ok(padded[pad..pad + n].to_vec())
}

/// The trapezoidal integral of `x` sampled every `step` s, 0 at the first sample.
fn integral(x: &[f64], step: f64) -> Vec<f64> {
    let mut sum = 0.0;
    std::iter::once(0.0)
        .chain(x.windows(2).map(|w| {
            sum += 0.5 * step * (w[0] + w[1]);
            sum
        }))
        .collect()
}

/// `isolator condition`: reads `input`, conditions it and prints the peaks; writes `csv`.
pub fn run(input: &Path, column: Option<&str>, cutoff: f64, csv: Option<&Path>) -> Result<String> {
    let record = Record::read_csv(input, column)?;
    let c = condition(&record, cutoff)?;
    let time = |k: usize| record.t0 + k as f64 * record.step;
    let peak = |x: &[f64]| {
        x.iter().enumerate().fold(
            (0.0f64, 0),
            |(m, at), (k, v)| if v.abs() > m { (v.abs(), k) } else { (m, at) },
        )
    };
    let mut out = format!(
        "{} samples at {} Hz, high-pass {cutoff} Hz (zero phase)\n",
        record.a.len(),
        1.0 / record.step
    );
    for (what, unit, x) in [
        ("acceleration", "m/s2", &c.a),
        ("velocity", "m/s", &c.v),
        ("displacement", "m", &c.u),
    ] {
        let (p, k) = peak(x);
        out.push_str(&format!("peak |{what}| {p:.6e} {unit} at t = {:.6} s\n", time(k)));
    }
    if let Some(path) = csv {
        let mut text = String::from("time,a_in,v,u\n");
        for k in 0..c.a.len() {
            for (i, v) in [time(k), c.a[k], c.v[k], c.u[k]].into_iter().enumerate() {
                if i > 0 {
                    text.push(',');
                }
                push_number(&mut text, v);
            }
            text.push('\n');
        }
        std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
        out.push_str(&format!("wrote {}\n", path.display()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of `a(t)` at `rate` Hz over `seconds`.
    fn record(rate: f64, seconds: f64, a: impl Fn(f64) -> f64) -> Record {
        let step = 1.0 / rate;
        let n = (seconds * rate) as usize + 1;
        Record {
            t0: 0.0,
            step,
            a: (0..n).map(|k| a(k as f64 * step)).collect(),
        }
    }

    /// A smooth shock at rest before and after, u = U·exp(−((t − 0.5 s)/5 ms)²) with U = 1 mm,
    /// its acceleration measured with a 0.5 m/s² offset that, integrated twice as it is, would
    /// drift by 0.25 m (250 U) in the second. Conditioned, the offset is gone and the
    /// displacement is the pulse within 1.1 % of U at a 0.5 Hz cut-off and 5 % at 2 Hz (a
    /// high-pass filter takes from the pulse's own low frequencies: the error grows with the
    /// cut-off; scipy's filtfilt with the same filter and padding gives the same figures).
    #[test]
    fn conditioning_recovers_a_displacement_pulse_from_an_offset_acceleration() {
        let (u, centre, width) = (1e-3, 0.5, 5e-3);
        let shape = |t: f64| ((t - centre) / width, u * (-((t - centre) / width).powi(2)).exp());
        let r = record(20_000.0, 1.0, |t| {
            let (x, d) = shape(t);
            d * (4.0 * x * x - 2.0) / (width * width) + 0.5
        });
        for (cutoff, bound) in [(0.5, 0.011), (2.0, 0.05)] {
            let c = condition(&r, cutoff).unwrap();
            let worst = (0..c.u.len())
                .map(|k| (c.u[k] - shape(k as f64 * r.step).1).abs())
                .fold(0.0f64, f64::max);
            assert!(
                worst <= bound * u,
                "at {cutoff} Hz the displacement is {:.4} U off",
                worst / u
            );
            println!("high-pass {cutoff} Hz: the displacement within {:.4} U", worst / u);
        }
    }

    #[test]
    fn a_cut_off_the_sampling_cannot_carry_is_refused() {
        let r = record(1000.0, 1.0, |t| t);
        for bad in [0.0, -1.0, 500.0, 800.0, f64::NAN] {
            let e = condition(&r, bad).unwrap_err().to_string();
            assert!(e.contains("below half the sampling rate (500 Hz)"), "{e}");
        }
    }
}
