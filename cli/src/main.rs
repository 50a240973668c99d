//! `isolator`: simulate the friction shock isolator of Ismail & Ferguson.

use anyhow::Result;
use clap::{Parser, Subcommand};
use isolator_cli::backend;
use isolator_cli::plot::{line_plot, Series};
use isolator_cli::scenario::Scenario;
use isolator_core::{ParamKind, OUTPUTS, PARAMETERS};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "isolator", version, about = "Shock isolation with Coulomb friction: the single-DOF benchmark and the two-DOF design of Ismail & Ferguson, simulated by an exact stick-slip method.", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one scenario and write every output to CSV.
    #[command(after_long_help = params_help())]
    Simulate(SimulateArgs),
    /// List the parameters (names, units, defaults) and outputs.
    Params,
    /// Shock response spectrum (SRS) of an acceleration record: CSV with columns time,a (or a_in).
    #[command(after_long_help = isolator_cli::srs::HELP)]
    Srs(SrsArgs),
    /// Modal Assurance Criterion (the paper's eq. 5.1) between two sets of mode shapes: CSVs with one column per mode, one row per point.
    #[command(after_long_help = isolator_cli::mac::HELP)]
    Mac(MacArgs),
    /// Condition a measured acceleration as the paper's section 5.3: high-pass, integrate, high-pass, integrate (to velocity and displacement).
    #[command(after_long_help = isolator_cli::condition::HELP)]
    Condition(ConditionArgs),
    /// Write the shaker drive of the paper's section 5.4: a versed-sine pulse as a WAV file for a sound card.
    #[command(after_long_help = isolator_cli::drive::HELP)]
    Pulse(PulseArgs),
    /// Model parameters from measurements (the paper's section 5): `identify frf` fits masses,
    /// stiffnesses and loss factors to measured acceleration transmissibilities.
    Identify {
        #[command(subcommand)]
        command: isolator_cli::identify::IdentifyCommand,
    },
    #[command(flatten)]
    Explore(isolator_cli::explore::ExploreCommand),
}

#[derive(clap::Args)]
struct SimulateArgs {
    #[arg(long, default_value = "native", value_name = "BACKEND", help = backend_help(false), long_help = backend_help(true))]
    backend: String,
    /// Set a parameter by its shared name, e.g. --set F=3.1 --set configuration=1 (SI units;
    /// see `isolator params`). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
    /// End time of the simulation, s [default: the end of the pulse, T_p]. A run may take at
    /// most 2e9 internal steps (about a minute); a costlier one is refused before it starts.
    #[arg(long, value_name = "SECONDS")]
    stop_time: Option<f64>,
    /// Spacing of the output rows (and the FMU communication step), s [default: stop time / 1000].
    #[arg(long, value_name = "SECONDS")]
    output_interval: Option<f64>,
    /// Output CSV: a header `time,x_base,...,events`, one row per output time from 0 to the stop time.
    #[arg(long, value_name = "PATH")]
    csv: PathBuf,
    /// Base motion for excitation=0: CSV with columns time (s), a_in (m/s²), linear between
    /// samples; or time (s), u (base displacement, m), from time 0, taken relative to its first
    /// sample: the base then moves through every sample (the acceleration of the cubic spline
    /// through them, at rest at the start).
    #[arg(long, value_name = "PATH.csv")]
    input: Option<PathBuf>,
    /// Also draw the base, mass 1 and mass 2 displacements (m) against time (s) into an SVG file.
    #[arg(long, value_name = "PATH.svg")]
    plot: Option<PathBuf>,
    /// Also write the shock response spectra of the base (a_base) and of mass 1's absolute
    /// acceleration (a1), computed from the output rows: `frequency_hz`, then the columns of
    /// `isolator srs` prefixed `base_` and `mass1_` (see `isolator srs --help`). The spectra are
    /// as accurate as the rows' sampling: choose a fine --output-interval (the default --fmax is
    /// a tenth of 1 / --output-interval, and an fmax at or above half of it is refused). A last
    /// row closer to the one before than the interval is left out.
    #[arg(long, value_name = "PATH.csv")]
    srs: Option<PathBuf>,
    /// With --srs: draw the maximax SRS of the base and of mass 1 on one log-log chart (SVG, or PNG by the extension).
    #[arg(long, value_name = "PATH.svg|.png", requires = "srs")]
    srs_plot: Option<PathBuf>,
    /// The spectra's settings (with --srs).
    #[command(flatten)]
    spectrum: isolator_cli::srs::SpectrumArgs,
}

