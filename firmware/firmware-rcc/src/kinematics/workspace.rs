//! The safe set of the 3-RCC platform: workspace, stroke, joint limits, conditioning.
use super::{
    KinError, LegFrame, RccGeometry, RccJoints, inverse::inverse_with, inverse::jacobian_with,
};
use agent_core::conditioning::conditioned_at_least;
use fpu_sqrt::sqrtf;
use nalgebra::Vector3;

/// Ok iff p is in the safe set. Checks, in order: finite input (`NonFinite`); p_z > 0 and
/// ρ < rho_ratio·e (`OutsideWorkspace`); limb strokes (`StrokeLimit`); φ and q limits
/// (`JointLimit`); 1/cond(J_t) ≥ inv_cond_min (`Singular`).
pub fn check_workspace(g: &RccGeometry, p: &Vector3<f32>) -> Result<(), KinError> {
    check_workspace_with(g, &g.legs(), p)
}

/// [`check_workspace`] with the legs' unit vectors already at hand (`g.legs()`, which costs
/// three sin/cos: the control loop computes them once).
pub fn check_workspace_with(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> Result<(), KinError> {
    guarded_inverse(g, legs, p).map(|_| ())
}

/// The safe-set check, returning the joints it computed on the way (for [`inverse`](super::inverse)).
pub(super) fn guarded_inverse(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> Result<RccJoints, KinError> {
    if !p.iter().all(|v| v.is_finite()) {
        return Err(KinError::NonFinite);
    }
    let rho = sqrtf(p.x * p.x + p.y * p.y);
    if !(p.z > 0.0) || !(rho < g.rho_ratio * g.e()) {
        return Err(KinError::OutsideWorkspace);
    }
    let j = inverse_with(g, legs, p)?;
    for (leg, d) in (0u8..).zip(j.d.iter()) {
        if !super::in_stroke(g, *d) {
            return Err(KinError::StrokeLimit { leg });
        }
    }
    for (leg, (phi, q)) in (0u8..).zip(j.phi.iter().zip(j.q.iter())) {
        let phi_ok = *phi >= g.phi_limits.0 && *phi <= g.phi_limits.1;
        if !phi_ok || !(q.abs() <= g.q_max) {
            return Err(KinError::JointLimit { leg });
        }
    }
    let jt = jacobian_with(g, legs, p)?;
    if !conditioned_at_least(&jt, g.inv_cond_min) {
        return Err(KinError::Singular);
    }
    Ok(j)
}
