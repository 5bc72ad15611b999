//! `cell`: the project's command line. Each subcommand lives in its own module.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod kin;
mod map;
mod run;
mod sweep;
mod trace;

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
    Run(run::RunArgs),
    /// Run only the plant (and supervisor) on a CAN interface, against agents started elsewhere.
    Plant(run::PlantArgs),
    /// Run one agent on its simulated board on a CAN interface (what `run --can` spawns).
    Agent(run::AgentArgs),
    /// Record each agent's inputs and outputs of an in-process run (the firmware replay's traces).
    Trace(trace::TraceArgs),
    /// Monte Carlo sweep: many trials drawn from a spec, judged by the plant's truth.
    Sweep(sweep::SweepArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Cmd::Kin(k) => kin::run(k),
        Cmd::Map(m) => map::run(m),
        Cmd::Run(a) => run::run(a),
        Cmd::Plant(a) => run::plant(a),
        Cmd::Agent(a) => run::agent(a),
        Cmd::Trace(a) => trace::run(a),
        Cmd::Sweep(a) => sweep::run(a),
    }
}
