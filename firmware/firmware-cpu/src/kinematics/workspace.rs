//! The safe set of the 3-CPU wrist: rotation ball, singularity floor, slide stroke.
use super::{CpuGeometry, KinError, inverse::jacobian_det_ratio, rotation::rotation_angle};
use nalgebra::Matrix3;

/// Tolerance on |RᵀR − I| (max entry) and |det R − 1| for accepting a matrix as a rotation.
const ROTATION_TOL: f32 = 1.0e-4;

/// True iff R is orthonormal with det +1 to within 1e-4 (entrywise).
pub fn is_rotation(r: &Matrix3<f32>) -> bool {
    let err = (r.transpose() * r - Matrix3::identity()).amax();
    err <= ROTATION_TOL && (r.determinant() - 1.0).abs() <= 3.0 * ROTATION_TOL
}

/// Ok iff R is in the safe set. Checks, in order: finite (`NonFinite`); a rotation
/// (`NotARotation`); angle from home ≤ ball_max (`OutsideWorkspace`); det J_s/d³ ≥ det_min
/// (`Singular`); slides within the stroke (`StrokeLimit`).
pub fn check_workspace(g: &CpuGeometry, r: &Matrix3<f32>) -> Result<(), KinError> {
    if !r.iter().all(|v| v.is_finite()) || !g.c.is_finite() || !g.d.is_finite() {
        return Err(KinError::NonFinite);
    }
    if !is_rotation(r) {
        return Err(KinError::NotARotation);
    }
    if !(rotation_angle(r) <= g.ball_max) {
        return Err(KinError::OutsideWorkspace);
    }
    if !(jacobian_det_ratio(r) >= g.det_min) {
        return Err(KinError::Singular);
    }
    let a = [g.c - g.d * r.m12, g.c - g.d * r.m23, g.c - g.d * r.m31];
    for (leg, ai) in (0u8..).zip(a.iter()) {
        if !(*ai >= g.stroke.0 && *ai <= g.stroke.1) {
            return Err(KinError::StrokeLimit { leg });
        }
    }
    Ok(())
}
