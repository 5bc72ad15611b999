//! Running a sweep's trials: each in process (no wall clock: a pure function of its
//! scenario), on a rayon pool of `jobs` threads, collected in index order — so the rows are
//! the same whatever the number of threads.

use super::error::SweepError;
use super::row::TrialRow;
use super::spec::SweepSpec;
use super::trial::Trial;
use crate::lockstep::RunOptions;
use crate::{inprocess, outputs};
use hal_sim::FaultInjection;
use rayon::prelude::*;
use std::ops::Range;
use std::path::Path;
use std::time::{Duration, Instant};

/// A trial that ran.
#[derive(Debug, Clone)]
pub struct Done {
    pub row: TrialRow,
    /// Wall time of its run (and, with `keep`, of writing its files).
    pub wall: Duration,
}

/// Builds the trials `range` (all first: a bad trial fails before any runs).
pub fn trials(spec: &SweepSpec, seed: u64, range: Range<u64>) -> Result<Vec<Trial>, SweepError> {
    range.map(|i| spec.trial(seed, i)).collect()
}

/// Runs one trial as `cell run` runs its scenario (in process, the scenario's seed for the
/// bus, no frame loss). With `keep`, writes that run's own files (figures, CSV, MCAP, …) into
/// `keep/<index>/`, with the trial's scenario as `scenario.toml`.
pub fn run_trial(spec: &SweepSpec, trial: &Trial, keep: Option<&Path>) -> Result<Done, SweepError> {
    let start = Instant::now();
    let sc = &trial.scenario;
    let faults = FaultInjection {
        seed: sc.run.seed,
        ..FaultInjection::NONE
    };
    let r = inprocess::run(sc, &RunOptions::default(), faults, &mut |_| {}).map_err(|source| {
        SweepError::Run {
            index: trial.index,
            source,
        }
    })?;
    if let Some(dir) = keep {
        let dir = dir.join(format!("{:06}", trial.index));
        let out = |e: String| SweepError::Output {
            path: dir.display().to_string(),
            message: e,
        };
        // A trial's own files, without Fig. 10 and the 3-D scene: the slow part of the outputs.
        outputs::write_all(&dir, &r, "can0", &outputs::OutputOptions { scene: false })?;
        std::fs::write(dir.join("scenario.toml"), sc.to_toml_string())
            .map_err(|e| out(e.to_string()))?;
    }
    Ok(Done {
        row: TrialRow::new(trial.index, trial.cells(spec), sc, &r),
        wall: start.elapsed(),
    })
}

/// Runs `trials` on `jobs` threads (`None`: one per core); `on_done` sees each row as it
/// finishes (in any order). The result is in the order of `trials`.
pub fn run_all(
    spec: &SweepSpec,
    trials: &[Trial],
    jobs: Option<usize>,
    keep: Option<&Path>,
    on_done: &(dyn Fn(&TrialRow) + Sync),
) -> Result<Vec<Done>, SweepError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| SweepError::Usage(format!("cannot start {jobs:?} threads: {e}")))?;
    pool.install(|| {
        trials
            .par_iter()
            .map(|t| {
                let d = run_trial(spec, t, keep)?;
                on_done(&d.row);
                Ok(d)
            })
            .collect()
    })
}
