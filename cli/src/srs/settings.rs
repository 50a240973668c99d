//! The spectrum's settings: the quality factor and the natural frequencies.

use super::Record;
use anyhow::{bail, Result};
use std::f64::consts::PI;

/// Most natural frequencies of one spectrum.
pub const MAX_FREQUENCIES: usize = 100_000;

/// The spectrum's settings: damping and frequency grid.
#[derive(clap::Args, Clone, Debug, PartialEq)]
pub struct SpectrumArgs {
    /// Quality factor Q of the oscillators (damping ratio 1/(2Q)); > 0.5.
    #[arg(long, value_name = "Q", default_value_t = 10.0)]
    pub q: f64,
    /// Lowest natural frequency, Hz [default: 1 / (10 × the record's length)].
    #[arg(long, value_name = "HZ")]
    pub fmin: Option<f64>,
    /// Highest natural frequency, Hz, below the Nyquist frequency [default: the sample rate / 10].
    #[arg(long, value_name = "HZ")]
    pub fmax: Option<f64>,
    /// Natural frequencies per octave, from fmin up to fmax (fmax itself when it falls on the grid).
    #[arg(long, value_name = "N", default_value_t = 12)]
    pub per_octave: u32,
}

impl Default for SpectrumArgs {
    fn default() -> Self {
        SpectrumArgs {
            q: 10.0,
            fmin: None,
            fmax: None,
            per_octave: 12,
        }
    }
}

impl SpectrumArgs {
    /// Whether any setting differs from the default (for `simulate`, where they need `--srs`).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The natural frequencies for `rec`, Hz: fmin · 2^(k/N) up to fmax. Refuses Q ≤ 0.5,
    /// an fmax at or above the Nyquist frequency and an empty or too large grid. Prints a note
    /// to stderr when fmax is above a tenth of the sample rate (sampled peaks then fall short).
    pub fn frequencies(&self, rec: &Record) -> Result<Vec<f64>> {
        if !(self.q.is_finite() && self.q > 0.5) {
            bail!(
                "--q must be a finite number > 0.5 (an underdamped oscillator; got {})",
                self.q
            );
        }
        if self.per_octave == 0 {
            bail!("--per-octave must be at least 1");
        }
        let rate = 1.0 / rec.step;
        let nyquist = rate / 2.0;
        let fmax = self.fmax.unwrap_or(rate / 10.0);
        let fmin = self.fmin.unwrap_or(1.0 / (10.0 * rec.duration()));
        if !(fmax.is_finite() && fmax > 0.0) {
            bail!("--fmax must be a positive number of Hz (got {fmax})");
        }
        if fmax >= nyquist {
            bail!(
                "--fmax {fmax} Hz is not below the Nyquist frequency {nyquist} Hz of the sampling ({rate} samples/s); \
                 sample faster or lower --fmax (a tenth of the sample rate or less keeps sampled peaks within 5 %)"
            );
        }
        if !(fmin.is_finite() && fmin > 0.0) {
            bail!("--fmin must be a positive number of Hz (got {fmin})");
        }
        if fmin > fmax {
            bail!("--fmin {fmin} Hz is above --fmax {fmax} Hz");
        }
        let octaves = (fmax / fmin).log2();
        let n = (octaves * self.per_octave as f64 * (1.0 + 1e-12) + 1e-9).floor() as usize + 1;
        if n > MAX_FREQUENCIES {
            bail!(
                "{n} natural frequencies from {fmin} to {fmax} Hz at {} per octave: more than {MAX_FREQUENCIES}",
                self.per_octave
            );
        }
        if fmax > rate / 10.0 * (1.0 + 1e-9) {
            eprintln!(
                "note: --fmax {fmax} Hz is above a tenth of the sample rate ({rate} samples/s): the peaks are those at \
                 the samples and may fall short of the true ones by up to {:.0} %",
                100.0 * (1.0 - (PI * fmax / rate).cos())
            );
        }
        Ok((0..n)
            .map(|k| fmin * (k as f64 / self.per_octave as f64).exp2())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_grid_follows_the_documented_rules() {
        let rec = Record {
            t0: 0.0,
            step: 1e-4,
            a: vec![0.0; 1001],
        };
        let f = SpectrumArgs::default().frequencies(&rec).unwrap();
        // fmin = 1 / (10 · 0.1 s) = 1 Hz, fmax = 10 kHz / 10 = 1 kHz: log2(1000) · 12 → 120 steps.
        assert_eq!(f.len(), 120);
        assert_eq!(f[0], 1.0);
        assert!(f[119] <= 1000.0 && f[119] > 1000.0 / 2f64.powf(1.0 / 12.0));
        let args = SpectrumArgs {
            fmin: Some(10.0),
            fmax: Some(80.0),
            per_octave: 1,
            ..Default::default()
        };
        assert_eq!(args.frequencies(&rec).unwrap(), [10.0, 20.0, 40.0, 80.0]);
    }
}