#[derive(clap::Args)]
struct SrsArgs {
    /// The acceleration record: CSV with a header naming `time` (s) and `a` (m/s²), or `a_in`
    /// when there is no `a`; uniformly sampled.
    #[arg(long, value_name = "A.csv")]
    input: PathBuf,
    /// The acceleration column's name [default: `a`, else `a_in`], e.g. `a1` or `a_base` of a `simulate` CSV.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    #[command(flatten)]
    spectrum: isolator_cli::srs::SpectrumArgs,
    /// Output CSV (header `frequency_hz,maximax,primary_positive,primary_negative,residual_positive,residual_negative,pvss,pvss_primary`) [default: standard output].
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// Draw the maximax SRS on log-log axes (SVG, or PNG when the path ends in .png).
    #[arg(long, value_name = "P.svg|.png")]
    plot: Option<PathBuf>,
    /// With --plot: also draw the primary and residual spectra (dashed).
    #[arg(long, requires = "plot")]
    plot_parts: bool,
}

#[derive(clap::Args)]
struct MacArgs {
    /// The first set of shapes (e.g. measured): CSV with a header naming the modes, one column per mode, one row per point; the MAC matrix's rows.
    #[arg(long, value_name = "A.csv")]
    a: PathBuf,
    /// The second set (e.g. model or FE modes), at the same points in the same order: the MAC matrix's columns.
    #[arg(long, value_name = "B.csv")]
    b: PathBuf,
    /// Also write the matrix as CSV: header `mode,<modes of B>`, one row per mode of A.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ConditionArgs {
    /// The measured acceleration: CSV with the columns time (s, uniformly sampled) and a (m/s²; or a_in).
    #[arg(long, value_name = "A.csv")]
    input: PathBuf,
    /// The acceleration column, if it is named neither `a` nor `a_in`.
    #[arg(long, value_name = "NAME")]
    column: Option<String>,
    /// Cut-off of the zero-phase high-pass filter, Hz (below half the sampling rate): the
    /// lower, the less it takes from the shock itself, the higher, the more drift it removes.
    #[arg(long, value_name = "HZ")]
    highpass: f64,
    /// Write `time,a_in,v,u` (s, m/s², m/s, m): an input for `isolator simulate --input`.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
}

#[derive(clap::Args)]
struct PulseArgs {
    /// Output WAV file (mono).
    #[arg(long, value_name = "OUT.wav")]
    wav: PathBuf,
    /// Length of the versed-sine pulse, T_p: seconds, or with a unit (`20ms`, `0.02s`).
    #[arg(long, value_name = "SECONDS", value_parser = seconds)]
    duration: f64,
    /// Sample rate, Hz (1000 to 384000).
    #[arg(long, value_name = "HZ", default_value_t = 48000)]
    rate: u32,
    /// Peak of the pulse as a fraction of full scale, in (0, 1].
    #[arg(long, value_name = "A", default_value_t = 0.9)]
    amplitude: f64,
    /// Sample format: 16 or 24 (bit integer PCM) or 32f (32-bit float).
    #[arg(long, value_name = "16|24|32f", default_value = "16", value_parser = isolator_cli::drive::Format::parse)]
    bits: isolator_cli::drive::Format,
    /// Silence before and after the pulse: seconds, or with a unit (`50ms`).
    #[arg(long, value_name = "SECONDS", default_value = "0", value_parser = seconds)]
    lead: f64,
}

/// A time on the command line: seconds, or a number with a unit of time (`20ms`).
fn seconds(text: &str) -> Result<f64> {
    Ok(isolator_cli::units::parse_quantity(text, "s")?.si)
}

/// The `--backend` help from [`backend::BACKENDS`]: the names (short help), or one line per
/// backend with what it runs (`--help`).
fn backend_help(long: bool) -> String {
    let names: Vec<&str> = backend::BACKENDS.iter().map(|b| b.0).collect();
    let mut s = format!("Implementation to run: {}", names.join(", "));
    if long {
        s.push(':');
        for (name, description) in backend::BACKENDS {
            s.push_str(&format!("\n  {name}: {description}"));
        }
    }
    s
}

