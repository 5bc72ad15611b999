//! Kinematics of the 3-CPU spherical wrist (shared/spec/mechanics.md §2), f32, no_std.
//!
//! Frames: fixed frame P-xyz with the C-joint axes e_1 = x, e_2 = y, e_3 = z meeting at the
//! centre of rotation P; platform frame P-uvw. Orientation R = R_x(α) R_y(β) R_z(γ) (rad).
//! Leg i: slide a_i (m) along e_i, U joint at B_i = d·R·b_i with b_1 = −v, b_2 = −w, b_3 = −u.
//!
//! The safe set (see [`check_workspace`]): finite, orthonormal R, rotation angle from home within
//! the ball (30° in the reference cell), det J_s / d³ above a floor, slides inside their stroke.
//! Leaving it is a typed [`KinError`], never a NaN.
//!
//! The spec's 60° note: the nearest singular orientation is a 60° rotation about (1,1,1)/√3, so
//! a 60° ball would touch the singularity. The reference cell keeps a 30° ball, where
//! det J_s/d³ ≥ 0.719 (measured over a grid of the ball in `kin_cpu_vectors`; an Euler box of
//! ±30° would go down to 0.14); the floor det_min = 0.3 only bites for wider balls.
//!
//! Measured f32 accuracy against an independent f64 reference over the 30° ball (6157 grid
//! orientations plus 2000 random, `kin_cpu_roundtrip`): IK 1.6e-8 m; closed-form DK + Newton
//! 1.9e-5°; warm Newton from a 2° guess 2.7e-5° (goal: 0.001°). J_s vs central differences:
//! 7.4e-9 m/rad.
//!
//! Host timings (criterion, `benches/kinematics.rs`, x86-64 release): inverse (with the guard)
//! 0.11 µs, jacobian 6 ns, forward_warm 0.43 µs, forward (closed form + Newton) 0.57 µs,
//! orientation_error 57 ns. sin/cos come from `agent_core::trig` (libm's sinf/cosf compute in
//! f64: soft float on the M4F).
//!
//! Numerics: closed forms or fixed, bounded iterations; nothing panics; Euler angles only as the
//! user-facing set-point, the orientation error for control is an axis-angle vector.

// Guards are written `!(x <= limit)` on purpose: a NaN fails them and becomes a typed error.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod direct;
pub(crate) use direct::forward_warm_from;
pub(crate) use rotation::EulerTrig;
mod error;
mod geometry;
mod inverse;
mod rotation;
mod workspace;

// The conditioning measure is plain 3×3 linear algebra, shared by both machines (agent-core).
pub use agent_core::conditioning::{inverse_condition, singular_values_3x3};
pub use direct::{NEWTON_MAX_ITER, forward, forward_any, forward_candidates, forward_warm};
pub use error::KinError;
pub use geometry::CpuGeometry;
pub use inverse::{
    actuator_forces, euler_rate_map, inverse, inverse_any, jacobian, jacobian_det_ratio,
    jacobian_euler,
};
pub use rotation::{euler_from_rotation, orientation_error, rotation_angle, rotation_from_euler};
pub use workspace::{check_workspace, is_rotation};
