//! Monte Carlo sweeps (`cell sweep`): many trials of one cell, each a scenario drawn from a
//! spec.
//!
//! - [`spec`]: the spec file (a base scenario and distributions of its keys, by dotted path:
//!   [`tree`]; distributions: [`dist`]; derived keys: [`expr`]).
//! - [`rng`]: each trial's random streams, from (seed, index, quantity) — reproducible on
//!   their own, whatever the thread or shard; [`trial`]: one trial's draws and scenario.
//! - [`whitney`]: the quasi-static peg-in-hole boundaries.

pub mod dist;
pub mod error;
pub mod expr;
pub mod rng;
pub mod spec;
pub mod tree;
pub mod trial;
pub mod whitney;

pub use error::SweepError;
pub use spec::SweepSpec;
pub use trial::Trial;
