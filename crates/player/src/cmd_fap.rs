//! `hypoface fap …`.

use std::process::ExitCode;

use clap::Subcommand;

/// `hypoface fap …`.
#[derive(Subcommand)]
pub enum FapCommand {}

/// Runs a `fap` subcommand.
pub fn run(cmd: &FapCommand) -> anyhow::Result<ExitCode> {
    match *cmd {}
}
