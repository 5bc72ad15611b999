//! The shared, `no_std`, allocation-free agent core used by both machines' firmware: the board
//! traits (what the firmware needs from a board), the sans-IO tick interface, and — written once
//! for both agents — the control law, activation function, trajectories, velocity estimation,
//! watchdogs and supervision.
#![no_std]
#![forbid(unsafe_code)]

pub mod activation;
pub mod board;
pub mod conditioning;
pub mod config;
pub mod filter;
pub mod friction;
pub mod inbox;
pub mod io;
pub mod law;
pub mod shell;
pub mod supervisor;
pub mod trajectory;
pub mod trig;
pub mod tx;
pub mod units;
pub mod watchdog;

pub use io::{Agent, MAX_TX_FRAMES, TickInput, TickOutput};

/// `x` limited to \[lo, hi\] without `f32::clamp`'s panic on bounds that are NaN or reversed
/// (with such bounds the result is still one of the inputs, and the callers validate bounds).
/// A NaN `x` gives `lo` when `lo` is a number.
pub fn clampf(x: f32, lo: f32, hi: f32) -> f32 {
    x.max(lo).min(hi)
}
