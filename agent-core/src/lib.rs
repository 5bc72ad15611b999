//! The shared, `no_std`, allocation-free agent core used by both machines' firmware: the board
//! traits (what the firmware needs from a board), the sans-IO tick interface, and — written once
//! for both agents — the control law, activation function, trajectories and supervision.
#![no_std]
#![forbid(unsafe_code)]

pub mod board;
pub mod config;
pub mod io;
pub mod tx;
pub mod units;

pub use io::{Agent, MAX_TX_FRAMES, TickInput, TickOutput};
