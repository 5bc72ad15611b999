//! `cell run`, `cell plant`, `cell agent`: the HIL cell from the command line.
//!
//! - `cell run [SCENARIO.toml] [--out DIR] [--can IFACE]`: the whole assembly. Without `--can`,
//!   plant and both agents in this process over the in-process bus; with `--can vcan0`, this
//!   process is the plant and it spawns one process per agent on that interface.
//! - `cell plant [SCENARIO.toml] --can IFACE [--out DIR]`: only the plant (agents started
//!   elsewhere, e.g. real boards).
//! - `cell agent rcc|cpu --can IFACE [--scenario SCENARIO.toml]`: one agent on its simulated
//!   board (what `cell run --can` spawns).
//!
//! Exit code: the verdict's, 1 for errors before a verdict: the table of
//! [`pkm_cell::verdict::EXIT_CODES`], which `--help` prints. The output directory is created
//! (and so checked) before the run; after it, any file that cannot be written is exit 1 naming
//! the file.

use crate::args;
use crate::error::CliError;
use crate::stdio;
use clap::{Args, ValueEnum};
use hal_sim::FaultInjection;
use pkm_cell::lockstep::{Event, RunOptions, RunResult};
use pkm_cell::processes::{self, ExternalAgents, RemoteAgents};
use pkm_cell::progress::Progress;
use pkm_cell::verdict::EXIT_CODES;
use pkm_cell::{CellError, Scenario, inprocess, outputs, scenario_bridge};
use protocol::Node;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct RunArgs {
    /// Scenario file (TOML); the reference cell when absent.
    pub scenario: Option<PathBuf>,
    /// Where the figures, the candump log, the CSV, the MCAP file and the summary go (created
    /// before the run).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Run plant and agents as separate processes on this SocketCAN interface (e.g. vcan0).
    #[arg(long)]
    pub can: Option<String>,
    #[command(flatten)]
    pub ticks: TickArgs,
    #[command(flatten)]
    pub outputs: OutputArgs,
    /// Random frame loss on the in-process bus, a probability in [0, 1], seeded from the
    /// scenario.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = args::closed(0.0, 1.0))]
    pub loss: f64,
    /// Per-frame corruption on the in-process bus, a probability in [0, 1]: 1–3 bit flips over
    /// identifier and payload, seeded from the scenario; the end-to-end check drops them.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = args::closed(0.0, 1.0))]
    pub corrupt: f64,
    /// Extra delivery rounds a frame may wait on the in-process bus, drawn uniformly from
    /// 0..=ROUNDS per frame and receiver, seeded from the scenario.
    #[arg(long, default_value_t = 0, value_name = "ROUNDS",
          value_parser = clap::value_parser!(u32).range(0..=100))]
    pub latency: u32,
    /// Print the scenario (the reference one if none given) as TOML and exit: a starting point
    /// for your own.
    #[arg(long)]
    pub print_scenario: bool,
}

/// Which outputs to write (`cell run` and `cell plant`).
#[derive(Args)]
pub struct OutputArgs {
    /// Skip Fig. 10 (the animation and its stills) and the MCAP file's 3-D scene: faster, for
    /// sweeps.
    #[arg(long)]
    pub no_scene: bool,
}

impl OutputArgs {
    fn options(&self) -> outputs::OutputOptions {
        outputs::OutputOptions {
            scene: !self.no_scene,
        }
    }
}

/// How the plant runs its ticks (`cell run` and `cell plant`).
#[derive(Args)]
pub struct TickArgs {
    /// Override the scenario's tick budget (at least 1).
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..))]
    pub max_ticks: Option<u32>,
    /// Pace the ticks to the wall clock (for real hardware in the loop).
    #[arg(long)]
    pub paced: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

impl TickArgs {
    /// The progress display and the run options for scenario `sc`.
    fn setup(&self, sc: &Scenario) -> (Progress, RunOptions) {
        let max = self
            .max_ticks
            .or_else(|| scenario_bridge::max_ticks(sc).ok())
            .unwrap_or(0);
        let progress = Progress::new(max, sc.run.period_us, self.quiet);
        let opts = RunOptions {
            max_ticks: self.max_ticks,
            paced: self.paced,
            ..RunOptions::default()
        };
        (progress, opts)
    }
}

