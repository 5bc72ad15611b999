//! 3-RCC translational platform agent (carries the peg).
#![no_std]
#![forbid(unsafe_code)]

pub mod kinematics;
