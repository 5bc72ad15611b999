//! `cell`: the project's command line. Each subcommand lives in its own module.
//!
//! Exit codes: `cell run`'s are the table of [`pkm_cell::verdict::EXIT_CODES`] (printed by its
//! `--help`); every command exits 1 on an error before its result (a usage error included:
//! clap's own 2 would read as "hole not found"). Output to a closed or full stdout: see
//! [`stdio`].
use clap::{Parser, Subcommand};
use pkm_cell::verdict::ERROR_EXIT_CODE;
use std::process::ExitCode;

mod args;
mod error;
mod kin;
mod map;
mod run;
mod stdio;
mod sweep;
mod trace;

use error::CliError;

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
    /// Run the assembly: plant and both agents in closed loop (in-process, or over --can IFACE).
    #[command(after_help = run::exit_codes_help())]
    Run(run::RunArgs),
    /// Run only the plant (and supervisor) on a CAN interface, against agents started elsewhere.
    #[command(after_help = run::exit_codes_help())]
    Plant(run::PlantArgs),
    /// Run one agent on its simulated board on a CAN interface (what `run --can` spawns).
    Agent(run::AgentArgs),
    /// Record each agent's inputs and outputs of an in-process run (the firmware replay's traces).
    #[command(after_help = run::exit_codes_help())]
    Trace(trace::TraceArgs),
    /// Monte Carlo sweep: many trials drawn from a spec, judged by the plant's truth.
    Sweep(sweep::SweepArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage(&e),
    };
    let result = match cli.command {
        Cmd::Kin(k) => kin::run(k),
        Cmd::Map(m) => map::run(m),
        Cmd::Run(a) => run::run(a),
        Cmd::Plant(a) => run::plant(a),
        Cmd::Agent(a) => run::agent(a),
        Cmd::Trace(a) => trace::run(a),
        Cmd::Sweep(a) => Ok(sweep::run(a)),
    };
    result.unwrap_or_else(|e| fail(&e))
}

/// Reports an error before a result: exit 1.
fn fail(e: &CliError) -> ExitCode {
    stdio::warn(&format!("error: {e}"));
    ExitCode::from(ERROR_EXIT_CODE)
}

/// `--help` and `--version` on stdout (exit 0, or 1 if stdout cannot be written); a usage error
/// on stderr, exit 1.
fn usage(e: &clap::Error) -> ExitCode {
    use std::io::{ErrorKind, Write as _};
    let printed = e.print().and_then(|()| std::io::stdout().flush());
    if e.use_stderr() {
        return ExitCode::from(ERROR_EXIT_CODE);
    }
    match printed {
        Err(io) if io.kind() != ErrorKind::BrokenPipe => fail(&CliError::Stdout(io)),
        _ => ExitCode::SUCCESS,
    }
}
