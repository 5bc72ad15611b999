//! 3-RCC: every error path of the kinematics (typed errors, never NaN).
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays
use firmware_rcc::kinematics::{self as k, KinError, RccGeometry};
use nalgebra::Vector3;

const G: RccGeometry = RccGeometry::REFERENCE;
const HOME: [f32; 3] = [0.0, 0.0, 0.30];

fn v(p: [f32; 3]) -> Vector3<f32> {
    Vector3::new(p[0], p[1], p[2])
}
fn home_lengths() -> [f32; 3] {
    k::inverse(&G, &v(HOME)).unwrap().d
}

#[test]
fn non_finite_inputs() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let p = v([bad, 0.0, 0.3]);
        assert_eq!(k::inverse(&G, &p), Err(KinError::NonFinite));
        assert_eq!(k::inverse_any(&G, &p), Err(KinError::NonFinite));
        assert_eq!(k::jacobian(&G, &p), Err(KinError::NonFinite));
        assert_eq!(k::check_workspace(&G, &p), Err(KinError::NonFinite));
        assert_eq!(
            k::actuator_forces(&G, &v(HOME), &v([0.0, bad, 0.0])),
            Err(KinError::NonFinite)
        );
        assert_eq!(k::forward(&G, &[0.36, bad, 0.36]), Err(KinError::NonFinite));
        assert_eq!(
            k::forward_warm(&G, &home_lengths(), &p),
            Err(KinError::NonFinite)
        );
        assert_eq!(
            k::forward_warm(&G, &[bad, 0.36, 0.36], &v(HOME)),
            Err(KinError::NonFinite)
        );
    }
}

#[test]
fn outside_workspace() {
    // ρ = e exactly, ρ > e, p_z ≤ 0, limb leaning outward (far outside).
    for p in [
        [0.0, 0.2001, 0.3],
        [0.15, 0.15, 0.3],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -0.3],
    ] {
        assert_eq!(
            k::check_workspace(&G, &v(p)),
            Err(KinError::OutsideWorkspace),
            "{p:?}"
        );
        assert_eq!(
            k::inverse(&G, &v(p)),
            Err(KinError::OutsideWorkspace),
            "{p:?}"
        );
    }
    assert_eq!(
        k::inverse_any(&G, &v([0.0, 0.5, 0.3])),
        Err(KinError::OutsideWorkspace)
    );
    assert_eq!(
        k::jacobian(&G, &v([0.0, 0.0, -0.1])),
        Err(KinError::OutsideWorkspace)
    );
}

#[test]
fn stroke_limits() {
    // Too low (d < 0.25 at the centre needs p_z < 0.15) and too high (d > 0.5).
    assert_eq!(
        k::inverse(&G, &v([0.0, 0.0, 0.14])),
        Err(KinError::StrokeLimit { leg: 0 })
    );
    assert_eq!(
        k::inverse(&G, &v([0.0, 0.0, 0.47])),
        Err(KinError::StrokeLimit { leg: 0 })
    );
    assert_eq!(
        k::forward(&G, &[0.36, 0.51, 0.36]),
        Err(KinError::StrokeLimit { leg: 1 })
    );
    assert_eq!(
        k::forward(&G, &[0.36, 0.36, 0.2]),
        Err(KinError::StrokeLimit { leg: 2 })
    );
    assert_eq!(
        k::forward_warm(&G, &[0.6, 0.36, 0.36], &v(HOME)),
        Err(KinError::StrokeLimit { leg: 0 })
    );
}

#[test]
fn joint_limits() {
    // φ limit: a narrower R-joint range makes the home pose (φ = 56.3°) illegal.
    let g = RccGeometry {
        phi_limits: (0.0, 50f32.to_radians()),
        ..G
    };
    assert_eq!(
        k::inverse(&g, &v(HOME)),
        Err(KinError::JointLimit { leg: 0 })
    );
    // Slide limit: q_1 = p·t_1 = −p_x for leg 1 at 90°.
    let g = RccGeometry { q_max: 0.05, ..G };
    assert_eq!(
        k::check_workspace(&g, &v([0.06, 0.0, 0.3])),
        Err(KinError::JointLimit { leg: 0 })
    );
}

