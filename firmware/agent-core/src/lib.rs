//! The shared, `no_std`, allocation-free agent core used by both machines' firmware: the board
//! traits (what the firmware needs from a board) and the HIL board's reading of the plant's sensor
//! frames, the sans-IO tick interface, and — written once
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
pub mod hil_sensor;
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
pub use io::{Agent, CanState, MAX_SAMPLES, MAX_TX_FRAMES, SampleStamp, TickInput, TickOutput};
pub use machine::{Machine, Plan, PlanContext, Planner};

/// |v|, as nalgebra's `norm` computes it (the same bits) but with the FPU's square root on the
/// M4F ([`fpu_sqrt`]): nalgebra's goes through libm's software routine.
#[inline]
pub fn norm(v: &nalgebra::Vector3<f32>) -> f32 {
    fpu_sqrt::norm3(v.x, v.y, v.z)
}

/// v/|v|, or `None` when |v| ≤ `min_norm`: nalgebra's `try_normalize`, bit for bit (a NaN
/// vector gives NaNs, as there), with the FPU's square root.
#[inline]
pub fn try_normalize(v: &nalgebra::Vector3<f32>, min_norm: f32) -> Option<nalgebra::Vector3<f32>> {
    let n = norm(v);
    if n <= min_norm {
        None
    } else {
        Some(v.unscale(n))
    }
}

/// `x` limited to \[lo, hi\] without `f32::clamp`'s panic on bounds that are NaN or reversed
/// (with such bounds the result is still one of the inputs, and the callers validate bounds).
/// A NaN `x` gives `lo` when `lo` is a number.
#[inline]
pub fn clampf(x: f32, lo: f32, hi: f32) -> f32 {
    minf(maxf(x, lo), hi)
}

/// `x.max(y)` as the M4F computes it — the C library's `fmaxf` (compiler-builtins: `y` if `x`
/// is NaN or below `y`, else `x`) — but inline: the M4F's FPU has no max instruction, so
/// `f32::max` is a library call there. Written out, the host computes the same bits.
#[inline(always)]
pub fn maxf(x: f32, y: f32) -> f32 {
    if x.is_nan() || x < y { y } else { x }
}

/// `x.min(y)` as the M4F's `fminf` computes it (`x` if `y` is NaN or `x` is below `y`, else
/// `y`), inline; see [`maxf`].
#[inline(always)]
pub fn minf(x: f32, y: f32) -> f32 {
    if y.is_nan() || x < y { x } else { y }
}
