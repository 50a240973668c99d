//! `isolator pulse`: the shaker drive of the paper's section 5.4 as a WAV file. The authors
//! generated "a versed sine base input" in MATLAB, exported it as WAV and played it through
//! a PC sound card and an amplifier into an electrodynamic shaker (Ramirez's technique). The
//! samples here follow the same curve, the versed-sine base displacement of eq. 3.2
//! normalised to the full-scale amplitude A: s(t) = (A/2)(1 − cos 2πt/T_p) for
//! 0 ≤ t ≤ T_p, 0 outside, with optional silence before and after.

use anyhow::{bail, Context, Result};
use std::f64::consts::PI;
use std::path::Path;

/// What `isolator pulse --help` adds after the options.
pub const HELP: &str = "\
The signal: the versed-sine base displacement of the paper's eq. 3.2, u(t)/u_mag = \
(1 − cos 2πt/T_p)/2 for 0 ≤ t ≤ T_p, scaled to --amplitude of full scale: the curve the \
authors exported as WAV and played through a sound card and amplifier into the shaker (section \
5.4), not its acceleration. The sound card, amplifier and shaker turn this voltage into base \
motion with their own dynamics (the paper measured a base pulse close to the versed sine up to \
half its length and drifting after it): measure the base and simulate with the measured motion.

Samples: k/rate for k = 0 … N, N = round(duration × rate) intervals (the pulse is N / rate \
long, said on stderr when that differs from --duration), both ends exactly 0 and, for even N, \
sample N/2 exactly at the amplitude; then --lead of silence is put before and after. Mono, \
PCM (16 or 24 bit, rounded to the nearest step of full scale 2^(bits−1) − 1) or 32-bit float \
(full scale 1.0).";

/// Sample rates accepted, Hz.
pub const RATES: (u32, u32) = (1000, 384_000);

/// Fewest samples a pulse may have.
pub const MIN_SAMPLES: usize = 8;

/// A WAV sample format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Pcm16,
    Pcm24,
    Float32,
}

impl Format {
    /// `--bits`: 16, 24 or 32f.
    pub fn parse(text: &str) -> Result<Self> {
        Ok(match text.trim() {
            "16" => Format::Pcm16,
            "24" => Format::Pcm24,
            "32f" | "32" => Format::Float32,
            other => bail!("--bits `{other}`: expected 16, 24 or 32f (32-bit float)"),
        })
    }

    /// How the summary names it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Pcm16 => "16-bit PCM",
            Format::Pcm24 => "24-bit PCM",
            Format::Float32 => "32-bit float",
        }
    }

    /// The integer sample value of full scale (1 for float).
    pub fn full_scale(self) -> f64 {
        match self {
            Format::Pcm16 => f64::from(i16::MAX),
            Format::Pcm24 => f64::from((1 << 23) - 1),
            Format::Float32 => 1.0,
        }
    }

    fn spec(self, rate: u32) -> hound::WavSpec {
        let (bits_per_sample, sample_format) = match self {
            Format::Pcm16 => (16, hound::SampleFormat::Int),
            Format::Pcm24 => (24, hound::SampleFormat::Int),
            Format::Float32 => (32, hound::SampleFormat::Float),
        };
        hound::WavSpec {
            channels: 1,
            sample_rate: rate,
            bits_per_sample,
            sample_format,
        }
    }
}

/// The drive's settings, checked by [`Drive::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Sample rate, Hz.
    pub rate: u32,
    /// Intervals in the pulse, N: the pulse has N + 1 samples and lasts N / rate s.
    pub intervals: usize,
    /// Peak as a fraction of full scale, (0, 1].
    pub amplitude: f64,
    /// Silent samples before and after the pulse.
    pub lead: usize,
}

