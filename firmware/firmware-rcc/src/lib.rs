//! 3-RCC translational platform agent (carries the peg): the machine the shared agent loop runs
//! ([`agent::RccMachine`]: kinematics, task frame, planners, cooperation frames) and its
//! configuration.
#![no_std]
#![forbid(unsafe_code)]

pub mod agent;
pub mod config;
pub mod kinematics;
pub mod plan;
pub mod task_frame;

pub use agent::{RccAgent, RccMachine, RccPose};
pub use config::RccAgentConfig;
pub use plan::{RccStage, SearchStep};
pub use task_frame::TaskFrame;
