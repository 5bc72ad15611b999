//! 3-CPU spherical wrist agent (carries the hole part): the machine the shared agent loop runs
//! ([`agent::CpuMachine`]: kinematics, planners, cooperation frames) and its configuration.
#![no_std]
#![forbid(unsafe_code)]

pub mod agent;
pub mod config;
pub mod kinematics;
pub mod plan;

pub use agent::{CpuAgent, CpuMachine};
pub use config::CpuAgentConfig;
