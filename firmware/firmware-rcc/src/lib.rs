//! 3-RCC translational platform agent (carries the peg).
#![no_std]
#![forbid(unsafe_code)]

pub mod agent;
pub mod config;
pub mod kinematics;

pub use agent::RccAgent;
pub use config::RccConfig;
