//! Closed-form inverse kinematics, Jacobian J_t and force map of the 3-RCC platform.
use super::{KinError, LegFrame, RccGeometry, inverse_condition, workspace::guarded_inverse};
use fpu_sqrt::sqrtf;
use libm::atan2f;
use nalgebra::{Matrix3, Vector3};

/// Joint coordinates of the three legs (index 0 = leg at θ0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RccJoints {
    /// Actuated limb lengths d_i (m).
    pub d: [f32; 3],
    /// R-joint angles φ_i (limb elevation above the base plane, rad).
    pub phi: [f32; 3],
    /// Passive platform slides q_i along t_i (m).
    pub q: [f32; 3],
}

fn finite3(p: &Vector3<f32>) -> bool {
    p.iter().all(|v| v.is_finite())
}

/// Per-leg horizontal lever w_i = e − s_i (> 0 in the working mode) and q_i.
pub(super) fn levers(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> ([f32; 3], [f32; 3]) {
    let e = g.e();
    let mut w = [0.0; 3];
    let mut q = [0.0; 3];
    for ((wi, qi), l) in w.iter_mut().zip(q.iter_mut()).zip(legs.iter()) {
        *wi = e - (p.x * l.r.x + p.y * l.r.y);
        *qi = p.x * l.t.x + p.y * l.t.y;
    }
    (w, q)
}

/// Limb lengths d(p) and J_t(p) for any p (both limb branches; no working-mode or limit checks):
/// the inner step of Newton, whose iterates may stray. J_t's rows divide by d_i: they mean
/// something only where every d_i > 0, which the caller checks ([`lengths_positive`]). Returned
/// bare, not as an `Option`: its copies were a byte-wise `memcpy` each.
pub(super) fn lengths_and_jacobian(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> (Vector3<f32>, Matrix3<f32>) {
    let (w, _) = levers(g, legs, p);
    let mut d = Vector3::zeros();
    let mut rows = [nalgebra::RowVector3::zeros(); 3];
    for ((di, row), (wi, l)) in d
        .iter_mut()
        .zip(rows.iter_mut())
        .zip(w.iter().zip(legs.iter()))
    {
        *di = sqrtf(wi * wi + p.z * p.z);
        // u_i = (p + b r_i − a r_i + slide)/d_i = [−w_i r_i + p_z z]/d_i
        *row = nalgebra::RowVector3::new(-wi * l.r.x / *di, -wi * l.r.y / *di, p.z / *di);
    }
    (d, Matrix3::from_rows(&rows))
}

/// Every limb length positive (false for NaN): J_t from [`lengths_and_jacobian`] is defined.
pub(super) fn lengths_positive(d: &Vector3<f32>) -> bool {
    d.iter().all(|di| *di > 0.0)
}

/// Closed-form IK wherever the working-mode formulas are defined (p finite, p_z > 0, every limb
/// leaning inward), without the stroke/joint/conditioning limits. For designers' queries and
/// the guard itself; the control path uses [`inverse`].
pub fn inverse_any(g: &RccGeometry, p: &Vector3<f32>) -> Result<RccJoints, KinError> {
    inverse_with(g, &g.legs(), p)
}

pub(super) fn inverse_with(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> Result<RccJoints, KinError> {
    if !finite3(p) || !g.e().is_finite() {
        return Err(KinError::NonFinite);
    }
    let (w, q) = levers(g, legs, p);
    if p.z <= 0.0 || w.iter().any(|wi| *wi <= 0.0) {
        return Err(KinError::OutsideWorkspace);
    }
    let mut d = [0.0; 3];
    let mut phi = [0.0; 3];
    for ((di, fi), wi) in d.iter_mut().zip(phi.iter_mut()).zip(w.iter()) {
        *di = sqrtf(wi * wi + p.z * p.z);
        *fi = atan2f(p.z, *wi);
    }
    Ok(RccJoints { d, phi, q })
}

/// Inverse kinematics inside the safe set: limb lengths, R-joint angles, passive slides.
pub fn inverse(g: &RccGeometry, p: &Vector3<f32>) -> Result<RccJoints, KinError> {
    guarded_inverse(g, &g.legs(), p)
}

/// J_t at p (rows are the limb unit vectors u_i, ḋ = J_t ṗ), wherever the working-mode IK is
/// defined (see [`inverse_any`]); no conditioning check (use [`inverse_condition`]).
pub fn jacobian(g: &RccGeometry, p: &Vector3<f32>) -> Result<Matrix3<f32>, KinError> {
    jacobian_with(g, &g.legs(), p)
}

/// [`jacobian`] with the legs' unit vectors already at hand (`g.legs()`).
pub fn jacobian_with(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> Result<Matrix3<f32>, KinError> {
    if !finite3(p) || !g.e().is_finite() {
        return Err(KinError::NonFinite);
    }
    let (w, _) = levers(g, legs, p);
    if !(p.z > 0.0) || !w.iter().all(|wi| *wi > 0.0) {
        return Err(KinError::OutsideWorkspace);
    }
    let (d, j) = lengths_and_jacobian(g, legs, p);
    if lengths_positive(&d) {
        Ok(j)
    } else {
        Err(KinError::Singular)
    }
}

/// det J_t at p (sign depends on the leg order; positive for the reference order).
pub fn jacobian_det(g: &RccGeometry, p: &Vector3<f32>) -> Result<f32, KinError> {
    Ok(jacobian(g, p)?.determinant())
}

/// Actuator (limb) forces f_a = J_t⁻ᵀ F balancing the platform force F (N, base frame),
/// i.e. F = J_tᵀ f_a. Refused where J_t is worse conditioned than the geometry's floor.
pub fn actuator_forces(
    g: &RccGeometry,
    p: &Vector3<f32>,
    f: &Vector3<f32>,
) -> Result<Vector3<f32>, KinError> {
    if !finite3(f) {
        return Err(KinError::NonFinite);
    }
    let j = jacobian(g, p)?;
    if !(inverse_condition(&j) >= g.inv_cond_min) {
        return Err(KinError::Singular);
    }
    let jt_inv = j.transpose().try_inverse().ok_or(KinError::Singular)?;
    let fa = jt_inv * f;
    if finite3(&fa) {
        Ok(fa)
    } else {
        Err(KinError::Singular)
    }
}
