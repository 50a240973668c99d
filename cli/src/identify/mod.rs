//! `isolator identify`: model parameters from measurements (the paper's §5). `frf` fits the
//! masses, stiffnesses and loss factors to measured acceleration transmissibilities (§5.3,
//! eq. 5.4); a free-decay friction fit (§5.5) is to sit beside it.

pub mod frf;

use anyhow::Result;
use clap::Subcommand;

#[derive(Subcommand)]
pub enum IdentifyCommand {
    /// Fit m1 m2 k1 k2 eta1 eta2 to measured acceleration transmissibilities (eq. 5.4). One of
    /// m1/k1 is fixed (default m1=1): transmissibilities fix only ratios.
    #[command(after_long_help = frf::HELP)]
    Frf(frf::FrfArgs),
}

/// Runs one `identify` subcommand; the text to print.
pub fn run(command: &IdentifyCommand) -> Result<String> {
    match command {
        IdentifyCommand::Frf(a) => frf::run(a),
    }
}
