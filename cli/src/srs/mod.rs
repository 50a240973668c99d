//! Shock response spectra (SRS): the peak absolute acceleration of a damped single-DOF
//! oscillator on the measured base, at each natural frequency of a log-spaced grid.
//!
//! The filter is ISO 18431-4's ramp-invariant one (Smallwood, "An improved recursive formula
//! for calculating shock response spectra", Shock and Vibration Bulletin 51, 1981): the input
//! is taken as linear between samples and the oscillator is advanced over each step by the
//! exact solution of z'' + 2ζω z' + ω² z = −a(t) for such a ramp. It is run here in its
//! state-space form, the relative displacement z and velocity z' advanced together
//! (`Oscillator::step`), whose transfer function from a to the absolute acceleration
//! −(2ζω z' + ω² z) is Smallwood's second-order recursion coefficient for coefficient (a unit
//! test checks it against ISO 18431-4's closed forms); the same state gives the relative
//! displacement for the pseudo-velocity and, at the record's end, the residual spectrum in
//! closed form. The oscillator is at rest at the first sample (z = z' = 0) and the base
//! acceleration is zero after the last one.
//!
//! By concern: `record` reads the sampled record, `settings` holds the damping and the
//! frequency grid, `oscillator` is the filter and its residual, `output` writes the CSV and
//! the plot.

mod oscillator;
mod output;
mod record;
mod settings;

pub use oscillator::Oscillator;
pub use output::{csv_text, curves, plot, plot_svg, write_csv, Curve};
pub use record::{Record, STEP_TOLERANCE};
pub use settings::{SpectrumArgs, MAX_FREQUENCIES};

use anyhow::{anyhow, Context, Result};
use std::path::Path;

/// The CSV columns of one signal's spectrum, in order.
pub const COLUMNS: [&str; 7] = [
    "maximax",
    "primary_positive",
    "primary_negative",
    "residual_positive",
    "residual_negative",
    "pvss",
    "pvss_primary",
];

/// The spectrum at one natural frequency. Accelerations are absolute, m/s²; negative peaks
/// are given as magnitudes (≥ 0 for a record that starts at rest).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    pub frequency_hz: f64,
    /// Largest response acceleration at the samples of the record.
    pub primary_positive: f64,
    /// Magnitude of the most negative response acceleration at the samples of the record.
    pub primary_negative: f64,
    /// Largest response acceleration after the record (exact: free decay in closed form).
    pub residual_positive: f64,
    /// Magnitude of the most negative response acceleration after the record (exact).
    pub residual_negative: f64,
    /// Pseudo-velocity ω·max|z| over the record and after it, m/s (z relative displacement).
    pub pvss: f64,
    /// Pseudo-velocity over the record's samples only, m/s.
    pub pvss_primary: f64,
}

impl Point {
    /// The largest of the four peaks.
    pub fn maximax(&self) -> f64 {
        self.primary_positive
            .max(self.primary_negative)
            .max(self.residual_positive)
            .max(self.residual_negative)
    }

    /// Values in the order of [`COLUMNS`].
    pub fn values(&self) -> [f64; 7] {
        [
            self.maximax(),
            self.primary_positive,
            self.primary_negative,
            self.residual_positive,
            self.residual_negative,
            self.pvss,
            self.pvss_primary,
        ]
    }
}

/// The spectrum of `rec` at the natural frequencies `freqs` with quality factor `q`.
pub fn spectrum(rec: &Record, freqs: &[f64], q: f64) -> Vec<Point> {
    use rayon::prelude::*;
    freqs
        .par_iter()
        .map(|&f| Oscillator::new(f, q, rec.step).response(&rec.a))
        .collect()
}

/// What `isolator srs --help` says after the options: the conventions and the CSV layout.
pub const HELP: &str = "\
Input: a CSV whose header names `time` (s) and `a` (absolute base acceleration, m/s²) in any
order; other columns are ignored; without an `a` column, `a_in` (the column of `simulate --input`
files) is used; --column names another (e.g. `a1` of a `simulate` CSV). `#` lines and blank lines
are skipped. The samples must be uniform: each interval within 0.1 % of the first one (the
recursive filter needs a constant step), else the line is named.

Method: ISO 18431-4's ramp-invariant recursive filter (Smallwood): exact for an input linear
between samples. Each oscillator is at rest at the first sample, so a record that does not start
at zero starts with a step (as the simulator's versed-sine base does, whose acceleration is
largest at t = 0); the base acceleration is zero after the last sample. Primary peaks are those
at the samples of the record; residual peaks are those after it, exact (the free decay's extrema
in closed form). The peaks at the samples fall short of the true ones by up to
1 - cos(pi f / sample rate) where the response is locally a sinusoid (5 % at a tenth of the sample
rate), and by more where the input jumps within a sample interval.

