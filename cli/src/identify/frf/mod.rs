//! `isolator identify frf`: the masses, stiffnesses and loss factors of the friction-free
//! two-DOF model (or the single-DOF one) fitted to measured acceleration transmissibilities,
//! as the paper's §5.3 does (eq. 5.4, its last term read as measured − model).
//!
//! The model is the core's [`isolator_core::frequency`] (eqs. 5.2–5.3, contact free: the
//! paper measured its FRFs with friction set to zero). The residuals are the real and
//! imaginary parts of T_model − T_measured of both channels at every frequency, unweighted
//! (eq. 5.4); they are minimised by the `levenberg-marquardt` crate (MINPACK's algorithm) over
//! the logarithms of the free parameters (which keeps them positive), from an initial guess
//! read off the data ([`initial_guess`]). Standard errors are σ²(JᵀJ)⁻¹ at the solution, with
//! σ² = RSS/(n − p), carried from the log-parameters to the parameters by the delta method;
//! beside them the sandwich (JᵀJ)⁻¹Jᵀdiag(r²)J(JᵀJ)⁻¹, which does not assume one noise level
//! at every frequency (measured noise proportional to |T| is largest at the resonances, where
//! the first underestimates the error by about half; see `cli/tests/identify_frf.rs`).
//!
//! By concern: `data` reads the measured FRFs, `model` evaluates the core's model and its
//! derivatives in the fitted parameters, `guess` reads the initial guess off the data, `fit`
//! runs the least squares and its standard errors, `output` writes the report, the CSV and the
//! plot.

mod data;
mod fit;
mod guess;
mod model;
mod output;

pub use data::FrfData;
pub use fit::{fit, parse_fixes, Fit};
pub use guess::initial_guess;
pub use model::{log_derivatives, model, model_params};
pub use output::{csv_text, plot_svg, report};

use anyhow::{anyhow, Context, Result};
use std::path::PathBuf;

/// The fitted parameters, in the order of every array here.
pub const NAMES: [&str; 6] = ["m1", "m2", "k1", "k2", "eta1", "eta2"];
const M1: usize = 0;
const M2: usize = 1;
const K1: usize = 2;
const K2: usize = 3;
const ETA1: usize = 4;
const ETA2: usize = 5;
/// The parameters of a single-DOF (configuration 1) fit.
const SINGLE: [usize; 3] = [M1, K1, ETA1];

/// The long help of `identify frf`.
pub const HELP: &str = "\
Input: a CSV with the header `frequency_hz,re_t1,im_t1,re_t2,im_t2` (columns in any order, `#` \
comment lines skipped): the measured acceleration transmissibilities ẍ1/ü and ẍ2/ü (absolute \
acceleration of mass 1 and of mass 2 over the base acceleration), complex, at increasing \
frequencies. Without the t2 columns the data are of configuration 1 (one mass) and only m1, \
k1, eta1 are fitted.

Model: the friction-free two-DOF system (m1 on k1(1+j·eta1) to the base, m2 on k2(1+j·eta2) to \
m1; eqs. 5.2-5.3 of the paper, friction set to zero as in its measurement). Least squares of \
the real and imaginary parts of both channels at once (eq. 5.4), by Levenberg-Marquardt over \
the logarithms of the parameters (they stay positive).

Scale: transmissibilities depend only on k/m ratios and the mass ratio, so the absolute scale \
cannot be identified from them. One of m1 or k1 must be fixed: m1=1 unless --fix m1=... or \
--fix k1=... is given. Any other parameter may be fixed too (--fix eta2=0.1).

Initial guess: the largest peak of |t2| (of |t1| for configuration 1; smoothed over 3 points) \
and the largest beyond the valleys either side of it (a valley ends where the curve has risen \
25 % above its lowest) give the natural frequencies, the half-power bandwidths give the modal damping ratios \
ζ (eta1 = 2ζ of the first, eta2 = 2ζ of the second); the secondary's own frequency k2/m2 is \
the median of Re(ω²/(1 − t1/t2)) (eq. 5.3), and with the sum and product of the squared \
natural frequencies that gives k1/m1 and k2/m1.

Output: the natural frequencies (Hz) and modal damping ratios of the fitted system, the \
residual norm, the standard errors (σ²(JᵀJ)⁻¹ at the solution, σ² = RSS/(n − p), n residuals, \
p free parameters; and the robust sandwich estimate, for noise that differs between \
frequencies), then one NAME=VALUE line per fitted parameter, last.";

#[derive(clap::Args)]
pub struct FrfArgs {
    /// Measured transmissibilities: CSV with header `frequency_hz,re_t1,im_t1,re_t2,im_t2`
    /// (the t2 columns absent for configuration 1).
    #[arg(long, value_name = "FRF.csv")]
    pub input: PathBuf,
    /// Fix a parameter (m1, m2, k1, k2, eta1, eta2; SI units) instead of fitting it; one of m1
    /// or k1 is fixed anyway (default m1=1: the scale is not identifiable). Repeatable.
    #[arg(long = "fix", value_name = "NAME=VALUE")]
    pub fix: Vec<String>,
    /// Plot the magnitude (log) and phase of measured and fitted transmissibilities (SVG, or
    /// PNG by the extension).
    #[arg(long, value_name = "P.svg|.png")]
    pub plot: Option<PathBuf>,
    /// Write frequency_hz and the measured and fitted real and imaginary parts of t1 (and t2).
    #[arg(long, value_name = "FIT.csv")]
    pub csv: Option<PathBuf>,
}

/// `isolator identify frf`: reads, fits, writes the CSV and the plot; the report to print.
pub fn run(a: &FrfArgs) -> Result<String> {
    let d = FrfData::read_csv(&a.input)?;
    let fixes = parse_fixes(&a.fix, d.two())?;
    let fit = fit(&d, &fixes)?;
    if let Some(path) = &a.csv {
        std::fs::write(path, csv_text(&d, &fit)).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.plot {
        let svg = plot_svg(&d, &fit).map_err(|e| anyhow!("plot {}: {e}", path.display()))?;
        crate::plot::write_figure(path, &svg)?;
    }
    Ok(report(&d, &fit))
}

/// What the tests of the submodules share: a true parameter set and its exact FRFs.
#[cfg(test)]
mod test_data {
    use super::*;
    use num_complex::Complex64;

    pub const TRUTH: [f64; 6] = [1.0, 0.44, 2.2e5, 1.1e5, 0.15, 0.11];

    pub fn exact(two: bool) -> FrfData {
        let f: Vec<f64> = (1..=260).map(|i| 0.5 * i as f64).collect();
        let t: Vec<(Complex64, Complex64)> = f.iter().map(|&hz| model(&TRUTH, two, hz)).collect();
        FrfData {
            name: "exact".into(),
            t1: t.iter().map(|x| x.0).collect(),
            t2: two.then(|| t.iter().map(|x| x.1).collect()),
            frequency_hz: f,
        }
    }
}
