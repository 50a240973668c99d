//! `isolator paper --out DIR`: the paper's figures 2, 3, 5, 6, 7, 8 and Table 1 regenerated
//! with the exact core (CSV + SVG + PNG), and `DIR/report.md` putting every published number
//! beside ours with the difference explained.
//!
//! Defaults m1 = k1 = 1 make the physical values equal to the paper's nondimensional ones
//! (F̂ = F, k̂ = k2, μ = m2, U = pulse_amplitude = 10, τ = t); displacements in the figures and
//! tables are normalised by U as in the paper, the CSV columns are SI.

pub mod analysis;
pub mod figures;
pub mod published;
pub mod report;

use crate::sweep::progress;
use analysis::{
    frictions, jumps, peak_over_u, sdof, sdof_optimum, smoothing_row, stick_row, table1_row, tdof, JumpRow,
    SdofOptimum, SmoothingRow, StickRow, Table1Row,
};
use anyhow::{anyhow, Context, Result};
use figures::Out;
use published::{STICK_PUBLISHED, TABLE1_MASS_RATIO, TABLE1_PUBLISHED};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug, Clone)]
pub struct PaperArgs {
    /// Output directory (created): figN*.csv/.svg/.png, table1.csv and report.md.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Spacing of the friction values in the peak-versus-friction maps (figures 3, 5, 8), N
    /// (= the paper's F̂ with m1 = 1, g = 1).
    #[arg(long, default_value_t = 0.05, value_name = "NEWTONS")]
    pub df: f64,
    /// Write SVG only (no PNG renderings).
    #[arg(long)]
    pub no_png: bool,
}

/// What `paper` produced: files and the report's figures (also used by the tests).
#[derive(Clone, Debug, Default)]
pub struct PaperResults {
    pub files: Vec<PathBuf>,
    /// Spacing of the friction values of the peak maps, N (`--df`).
    pub df: f64,
    /// SDOF: peak y/U at F̂ = 0 and F̂ = 4, the full-stick friction (N) and the optimum.
    pub sdof_peak_f0: f64,
    pub sdof_peak_f4: f64,
    pub sdof_stick: f64,
    pub sdof_opt: SdofOptimum,
    /// Table 1, in the order of [`TABLE1_PUBLISHED`].
    pub table1: Vec<Table1Row>,
    /// Full stick, in the order of [`STICK_PUBLISHED`].
    pub stick: Vec<StickRow>,
    /// Section 4.2, at every Table 1 optimum, with the common internal step (s) they use.
    pub jumps: Vec<JumpRow>,
    pub internal_step: f64,
    /// The paper's smoothed law at every Table 1 optimum.
    pub smoothing: Vec<SmoothingRow>,
}

/// `isolator paper`: writes everything under `--out`; returns the summary it prints.
pub fn paper(a: &PaperArgs) -> Result<String> {
    let r = generate(&a.out, a.df, !a.no_png)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 1 (peak of the primary mass / U at the optimum friction; μ = 0.1):"
    );
    let _ = writeln!(
        s,
        "{:>6} {:>12} {:>10} {:>14} {:>12}",
        "k̂", "F̂opt ours", "paper", "y1/U ours", "paper"
    );
    for row in &r.table1 {
        let _ = writeln!(
            s,
            "{:>6} {:>12.4} {:>10} {:>14.5} {:>12}",
            row.k2(),
            row.f_opt,
            row.published.f_opt.map_or("-".into(), |v| v.to_string()),
            row.peak_over_u(),
            row.published.peak_over_u.map_or("-".into(), |v| v.to_string())
        );
    }
    let _ = writeln!(
        s,
        "SDOF: peak/U {:.5} at F̂ = 0 (paper 1.7), {:.5} at F̂ = 4 (paper 0.99), stuck from F̂ = {:.4} (paper about 5)",
        r.sdof_peak_f0, r.sdof_peak_f4, r.sdof_stick
    );
    let _ = writeln!(
        s,
        "wrote {} files and the report {}",
        r.files.len(),
        a.out.join("report.md").display()
    );
    Ok(s)
}

/// The common internal step of the acceleration-jump comparison (section 4.2), s: 2000 steps
/// per undamped period of the unit oscillator.
const JUMP_STEP: f64 = 2.0 * std::f64::consts::PI / 2000.0;

/// Generates every figure, table and the report into `dir`.
pub fn generate(dir: &Path, df: f64, png: bool) -> Result<PaperResults> {
    if !(df.is_finite() && df > 0.0 && df <= 1.0) {
        return Err(anyhow!("--df must be a number of newtons in (0, 1] (got {df})"));
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut o = Out {
        dir,
        png,
        files: vec![],
    };
    let pb = progress(9, "paper");
    let fs = frictions(10.0, df);
    let mut r = PaperResults {
        df,
        internal_step: JUMP_STEP,
        ..PaperResults::default()
    };

    figures::figure2(&mut o)?;
    pb.inc(1);
    figures::figure3(&mut o, &fs)?;
    pb.inc(1);
    figures::figures5_8(&mut o, &fs)?;
    pb.inc(1);

    // Section 3 numbers.
    r.sdof_peak_f0 = peak_over_u(&sdof(0.0)?)?;
    r.sdof_peak_f4 = peak_over_u(&sdof(4.0)?)?;
    r.sdof_stick = analysis::full_stick_friction(&sdof, 1e-6)?;
    r.sdof_opt = sdof_optimum()?;
    pb.inc(1);

    r.table1 = TABLE1_PUBLISHED.iter().map(table1_row).collect::<Result<_>>()?;
    figures::table1(&mut o, &r.table1)?;
    pb.inc(1);

    // Figures 6 and 7 at our optima.
    let fopt: Vec<(f64, f64)> = r.table1.iter().map(|t| (t.k2(), t.f_opt)).collect();
    figures::figure6(&mut o, &fopt[..2])?;
    pb.inc(1);
    figures::figure7(&mut o, &fopt[..3], r.sdof_opt.f_opt)?;
    pb.inc(1);

    r.stick = STICK_PUBLISHED
        .iter()
        .map(|p| stick_row(p, df))
        .collect::<Result<_>>()?;
    pb.inc(1);

    // Section 4.2: acceleration jumps at a common internal step.
    let sdof_jumps = jumps(&sdof(r.sdof_opt.f_opt)?, JUMP_STEP)?;
    for &(k, f) in &fopt {
        r.jumps.push(JumpRow {
            k2: k,
            f_opt: f,
            two_dof: jumps(&tdof(k, TABLE1_MASS_RATIO, f)?, JUMP_STEP)?,
            sdof: sdof_jumps,
        });
    }
    r.smoothing = fopt.iter().map(|&(k, f)| smoothing_row(k, f)).collect::<Result<_>>()?;
    pb.inc(1);
    pb.finish_and_clear();

    o.text("report.md", &report::report(&r))?;
    r.files = o.files;
    Ok(r)
}
