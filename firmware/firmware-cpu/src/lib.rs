//! 3-CPU spherical wrist agent (carries the hole part).
#![no_std]
#![forbid(unsafe_code)]

pub mod agent;
pub mod config;
pub mod kinematics;

pub use agent::CpuAgent;
pub use config::CpuConfig;
