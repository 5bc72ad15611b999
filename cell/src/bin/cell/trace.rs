//! `cell trace [SCENARIO.toml] --out DIR`: runs the scenario in process, as `cell run` does, with
//! each agent's every tick recorded — its input (time, encoder counts, received frames) and its
//! output (duty bit patterns, enable, transmitted frames) — and writes `rcc.trace` and
//! `cpu.trace` for the firmware replay on an emulated Cortex-M4F (`scripts/firmware-qemu.sh`).
//! Exit code: the verdict's, as `cell run`; the output directory is created before the run.

use crate::error::CliError;
use crate::run::load;
use crate::stdio;
use clap::Args;
use pkm_cell::agent_trace;
use pkm_cell::lockstep::RunOptions;
use pkm_cell::outputs;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct TraceArgs {
    /// Scenario file (TOML); the reference cell when absent.
    pub scenario: Option<PathBuf>,
    /// Directory the traces are written to (created before the run if missing).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: TraceArgs) -> Result<ExitCode, CliError> {
    let sc = load(a.scenario.as_deref())?;
    let out = outputs::prepare_dir(&a.out)?;
    let recorded = agent_trace::record(&sc, &RunOptions::default())?;
    let paths = recorded.write(&out)?;
    let r = &recorded.result;
    let phases: Vec<String> = r
        .timeline
        .first_entries()
        .iter()
        .map(|(t, p)| format!("{p:?}@{t}"))
        .collect();
    let mut text = format!(
        "cell trace: {} run: {} ticks, verdict {}, digest {:016x}\n  phases: {}\n",
        sc.name,
        r.ticks_run,
        r.verdict,
        r.digest,
        phases.join(" ")
    );
    for (path, trace) in paths.iter().zip([&recorded.rcc, &recorded.cpu]) {
        let frames: usize = trace.records.iter().map(|r| r.rx.len() + r.tx.len()).sum();
        let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        let _ = writeln!(
            text,
            "  {}: {} ticks, {} frames, {} bytes",
            path.display(),
            trace.records.len(),
            frames,
            bytes
        );
    }
    stdio::print(&text)?;
    Ok(ExitCode::from(r.verdict.exit_code()))
}
