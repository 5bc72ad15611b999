//! `cell`: the project's command line. Each subcommand lives in its own module.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod kin;
mod map;

#[derive(Parser)]
#[command(
    name = "cell",
    version,
    about = "Cooperating 3-RCC / 3-CPU peg-in-hole cell"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Query the machines' kinematic models (prints one JSON object).
    #[command(subcommand)]
    Kin(kin::KinCmd),
    /// Draw a workspace/singularity map of a machine (PNG and SVG).
    #[command(subcommand)]
    Map(map::MapCmd),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Cmd::Kin(k) => kin::run(k),
        Cmd::Map(m) => map::run(m),
    }
}
