//! Independent f64 reference of the 3-CPU geometry for the kinematics tests, written from the leg
//! description in mechanics.md §2 (U joint at B_i = d·R·b_i, slide a_i = c + e_iᵀ B_i), with
//! rotations built by Rodrigues' formula and products of elementary rotations, not from the
//! code under test.
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays

use nalgebra::{Matrix3, Vector3};

pub const C: f64 = 0.15;
pub const D: f64 = 0.10;
pub const BALL_DEG: f64 = 30.0;
pub const DET_MIN: f64 = 0.3;
pub const STROKE: (f64, f64) = (0.09, 0.21);

pub fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}
/// exp([w]×) by Rodrigues' formula.
pub fn expm(w: &Vector3<f64>) -> Matrix3<f64> {
    let th = w.norm();
    if th < 1e-300 {
        return Matrix3::identity();
    }
    let k = skew(&(w / th));
    Matrix3::identity() + k * th.sin() + k * k * (1.0 - th.cos())
}
pub fn rx(a: f64) -> Matrix3<f64> {
    expm(&(Vector3::x() * a))
}
pub fn ry(a: f64) -> Matrix3<f64> {
    expm(&(Vector3::y() * a))
}
pub fn rz(a: f64) -> Matrix3<f64> {
    expm(&(Vector3::z() * a))
}
/// R = R_x(α) R_y(β) R_z(γ).
pub fn euler(e: &Vector3<f64>) -> Matrix3<f64> {
    rx(e.x) * ry(e.y) * rz(e.z)
}
/// Rotation angle (rad) between two rotations, via the trace of R₁ᵀR₂ (f64: accurate enough
/// above 1e-7 rad for a test, and we compare against 1.7e-5 rad).
pub fn angle_between(r1: &Matrix3<f64>, r2: &Matrix3<f64>) -> f64 {
    let m = r1.transpose() * r2;
    // Use the skew part for small angles (trace formula is ill-conditioned near 0).
    let s = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
    .norm()
        / 2.0;
    let c = (m.trace() - 1.0) / 2.0;
    s.atan2(c)
}

/// Attachment vectors b_1 = −v, b_2 = −w, b_3 = −u in platform coordinates.
pub fn b(i: usize) -> Vector3<f64> {
    match i {
        0 => -Vector3::y(),
        1 => -Vector3::z(),
        _ => -Vector3::x(),
    }
}
pub fn e(i: usize) -> Vector3<f64> {
    match i {
        0 => Vector3::x(),
        1 => Vector3::y(),
        _ => Vector3::z(),
    }
}
/// U-joint centre B_i = d·R·b_i.
pub fn joint(r: &Matrix3<f64>, i: usize) -> Vector3<f64> {
    r * b(i) * D
}
/// Slides: the leg plane (normal e_i) through B_i sits at a_i − c along e_i.
pub fn ik(r: &Matrix3<f64>) -> [f64; 3] {
    let mut a = [0.0; 3];
    for i in 0..3 {
        a[i] = C + e(i).dot(&joint(r, i));
    }
    a
}
/// J_s by central differences: column k = ∂a/∂ω_k with R(t) = exp(t [e_k]×) R.
pub fn jacobian_fd(r: &Matrix3<f64>) -> Matrix3<f64> {
    let h = 1e-6;
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let ap = ik(&(expm(&(e(k) * h)) * r));
        let am = ik(&(expm(&(-e(k) * h)) * r));
        for i in 0..3 {
            j[(i, k)] = (ap[i] - am[i]) / (2.0 * h);
        }
    }
    j
}
/// ∂a/∂(α, β, γ) by central differences.
pub fn euler_jacobian_fd(ang: &Vector3<f64>) -> Matrix3<f64> {
    let h = 1e-6;
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let ap = ik(&euler(&(ang + e(k) * h)));
        let am = ik(&euler(&(ang - e(k) * h)));
        for i in 0..3 {
            j[(i, k)] = (ap[i] - am[i]) / (2.0 * h);
        }
    }
    j
}
/// det J_s / d³ from the finite-difference Jacobian.
pub fn det_ratio(r: &Matrix3<f64>) -> f64 {
    jacobian_fd(r).determinant() / (D * D * D)
}
/// How far R is inside the reference safe set (rad for the ball, det ratio, m for the stroke).
pub fn safe_margin(r: &Matrix3<f64>) -> f64 {
    let ang = angle_between(&Matrix3::identity(), r);
    let mut m = BALL_DEG.to_radians() - ang;
    m = m.min(det_ratio(r) - DET_MIN);
    for a in ik(r) {
        m = m.min(a - STROKE.0).min(STROKE.1 - a);
    }
    m
}
/// Rotation from axis (spherical angles) and angle: grid/random sampling of the ball.
pub fn ball_point(az: f64, cos_pol: f64, frac: f64) -> Matrix3<f64> {
    let s = (1.0 - cos_pol * cos_pol).max(0.0).sqrt();
    let axis = Vector3::new(s * az.cos(), s * az.sin(), cos_pol);
    // Uniform in volume: radius ∝ cbrt(frac).
    expm(&(axis * BALL_DEG.to_radians() * frac.cbrt()))
}
pub fn grid(n_az: usize, n_pol: usize, n_ang: usize) -> Vec<Matrix3<f64>> {
    let mut v = vec![Matrix3::identity()];
    for i in 0..n_az {
        for j in 0..=n_pol {
            for k in 1..=n_ang {
                let az = std::f64::consts::TAU * i as f64 / n_az as f64;
                let cp = -1.0 + 2.0 * j as f64 / n_pol as f64;
                let ang = BALL_DEG.to_radians() * k as f64 / n_ang as f64;
                let s = (1.0 - cp * cp).max(0.0).sqrt();
                v.push(expm(&(Vector3::new(s * az.cos(), s * az.sin(), cp) * ang)));
            }
        }
    }
    v
}
pub fn to32(m: &Matrix3<f64>) -> Matrix3<f32> {
    m.map(|v| v as f32)
}
pub fn to64(m: &Matrix3<f32>) -> Matrix3<f64> {
    m.map(|v| v as f64)
}
pub fn a32(a: [f64; 3]) -> [f32; 3] {
    [a[0] as f32, a[1] as f32, a[2] as f32]
}
