//! 3-RCC: J_t against central finite differences of the f64 reference IK; the force map against
//! statics (F = J_tᵀ f_a) and virtual work; the conditioning measure against an f64 SVD.
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays
mod kin_support;
use firmware_rcc::kinematics::{self as k, RccGeometry};
use kin_support as r;
use nalgebra::Vector3;
use proptest::prelude::*;

const G: RccGeometry = RccGeometry::REFERENCE;

#[test]
fn jacobian_matches_finite_differences() {
    let mut worst = 0.0f64;
    let mut worst_ic = 0.0f64;
    let mut min_ic = f64::INFINITY;
    for p in r::grid(16, 12) {
        if r::safe_margin(&p) <= 0.0 {
            continue;
        }
        let fd = r::jacobian_fd(&p);
        let j = k::jacobian(&G, &r::to32(&p)).unwrap();
        let j64 = j.map(|v| v as f64);
        worst = worst.max((j64 - fd).amax());
        let ic_ref = r::inv_cond(&fd);
        min_ic = min_ic.min(ic_ref);
        worst_ic = worst_ic.max((k::inverse_condition(&j) as f64 - ic_ref).abs());
    }
    eprintln!(
        "RCC J_t vs FD: worst entry error {worst:.2e}; 1/cond error {worst_ic:.2e}; min 1/cond over the safe set {min_ic:.4}"
    );
    assert!(worst < 1e-6);
    assert!(worst_ic < 1e-4);
}

#[test]
fn singular_values_match_svd() {
    for p in r::grid(6, 4) {
        let Ok(j) = k::jacobian(&G, &r::to32(&p)) else {
            continue;
        };
        let sv = j.map(|v| v as f64).svd(false, false).singular_values;
        let mut s: Vec<f64> = sv.iter().copied().collect();
        s.sort_by(|a, b| b.partial_cmp(a).unwrap());
        let got = k::singular_values_3x3(&j);
        for i in 0..3 {
            assert!((got[i] as f64 - s[i]).abs() < 1e-4, "{got:?} vs {s:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, max_global_rejects: 50_000, ..ProptestConfig::default() })]
    #[test]
    fn force_map_is_statics(x in -0.2f64..0.2, y in -0.2f64..0.2, z in 0.14f64..0.5,
                            fx in -100.0f64..100.0, fy in -100.0f64..100.0, fz in -100.0f64..100.0) {
        let p = Vector3::new(x, y, z);
        prop_assume!(r::safe_margin(&p) > 1e-4);
        let f = Vector3::new(fx, fy, fz);
        let fa = k::actuator_forces(&G, &r::to32(&p), &Vector3::new(fx as f32, fy as f32, fz as f32)).unwrap();
        let fa = r::to64(&fa);
        let j = r::jacobian_fd(&p);
        // F = J_tᵀ f_a, and virtual work: f_a·ḋ = F·ṗ for ḋ = J_t ṗ.
        let back = j.transpose() * fa;
        prop_assert!((back - f).amax() < 1e-3 + 1e-5 * f.amax(), "{back:?} vs {f:?}");
        let pdot = Vector3::new(0.3, -0.2, 0.1);
        prop_assert!((fa.dot(&(j * pdot)) - f.dot(&pdot)).abs() < 1e-3);
    }
}

proptest! {
    /// The safe-set check's shortcut decides as Jacobi does: `conditioned_at_least(j, floor)` is
    /// `inverse_condition(j) >= floor`, for matrices of every conditioning (a third row near a
    /// combination of the first two gives the near-singular ones) and floors on both sides.
    #[test]
    fn the_conditioning_shortcut_decides_as_jacobi(
        a in prop::array::uniform9(-1.0f32..1.0),
        mix in (-1.0f32..1.0, -1.0f32..1.0),
        near in 0.0f32..1.0,
        floor in 0.0f32..0.6,
    ) {
        let mut j = nalgebra::Matrix3::from_row_slice(&a);
        let combo = j.row(0) * mix.0 + j.row(1) * mix.1;
        let third = combo * (1.0 - near) + j.row(2) * near;
        j.set_row(2, &third);
        prop_assert_eq!(
            agent_core::conditioning::conditioned_at_least(&j, floor),
            k::inverse_condition(&j) >= floor,
            "j {:?} floor {}", j, floor
        );
    }

    /// The shortcut's bound is one: 2|det J|/(tr JᵀJ)^{3/2} ≤ σ_min/σ_max (to rounding).
    #[test]
    fn the_conditioning_bound_is_below_the_inverse_condition(a in prop::array::uniform9(-1.0f32..1.0)) {
        let j = nalgebra::Matrix3::from_row_slice(&a);
        let tr: f64 = a.iter().map(|x| f64::from(*x) * f64::from(*x)).sum();
        let bound = 2.0 * f64::from(j.determinant().abs()) / tr.powf(1.5);
        let sv = j.map(f64::from).svd(false, false).singular_values;
        let ic = sv.min() / sv.max();
        prop_assert!(bound <= ic * (1.0 + 1e-4) + 1e-6, "bound {} 1/cond {}", bound, ic);
    }
}
