//! Direct kinematics of the 3-CPU wrist: the closed form selecting the working mode (init and
//! recovery) and a warm-started Newton iteration on the Euler angles (control loop).
use super::{
    CpuGeometry, KinError, euler_from_rotation, inverse::jacobian_det_ratio,
    inverse::jacobian_euler_at, rotation::EulerTrig, rotation_from_euler,
    workspace::BUILT_ANGLE_MAX, workspace::check_built_rotation, workspace::check_workspace,
};
use fpu_sqrt::sqrtf;
use libm::atan2f;
use nalgebra::{Matrix3, Vector3};

/// Upper bound of Newton iterations per call.
pub const NEWTON_MAX_ITER: usize = 6;
/// Newton stops once the slide residual is below this (m); f32 rounding of a(R) is ~2e-8.
const RESIDUAL_TOL: f32 = 1.0e-7;
/// Newton refuses a step where det(J_s T)/d³ is below this (far below any safe-set floor).
const NEWTON_DET_MIN: f32 = 1.0e-3;
/// Slack for rounding when testing |sin| ≤ 1 and cos²β ∈ (0, 1].
const SLACK: f32 = 1.0e-6;

fn check_slides(g: &CpuGeometry, a: &[f32; 3]) -> Result<(), KinError> {
    if !a.iter().all(|v| v.is_finite()) || !g.c.is_finite() || !g.d.is_finite() {
        return Err(KinError::NonFinite);
    }
    for (leg, ai) in (0u8..).zip(a.iter()) {
        if !(*ai >= g.stroke.0 && *ai <= g.stroke.1) {
            return Err(KinError::StrokeLimit { leg });
        }
    }
    Ok(())
}

fn slides(g: &CpuGeometry, r: &Matrix3<f32>) -> Vector3<f32> {
    Vector3::new(g.c - g.d * r.m12, g.c - g.d * r.m23, g.c - g.d * r.m31)
}

/// All real closed-form solutions [α, β, γ] (rad, with cos β > 0) of the slides `a`: up to 8.
/// With k_i = (c − a_i)/d: R₁₂ = k₁, R₂₃ = k₂, R₃₁ = k₃, and C = cos²β solves
/// (C − k₁²)(C − k₂²)(1 − C) − (k₁k₂ − k₃C)² = 0. Its constant term vanishes (k₁²k₂² − (k₁k₂)²),
/// so C = 0 (β = ±90°, spurious: introduced by clearing the 1/C denominators) factors out and
/// the rest is the quadratic C² − (1 + k₁² + k₂² − k₃²) C + (k₁² + k₂² + k₁²k₂² − 2k₁k₂k₃) = 0.
pub fn forward_candidates(
    g: &CpuGeometry,
    a: &[f32; 3],
) -> Result<[Option<Vector3<f32>>; 8], KinError> {
    check_slides(g, a)?;
    let mut out = [None; 8];
    candidates(g, a, &mut out)?;
    Ok(out)
}

