//! Direct kinematics of the 3-RCC platform: a bracketed root of the monotone f(t) for
//! initialisation/recovery, and a warm-started Newton iteration for the control loop.
use super::{
    KinError, LegFrame, RccGeometry,
    inverse::{lengths_and_jacobian, lengths_positive},
    workspace::check_solved,
};
use agent_core::{maxf, minf};
use fpu_sqrt::sqrtf;
use nalgebra::{Matrix3, Vector3};

/// Upper bound of Newton iterations per call (each: one IK, one J_t, one 3×3 inverse).
pub const NEWTON_MAX_ITER: usize = 6;
/// Bisection steps on t = p_z² ∈ [0, min d²]: 2⁻⁴⁰ of a 0.25 m² bracket is below f32 resolution.
const BISECTION_STEPS: usize = 40;
/// Newton stops early once the limb-length residual is at the f32 rounding floor of d(p) (m)...
const RESIDUAL_FLOOR: f32 = 6.0e-8;
/// ...and accepts the result if the residual is below this after the last iteration (m).
const RESIDUAL_TOL: f32 = 2.0e-7;

fn check_lengths(g: &RccGeometry, d: &[f32; 3]) -> Result<(), KinError> {
    if !d.iter().all(|v| v.is_finite()) {
        return Err(KinError::NonFinite);
    }
    for (leg, di) in (0u8..).zip(d.iter()) {
        if !super::in_stroke(g, *di) {
            return Err(KinError::StrokeLimit { leg });
        }
    }
    Ok(())
}

/// A pose the direct kinematics found, with what its last Newton step computed at it: the limb
/// lengths d(p) and J_t(p), the same bits as [`super::jacobian_with`] gives there (the safe-set
/// check and the force map use them instead of computing them again).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectSolution {
    /// Platform centre (base frame) \[m\].
    pub p: Vector3<f32>,
    /// J_t at `p`.
    pub jacobian: Matrix3<f32>,
}

/// Newton's result: the pose, its limb lengths and J_t.
struct Solved {
    p: Vector3<f32>,
    d: Vector3<f32>,
    jacobian: Matrix3<f32>,
}

impl Solved {
    /// The solution, once the safe-set check has passed it.
    fn checked(self, g: &RccGeometry, legs: &[LegFrame; 3]) -> Result<DirectSolution, KinError> {
        check_solved(g, legs, &self.p, &self.d, &self.jacobian)?;
        Ok(DirectSolution {
            p: self.p,
            jacobian: self.jacobian,
        })
    }
}

/// f(t) = Σ sqrt(d_i² − t) − 3e, strictly decreasing on [0, min d²]. (`maxf`: `f32::max` is a
/// library call on the M4F, 40 of them in the 40-step bisection.)
fn f(d2: &[f32; 3], e3: f32, t: f32) -> f32 {
    d2.iter().map(|v| sqrtf(maxf(v - t, 0.0))).sum::<f32>() - e3
}

/// Robust direct kinematics (init and recovery): stroke check, [`forward_any`], safe-set check.
pub fn forward(g: &RccGeometry, d: &[f32; 3]) -> Result<Vector3<f32>, KinError> {
    forward_solution(g, &g.legs(), d).map(|s| s.p)
}

/// [`forward`] with the legs' unit vectors at hand, and J_t at the pose.
pub fn forward_solution(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    d: &[f32; 3],
) -> Result<DirectSolution, KinError> {
    check_lengths(g, d)?;
    solve_any(g, legs, d)?.checked(g, legs)
}

/// The working-mode pose of any positive limb lengths, without the stroke and safe-set limits
/// (designers' queries): the unique root of f(t) by bisection, then Newton polishing.
/// `NoSolution` if the lengths admit no working-mode pose (Σd ≤ 3e or 3e < Σ sqrt(d_i² − min d²)).
pub fn forward_any(g: &RccGeometry, d: &[f32; 3]) -> Result<Vector3<f32>, KinError> {
    solve_any(g, &g.legs(), d).map(|s| s.p)
}

