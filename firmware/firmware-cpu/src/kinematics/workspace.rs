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
    check_singularity_and_stroke(g, r)
}

/// [`check_workspace`] for an R built from the sines and cosines of Euler angles within
/// [`BUILT_ANGLE_MAX`] (`EulerTrig::rotation`, the warm Newton's result): such an R is finite
/// and orthonormal to within 10⁻⁶ (`agent_core::trig::sin_cos` is accurate there), far inside
/// `is_rotation`'s 10⁻⁴, so that check (≈ 100 instructions on the M4F) always passed and is
/// skipped; the ball is screened by the trace. Same results as [`check_workspace`].
pub(crate) fn check_built_rotation(g: &CpuGeometry, r: &Matrix3<f32>) -> Result<(), KinError> {
    if !g.c.is_finite() || !g.d.is_finite() {
        return Err(KinError::NonFinite);
    }
    if !in_ball(g, r) {
        return Err(KinError::OutsideWorkspace);
    }
    check_singularity_and_stroke(g, r)
}

/// Euler angles up to this magnitude (rad) build a rotation [`check_built_rotation`] may take.
pub(crate) const BUILT_ANGLE_MAX: f32 = 400.0;

/// Margin of the ball's trace screen, on cos θ: far above the trace's rounding and the
/// difference to the axis-angle's θ of an R orthonormal to 10⁻⁶ (both ≲ 10⁻⁶).
const BALL_SCREEN_MARGIN: f32 = 1.0e-4;

/// `rotation_angle(r) <= ball_max`, decided by cos θ = (tr R − 1)/2 against Taylor bounds of
/// cos(ball_max) (1 − b²/2 ≤ cos b ≤ 1 − b²/2 + b⁴/24) where it is clear by a margin, by the
/// axis-angle (an `atan2f`) only within it; R orthonormal to 10⁻⁶.
fn in_ball(g: &CpuGeometry, r: &Matrix3<f32>) -> bool {
    let b = g.ball_max;
    if b >= 0.0 {
        let cos_theta = (r.m11 + r.m22 + r.m33 - 1.0) * 0.5;
        let b2 = b * b;
        let lo = 1.0 - 0.5 * b2;
        let hi = lo + b2 * b2 * (1.0 / 24.0);
        if cos_theta >= hi + BALL_SCREEN_MARGIN {
            return true;
        }
        if cos_theta <= lo - BALL_SCREEN_MARGIN {
            return false;
        }
    }
    rotation_angle(r) <= b
}

/// The safe set's singularity floor and slide strokes.
fn check_singularity_and_stroke(g: &CpuGeometry, r: &Matrix3<f32>) -> Result<(), KinError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::rotation::EulerTrig;
    use nalgebra::Vector3;

    /// Pseudo-random Euler angles within `BUILT_ANGLE_MAX`, most near the reference ball's edge.
    fn angles() -> impl Iterator<Item = Vector3<f32>> {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        (0..200_000).map(move |i| {
            let scale = match i % 4 {
                0 => BUILT_ANGLE_MAX,
                1 => 1.0,
                _ => 0.35,
            };
            Vector3::new(next(), next(), next()) * scale
        })
    }

    #[test]
    fn rotations_built_from_euler_trig_are_orthonormal_to_1e_6() {
        for e in angles() {
            let r = EulerTrig::of(&e).rotation();
            let err = (r.transpose() * r - Matrix3::identity()).amax();
            assert!(
                err <= 1.0e-6 && (r.determinant() - 1.0).abs() <= 3.0e-6,
                "{e:?}: {err:e}"
            );
            assert!(is_rotation(&r));
        }
    }

    #[test]
    fn check_built_rotation_decides_as_check_workspace() {
        let balls = [
            0.0,
            1.0e-3,
            0.1,
            30.0f32.to_radians(),
            30.0f32.to_radians() + 1.0e-4,
            3.0,
            3.2,
            -0.1,
            f32::NAN,
        ];
        for ball_max in balls {
            let g = CpuGeometry {
                ball_max,
                ..CpuGeometry::REFERENCE
            };
            for e in angles() {
                let r = EulerTrig::of(&e).rotation();
                assert_eq!(
                    check_built_rotation(&g, &r),
                    check_workspace(&g, &r),
                    "{e:?}"
                );
            }
        }
    }
}
