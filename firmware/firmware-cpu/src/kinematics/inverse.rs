//! Closed-form inverse kinematics, Jacobians and torque map of the 3-CPU wrist.
use super::rotation::EulerTrig;
use super::{CpuGeometry, KinError, workspace::check_workspace, workspace::is_rotation};
use nalgebra::{Matrix3, Vector3};

fn finite(m: &Matrix3<f32>) -> bool {
    m.iter().all(|v| v.is_finite())
}

/// a_i = c + d·e_iᵀ R b_i = c − d·[R₁₂, R₂₃, R₃₁] for any rotation R (no workspace limits; for
/// designers' queries and the guard itself; the control path uses [`inverse`]).
/// The OCR's sign of the first term of a₃ is wrong; a₃ = c + d (cα sβ cγ − sα sγ).
pub fn inverse_any(g: &CpuGeometry, r: &Matrix3<f32>) -> Result<[f32; 3], KinError> {
    if !finite(r) || !g.c.is_finite() || !g.d.is_finite() {
        return Err(KinError::NonFinite);
    }
    if !is_rotation(r) {
        return Err(KinError::NotARotation);
    }
    Ok([g.c - g.d * r.m12, g.c - g.d * r.m23, g.c - g.d * r.m31])
}

/// Slides a_i (m) for an orientation inside the safe set.
pub fn inverse(g: &CpuGeometry, r: &Matrix3<f32>) -> Result<[f32; 3], KinError> {
    check_workspace(g, r)?;
    inverse_any(g, r)
}

/// J_s with ȧ = J_s ω, ω the angular velocity in the fixed frame (m/rad);
/// row i = d·(R b_i × e_i)ᵀ. Pure arithmetic: finite for finite R.
pub fn jacobian(g: &CpuGeometry, r: &Matrix3<f32>) -> Matrix3<f32> {
    let d = g.d;
    // R b_1 = −v, R b_2 = −w, R b_3 = −u (columns of R).
    let (u, v, w) = (r.column(0), r.column(1), r.column(2));
    let row = |rb: Vector3<f32>, i: usize| {
        let e = match i {
            0 => Vector3::x(),
            1 => Vector3::y(),
            _ => Vector3::z(),
        };
        (rb.cross(&e) * d).transpose()
    };
    Matrix3::from_rows(&[
        row(-v.into_owned(), 0),
        row(-w.into_owned(), 1),
        row(-u.into_owned(), 2),
    ])
}

/// det J_s / d³ = R₁₁R₂₂R₃₃ − R₁₃R₂₁R₃₂ (1 at home, 0 at a 90° turn about an axis).
pub fn jacobian_det_ratio(r: &Matrix3<f32>) -> f32 {
    r.m11 * r.m22 * r.m33 - r.m13 * r.m21 * r.m32
}

/// T(α, β) with ω = T [α̇, β̇, γ̇]ᵀ for R = R_x(α) R_y(β) R_z(γ).
pub fn euler_rate_map(e: &Vector3<f32>) -> Matrix3<f32> {
    rate_map(&EulerTrig::of(e))
}

fn rate_map(t: &EulerTrig) -> Matrix3<f32> {
    let EulerTrig { sa, ca, sb, cb, .. } = *t;
    Matrix3::new(1.0, 0.0, sb, 0.0, ca, -sa * cb, 0.0, sa, ca * cb)
}

/// J_s·T: ȧ = (J_s T) [α̇, β̇, γ̇]ᵀ, at the orientation given by Euler angles e (rad).
pub fn jacobian_euler(g: &CpuGeometry, e: &Vector3<f32>) -> Matrix3<f32> {
    let t = EulerTrig::of(e);
    jacobian_euler_at(g, &t.rotation(), &t)
}

/// [`jacobian_euler`] with the rotation and the angles' sines and cosines at hand (the same
/// bits, without computing them again).
pub(crate) fn jacobian_euler_at(g: &CpuGeometry, r: &Matrix3<f32>, t: &EulerTrig) -> Matrix3<f32> {
    jacobian(g, r) * rate_map(t)
}

/// Actuator (slide) forces f_a = J_s⁻ᵀ τ balancing the torque τ about P (N·m, fixed frame),
/// i.e. τ = J_sᵀ f_a. Refused (`Singular`) where det J_s / d³ is below the floor.
pub fn actuator_forces(
    g: &CpuGeometry,
    r: &Matrix3<f32>,
    tau: &Vector3<f32>,
) -> Result<Vector3<f32>, KinError> {
    if !tau.iter().all(|v| v.is_finite()) {
        return Err(KinError::NonFinite);
    }
    inverse_any(g, r)?;
    if !(jacobian_det_ratio(r) >= g.det_min) {
        return Err(KinError::Singular);
    }
    let inv = jacobian(g, r)
        .transpose()
        .try_inverse()
        .ok_or(KinError::Singular)?;
    let fa = inv * tau;
    if fa.iter().all(|v| v.is_finite()) {
        Ok(fa)
    } else {
        Err(KinError::Singular)
    }
}