fn solve_any(g: &RccGeometry, legs: &[LegFrame; 3], d: &[f32; 3]) -> Result<Solved, KinError> {
    if !d.iter().all(|v| v.is_finite()) || !g.e().is_finite() {
        return Err(KinError::NonFinite);
    }
    if !d.iter().all(|v| *v > 0.0) || !(g.e() > 0.0) {
        return Err(KinError::NoSolution);
    }
    let e = g.e();
    let d2 = [d[0] * d[0], d[1] * d[1], d[2] * d[2]];
    let tmax = d2.iter().fold(f32::INFINITY, |m, v| minf(m, *v));
    let e3 = 3.0 * e;
    if !(f(&d2, e3, 0.0) > 0.0) || !(f(&d2, e3, tmax) <= 0.0) {
        return Err(KinError::NoSolution);
    }
    let (mut lo, mut hi) = (0.0f32, tmax);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        // f(lo) > 0 and !(f(hi) > 0) throughout, so a midpoint that rounds to lo or hi changes
        // nothing, in this step or any later one: stopping gives the bits all the steps give
        // (the bracket is down to adjacent floats after ~25 of the 40).
        if mid == lo || mid == hi {
            break;
        }
        if f(&d2, e3, mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    let pz = sqrtf(t);
    // s_i = e − sqrt(d_i² − t); p_xy = (2/3) Σ s_i r_i because Σ r_i r_iᵀ = (3/2) I_xy.
    let mut p = Vector3::new(0.0, 0.0, pz);
    for (l, v) in legs.iter().zip(d2.iter()) {
        let s = e - sqrtf(maxf(v - t, 0.0));
        p.x += (2.0 / 3.0) * s * l.r.x;
        p.y += (2.0 / 3.0) * s * l.r.y;
    }
    let s = newton(g, legs, d, p)?;
    // Newton started next to the working-mode root; make sure it stayed in that mode.
    let p = s.p;
    let (w, _) = super::inverse::levers(g, legs, &p);
    if !(p.z > 0.0) || !w.iter().all(|wi| *wi > 0.0) {
        return Err(KinError::NoSolution);
    }
    Ok(s)
}

/// Warm-started Newton p ← p + J_t⁻¹ (d − d(p)) from `guess` (e.g. the last tick's pose), at
/// most [`NEWTON_MAX_ITER`] iterations; the result is checked against the safe set.
/// `NotConverged` if the residual is not below 0.2 µm, `Singular` if J_t cannot be inverted.
pub fn forward_warm(
    g: &RccGeometry,
    d: &[f32; 3],
    guess: &Vector3<f32>,
) -> Result<Vector3<f32>, KinError> {
    forward_warm_with(g, &g.legs(), d, guess)
}

/// [`forward_warm`] with the legs' unit vectors already at hand (`g.legs()`, which costs three
/// sin/cos: the control loop computes them once), and J_t at the pose.
pub fn forward_warm_solution(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    d: &[f32; 3],
    guess: &Vector3<f32>,
) -> Result<DirectSolution, KinError> {
    check_lengths(g, d)?;
    if !guess.iter().all(|v| v.is_finite()) {
        return Err(KinError::NonFinite);
    }
    // Newton may also converge to the other limb branch (limbs leaning outward): the guard
    // (ρ < e implies the working mode) refuses it.
    newton(g, legs, d, *guess)?.checked(g, legs)
}

/// [`forward_warm`] with the legs' unit vectors already at hand (`g.legs()`, which costs three
/// sin/cos: the control loop computes them once).
pub fn forward_warm_with(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    d: &[f32; 3],
    guess: &Vector3<f32>,
) -> Result<Vector3<f32>, KinError> {
    forward_warm_solution(g, legs, d, guess).map(|s| s.p)
}

/// Bounded Newton iteration on the limb lengths; no limits checked. Returns the pose with the
/// limb lengths and J_t its last step computed there.
fn newton(
    g: &RccGeometry,
    legs: &[LegFrame; 3],
    d: &[f32; 3],
    guess: Vector3<f32>,
) -> Result<Solved, KinError> {
    let target = Vector3::new(d[0], d[1], d[2]);
    let mut p = guess;
    for _ in 0..NEWTON_MAX_ITER {
        let (dp, jt) = lengths_and_jacobian(g, legs, &p);
        if !lengths_positive(&dp) {
            return Err(KinError::NotConverged);
        }
        let r = target - dp;
        if r.amax() <= RESIDUAL_FLOOR {
            return Ok(Solved {
                p,
                d: dp,
                jacobian: jt,
            });
        }
        let inv = jt.try_inverse().ok_or(KinError::Singular)?;
        p += inv * r;
        if !p.iter().all(|v| v.is_finite()) {
            return Err(KinError::NotConverged);
        }
    }
    let (dp, jt) = lengths_and_jacobian(g, legs, &p);
    if !lengths_positive(&dp) {
        return Err(KinError::NotConverged);
    }
    if !((target - dp).amax() <= RESIDUAL_TOL) {
        return Err(KinError::NotConverged);
    }
    Ok(Solved {
        p,
        d: dp,
        jacobian: jt,
    })
}
