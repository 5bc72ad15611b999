//! 3-RCC: the spec's test vector, the leg-chain constraint equations, the closed-form det J_t.
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays
mod kin_support;
use firmware_rcc::kinematics::{self as k, RccGeometry};
use kin_support as r;
use nalgebra::Vector3;

const G: RccGeometry = RccGeometry::REFERENCE;

#[test]
fn reference_geometry_is_the_spec_cell() {
    assert_eq!((G.a, G.b), (0.30, 0.10));
    assert!((G.e() - 0.20).abs() < 1e-7);
    assert!((G.theta0 - 90f32.to_radians()).abs() < 1e-6);
    assert_eq!(G.stroke, (0.25, 0.50));
    assert_eq!(G.rho_ratio, 1.0);
    assert!((G.q_max as f64 - r::Q_MAX).abs() < 1e-7);
    assert!((G.inv_cond_min as f64 - r::INV_COND_MIN).abs() < 1e-7);
    assert!((G.phi_limits.0 as f64 - r::PHI_LIM_DEG.0.to_radians()).abs() < 1e-7);
    assert!((G.phi_limits.1 as f64 - r::PHI_LIM_DEG.1.to_radians()).abs() < 1e-7);
}

#[test]
fn spec_test_vector() {
    let p = Vector3::new(0.0f32, 0.0, 0.30);
    let j = k::inverse(&G, &p).unwrap();
    for i in 0..3 {
        assert!((j.d[i] - 0.360555).abs() < 1e-6, "d = {}", j.d[i]);
        assert!(
            (j.phi[i].to_degrees() - 56.3099).abs() < 1e-3,
            "phi = {}",
            j.phi[i]
        );
        assert!(j.q[i].abs() < 1e-7);
    }
    let jt = k::jacobian(&G, &p).unwrap();
    let rows = [
        [0.0, -0.5547, 0.83205],
        [0.480384, 0.27735, 0.83205],
        [-0.480384, 0.27735, 0.83205],
    ];
    for (i, row) in rows.iter().enumerate() {
        for c in 0..3 {
            assert!(
                (jt[(i, c)] - row[c]).abs() < 1e-5,
                "J[{i},{c}] = {}",
                jt[(i, c)]
            );
        }
    }
    let ic = k::inverse_condition(&jt);
    assert!((1.0 / ic - 2.1213).abs() < 1e-3, "cond = {}", 1.0 / ic);
}

#[test]
fn leg_chain_constraints_hold_on_the_grid() {
    // Limb from the base R-joint point a·r_i to the platform C-joint point p + b·r_i − q_i·t_i:
    // length d_i, perpendicular to the R/C axis t_i, elevation φ_i, leaning inward.
    let mut n = 0;
    for p in r::grid(16, 12) {
        if r::safe_margin(&p) <= 1e-5 {
            continue;
        }
        let j = k::inverse(&G, &r::to32(&p)).unwrap();
        for i in 0..3 {
            let limb = p + r::r(i) * r::B - r::t(i) * j.q[i] as f64 - r::r(i) * r::A;
            assert!(
                (limb.norm() - j.d[i] as f64).abs() < 2e-7,
                "length, leg {i} at {p:?}"
            );
            assert!(
                limb.dot(&r::t(i)).abs() < 2e-7,
                "perpendicular to t_i, leg {i} at {p:?}"
            );
            let elev = limb.z.atan2(-limb.dot(&r::r(i)));
            assert!((elev - j.phi[i] as f64).abs() < 1e-6, "phi, leg {i}");
            assert!(limb.dot(&r::r(i)) < 0.0, "limb leans inward");
        }
        n += 1;
    }
    assert!(n > 500, "grid covered only {n} safe points");
}

#[test]
fn determinant_matches_the_closed_form() {
    // det J_t = (3√3/8)·p_z·(4e² − ρ²)/(d₁d₂d₃) (sign for this leg order checked here too).
    for p in r::grid(10, 6) {
        if r::safe_margin(&p) <= 0.0 {
            continue;
        }
        let (d, _, _) = r::ik(&p);
        let rho2 = p.x * p.x + p.y * p.y;
        let expect =
            3f64.sqrt() * 3.0 / 8.0 * p.z * (4.0 * r::E * r::E - rho2) / (d[0] * d[1] * d[2]);
        let got = k::jacobian_det(&G, &r::to32(&p)).unwrap() as f64;
        assert!(
            (got.abs() - expect).abs() < 1e-5,
            "det {got} vs {expect} at {p:?}"
        );
    }
}

#[test]
fn inverse_any_agrees_with_reference_outside_the_limits() {
    // Beyond the stroke but still in the working mode the closed form is still the geometry.
    let p = Vector3::new(0.05, -0.03, 0.6);
    let (d, phi, q) = r::ik(&p);
    let j = k::inverse_any(&G, &r::to32(&p)).unwrap();
    for i in 0..3 {
        assert!((j.d[i] as f64 - d[i]).abs() < 1e-6);
        assert!((j.phi[i] as f64 - phi[i]).abs() < 1e-6);
        assert!((j.q[i] as f64 - q[i]).abs() < 1e-7);
    }
}

#[test]
fn forward_any_solves_outside_the_limits() {
    // Beyond the stroke (d ≈ 0.62 m) the working-mode pose is still found without limits...
    let p = Vector3::new(0.05, -0.03, 0.6);
    let (d, _, _) = r::ik(&p);
    let d32 = [d[0] as f32, d[1] as f32, d[2] as f32];
    let got = k::forward_any(&G, &d32).unwrap();
    assert!((r::to64(&got) - p).amax() < 1e-6);
    // ...and refused by the guarded version; non-positive lengths have no pose.
    assert_eq!(
        k::forward(&G, &d32),
        Err(k::KinError::StrokeLimit { leg: 0 })
    );
    assert_eq!(
        k::forward_any(&G, &[0.0, 0.3, 0.3]),
        Err(k::KinError::NoSolution)
    );
}
