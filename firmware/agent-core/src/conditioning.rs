//! Conditioning of a 3×3 matrix: singular values as square roots of the eigenvalues of M = JᵀJ,
//! found by cyclic Jacobi rotations with a fixed number of sweeps (bounded work, no panic).
//! Jacobi is used rather than the closed-form cubic because the latter loses half the digits at
//! repeated eigenvalues (the 3-RCC at ρ = 0 has one); Jacobi gives each eigenvalue of M to
//! ~ε·‖M‖, i.e. σ_min to a relative ~ε·cond²/2 (2e-5 at cond 20).
//!
//! Used by both machines' kinematics (firmware_rcc and firmware_cpu re-export it).
use fpu_sqrt::sqrtf;
use nalgebra::Matrix3;

/// Sweeps of 3 rotations each; Jacobi converges quadratically, 3×3 in f32 needs about 4.
const SWEEPS: usize = 6;

/// One Jacobi rotation zeroing a_pq; r is the third index. Returns (a_pp, a_qq, a_rp, a_rq).
fn rotate(app: f32, aqq: f32, apq: f32, arp: f32, arq: f32) -> (f32, f32, f32, f32) {
    if apq == 0.0 {
        return (app, aqq, arp, arq);
    }
    let theta = (aqq - app) / (2.0 * apq);
    let t = 1.0 / (theta.abs() + sqrtf(theta * theta + 1.0));
    let t = if theta < 0.0 { -t } else { t };
    let c = 1.0 / sqrtf(t * t + 1.0);
    let s = t * c;
    (
        app - t * apq,
        aqq + t * apq,
        c * arp - s * arq,
        s * arp + c * arq,
    )
}

/// Singular values of `j`, largest first. Finite input gives finite, non-negative output.
pub fn singular_values_3x3(j: &Matrix3<f32>) -> [f32; 3] {
    let m = j.transpose() * j;
    let (mut d0, mut d1, mut d2) = (m.m11, m.m22, m.m33);
    let (mut o01, mut o02, mut o12) = (m.m12, m.m13, m.m23);
    for _ in 0..SWEEPS {
        // Converged once the off-diagonal is at the rounding level of the diagonal: the
        // remaining eigenvalue error is then ~off²/gap.
        let off = o01 * o01 + o02 * o02 + o12 * o12;
        let scale = f32::EPSILON * (d0.abs() + d1.abs() + d2.abs());
        if off <= scale * scale {
            break;
        }
        // (p, q) = (0, 1), r = 2
        let (a, b, rp, rq) = rotate(d0, d1, o01, o02, o12);
        (d0, d1, o01, o02, o12) = (a, b, 0.0, rp, rq);
        // (p, q) = (0, 2), r = 1
        let (a, b, rp, rq) = rotate(d0, d2, o02, o01, o12);
        (d0, d2, o02, o01, o12) = (a, b, 0.0, rp, rq);
        // (p, q) = (1, 2), r = 0
        let (a, b, rp, rq) = rotate(d1, d2, o12, o01, o02);
        (d1, d2, o12, o01, o02) = (a, b, 0.0, rp, rq);
    }
    let s = |l: f32| {
        if l.is_finite() {
            sqrtf(l.max(0.0))
        } else {
            0.0
        }
    };
    let mut v = [s(d0), s(d1), s(d2)];
    // Sort three values descending without indexing.
    let [x, y, z] = v;
    let (hi, lo) = if x >= y { (x, y) } else { (y, x) };
    v = if z >= hi {
        [z, hi, lo]
    } else if z >= lo {
        [hi, z, lo]
    } else {
        [hi, lo, z]
    };
    v
}

/// Whether `inverse_condition(j) >= floor`, decided the same way but mostly without the Jacobi
/// sweeps (a safe-set check per tick needs only the decision). With M = JᵀJ and its eigenvalues
/// λ₁ ≥ λ₂ ≥ λ₃: λ₁ ≤ tr M and λ₁λ₂ ≤ (tr M)²/4, so λ₃ = det M/(λ₁λ₂) ≥ 4 det M/(tr M)² and
/// σ_min/σ_max ≥ 2|det J|/(tr M)^{3/2}. When that bound clears the floor by a margin far above
/// its rounding and Jacobi's error (relative 1e-3, absolute 1e-5; Jacobi's is ~1e-4 at cond 20),
/// Jacobi would find the matrix conditioned too, and it is not run; otherwise it decides.
pub fn conditioned_at_least(j: &Matrix3<f32>, floor: f32) -> bool {
    let tr = j.iter().map(|x| x * x).sum::<f32>();
    let det = j.determinant().abs();
    let bound = 2.0 * det / (tr * sqrtf(tr));
    if bound >= floor * (1.0 + 1.0e-3) + 1.0e-5 {
        return true;
    }
    inverse_condition(j) >= floor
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
