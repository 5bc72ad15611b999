//! Monte Carlo sweeps (`cell sweep`): many trials of one cell, each a scenario drawn from a
//! spec, judged by the plant's truth, summarised against Whitney's peg-in-hole boundaries.
//!
//! - [`spec`]: the spec file (a base scenario and distributions of its keys, by dotted path:
//!   [`tree`]; distributions: [`dist`]; derived keys: [`expr`]).
//! - [`rng`]: each trial's random streams, from (seed, index, quantity) — reproducible on
//!   their own, whatever the thread or shard; [`trial`]: one trial's draws and scenario.
//! - [`run`]: the trials on all cores; [`judge`]: the outcome from the plant's truth;
//!   [`row`]: one trial's row.
//! - [`table`] (trials.csv), [`summary`] (summary.json, Wilson intervals), [`figures`],
//!   [`whitney`] (the boundaries drawn), [`output`] (the folder, and merging shards:
//!   [`shard`]).

pub mod dist;
pub mod error;
pub mod expr;
pub mod figures;
pub mod judge;
pub mod output;
pub mod rng;
pub mod row;
pub mod run;
pub mod shard;
pub mod spec;
pub mod summary;
pub mod table;
pub mod tree;
pub mod trial;
pub mod whitney;

pub use error::SweepError;
pub use output::SweepMeta;
pub use row::TrialRow;
pub use shard::Shard;
pub use spec::SweepSpec;
pub use trial::Trial;