Frequencies: fmin * 2^(k/N) up to fmax; fmin defaults to 1 / (10 x the record length), fmax to a
tenth of the sample rate; fmax must be below the Nyquist frequency (a note is printed above a
tenth of the sample rate).

Output CSV columns: frequency_hz, maximax, primary_positive, primary_negative, residual_positive,
residual_negative (absolute acceleration, m/s²; the negative peaks as magnitudes, >= 0; maximax
the largest of the four), pvss (pseudo-velocity omega * max|z| over the record and after it, m/s,
z the relative displacement), pvss_primary (the same over the record's samples only). Numbers
round-trip exactly (shortest f64 form). Without --csv the CSV goes to standard output.";

/// `isolator srs`: the spectrum of the record in `input`, written to `csv` (or returned as
/// the CSV text when `csv` is `None`) and drawn into `plot`; returns what to print.
pub fn run_record(
    input: &Path,
    column: Option<&str>,
    args: &SpectrumArgs,
    csv: Option<&Path>,
    plot_path: Option<&Path>,
    parts: bool,
) -> Result<String> {
    let rec = Record::read_csv(input, column)?;
    let freqs = args.frequencies(&rec)?;
    let points = spectrum(&rec, &freqs, args.q);
    if let Some(p) = plot_path {
        let name = input
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        plot(
            p,
            &format!("SRS of {name}, Q = {}", args.q),
            &curves("", &points, 0, parts),
        )?;
    }
    let Some(csv) = csv else {
        return Ok(csv_text(&[("", &points)]));
    };
    write_csv(csv, &[("", &points)])?;
    let top = points
        .iter()
        .max_by(|a, b| a.maximax().total_cmp(&b.maximax()))
        .copied()
        .unwrap_or_default();
    Ok(format!(
        "wrote {} frequencies ({} to {} Hz, Q = {}) of {} samples to {}\nlargest maximax = {} m/s² at {} Hz\n",
        points.len(),
        freqs[0],
        freqs[freqs.len() - 1],
        args.q,
        rec.a.len(),
        csv.display(),
        top.maximax(),
        top.frequency_hz
    ))
}

/// What `simulate --srs` writes: the prefixes of the two spectra in its CSV.
pub const SIMULATE_PREFIXES: [&str; 2] = ["base_", "mass1_"];

/// `simulate --srs`: the spectra of the base (`a_base`) and of mass 1's absolute acceleration
/// (`a1`) at the trajectory's rows, into one CSV (`frequency_hz`, then the [`COLUMNS`]
/// prefixed `base_` and `mass1_`) and optionally one plot of both maximax curves. A last row
/// closer than the output interval to the one before (a stop time that is not a multiple of
/// it) is left out.
pub fn run_trajectory(
    traj: &crate::trajectory::Trajectory,
    args: &SpectrumArgs,
    csv: &Path,
    plot_path: Option<&Path>,
) -> Result<String> {
    let series = |name: &str| {
        traj.series(name)
            .ok_or_else(|| anyhow!("the trajectory has no column `{name}`"))
    };
    let (mut t, mut base, mut mass1) = (series("time")?, series("a_base")?, series("a1")?);
    let n = t.len();
    if n >= 3 && (t[n - 1] - t[n - 2]) < (1.0 - STEP_TOLERANCE) * (t[n - 2] - t[n - 3]) {
        for v in [&mut t, &mut base, &mut mass1] {
            v.pop();
        }
    }
    let place = |k: usize| format!("--srs: output row {k} (time {})", t[k]);
    let rb = Record::uniform("--srs", &t, base, place)?;
    let rm = Record { a: mass1, ..rb.clone() };
    let freqs = args
        .frequencies(&rb)
        .context("--srs (the sample rate is 1 / --output-interval)")?;
    let (sb, sm) = (spectrum(&rb, &freqs, args.q), spectrum(&rm, &freqs, args.q));
    write_csv(csv, &[(SIMULATE_PREFIXES[0], &sb), (SIMULATE_PREFIXES[1], &sm)])?;
    if let Some(p) = plot_path {
        let mut c = curves("base ", &sb, 0, false);
        c.extend(curves("mass 1 ", &sm, 1, false));
        plot(p, &format!("SRS of the base and of mass 1, Q = {}", args.q), &c)?;
    }
    Ok(format!(
        "wrote the SRS of a_base and a1 at {} frequencies ({} to {} Hz, Q = {}) to {}\n",
        freqs.len(),
        freqs[0],
        freqs[freqs.len() - 1],
        args.q,
        csv.display()
    ))
}