fn params_help() -> String {
    let mut s = String::from("Parameters (--set NAME=VALUE):\n");
    for p in PARAMETERS.iter() {
        let unit = if p.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", p.unit)
        };
        s.push_str(&format!(
            "  {:<22}{unit} default {}: {}\n",
            p.name, p.default, p.description
        ));
        if let ParamKind::Enumeration(opts) = p.kind {
            for (v, n, d) in opts {
                s.push_str(&format!("  {:<24}{v} = {n}: {d}\n", ""));
            }
        }
    }
    s.push_str("Outputs (CSV columns after `time` [s]):\n");
    for o in OUTPUTS.iter() {
        let unit = if o.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", o.unit)
        };
        s.push_str(&format!("  {:<22}{unit} {}\n", o.name, o.description));
    }
    s
}

fn simulate(a: &SimulateArgs) -> Result<()> {
    if a.srs.is_none() && !a.spectrum.is_default() {
        anyhow::bail!("--q, --fmin, --fmax and --per-octave set the spectra of --srs, which was not given");
    }
    let sc = Scenario::new(&a.sets, a.stop_time, a.output_interval, a.input.as_deref())?;
    let mut b = backend::create(&a.backend)?;
    let traj = b.run(&sc)?;
    traj.write_csv(&a.csv)?;
    if let Some(path) = &a.plot {
        let t = traj.series("time").unwrap_or_default();
        let mut series = vec![];
        let cols: &[&str] = if sc.params.dofs() == 2 {
            &["x_base", "x1", "x2"]
        } else {
            &["x_base", "x1"]
        };
        let data: Vec<Vec<f64>> = cols.iter().map(|c| traj.series(c).unwrap_or_default()).collect();
        for (c, y) in cols.iter().zip(&data) {
            series.push(Series {
                label: c.to_string(),
                x: &t,
                y,
            });
        }
        line_plot(
            path,
            &format!("isolator ({} backend)", b.name()),
            "time [s]",
            "displacement [m]",
            &series,
        )?;
    }
    let u = sc.params.pulse_amplitude;
    let get = |n: &str| traj.last(n).unwrap_or(f64::NAN);
    let ratio = |v: f64| {
        if u > 0.0 {
            format!(" ({:.6} x pulse_amplitude)", v / u)
        } else {
            String::new()
        }
    };
    println!("wrote {} rows to {}", traj.rows.len(), a.csv.display());
    println!("peak_x1 = {:.9} m{}", get("peak_x1"), ratio(get("peak_x1")));
    if sc.params.dofs() == 2 {
        println!("peak_x2 = {:.9} m{}", get("peak_x2"), ratio(get("peak_x2")));
    }
    println!("events = {}", get("events"));
    println!("dissipated_energy = {:.9} J", get("dissipated_energy"));
    if let Some(path) = &a.srs {
        print!(
            "{}",
            isolator_cli::srs::run_trajectory(&traj, &a.spectrum, path, a.srs_plot.as_deref())?
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Params => {
            print!("{}", params_help());
            Ok(())
        }
        Command::Srs(a) => isolator_cli::srs::run_record(
            &a.input,
            a.column.as_deref(),
            &a.spectrum,
            a.csv.as_deref(),
            a.plot.as_deref(),
            a.plot_parts,
        )
        .map(|out| print!("{out}")),
        Command::Mac(a) => isolator_cli::mac::run(&a.a, &a.b, a.csv.as_deref()).map(|out| print!("{out}")),
        Command::Condition(a) => {
            isolator_cli::condition::run(&a.input, a.column.as_deref(), a.highpass, a.csv.as_deref())
                .map(|out| print!("{out}"))
        }
        Command::Pulse(a) => {
            isolator_cli::drive::run(&a.wav, a.duration, a.rate, a.amplitude, a.bits, a.lead).map(|out| print!("{out}"))
        }
        Command::Identify { command } => isolator_cli::identify::run(command).map(|out| print!("{out}")),
        Command::Explore(c) => isolator_cli::explore::run(c).map(|out| print!("{out}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
