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
    /// End time of the simulation, s [default: the end of the pulse, T_p].
    #[arg(long, value_name = "SECONDS")]
    stop_time: Option<f64>,
    /// Spacing of the output rows (and the FMU communication step), s [default: stop time / 1000].
    #[arg(long, value_name = "SECONDS")]
    output_interval: Option<f64>,
    /// Output CSV: a header `time,x_base,...,events`, one row per output time from 0 to the stop time.
    #[arg(long, value_name = "PATH")]
    csv: PathBuf,
    /// Base acceleration for excitation=0: CSV with columns time (s), a_in (m/s²); linear between samples.
    #[arg(long, value_name = "PATH.csv")]
    input: Option<PathBuf>,
    /// Also draw the base, mass 1 and mass 2 displacements (m) against time (s) into an SVG file.
    #[arg(long, value_name = "PATH.svg")]
    plot: Option<PathBuf>,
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
