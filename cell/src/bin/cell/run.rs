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
//! Exit code: the verdict's (0 inserted, 2 hole not found, 3 fault, 4 agent silent, 5 timeout);
//! 1 for errors before a verdict (bad scenario, missing interface, ...).

use clap::{Args, ValueEnum};
use hal_sim::FaultInjection;
use pkm_cell::lockstep::{Event, RunOptions, RunResult};
use pkm_cell::processes::{self, ExternalAgents, RemoteAgents};
use pkm_cell::progress::Progress;
use pkm_cell::{CellError, Scenario, inprocess, outputs, scenario_bridge};
use protocol::Node;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct RunArgs {
    /// Scenario file (TOML); the reference cell when absent.
    pub scenario: Option<PathBuf>,
    /// Where the figures, the candump log, the CSV, the MCAP file and the summary go.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Run plant and agents as separate processes on this SocketCAN interface (e.g. vcan0).
    #[arg(long)]
    pub can: Option<String>,
    #[command(flatten)]
    pub ticks: TickArgs,
    #[command(flatten)]
    pub outputs: OutputArgs,
    /// Random frame loss on the in-process bus (0..1), seeded from the scenario.
    #[arg(long, default_value_t = 0.0)]
    pub loss: f64,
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
    /// Override the scenario's tick budget.
    #[arg(long)]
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
    /// Where the figures, the candump log, the CSV, the MCAP file and the summary go.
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

/// The scenario at `path`, or the reference one.
pub fn load(path: Option<&Path>) -> Result<Scenario, CellError> {
    match path {
        None => Ok(Scenario::reference()),
        Some(p) => {
            Scenario::load(p).map_err(|e| CellError::Scenario(format!("{}: {e}", p.display())))
        }
    }
}

/// Reports an error before a verdict: exit code 1.
pub fn fail(e: CellError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(1)
}

fn finish(
    r: &RunResult,
    out: &Path,
    iface: &str,
    opts: &outputs::OutputOptions,
    progress: &mut Progress,
) -> ExitCode {
    progress.finish();
    // A closed stdout (e.g. `| head`) must not turn the verdict into a panic.
    let mut stdout = std::io::stdout().lock();
    let _ = write!(stdout, "{}", outputs::summary_text(r));
    match outputs::write_all(out, r, iface, opts) {
        Ok(files) => {
            let _ = writeln!(stdout, "files in {}: {}", out.display(), files.join(", "));
        }
        Err(e) => {
            eprintln!("error: writing outputs: {e}");
            return ExitCode::from(1);
        }
    }
    ExitCode::from(r.verdict.exit_code())
}

pub fn run(a: RunArgs) -> ExitCode {
    let sc = match load(a.scenario.as_deref()) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    if a.print_scenario {
        let _ = write!(std::io::stdout().lock(), "{}", sc.to_toml_string());
        return ExitCode::SUCCESS;
    }
    let (mut progress, opts) = a.ticks.setup(&sc);
    let mut on_event = |e: Event| progress.event(e);
    let result = match &a.can {
        None => {
            if !(0.0..=1.0).contains(&a.loss) {
                return fail(CellError::Scenario(format!(
                    "--loss {} is not in [0, 1]",
                    a.loss
                )));
            }
            let faults = FaultInjection {
                seed: sc.run.seed,
                loss: a.loss,
                ..FaultInjection::NONE
            };
            inprocess::run(&sc, &opts, faults, &mut on_event)
        }
        Some(iface) => {
            // Check the interface before spawning anything: the error says how to create it.
            if let Err(e) = hal_sim::SocketCanPort::open(iface) {
                return fail(e.into());
            }
            let exe = match processes::current_exe() {
                Ok(p) => p,
                Err(e) => return fail(e),
            };
            match RemoteAgents::spawn(&exe, iface, a.scenario.as_deref()) {
                Ok(mut agents) => processes::run_plant(
                    &sc,
                    iface,
                    &mut agents,
                    &mut |ag: &mut RemoteAgents, port| ag.wait_ready(port),
                    &opts,
                    &mut on_event,
                ),
                Err(e) => Err(e),
            }
        }
    };
    match result {
        Ok(r) => finish(
            &r,
            &a.out,
            a.can.as_deref().unwrap_or("can0"),
            &a.outputs.options(),
            &mut progress,
        ),
        Err(e) => {
            progress.finish();
            fail(e)
        }
    }
}

pub fn plant(a: PlantArgs) -> ExitCode {
    let sc = match load(a.scenario.as_deref()) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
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
    match result {
        Ok(r) => finish(&r, &a.out, &a.can, &a.outputs.options(), &mut progress),
        Err(e) => {
            progress.finish();
            fail(e)
        }
    }
}

pub fn agent(a: AgentArgs) -> ExitCode {
    let sc = match load(a.scenario.as_deref()) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let node = match a.machine {
        Machine::Rcc => Node::Rcc,
        Machine::Cpu => Node::Cpu,
    };
    match processes::agent_main(node, &a.can, &sc) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e),
    }
}