impl Drive {
    /// Checks the settings: `duration` and `lead` in s, `rate` in Hz, `amplitude` of full scale.
    pub fn new(duration: f64, rate: u32, amplitude: f64, lead: f64) -> Result<Self> {
        if !(duration.is_finite() && duration > 0.0) {
            bail!("--duration {duration} s: the pulse length must be a positive number of seconds");
        }
        if !(RATES.0..=RATES.1).contains(&rate) {
            bail!("--rate {rate} Hz: out of the range {} to {} Hz", RATES.0, RATES.1);
        }
        if !(amplitude > 0.0 && amplitude <= 1.0) {
            bail!("--amplitude {amplitude}: must be in (0, 1], a fraction of full scale");
        }
        if !(lead.is_finite() && lead >= 0.0) {
            bail!("--lead {lead} s: the silence must be zero or a positive number of seconds");
        }
        let intervals = (duration * f64::from(rate)).round();
        if intervals + 1.0 < MIN_SAMPLES as f64 {
            bail!(
                "--duration {duration} s at --rate {rate} Hz: the pulse would have {} sample(s), fewer than {MIN_SAMPLES}; \
                 raise --rate or --duration",
                intervals as usize + 1
            );
        }
        let lead_samples = (lead * f64::from(rate)).round();
        let total = 2.0 * lead_samples + intervals + 1.0;
        if total > f64::from(u32::MAX / 4) {
            bail!("{total} samples: too long for a WAV file (at most {})", u32::MAX / 4);
        }
        Ok(Drive {
            rate,
            intervals: intervals as usize,
            amplitude,
            lead: lead_samples as usize,
        })
    }

    /// The pulse's length, s (its duration rounded to whole samples).
    pub fn pulse_duration(&self) -> f64 {
        self.intervals as f64 / f64::from(self.rate)
    }

    /// All samples as fractions of full scale: silence, the pulse, silence.
    pub fn samples(&self) -> Vec<f64> {
        let n = self.intervals;
        let mut s = vec![0.0; self.lead];
        // From the nearer end, so that the pulse is exactly symmetric and both ends are 0.
        s.extend((0..=n).map(|k| {
            let k = k.min(n - k);
            if k == 0 {
                0.0
            } else {
                self.amplitude / 2.0 * (1.0 - (2.0 * PI * k as f64 / n as f64).cos())
            }
        }));
        s.extend(std::iter::repeat_n(0.0, self.lead));
        s
    }

    /// Writes the WAV file.
    pub fn write_wav(&self, path: &Path, format: Format) -> Result<()> {
        let write = || -> Result<(), hound::Error> {
            let mut w = hound::WavWriter::create(path, format.spec(self.rate))?;
            let fs = format.full_scale();
            for v in self.samples() {
                match format {
                    Format::Pcm16 => w.write_sample((v * fs).round() as i16)?,
                    Format::Pcm24 => w.write_sample((v * fs).round() as i32)?,
                    Format::Float32 => w.write_sample(v as f32)?,
                }
            }
            w.finalize()
        };
        write().with_context(|| format!("cannot write {}", path.display()))
    }
}

/// `isolator pulse`: writes the file and returns the lines to print.
pub fn run(path: &Path, duration: f64, rate: u32, amplitude: f64, bits: Format, lead: f64) -> Result<String> {
    let d = Drive::new(duration, rate, amplitude, lead)?;
    if (d.pulse_duration() - duration).abs() > 1e-9 * duration {
        eprintln!(
            "note: the pulse is {} intervals of 1/{rate} s, {} s long (--duration {duration} s rounded to whole samples)",
            d.intervals,
            d.pulse_duration()
        );
    }
    d.write_wav(path, bits)?;
    let total = d.intervals + 1 + 2 * d.lead;
    Ok(format!(
        "wrote {}: {total} samples at {rate} Hz ({:.6} s), mono {}; versed-sine pulse of {} s ({} samples, peak {amplitude} of full scale) \
         with {} s of silence before and after\n",
        path.display(),
        total as f64 / f64::from(rate),
        bits.name(),
        d.pulse_duration(),
        d.intervals + 1,
        d.lead as f64 / f64::from(rate)
    ))
}
