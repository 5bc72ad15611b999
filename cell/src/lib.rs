//! The HIL cell: the plant ([`host_plant`]) and both agents in closed loop over a CAN bus, in
//! lockstep on the plant's integer clock, set up from a scenario file.
//!
//! - [`scenario`]: the scenario file (TOML) and its validation; [`scenario_bridge`]: from the
//!   scenario to the plant's parameters, the agents' configuration and the bus's
//!   `ScenarioParams` frame.
//! - [`lockstep`]: the tick loop (publish sensors, wait for both actuator commands with a
//!   deadline, integrate), independent of where the agents run; [`plant_model`]: the plant as
//!   the loop drives it.
//! - [`inprocess`]: both agents hosted in this process on the in-process bus.
//! - [`processes`]: plant and agents as separate processes on a SocketCAN interface.
//! - [`supervisor`]: the cell supervisor's sequence (scenario parameters, arm, start).
//! - [`timeline`], [`recorder`], [`verdict`], [`digest`]: what happened, and how it ended.
//! - [`outputs`]: the files a run leaves behind (figures, candump log, CSV, MCAP, summary).
//! - [`agent_trace`]: each agent's inputs and outputs of a run, for the firmware replay on an
//!   emulated Cortex-M4F.
//! - [`progress`]: the phase timeline while it runs.
//! - [`sweep`]: Monte Carlo sweeps of many trials, judged by the plant's truth (`cell sweep`).
#![forbid(unsafe_code)]

pub mod agent_trace;
pub mod digest;
pub mod drive_watchdog;
pub mod error;
pub mod inprocess;
pub mod lockstep;
pub mod outputs;
pub mod plant_model;
pub mod processes;
pub mod progress;
pub mod recorder;
pub mod scenario;
pub mod scenario_bridge;
pub mod supervisor;
pub mod sweep;
pub mod timeline;
pub mod verdict;

pub use error::CellError;
pub use lockstep::{RunOptions, RunResult, SilenceTrigger};
pub use scenario::{Scenario, ScenarioError};
pub use verdict::Verdict;
