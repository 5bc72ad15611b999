//! Kinematics of the 3-RCC translational platform (shared/spec/mechanics.md §1), f32, no_std.
//!
//! Frames: base frame O-xyz at the centre of the base triangle, z normal to the base; the platform
//! only translates, `p` is its centre in the base frame (m). Legs i = 1..3 sit at
//! θ_i = θ0 + (i−1)·120°, r_i = [cos θ_i, sin θ_i, 0], t_i = z × r_i, e = a − b.
//!
//! The safe set (see [`check_workspace`]): finite p, p_z > 0, ρ = |(p_x, p_y)| < ρ_max·e (which
//! keeps every limb leaning inward: the working mode), limb lengths inside the stroke, R-joint angles
//! and passive slides inside their limits, and the inverse condition number of J_t above a floor.
//! Leaving it is a typed [`KinError`], never a NaN.
//!
//! Numerics: every function is closed form or a fixed, bounded number of iterations; nothing
//! panics (nalgebra's `try_inverse` returns `Option`, all indexing is on fixed-size arrays with
//! constant indices or iterators).
//!
//! Measured f32 accuracy against an independent f64 reference over the whole safe workspace of the
//! reference cell (7412 grid points plus 2000 random, `kin_rcc_roundtrip`): IK limb lengths
//! 8.8e-8 m; robust DK (bisection + Newton) 2.8e-7 m; warm Newton from a 5 mm guess 1.8e-7 m
//! (goal: 1 µm). J_t vs central differences: 2.8e-7; 1/cond(J_t) 2e-7. The safe set's worst
//! 1/cond(J_t) is 0.197 (cond 5.1), so the floor 0.05 only bites for other geometries.
//!
//! Host timings (criterion, `benches/kinematics.rs`, x86-64 release): inverse (with the guard)
//! 0.62 µs, jacobian 0.08 µs, inverse_condition 0.37 µs, forward_warm 0.97 µs, forward 1.97 µs.
//! sin/cos come from `agent_core::trig` (libm's sinf/cosf compute in f64: soft float on the M4F).

// Guards are written `!(x <= limit)` on purpose: a NaN fails them and becomes a typed error.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod direct;
mod error;
mod geometry;
mod inverse;
mod workspace;

// The conditioning measure is plain 3×3 linear algebra, shared by both machines (agent-core).
pub use agent_core::conditioning::{inverse_condition, singular_values_3x3};
pub use direct::{
    DirectSolution, NEWTON_MAX_ITER, forward, forward_any, forward_solution, forward_warm,
    forward_warm_solution, forward_warm_with,
};
pub use error::KinError;
pub use geometry::{LegFrame, RccGeometry};
pub use inverse::{
    RccJoints, actuator_forces, inverse, inverse_any, jacobian, jacobian_det, jacobian_with,
};
pub use workspace::{check_workspace, check_workspace_with};

/// How far a limb length may read outside the stroke before it is `StrokeLimit` \[m\]: one
/// count of the reference encoder (5 mm lead, 2^14 counts/rev = 0.305 µm). The encoder's count 0
/// is the stroke start, 0.25 m, which reads 0.24999999 in f32: without the tolerance the machine
/// at its stroke start would be outside its stroke.
pub const STROKE_TOLERANCE_M: f32 = 5.0e-3 / 16384.0;

/// Whether limb length `d` is inside `g`'s stroke, within [`STROKE_TOLERANCE_M`] (false for NaN).
pub(crate) fn in_stroke(g: &RccGeometry, d: f32) -> bool {
    d >= g.stroke.0 - STROKE_TOLERANCE_M && d <= g.stroke.1 + STROKE_TOLERANCE_M
}
