//! Errors of a sweep: a spec that does not load (the error names the key), a trial whose
//! scenario is invalid or whose run failed, shards that do not merge, outputs not written.

use crate::error::CellError;

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    /// TOML syntax error in a spec.
    #[error("{path}: {message}")]
    Toml { path: String, message: String },
    /// A key of the spec is missing, unknown or has a bad value (the key is named).
    #[error("{key}: {message}")]
    Key { key: String, message: String },
    /// A trial's scenario is invalid, or one of its draws failed.
    #[error("trial {index}: {message}")]
    Trial { index: u64, message: String },
    /// A trial's run stopped before a verdict.
    #[error("trial {index}: {source}")]
    Run { index: u64, source: CellError },
    /// Command-line values out of range (`--trials 0`, `--shard 3/2`, `--show` past the end).
    #[error("{0}")]
    Usage(String),
    /// Shard directories that do not make one sweep.
    #[error("merge: {0}")]
    Merge(String),
    /// An output file could not be written.
    #[error("writing {path}: {message}")]
    Output { path: String, message: String },
    /// A trial's own run files (`--keep-runs`) could not be written (the file is named).
    #[error("writing {0}")]
    RunFiles(#[from] crate::outputs::OutputError),
}

impl SweepError {
    /// A bad value at `key`.
    pub fn key(key: impl Into<String>, message: impl std::fmt::Display) -> Self {
        SweepError::Key {
            key: key.into(),
            message: message.to_string(),
        }
    }
}
