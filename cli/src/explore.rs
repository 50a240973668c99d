//! The design-exploration subcommands (`sweep`, `optimize`, `merge`, `paper`), flattened into
//! the `isolator` command and callable from tests by [`run_command_line`].

use crate::optimize::{optimize, OptimizeArgs};
use crate::paper::{paper, PaperArgs};
use crate::sweep::{merge, metrics_help, sweep, MergeArgs, SweepArgs};
use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Subcommand, Debug, Clone)]
pub enum ExploreCommand {
    /// Run one full simulation per point of a parameter grid (in parallel) and write one CSV
    /// row of metrics per point, in grid order.
    #[command(after_long_help = metrics_help())]
    Sweep(SweepArgs),
    /// Find the parameter value in [LO, HI] that minimises a metric (e.g. the optimum friction
    /// F_opt of the paper's Table 1): a scan, then golden-section refinement to a tolerance.
    #[command(after_long_help = metrics_help())]
    Optimize(OptimizeArgs),
    /// Join the shard CSVs of `isolator sweep --shard I/N` into one, checking that they fit.
    Merge(MergeArgs),
    /// Regenerate the paper's figures 2, 3, 5, 6, 7, 8 and Table 1 (CSV, SVG, PNG) and a
    /// report comparing every published number with ours.
    Paper(PaperArgs),
}

/// Runs a subcommand; returns what it prints on stdout.
pub fn run(cmd: &ExploreCommand) -> Result<String> {
    match cmd {
        ExploreCommand::Sweep(a) => sweep(a),
        ExploreCommand::Optimize(a) => optimize(a),
        ExploreCommand::Merge(a) => merge(a),
        ExploreCommand::Paper(a) => paper(a),
    }
}

#[derive(Parser, Debug)]
#[command(name = "isolator")]
struct ExploreCli {
    #[command(subcommand)]
    command: ExploreCommand,
}

/// Parses and runs a full command line (`["isolator", "sweep", ...]`) as the binary does,
/// returning its stdout, or the error message the binary prints before exiting with status 2.
pub fn run_command_line<I, S>(args: I) -> Result<String>
where
    I: IntoIterator<Item = S>,
    S: Into<std::ffi::OsString> + Clone,
{
    let cli = ExploreCli::try_parse_from(args).map_err(|e| anyhow::anyhow!("{}", e.render()))?;
    run(&cli.command)
}