/// [`forward_candidates`] without the checks of the strokes, into `out` (all `None` on entry):
/// returned in a `Result`, the 132 bytes were copied three times on the way to the caller
/// (≈ 1 200 instructions of `memcpy` on the M4F, a sixth of the first tick).
fn candidates(
    g: &CpuGeometry,
    a: &[f32; 3],
    out: &mut [Option<Vector3<f32>>; 8],
) -> Result<(), KinError> {
    if !a.iter().all(|v| v.is_finite()) || !g.c.is_finite() || !g.d.is_finite() {
        return Err(KinError::NonFinite);
    }
    let k = [(g.c - a[0]) / g.d, (g.c - a[1]) / g.d, (g.c - a[2]) / g.d];
    if !k.iter().all(|v| v.is_finite() && v.abs() <= 1.0) {
        return Err(KinError::NoSolution);
    }
    let (k1, k2, k3) = (k[0], k[1], k[2]);
    let (aa, bb) = (k1 * k1, k2 * k2);
    let p = 1.0 + aa + bb - k3 * k3;
    let q = aa + bb + aa * bb - 2.0 * k1 * k2 * k3;
    let disc = p * p - 4.0 * q;
    if disc < -SLACK {
        return Ok(());
    }
    let big = 0.5 * (p + sqrtf(disc.max(0.0)));
    // Vieta for the small root: no cancellation.
    let small = if big > 0.0 { q / big } else { 0.0 };
    let mut slot = out.iter_mut();
    for cc in [big, small] {
        if !(cc > SLACK && cc <= 1.0 + SLACK) {
            continue;
        }
        let cb = sqrtf(cc.min(1.0));
        let (sg, sa) = (-k1 / cb, -k2 / cb);
        if !(sg.abs() <= 1.0 + SLACK && sa.abs() <= 1.0 + SLACK) {
            continue;
        }
        let (sg, sa) = (sg.clamp(-1.0, 1.0), sa.clamp(-1.0, 1.0));
        let (ca0, cg0) = (sqrtf(1.0 - sa * sa), sqrtf(1.0 - sg * sg));
        for (ca, cg) in [(ca0, cg0), (ca0, -cg0), (-ca0, cg0), (-ca0, -cg0)] {
            let den = ca * cg;
            if den == 0.0 {
                continue;
            }
            let sb = (k1 * k2 / cc - k3) / den;
            // Consistency with sβ² = 1 − C (loose: it only rejects extraneous sign pairs).
            if !((sb * sb + cc - 1.0).abs() <= 1.0e-3) {
                continue;
            }
            if let Some(s) = slot.next() {
                *s = Some(Vector3::new(atan2f(sa, ca), atan2f(sb, cb), atan2f(sg, cg)));
            }
        }
    }
    Ok(())
}

/// Robust direct kinematics (init and recovery): stroke check, [`forward_any`], safe-set check.
pub fn forward(g: &CpuGeometry, a: &[f32; 3]) -> Result<Matrix3<f32>, KinError> {
    check_slides(g, a)?;
    let r = forward_any(g, a)?;
    check_workspace(g, &r)?;
    Ok(r)
}

/// The working-mode orientation (det J_s > 0, |α|, |β|, |γ| < 90°) of any slides, without the
/// stroke and safe-set limits (designers' queries): the closed form, polished by Newton.
pub fn forward_any(g: &CpuGeometry, a: &[f32; 3]) -> Result<Matrix3<f32>, KinError> {
    let mut cands = [None; 8];
    candidates(g, a, &mut cands)?;
    let half_pi = core::f32::consts::FRAC_PI_2;
    let mut best: Option<(f32, Matrix3<f32>)> = None;
    for e in cands.iter().flatten() {
        if !(e.iter().all(|v| v.abs() < half_pi)) {
            continue;
        }
        let r = rotation_from_euler(e);
        let det = jacobian_det_ratio(&r);
        if det > 0.0 && best.is_none_or(|(b, _)| det > b) {
            best = Some((det, r));
        }
    }
    let (_, r0) = best.ok_or(KinError::NoSolution)?;
    let (r, _) = newton(g, a, &r0)?;
    // Newton started at the working-mode solution; make sure it stayed there.
    let e = euler_from_rotation(&r);
    if !(e.iter().all(|v| v.abs() < half_pi) && jacobian_det_ratio(&r) > 0.0) {
        return Err(KinError::NoSolution);
    }
    Ok(r)
}

/// Warm-started Newton on the Euler angles, e ← e + (J_s T)⁻¹ (a − a(e)), from `guess` (e.g.
/// the last tick's orientation), at most [`NEWTON_MAX_ITER`] iterations; the result is checked
/// against the safe set. `NotConverged` if the slide residual stays above 0.1 µm.
// Inlined, with `newton`: through calls, the rotation is copied in and out of each `Result`.
#[inline(always)]
pub fn forward_warm(
    g: &CpuGeometry,
    a: &[f32; 3],
    guess: &Matrix3<f32>,
) -> Result<Matrix3<f32>, KinError> {
    forward_warm_from(g, a, guess, None).map(|w| w.r)
}

