//! The safe set of the 3-RCC platform: workspace, stroke, joint limits, conditioning.
use super::{
    KinError, LegFrame, RccGeometry, RccJoints,
    inverse::{inverse_with, lengths_and_jacobian, lengths_positive, levers},
};
use agent_core::conditioning::conditioned_at_least;
use fpu_sqrt::sqrtf;
use libm::atan2f;
use nalgebra::{Matrix3, Vector3};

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
    screen(g, p)?;
    // p_z > 0 now: the limb lengths are positive, the `Singular` cannot happen (it is
    // `jacobian_with`'s if it did).
    let (d, jt) = lengths_and_jacobian(g, legs, p);
    if !lengths_positive(&d) {
        return Err(KinError::Singular);
    }
    limits(g, legs, p, &d, &jt)
}

/// [`check_workspace_with`] of a pose whose limb lengths `d` and J_t the caller computed at it
/// (the forward kinematics' last Newton step): the same decision, without computing them again.
pub(super) fn check_solved(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
    d: &Vector3<f32>,
    jt: &Matrix3<f32>,
) -> Result<(), KinError> {
    screen(g, p)?;
    limits(g, legs, p, d, jt)
}

/// The safe set's first checks, in order: finite p (`NonFinite`), p_z > 0 and ρ < ρ_max·e
/// (`OutsideWorkspace`), a finite e (`NonFinite`).
fn screen(g: &RccGeometry, p: &Vector3<f32>) -> Result<(), KinError> {
    if !p.iter().all(|v| v.is_finite()) {
        return Err(KinError::NonFinite);
    }
    let rho = sqrtf(p.x * p.x + p.y * p.y);
    if !(p.z > 0.0) || !(rho < g.rho_ratio * g.e()) {
        return Err(KinError::OutsideWorkspace);
    }
    if !g.e().is_finite() {
        return Err(KinError::NonFinite);
    }
    Ok(())
}

/// The limits at a screened pose with its limb lengths and J_t: every lever w_i > 0 (the
/// working-mode IK is defined; `OutsideWorkspace`), strokes (`StrokeLimit`), φ and q
/// (`JointLimit`), then 1/cond(J_t) (`Singular`). The levers are computed here, not returned
/// by [`screen`]: a `Result` of them was copied byte by byte.
fn limits(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
    d: &Vector3<f32>,
    jt: &Matrix3<f32>,
) -> Result<(), KinError> {
    let (w, q) = levers(g, legs, p);
    if w.iter().any(|wi| *wi <= 0.0) {
        return Err(KinError::OutsideWorkspace);
    }
    for (leg, di) in (0u8..).zip(d.iter()) {
        if !super::in_stroke(g, *di) {
            return Err(KinError::StrokeLimit { leg });
        }
    }
    for (leg, ((wi, qi), di)) in (0u8..).zip(w.iter().zip(q.iter()).zip(d.iter())) {
        if !phi_in_limits(g, p.z, *wi, *di) || !(qi.abs() <= g.q_max) {
            return Err(KinError::JointLimit { leg });
        }
    }
    if !conditioned_at_least(jt, g.inv_cond_min) {
        return Err(KinError::Singular);
    }
    Ok(())
}

/// The safe-set check, returning the joints it computed on the way (for [`inverse`](super::inverse)).
pub(super) fn guarded_inverse(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    p: &Vector3<f32>,
) -> Result<RccJoints, KinError> {
    check_workspace_with(g, legs, p)?;
    inverse_with(g, legs, p)
}

/// Margin of the trigonometry-free test \[rad\]: far above `atan2f`'s error (< 2 ulp) and the
/// test's own roundings (≈ 1e-6), far below any joint limit's meaning.
const PHI_MARGIN: f32 = 1.0e-4;

/// φ = atan2(p_z, w) within `g.phi_limits` (p_z > 0, w > 0, d = |(w, p_z)|): what
/// [`inverse`](super::inverse) decides with `atan2f`, which is only called within
/// [`PHI_MARGIN`] of a limit. Away from them sin φ = p_z/d and cos φ = w/d decide it:
/// sin φ ≥ φ_min + m gives φ ≥ asin(φ_min + m) ≥ φ_min + m, and cos φ ≥ π/2 − φ_max + m gives
/// π/2 − φ ≥ asin(cos φ) ≥ π/2 − φ_max + m (x ≤ asin x on [0, 1]).
fn phi_in_limits(g: &RccGeometry, pz: f32, w: f32, d: f32) -> bool {
    let (lo, hi) = g.phi_limits;
    let above_lo = pz >= d * (lo + PHI_MARGIN);
    let below_hi = w >= d * ((core::f32::consts::FRAC_PI_2 - hi) + PHI_MARGIN);
    if above_lo && below_hi {
        return true;
    }
    let phi = atan2f(pz, w);
    phi >= lo && phi <= hi
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use core::f32::consts::FRAC_PI_2;
    use std::vec::Vec;

    /// The trigonometry-free φ test decides as `atan2f` does, on a dense sweep of angles
    /// across both reference limits (where the fallback runs) and over the whole quadrant, and
    /// for limits at and beyond 0 and π/2 (where the bounds' signs flip).
    #[test]
    fn the_phi_test_decides_as_atan2_does() {
        let reference = RccGeometry::REFERENCE.phi_limits;
        let limit_sets = [
            reference,
            (0.0, FRAC_PI_2),
            (-0.3, 1.7),
            (0.7, 0.7),
            (
                f32::from_bits(FRAC_PI_2.to_bits() - 1),
                f32::from_bits(FRAC_PI_2.to_bits() + 1),
            ),
            (f32::NAN, 1.0),
            (0.2, f32::NAN),
        ];
        let mut g = RccGeometry::REFERENCE;
        let mut checked = 0;
        for limits in limit_sets {
            g.phi_limits = limits;
            let mut angles: Vec<f32> = (1..5_000).map(|k| k as f32 * 3.1413e-4).collect();
            for lim in [reference.0, reference.1, limits.0, limits.1] {
                // a few ulps apart, 2e-4 rad either side of the limit
                let step = 3.6e-7 * lim.abs().max(0.1);
                angles.extend((-600..600).map(|k| lim + k as f32 * step));
            }
            for a in angles
                .into_iter()
                .filter(|a| *a > 0.0 && *a < FRAC_PI_2 - 1.0e-4)
            {
                for d in [0.25f32, 0.3719, 0.5] {
                    let (pz, w) = (d * a.sin(), d * a.cos());
                    let dd = sqrtf(w * w + pz * pz);
                    let phi = atan2f(pz, w);
                    let want = phi >= limits.0 && phi <= limits.1;
                    assert_eq!(phi_in_limits(&g, pz, w, dd), want, "{limits:?} φ {phi}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 100_000);
    }
}
