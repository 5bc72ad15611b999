//! `cell sweep`: Monte Carlo sweeps.
//!
//! - `cell sweep SPEC [--trials N] [--seed S] [--jobs J] [--out DIR] [--shard K/N] [--keep-runs]`:
//!   runs the trials (all cores by default) and writes trials.csv, summary.json, sweep.json
//!   and the figures into DIR (default `out/sweep-<name>`). SPEC is a spec file or the name of
//!   a bundled one (`scenarios/sweeps/`: mission, clearance, lateral, tilt, friction, chamfer).
//! - `cell sweep SPEC --show IDX [--seed S]`: prints trial IDX's scenario (TOML, for `cell run`).
//! - `cell sweep merge DIR… --out DIR`: combines the folders of `--shard` runs into the outputs
//!   of the whole sweep.
//!
//! Exit code 0 when the outputs are written (whatever the success rate), 1 on an error.

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pkm_cell::sweep::output::{self, SweepMeta};
use pkm_cell::sweep::run::{self as runner, Done};
use pkm_cell::sweep::summary::{Z95, wilson};
use pkm_cell::sweep::{Shard, SweepError, SweepSpec, TrialRow};
use std::io::{IsTerminal, Write as _};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub cmd: Option<SweepCmd>,
    /// Spec file (TOML), or a bundled spec's name (mission, clearance, lateral, tilt, friction,
    /// chamfer).
    #[arg(required = true)]
    pub spec: Option<String>,
    /// Number of trials (default: the spec's `trials`).
    #[arg(long)]
    pub trials: Option<u64>,
    /// Seed of the sweep (default: the spec's `seed`); trial i's draws come from (seed, i).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Threads (default: one per core). The results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder (default: out/sweep-NAME, NAME the spec's name).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print trial IDX's scenario as TOML (ready for `cell run`) and exit.
    #[arg(long, value_name = "IDX")]
    pub show: Option<u64>,
    /// Run only the K-th (from 0) of N slices of the trials (`cell sweep merge` joins them).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Also write each trial's own run files (figures, CSV, MCAP, …) under DIR/runs/.
    #[arg(long)]
    pub keep_runs: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Subcommand)]
pub enum SweepCmd {
    /// Combine the output folders of `--shard K/N` runs into the outputs of the whole sweep.
    Merge {
        /// The shards' folders (each once, any order).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where the merged outputs go.
        #[arg(long, default_value = "out/sweep-merged")]
        out: PathBuf,
    },
}

/// Reports an error: exit code 1.
fn failed(e: SweepError) -> ExitCode {
    crate::stdio::warn(&format!("error: {e}"));
    ExitCode::from(1)
}

pub fn run(a: SweepArgs) -> ExitCode {
    if let Some(SweepCmd::Merge { dirs, out }) = &a.cmd {
        return match output::merge(dirs).and_then(|(meta, rows)| {
            let files = output::write(out, &meta, &rows)?;
            Ok((meta, rows, files))
        }) {
            Ok((meta, rows, files)) => {
                report(&meta, &rows, &files, out, None);
                ExitCode::SUCCESS
            }
            Err(e) => failed(e),
        };
    }
    let Some(spec_arg) = a.spec.as_deref() else {
        return failed(SweepError::Usage("a spec is required".to_owned()));
    };
    let spec = match SweepSpec::load(spec_arg) {
        Ok(s) => s,
        Err(e) => return failed(e),
    };
    let trials = a.trials.unwrap_or(spec.trials);
    let seed = a.seed.unwrap_or(spec.seed);
    if trials == 0 {
        return failed(SweepError::Usage("--trials must be at least 1".to_owned()));
    }
    if let Some(idx) = a.show {
        return show(&spec, seed, trials, idx);
    }
    match sweep(&a, &spec, trials, seed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => failed(e),
    }
}

fn show(spec: &SweepSpec, seed: u64, trials: u64, idx: u64) -> ExitCode {
    if idx >= trials {
        return failed(SweepError::Usage(format!(
            "--show {idx}: the sweep has trials 0..{trials}"
        )));
    }
    match spec.trial(seed, idx) {
        Ok(t) => {
            let _ = write!(std::io::stdout().lock(), "{}", t.scenario.to_toml_string());
            ExitCode::SUCCESS
        }
        Err(e) => failed(e),
    }
}

fn sweep(a: &SweepArgs, spec: &SweepSpec, trials: u64, seed: u64) -> Result<(), SweepError> {
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/sweep-{}", spec.name)));
    let meta = SweepMeta::new(spec, seed, trials, a.shard);
    let built = runner::trials(spec, seed, meta.range())?;
    let keep = a.keep_runs.then(|| out.join("runs"));
    let progress = Tally::new(built.len() as u64, a.quiet);
    let started = Instant::now();
    let done = runner::run_all(spec, &built, a.jobs, keep.as_deref(), &|r| progress.add(r));
    progress.finish();
    let done = done?;
    let elapsed = started.elapsed();
    let rows: Vec<TrialRow> = done.iter().map(|d| d.row.clone()).collect();
    let files = output::write(&out, &meta, &rows)?;
    report(
        &meta,
        &rows,
        &files,
        &out,
        Some(Timing::of(&done, elapsed, a.jobs)),
    );
    Ok(())
}

