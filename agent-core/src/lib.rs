//! The shared, `no_std`, allocation-free agent core used by both machines' firmware: the board
//! traits (what the firmware needs from a board), and — written once for both agents — the control
//! law, activation function, trajectories and supervision.
#![no_std]
#![forbid(unsafe_code)]

pub mod board;
