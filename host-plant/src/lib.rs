//! The plant simulator (f64, std): both machines' dynamics, the ball-screw drives, the peg-in-hole
//! contact, the scenario files.
#![forbid(unsafe_code)]

pub mod cell;