/// A rotation the warm Newton built from Euler angles: R = `trig.rotation()`, `trig` =
/// `EulerTrig::of(&e)`. The next tick's Newton starts from these angles and their sines and
/// cosines instead of re-deriving them from R (three `atan2f`, three `sin_cos`, R built again:
/// ≈ 250 instructions on the M4F).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Warm {
    pub(crate) r: Matrix3<f32>,
    pub(crate) e: Vector3<f32>,
    pub(crate) trig: EulerTrig,
}

/// [`forward_warm`], started from `start`'s angles when given (`guess` must be the rotation a
/// [`Warm`] result built from them: the caller checks it; such a rotation is finite), else from
/// those of `guess` ([`euler_from_rotation`]); with the result's angles.
#[inline(always)]
pub(crate) fn forward_warm_from(
    g: &CpuGeometry,
    a: &[f32; 3],
    guess: &Matrix3<f32>,
    start: Option<(Vector3<f32>, EulerTrig)>,
) -> Result<Warm, KinError> {
    check_slides(g, a)?;
    if start.is_none() && !guess.iter().all(|v| v.is_finite()) {
        return Err(KinError::NonFinite);
    }
    let (w, built) = newton_from(g, a, guess, start)?;
    if built {
        check_built_rotation(g, &w.r)?;
    } else {
        check_workspace(g, &w.r)?;
    }
    Ok(w)
}

/// Bounded Newton iteration on the Euler angles; no limits checked. With the rotation, whether
/// its angles are within `BUILT_ANGLE_MAX` (then [`check_built_rotation`] may check it).
#[inline(always)]
fn newton(
    g: &CpuGeometry,
    a: &[f32; 3],
    guess: &Matrix3<f32>,
) -> Result<(Matrix3<f32>, bool), KinError> {
    newton_from(g, a, guess, None).map(|(w, built)| (w.r, built))
}

/// [`newton`] from `start`'s angles (`guess` built from them) or, without, from `guess`'s.
#[inline(always)]
fn newton_from(
    g: &CpuGeometry,
    a: &[f32; 3],
    guess: &Matrix3<f32>,
    start: Option<(Vector3<f32>, EulerTrig)>,
) -> Result<(Warm, bool), KinError> {
    let target = Vector3::new(a[0], a[1], a[2]);
    // The angles' sines and cosines once per iterate, for both R and the Jacobian.
    let (mut e, mut trig, mut r) = match start {
        Some((e, trig)) => (e, trig, *guess),
        None => {
            let e = euler_from_rotation(guess);
            let trig = EulerTrig::of(&e);
            (e, trig, trig.rotation())
        }
    };
    let mut converged = false;
    for _ in 0..NEWTON_MAX_ITER {
        let res = target - slides(g, &r);
        if res.amax() <= RESIDUAL_TOL {
            converged = true;
            break;
        }
        let je = jacobian_euler_at(g, &r, &trig);
        // det(J_s T) = det J_s · cos β: refuse near-singular steps (also gimbal lock of the guess).
        if !(je.determinant().abs() >= NEWTON_DET_MIN * g.d * g.d * g.d) {
            return Err(KinError::Singular);
        }
        let inv = je.try_inverse().ok_or(KinError::Singular)?;
        e += inv * res;
        if !e.iter().all(|v| v.is_finite()) {
            return Err(KinError::NotConverged);
        }
        trig = EulerTrig::of(&e);
        r = trig.rotation();
    }
    if !converged && !((target - slides(g, &r)).amax() <= RESIDUAL_TOL) {
        return Err(KinError::NotConverged);
    }
    let built = e.iter().all(|v| v.abs() <= BUILT_ANGLE_MAX);
    Ok((Warm { r, e, trig }, built))
}
