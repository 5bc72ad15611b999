//! `cell trace [SCENARIO.toml] --out DIR`: runs the scenario in process, as `cell run` does, with
//! each agent's every tick recorded — its input (time, encoder counts, received frames) and its
//! output (duty bit patterns, enable, transmitted frames) — and writes `rcc.trace` and
//! `cpu.trace` for the firmware replay on an emulated Cortex-M4F (`scripts/firmware-qemu.sh`).
//! Exit code: the verdict's, as `cell run`.

use crate::run::{fail, load};
use clap::Args;
use pkm_cell::agent_trace;
use pkm_cell::lockstep::RunOptions;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct TraceArgs {
    /// Scenario file (TOML); the reference cell when absent.
    pub scenario: Option<PathBuf>,
    /// Directory the traces are written to (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: TraceArgs) -> ExitCode {
    let sc = match load(a.scenario.as_deref()) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let recorded = match agent_trace::record(&sc, &RunOptions::default()) {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    let paths = match recorded.write(&a.out) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let r = &recorded.result;
    let phases: Vec<String> = r
        .timeline
        .first_entries()
        .iter()
        .map(|(t, p)| format!("{p:?}@{t}"))
        .collect();
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "cell trace: {} run: {} ticks, verdict {}, digest {:016x}\n  phases: {}",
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
            out,
            "  {}: {} ticks, {} frames, {} bytes",
            path.display(),
            trace.records.len(),
            frames,
            bytes
        );
    }
    ExitCode::from(r.verdict.exit_code())
}
