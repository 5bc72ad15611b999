//! Rotation matrices, the paper's Euler angles (R = R_x(α) R_y(β) R_z(γ)) and axis-angle errors.
// agent-core's f32 sin/cos: libm's sinf/cosf compute in f64 (soft float on the M4F).
use agent_core::trig::sin_cos;
use fpu_sqrt::sqrtf;
use libm::atan2f;
use nalgebra::{Matrix3, Vector3};

/// R = R_x(α) R_y(β) R_z(γ) from e = [α, β, γ] (rad).
pub fn rotation_from_euler(e: &Vector3<f32>) -> Matrix3<f32> {
    EulerTrig::of(e).rotation()
}

/// The sines and cosines of a set of Euler angles, computed once for everything built from them
/// (the rotation, the rate map): the same bits as computing them for each.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EulerTrig {
    pub(crate) sa: f32,
    pub(crate) ca: f32,
    pub(crate) sb: f32,
    pub(crate) cb: f32,
    sg: f32,
    cg: f32,
}

impl EulerTrig {
    pub(crate) fn of(e: &Vector3<f32>) -> Self {
        let (sa, ca) = sin_cos(e.x);
        let (sb, cb) = sin_cos(e.y);
        let (sg, cg) = sin_cos(e.z);
        Self {
            sa,
            ca,
            sb,
            cb,
            sg,
            cg,
        }
    }

    /// R = R_x(α) R_y(β) R_z(γ).
    pub(crate) fn rotation(&self) -> Matrix3<f32> {
        let Self {
            sa,
            ca,
            sb,
            cb,
            sg,
            cg,
        } = *self;
        Matrix3::new(
            cb * cg,
            -cb * sg,
            sb,
            ca * sg + sa * sb * cg,
            ca * cg - sa * sb * sg,
            -sa * cb,
            sa * sg - ca * sb * cg,
            sa * cg + ca * sb * sg,
            ca * cb,
        )
    }
}

/// [α, β, γ] (rad) with β ∈ [−90°, 90°]; at β = ±90° (gimbal lock) γ is set to 0. Never NaN for
/// finite input (atan2 only).
pub fn euler_from_rotation(r: &Matrix3<f32>) -> Vector3<f32> {
    let cb = sqrtf(r.m11 * r.m11 + r.m12 * r.m12);
    let beta = atan2f(r.m13, cb);
    if cb > 1.0e-6 {
        Vector3::new(atan2f(-r.m23, r.m33), beta, atan2f(-r.m12, r.m11))
    } else {
        // R = R_x(α ± γ) ...: put everything into α.
        Vector3::new(atan2f(r.m32, r.m22), beta, 0.0)
    }
}

/// Unit quaternion (w, x, y, z) with w ≥ 0 of a rotation matrix (Shepperd's method: divides by
/// the largest of the four candidates, so it is well conditioned everywhere).
fn quaternion(r: &Matrix3<f32>) -> (f32, f32, f32, f32) {
    let tr = r.m11 + r.m22 + r.m33;
    let (w, x, y, z) = if tr >= r.m11 && tr >= r.m22 && tr >= r.m33 {
        let s = 2.0 * sqrtf(agent_core::maxf(1.0 + tr, 0.0));
        (
            0.25 * s,
            (r.m32 - r.m23) / s,
            (r.m13 - r.m31) / s,
            (r.m21 - r.m12) / s,
        )
    } else if r.m11 >= r.m22 && r.m11 >= r.m33 {
        let s = 2.0 * sqrtf(agent_core::maxf(1.0 + r.m11 - r.m22 - r.m33, 0.0));
        (
            (r.m32 - r.m23) / s,
            0.25 * s,
            (r.m12 + r.m21) / s,
            (r.m13 + r.m31) / s,
        )
    } else if r.m22 >= r.m33 {
        let s = 2.0 * sqrtf(agent_core::maxf(1.0 + r.m22 - r.m11 - r.m33, 0.0));
        (
            (r.m13 - r.m31) / s,
            (r.m12 + r.m21) / s,
            0.25 * s,
            (r.m23 + r.m32) / s,
        )
    } else {
        let s = 2.0 * sqrtf(agent_core::maxf(1.0 + r.m33 - r.m11 - r.m22, 0.0));
        (
            (r.m21 - r.m12) / s,
            (r.m13 + r.m31) / s,
            (r.m23 + r.m32) / s,
            0.25 * s,
        )
    };
    if w < 0.0 {
        (-w, -x, -y, -z)
    } else {
        (w, x, y, z)
    }
}

/// Axis-angle vector θ·n (rad) of a rotation matrix, θ ∈ [0, π]. Uses atan2, so no acos
/// domain problems near 0 or π.
fn axis_angle(r: &Matrix3<f32>) -> Vector3<f32> {
    let (w, x, y, z) = quaternion(r);
    let vn = sqrtf(x * x + y * y + z * z);
    if !(vn > 0.0) {
        return Vector3::zeros();
    }
    let theta = 2.0 * atan2f(vn, w);
    Vector3::new(x, y, z) * (theta / vn)
}

/// Orientation error for control: the axis-angle vector of R R_dᵀ, in the fixed frame
/// (rad). Rotating R_d by this vector gives R. Zero iff R = R_d; finite for finite rotations.
pub fn orientation_error(r: &Matrix3<f32>, r_d: &Matrix3<f32>) -> Vector3<f32> {
    axis_angle(&(r * r_d.transpose()))
}

/// Rotation angle of R from home (rad, [0, π]).
pub fn rotation_angle(r: &Matrix3<f32>) -> f32 {
    agent_core::norm(&axis_angle(r))
}
