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
//! a 60° ball would touch the singularity; the reference cell keeps a 30° ball, where
//! det J_s/d³ stays ≥ 0.5 (see `kin_cpu_*` tests).
//!
//! Numerics: closed forms or fixed, bounded iterations; nothing panics; Euler angles only as the
//! user-facing set-point, the orientation error for control is an axis-angle vector.

mod conditioning;
mod direct;
mod error;
mod geometry;
mod inverse;
mod rotation;
mod workspace;

pub use conditioning::{inverse_condition, singular_values_3x3};
pub use direct::{NEWTON_MAX_ITER, forward, forward_candidates, forward_warm};
pub use error::KinError;
pub use geometry::CpuGeometry;
pub use inverse::{
    actuator_forces, euler_rate_map, inverse, inverse_any, jacobian, jacobian_euler, jacobian_det_ratio,
};
pub use rotation::{euler_from_rotation, orientation_error, rotation_angle, rotation_from_euler};
pub use workspace::{check_workspace, is_rotation};
