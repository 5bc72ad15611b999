//! Conditioning of a 3×3 matrix from the closed-form eigenvalues of JᵀJ (bounded work, no
//! iteration, no panic). The smallest eigenvalue of JᵀJ carries a relative error of about
//! ε·cond², so the inverse condition number is accurate to ~1e-3 for cond ≤ 100 in f32: ample for
//! a guard threshold.
use libm::{acosf, cosf, sqrtf};
use nalgebra::Matrix3;

/// Singular values of `j`, largest first. Finite input gives finite, non-negative output.
pub fn singular_values_3x3(j: &Matrix3<f32>) -> [f32; 3] {
    let m = j.transpose() * j;
    let (m00, m11, m22) = (m.m11, m.m22, m.m33);
    let (m01, m02, m12) = (m.m12, m.m13, m.m23);
    let p1 = m01 * m01 + m02 * m02 + m12 * m12;
    let q = (m00 + m11 + m22) / 3.0;
    let p2 = (m00 - q) * (m00 - q) + (m11 - q) * (m11 - q) + (m22 - q) * (m22 - q) + 2.0 * p1;
    let p = sqrtf(p2 / 6.0);
    let (l1, l2, l3) = if p > 0.0 && p.is_finite() {
        let b = (m - Matrix3::from_diagonal_element(q)) / p;
        let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
        let phi = acosf(r) / 3.0;
        let l1 = q + 2.0 * p * cosf(phi);
        let l3 = q + 2.0 * p * cosf(phi + 2.0 * core::f32::consts::FRAC_PI_3);
        (l1, 3.0 * q - l1 - l3, l3)
    } else {
        (q, q, q)
    };
    let s = |l: f32| sqrtf(l.max(0.0));
    [s(l1), s(l2), s(l3)]
}

/// σ_min/σ_max of `j` in [0, 1]: 0 when singular (or non-finite), 1 for an orthogonal matrix.
pub fn inverse_condition(j: &Matrix3<f32>) -> f32 {
    let [smax, _, smin] = singular_values_3x3(j);
    if smax > 0.0 && smax.is_finite() && smin.is_finite() {
        (smin / smax).clamp(0.0, 1.0)
    } else {
        0.0
    }
}
