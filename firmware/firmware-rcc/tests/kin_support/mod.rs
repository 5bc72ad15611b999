//! Independent f64 reference of the 3-RCC geometry for the kinematics tests, written from the
//! leg description in mechanics.md §1 (base point a·r_i, platform point p + b·r_i, limb vector
//! between them), not from the code under test.
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays
#![allow(dead_code)]

use nalgebra::{Matrix3, Vector3};

pub const A: f64 = 0.30;
pub const B: f64 = 0.10;
pub const E: f64 = A - B;
pub const STROKE: (f64, f64) = (0.25, 0.50);
pub const PHI_LIM_DEG: (f64, f64) = (15.0, 89.5);
pub const Q_MAX: f64 = 0.20;
pub const INV_COND_MIN: f64 = 0.05;

pub fn theta(i: usize) -> f64 {
    (90.0 + 120.0 * i as f64).to_radians()
}
pub fn r(i: usize) -> Vector3<f64> {
    Vector3::new(theta(i).cos(), theta(i).sin(), 0.0)
}
pub fn t(i: usize) -> Vector3<f64> {
    Vector3::z().cross(&r(i))
}

/// Limb vector from the base R-joint point a·r_i to the platform C-joint point p + b·r_i + q_i t_i,
/// with q_i chosen so that the limb is perpendicular to the joint axis t_i (the R joint's plane).
pub fn limb(p: &Vector3<f64>, i: usize) -> Vector3<f64> {
    let base = r(i) * A;
    let q = -(p + r(i) * B - base).dot(&t(i)); // slide that removes the t_i component
    p + r(i) * B + t(i) * q - base
}

/// (d_i, φ_i, q_i): length of the limb, its elevation above the base plane, the platform slide
/// (position of the limb's platform end along t_i, measured from p + b·r_i, with the sign of
/// the spec: q_i is the coordinate of p along t_i).
pub fn ik(p: &Vector3<f64>) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let mut d = [0.0; 3];
    let mut phi = [0.0; 3];
    let mut q = [0.0; 3];
    for i in 0..3 {
        let l = limb(p, i);
        d[i] = l.norm();
        let horiz = -l.dot(&r(i)); // inward lean
        phi[i] = l.z.atan2(horiz);
        q[i] = p.dot(&t(i));
    }
    (d, phi, q)
}

pub fn jacobian_fd(p: &Vector3<f64>) -> Matrix3<f64> {
    let h = 1e-6;
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let mut dp = Vector3::zeros();
        dp[k] = h;
        let (dpl, _, _) = ik(&(p + dp));
        let (dmi, _, _) = ik(&(p - dp));
        for i in 0..3 {
            j[(i, k)] = (dpl[i] - dmi[i]) / (2.0 * h);
        }
    }
    j
}

pub fn inv_cond(j: &Matrix3<f64>) -> f64 {
    let sv = j.svd(false, false).singular_values;
    sv.min() / sv.max()
}

/// Distance (in the limit's own units) by which p is inside every limit of the reference safe
/// set; negative outside. Lengths in m, angles compared in degrees/100 so that 1e-4 ~ 0.01°.
pub fn safe_margin(p: &Vector3<f64>) -> f64 {
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    let mut m = (E - rho).min(p.z);
    let (d, phi, q) = ik(p);
    for i in 0..3 {
        m = m.min(d[i] - STROKE.0).min(STROKE.1 - d[i]);
        let pd = phi[i].to_degrees();
        m = m
            .min((pd - PHI_LIM_DEG.0) / 100.0)
            .min((PHI_LIM_DEG.1 - pd) / 100.0);
        m = m.min(Q_MAX - q[i].abs());
    }
    m.min(inv_cond(&jacobian_fd(p)) - INV_COND_MIN)
}

/// Grid over the bounding box of the safe set: ρ < e, p_z from 0.14 to 0.50 m.
pub fn grid(n_xy: usize, n_z: usize) -> Vec<Vector3<f64>> {
    let mut v = Vec::new();
    for ix in 0..=n_xy {
        for iy in 0..=n_xy {
            for iz in 0..=n_z {
                let x = -E + 2.0 * E * ix as f64 / n_xy as f64;
                let y = -E + 2.0 * E * iy as f64 / n_xy as f64;
                let z = 0.14 + 0.36 * iz as f64 / n_z as f64;
                v.push(Vector3::new(x, y, z));
            }
        }
    }
    v
}

pub fn to32(p: &Vector3<f64>) -> Vector3<f32> {
    Vector3::new(p.x as f32, p.y as f32, p.z as f32)
}
pub fn to64(p: &Vector3<f32>) -> Vector3<f64> {
    Vector3::new(p.x as f64, p.y as f64, p.z as f64)
}
