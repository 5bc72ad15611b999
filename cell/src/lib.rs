//! The HIL cell: the plant and both agents in closed loop over a CAN bus, in lockstep on the
//! plant's integer clock.
//!
//! - [`lockstep`]: the tick loop (publish sensors, wait for both actuator commands with a
//!   deadline, integrate), independent of where the agents run.
//! - [`inprocess`]: both agents hosted in this process on the in-process bus.
//! - [`processes`]: plant and agents as separate processes on a SocketCAN interface.
//! - [`supervisor`]: the cell supervisor's sequence (scenario parameters, arm, start).
//! - [`timeline`], [`recorder`], [`verdict`]: what happened, and how it ended.
//! - [`candump`], [`csv`], [`mcap_out`], [`plots`], [`outputs`]: the files a run leaves behind.
//! - [`progress`]: the phase timeline while it runs.

pub mod candump;
pub mod csv;
pub mod digest;
pub mod error;
pub mod inprocess;
pub mod lockstep;
pub mod mcap_out;
pub mod outputs;
pub mod plant_model;
pub mod plots;
pub mod processes;
pub mod progress;
pub mod recorder;
pub mod scenario_bridge;
pub mod supervisor;
pub mod timeline;
pub mod verdict;

pub use error::CellError;
pub use lockstep::{RunOptions, RunResult, SilenceTrigger};
pub use verdict::Verdict;
