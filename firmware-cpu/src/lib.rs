//! 3-CPU spherical wrist agent (carries the hole part).
#![no_std]
#![forbid(unsafe_code)]

pub mod kinematics;