#[test]
fn singular_and_badly_conditioned() {
    // Allow ρ up to 1.99 e: near the singular cylinder ρ = 2e the conditioning guard must bite.
    let g = RccGeometry {
        rho_ratio: 1.99,
        stroke: (0.0, 10.0),
        phi_limits: (0.0, 1.6),
        q_max: 1.0,
        ..G
    };
    // Leaning-inward needs w_i > 0 for all legs; along −r_1 (p = −ρ r_1) w_2,3 = e − ρ/2 > 0.
    let p = v([0.0, -0.395, 0.3]);
    assert_eq!(k::check_workspace(&g, &p), Err(KinError::Singular));
    assert_eq!(
        k::actuator_forces(&g, &p, &v([1.0, 0.0, 0.0])),
        Err(KinError::Singular)
    );
    // Near p_z = 0 (the other singularity) with the stroke and φ limits out of the way.
    let g = RccGeometry {
        stroke: (0.0, 10.0),
        phi_limits: (0.0, 1.6),
        ..G
    };
    assert_eq!(
        k::check_workspace(&g, &v([0.0, 0.0, 0.005])),
        Err(KinError::Singular)
    );
}

#[test]
fn no_dk_solution() {
    // Σd < 3e is impossible here (stroke ≥ 0.25 > e); lengths too different for one p_z: one
    // limb would have to be shorter than p_z.
    assert_eq!(
        k::forward(&G, &[0.25, 0.50, 0.50]),
        Err(KinError::NoSolution)
    );
    // With a looser stroke, Σd < 3e.
    let g = RccGeometry {
        stroke: (0.0, 1.0),
        ..G
    };
    assert_eq!(
        k::forward(&g, &[0.19, 0.19, 0.19]),
        Err(KinError::NoSolution)
    );
}

#[test]
fn dk_solution_outside_the_safe_set_is_refused() {
    // Lengths of a pose with ρ slightly above e (still in the working mode): the DK exists, the
    // guard refuses it.
    let p = v([0.0, -0.21, 0.25]);
    let d = k::inverse_any(&G, &p).unwrap().d;
    assert_eq!(k::forward(&G, &d), Err(KinError::OutsideWorkspace));
}

#[test]
fn newton_failures_from_bad_guesses() {
    let d = home_lengths();
    // Mirror guess below the base: Newton converges to the mirror pose, the guard refuses it.
    assert_eq!(
        k::forward_warm(&G, &d, &v([0.0, 0.0, -0.3])),
        Err(KinError::OutsideWorkspace)
    );
    // On the base plane J_t has a zero column.
    assert_eq!(
        k::forward_warm(&G, &d, &v([0.01, 0.02, 0.0])),
        Err(KinError::Singular)
    );
    // Far away: the bounded iteration count runs out.
    assert_eq!(
        k::forward_warm(&G, &d, &v([1.0e3, -2.0e3, 1.0e3])),
        Err(KinError::NotConverged)
    );
}

#[test]
fn errors_display() {
    let s = format!("{}", KinError::StrokeLimit { leg: 2 });
    assert!(s.contains('3'), "{s}");
}

/// Issue 11: the encoder's count 0 is the stroke start, 0.25 m, which reads 0.24999999 in f32
/// and tripped `StrokeLimit`; the stroke holds within one encoder count.
#[test]
fn stroke_start_read_at_count_zero_is_inside_the_stroke() {
    let scale = agent_core::units::CountScale::reference(G.stroke.0).unwrap();
    let count = scale.resolution_m();
    assert!(k::STROKE_TOLERANCE_M >= count && k::STROKE_TOLERANCE_M < 1.01 * count);
    let d0 = scale.position_m(0);
    let r = k::forward(&G, &[d0; 3]);
    assert!(
        !matches!(r, Err(KinError::StrokeLimit { .. })),
        "{d0} m: {r:?}"
    );
    // Two counts short is outside.
    let short = G.stroke.0 - 2.0 * count;
    assert_eq!(
        k::forward(&G, &[short, d0, d0]),
        Err(KinError::StrokeLimit { leg: 0 })
    );
}
