//! The shared, `no_std`, allocation-free agent core used by both machines' firmware: the board
//! traits (what the firmware needs from a board), the sans-IO tick interface, and — written once
//! for both agents — the agent loop ([`agent_loop::AgentLoop`], generic over a [`machine::Machine`]
//! and its [`machine::Planner`]), the control law, activation function, trajectories, velocity
//! estimation, watchdogs, the mode machine and the supervision.
#![no_std]
#![forbid(unsafe_code)]

pub mod activation;
pub mod agent_loop;
pub mod board;
pub mod conditioning;
pub mod config;
pub mod filter;
pub mod friction;
pub mod inbox;
pub mod io;
pub mod law;
pub mod machine;
pub mod mode;
pub mod supervision;
pub mod trajectory;
pub mod trig;
pub mod tx;
pub mod units;
pub mod watchdog;

pub use agent_loop::AgentLoop;
pub use io::{Agent, MAX_TX_FRAMES, TickInput, TickOutput};
pub use machine::{Machine, Plan, PlanContext, Planner};

/// `x` limited to \[lo, hi\] without `f32::clamp`'s panic on bounds that are NaN or reversed
/// (with such bounds the result is still one of the inputs, and the callers validate bounds).
/// A NaN `x` gives `lo` when `lo` is a number.
pub fn clampf(x: f32, lo: f32, hi: f32) -> f32 {
    x.max(lo).min(hi)
}