/// The running success rate while the trials go: a bar on a terminal, a line every 5 %
/// otherwise (CI logs).
struct Tally {
    bar: Option<ProgressBar>,
    total: u64,
    quiet: bool,
    /// (finished, inserted)
    counts: Mutex<(u64, u64)>,
}

impl Tally {
    fn new(total: u64, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40.cyan/blue} {pos:>6}/{len} trials  {msg}  [{elapsed_precise}, eta {eta}]",
            ) {
                b.set_style(style);
            }
            b
        });
        Self {
            bar,
            total,
            quiet,
            counts: Mutex::new((0, 0)),
        }
    }

    fn add(&self, row: &TrialRow) {
        let (n, k) = {
            let mut c = self.counts.lock().unwrap_or_else(|p| p.into_inner());
            c.0 += 1;
            c.1 += u64::from(row.inserted());
            *c
        };
        let msg = format!("inserted {:.1} % ({k}/{n})", 100.0 * k as f64 / n as f64);
        match &self.bar {
            Some(b) => {
                b.set_message(msg);
                b.inc(1);
            }
            None if !self.quiet => {
                let step = (self.total / 20).max(1);
                if n % step == 0 || n == self.total {
                    crate::stdio::warn(&format!("[{n:>6}/{}] {msg}", self.total));
                }
            }
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Wall-clock figures of a sweep (printed only: the outputs do not depend on the machine).
struct Timing {
    elapsed: Duration,
    mean_trial: Duration,
    ticks: u64,
    threads: usize,
    /// CPU time of the process (all threads): on a shared machine the wall time overstates
    /// what a trial costs, this does not.
    cpu_s: Option<f64>,
}

/// This process's user + system CPU time so far, from `/proc/self/stat` (Linux; in clock
/// ticks of 1/100 s, the kernel's USER_HZ on every Linux port).
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the fields after the command name (which may hold spaces) start at field 3 (state);
    // utime and stime are fields 14 and 15
    let rest = &stat[stat.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 / 100.0)
}

impl Timing {
    fn of(done: &[Done], elapsed: Duration, jobs: Option<usize>) -> Timing {
        let busy: Duration = done.iter().map(|d| d.wall).sum();
        Timing {
            elapsed,
            mean_trial: busy / u32::try_from(done.len().max(1)).unwrap_or(u32::MAX),
            ticks: done.iter().map(|d| u64::from(d.row.ticks)).sum(),
            threads: jobs.unwrap_or_else(rayon::current_num_threads),
            cpu_s: process_cpu_s(),
        }
    }
}

fn report(
    meta: &SweepMeta,
    rows: &[TrialRow],
    files: &[String],
    out: &std::path::Path,
    t: Option<Timing>,
) {
    let mut s = std::io::stdout().lock();
    let n = rows.len() as u64;
    let k = rows.iter().filter(|r| r.inserted()).count() as u64;
    let shard = meta
        .shard
        .map(|s| format!(", shard {s}"))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "sweep {}: {n} trials (seed {}{shard})",
        meta.spec, meta.seed
    );
    if let Some((lo, hi)) = wilson(k, n, Z95) {
        let _ = writeln!(
            s,
            "inserted:  {k}/{n} = {:.1} % (Wilson 95 %: {:.1}–{:.1} %)",
            100.0 * k as f64 / n as f64,
            100.0 * lo,
            100.0 * hi
        );
    }
    let outcomes: Vec<String> = pkm_cell::sweep::judge::TrialOutcome::LABELS
        .iter()
        .map(|l| (l, rows.iter().filter(|r| r.outcome == *l).count()))
        .filter(|(_, c)| *c > 0)
        .map(|(l, c)| format!("{l} {c}"))
        .collect();
    let _ = writeln!(s, "outcomes:  {}", outcomes.join(", "));
    if let Some(t) = t {
        let busy = t.mean_trial.as_secs_f64() * n as f64;
        let _ = writeln!(
            s,
            "wall time: {:.1} s on {} thread{}; {:.3} s per trial (mean, one thread); {} ticks simulated, {:.0} ticks/s per thread, {:.0} ticks/s in all",
            t.elapsed.as_secs_f64(),
            t.threads,
            if t.threads == 1 { "" } else { "s" },
            t.mean_trial.as_secs_f64(),
            t.ticks,
            t.ticks as f64 / busy.max(1e-9),
            t.ticks as f64 / t.elapsed.as_secs_f64().max(1e-9),
        );
        if let Some(cpu) = t.cpu_s {
            let _ = writeln!(
                s,
                "cpu time:  {cpu:.1} s ({:.3} s per trial, {:.0} ticks per CPU-second)",
                cpu / n.max(1) as f64,
                t.ticks as f64 / cpu.max(1e-9)
            );
        }
    }
    let _ = writeln!(s, "files in {}: {}", out.display(), files.join(", "));
}
