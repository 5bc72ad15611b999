//! A sweep's output folder: `trials.csv`, `summary.json`, `sweep.json` (what the sweep was:
//! spec, seed, shard, columns, factor bins, the nominal fit — all a merge needs, so shards
//! merge without the spec) and the figures; and `cell sweep merge`, which reads shards'
//! folders back into one sweep.

use super::dist::Factor;
use super::error::SweepError;
use super::figures;
use super::row::TrialRow;
use super::shard::Shard;
use super::spec::SweepSpec;
use super::summary::summary;
use super::table::{self, Column};
use super::whitney::Fit;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeta {
    pub spec: String,
    pub description: String,
    pub base: String,
    /// [`SweepSpec::fingerprint`] in hex.
    pub fingerprint: String,
    pub seed: u64,
    /// Trials of the whole sweep (all shards).
    pub trials: u64,
    /// `None`: the whole sweep.
    pub shard: Option<Shard>,
    /// The draw columns of trials.csv.
    pub columns: Vec<Column>,
    pub factors: Vec<Factor>,
    /// What the Whitney boundaries are drawn for.
    pub nominal: Fit,
    /// The programmed insertion depth of the base.
    pub insertion_depth_m: f64,
}

impl SweepMeta {
    pub fn new(spec: &SweepSpec, seed: u64, trials: u64, shard: Option<Shard>) -> SweepMeta {
        let mut columns = Vec::new();
        for d in &spec.draws {
            let label = matches!(d.dist, super::dist::Dist::Choice { .. });
            columns.extend(
                d.dist
                    .columns(&d.qualified_name())
                    .into_iter()
                    .map(|name| Column { name, label }),
            );
        }
        SweepMeta {
            spec: spec.name.clone(),
            description: spec.description.clone(),
            base: spec.base_name.clone(),
            fingerprint: format!("{:016x}", spec.fingerprint),
            seed,
            trials,
            shard,
            columns,
            factors: spec.factors(),
            nominal: spec.nominal_fit(),
            insertion_depth_m: spec.base_scenario.control.insertion_depth_m,
        }
    }

    /// The trial indices this output holds.
    pub fn range(&self) -> std::ops::Range<u64> {
        self.shard.unwrap_or(Shard::ALL).range(self.trials)
    }
}

fn put(dir: &Path, name: &str, text: &str) -> Result<(), SweepError> {
    std::fs::write(dir.join(name), text).map_err(|e| SweepError::Output {
        path: dir.join(name).display().to_string(),
        message: e.to_string(),
    })
}

/// Writes the outputs of `rows` (in index order) into `dir` (created if needed); returns the
/// file names. A figure that cannot be drawn is reported, not fatal (as `cell run` does).
pub fn write(dir: &Path, meta: &SweepMeta, rows: &[TrialRow]) -> Result<Vec<String>, SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| SweepError::Output {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    put(dir, "trials.csv", &table::write(&meta.columns, rows)?)?;
    put(dir, "summary.json", &pretty(&summary(meta, rows)))?;
    put(dir, "sweep.json", &pretty(meta))?;
    let mut files = vec![
        "trials.csv".to_owned(),
        "summary.json".to_owned(),
        "sweep.json".to_owned(),
    ];
    match figures::all(dir, meta, rows) {
        Ok(mut names) => files.append(&mut names),
        Err(e) => eprintln!("warning: sweep figures not drawn: {e}"),
    }
    Ok(files)
}

/// Pretty JSON with a final newline.
fn pretty<T: Serialize>(v: &T) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}

fn read_to_string(p: &Path) -> Result<String, SweepError> {
    std::fs::read_to_string(p).map_err(|source| SweepError::Io {
        path: p.display().to_string(),
        source,
    })
}

/// One shard's folder: its sweep.json and its rows.
fn read_shard(dir: &Path) -> Result<(SweepMeta, Vec<TrialRow>), SweepError> {
    let meta_path = dir.join("sweep.json");
    let meta: SweepMeta = serde_json::from_str(&read_to_string(&meta_path)?)
        .map_err(|e| SweepError::Merge(format!("{}: {e}", meta_path.display())))?;
    let csv_path = dir.join("trials.csv");
    let rows = table::read(
        &read_to_string(&csv_path)?,
        &meta.columns,
        &csv_path.display().to_string(),
    )?;
    let want: Vec<u64> = meta.range().collect();
    let got: Vec<u64> = rows.iter().map(|r| r.index).collect();
    if got != want {
        return Err(SweepError::Merge(format!(
            "{}: holds trials other than its shard's {:?}",
            csv_path.display(),
            meta.range()
        )));
    }
    Ok((meta, rows))
}

/// Reads shards' folders (any order) into the whole sweep: the same sweep (spec, base, seed,
/// trials), each shard of the same count once, all of them.
pub fn merge(dirs: &[PathBuf]) -> Result<(SweepMeta, Vec<TrialRow>), SweepError> {
    let mut shards = Vec::with_capacity(dirs.len());
    for d in dirs {
        shards.push((d, read_shard(d)?));
    }
    let Some((first_dir, (first, _))) = shards.first() else {
        return Err(SweepError::Merge("no shard folders given".to_owned()));
    };
    let whole = SweepMeta {
        shard: None,
        ..first.clone()
    };
    let count = first.shard.map_or(1, |s| s.count);
    if count > dirs.len() as u64 {
        return Err(SweepError::Merge(format!(
            "{} folders for {count} shards",
            dirs.len()
        )));
    }
    let mut seen = vec![false; count as usize];
    for (dir, (meta, _)) in &shards {
        let Some(s) = meta.shard else {
            return Err(SweepError::Merge(format!(
                "{}: not a shard (no --shard)",
                dir.display()
            )));
        };
        if (SweepMeta {
            shard: None,
            ..meta.clone()
        }) != whole
        {
            return Err(SweepError::Merge(format!(
                "{} and {} are not shards of the same sweep (spec, base, seed or trials differ)",
                first_dir.display(),
                dir.display()
            )));
        }
        if s.count != count || s.index >= seen.len() as u64 {
            return Err(SweepError::Merge(format!(
                "{}: shard {s}, others of {count}",
                dir.display()
            )));
        }
        if std::mem::replace(&mut seen[s.index as usize], true) {
            return Err(SweepError::Merge(format!(
                "{}: shard {s} given twice",
                dir.display()
            )));
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(SweepError::Merge(format!(
            "shard {missing}/{count} missing"
        )));
    }
    let mut rows: Vec<TrialRow> = shards.into_iter().flat_map(|(_, (_, r))| r).collect();
    rows.sort_by_key(|r| r.index);
    Ok((whole, rows))
}