#[derive(Args)]
pub struct PlantArgs {
    /// Scenario file (TOML); the reference cell when absent.
    pub scenario: Option<PathBuf>,
    /// Where the figures, the candump log, the CSV, the MCAP file and the summary go (created
    /// before the run).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// The SocketCAN interface the agents are on (e.g. vcan0, can0).
    #[arg(long)]
    pub can: String,
    #[command(flatten)]
    pub ticks: TickArgs,
    #[command(flatten)]
    pub outputs: OutputArgs,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Machine {
    Rcc,
    Cpu,
}

#[derive(Args)]
pub struct AgentArgs {
    pub machine: Machine,
    #[arg(long)]
    pub can: String,
    #[arg(long)]
    pub scenario: Option<PathBuf>,
}

/// The exit-code table for `--help`.
pub fn exit_codes_help() -> String {
    let mut s = String::from("Exit codes:\n");
    for row in EXIT_CODES {
        s.push_str(&format!("  {}  {}\n", row.code, row.meaning));
    }
    s.push_str(
        "A closed stdout (`| head`) is not an error: the output stops, the exit code stays.\n\
         Progress and messages on stderr are best effort.",
    );
    s
}

/// The scenario at `path`, or the reference one.
pub fn load(path: Option<&Path>) -> Result<Scenario, CellError> {
    match path {
        None => Ok(Scenario::reference()),
        Some(p) => {
            Scenario::load(p).map_err(|e| CellError::Scenario(format!("{}: {e}", p.display())))
        }
    }
}

/// The end of a run: the summary on stdout, the files in `out`, the verdict's exit code.
fn finish(
    result: Result<RunResult, CellError>,
    out: &Path,
    iface: &str,
    opts: &outputs::OutputOptions,
    progress: &mut Progress,
) -> Result<ExitCode, CliError> {
    progress.finish();
    let r = result?;
    // The files are written even if stdout fails; that failure is reported after them.
    let printed = stdio::print(&outputs::summary_text(&r));
    let files = outputs::write_all(out, &r, iface, opts)?;
    printed?;
    stdio::print(&format!(
        "files in {}: {}\n",
        out.display(),
        files.join(", ")
    ))?;
    Ok(ExitCode::from(r.verdict.exit_code()))
}

pub fn run(a: RunArgs) -> Result<ExitCode, CliError> {
    let sc = load(a.scenario.as_deref())?;
    if a.print_scenario {
        stdio::print(&sc.to_toml_string())?;
        return Ok(ExitCode::SUCCESS);
    }
    let out = outputs::prepare_dir(&a.out)?;
    let (mut progress, opts) = a.ticks.setup(&sc);
    let mut on_event = |e: Event| progress.event(e);
    let result = match &a.can {
        None => {
            let faults = FaultInjection {
                seed: sc.run.seed,
                loss: a.loss,
                corruption: a.corrupt,
                max_latency_rounds: a.latency,
                ..FaultInjection::NONE
            };
            inprocess::run(&sc, &opts, faults, &mut on_event)
        }
        Some(iface) => over_can(&sc, iface, a.scenario.as_deref(), &opts, &mut on_event),
    };
    let iface = a.can.as_deref().unwrap_or("can0");
    finish(result, &out, iface, &a.outputs.options(), &mut progress)
}

/// The plant here, each agent in its own process on `iface`.
fn over_can(
    sc: &Scenario,
    iface: &str,
    scenario: Option<&Path>,
    opts: &RunOptions,
    on_event: &mut dyn FnMut(Event),
) -> Result<RunResult, CellError> {
    // Check the interface before spawning anything: the error says how to create it.
    hal_sim::SocketCanPort::open(iface)?;
    let exe = processes::current_exe()?;
    let mut agents = RemoteAgents::spawn(&exe, iface, scenario)?;
    processes::run_plant(
        sc,
        iface,
        &mut agents,
        &mut |ag: &mut RemoteAgents, port| ag.wait_ready(port),
        opts,
        on_event,
    )
}

pub fn plant(a: PlantArgs) -> Result<ExitCode, CliError> {
    let sc = load(a.scenario.as_deref())?;
    let out = outputs::prepare_dir(&a.out)?;
    let (mut progress, opts) = a.ticks.setup(&sc);
    let mut on_event = |e: Event| progress.event(e);
    let result = processes::run_plant(
        &sc,
        &a.can,
        &mut ExternalAgents,
        &mut |_: &mut ExternalAgents, port| {
            processes::wait_for_agents(port, processes::STARTUP_TIMEOUT, &mut || None)
        },
        &opts,
        &mut on_event,
    );
    finish(result, &out, &a.can, &a.outputs.options(), &mut progress)
}

pub fn agent(a: AgentArgs) -> Result<ExitCode, CliError> {
    let sc = load(a.scenario.as_deref())?;
    let node = match a.machine {
        Machine::Rcc => Node::Rcc,
        Machine::Cpu => Node::Cpu,
    };
    processes::agent_main(node, &a.can, &sc)?;
    Ok(ExitCode::SUCCESS)
}
