//! 3-RCC: IK∘DK round trips over the whole safe workspace (grid and random) against the f64
//! reference, and the measured f32 worst case (printed; recorded in the module docs).
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays
mod kin_support;
use firmware_rcc::kinematics::{self as k, RccGeometry};
use kin_support as r;
use nalgebra::Vector3;
use proptest::prelude::*;

const G: RccGeometry = RccGeometry::REFERENCE;
/// Accuracy goal: 1 µm.
const POS_TOL: f64 = 1e-6;

fn lengths32(p: &Vector3<f64>) -> [f32; 3] {
    let (d, _, _) = r::ik(p);
    [d[0] as f32, d[1] as f32, d[2] as f32]
}

/// Uniform over the disc ρ < e at height z.
fn cyl(u: f64, ang: f64, z: f64) -> Vector3<f64> {
    let rho = r::E * u.sqrt();
    Vector3::new(rho * ang.cos(), rho * ang.sin(), z)
}

#[test]
fn grid_round_trip_and_worst_case() {
    let (mut w_ik, mut w_dk, mut w_warm) = (0.0f64, 0.0f64, 0.0f64);
    let mut n = 0;
    for p in r::grid(30, 24) {
        if r::safe_margin(&p) <= 1e-5 {
            continue;
        }
        n += 1;
        // IK: f32 code vs f64 reference.
        let (d, _, _) = r::ik(&p);
        let j = k::inverse(&G, &r::to32(&p)).unwrap();
        for i in 0..3 {
            w_ik = w_ik.max((j.d[i] as f64 - d[i]).abs());
        }
        // DK (robust) of the exact lengths (rounded to f32) vs the pose.
        let dl = lengths32(&p);
        let pf = k::forward(&G, &dl).unwrap_or_else(|e| panic!("forward {e} at {p:?}"));
        w_dk = w_dk.max((r::to64(&pf) - p).amax());
        // Warm Newton from a 5 mm offset (a tick's worth of motion is ~1000× less).
        let guess = r::to32(&(p + Vector3::new(0.005, -0.003, 0.002)));
        let pw = k::forward_warm(&G, &dl, &guess).unwrap_or_else(|e| panic!("warm {e} at {p:?}"));
        w_warm = w_warm.max((r::to64(&pw) - p).amax());
    }
    eprintln!(
        "RCC f32 worst case over {n} safe grid points: IK |d - d_ref| {:.3e} m, DK |p - p_ref| {:.3e} m, warm-Newton (5 mm start) {:.3e} m",
        w_ik, w_dk, w_warm
    );
    assert!(n > 3000, "only {n} grid points in the safe set");
    assert!(w_ik < POS_TOL && w_dk < POS_TOL && w_warm < POS_TOL);
}

#[test]
fn warm_newton_iterations_from_a_tick_step() {
    // One control tick at 0.5 m/s moves 0.5 mm: Newton must land within 1 µm.
    let p = Vector3::new(0.07, -0.05, 0.33);
    let guess = r::to32(&(p + Vector3::new(0.0003, 0.0003, -0.0002)));
    let pw = k::forward_warm(&G, &lengths32(&p), &guess).unwrap();
    assert!((r::to64(&pw) - p).amax() < POS_TOL);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_global_rejects: 50_000, ..ProptestConfig::default() })]
    #[test]
    fn random_round_trip(u in 0.0f64..1.0, ang in 0.0f64..std::f64::consts::TAU, z in 0.15f64..0.46) {
        let p = cyl(u, ang, z);
        prop_assume!(r::safe_margin(&p) > 1e-5);
        let dl = lengths32(&p);
        let pf = k::forward(&G, &dl).unwrap();
        prop_assert!((r::to64(&pf) - p).amax() < POS_TOL, "DK {pf:?} vs {p:?}");
        // IK of the DK result reproduces the lengths.
        let j = k::inverse(&G, &pf).unwrap();
        for i in 0..3 {
            prop_assert!((j.d[i] - dl[i]).abs() < 1e-6);
        }
    }

    #[test]
    fn warm_start_anywhere_within_5mm(u in 0.0f64..1.0, ang in 0.0f64..std::f64::consts::TAU, z in 0.15f64..0.46,
                                      dx in -0.005f64..0.005, dy in -0.005f64..0.005, dz in -0.005f64..0.005) {
        let p = cyl(u, ang, z);
        prop_assume!(r::safe_margin(&p) > 1e-5);
        let guess = r::to32(&(p + Vector3::new(dx, dy, dz)));
        let pw = k::forward_warm(&G, &lengths32(&p), &guess).unwrap();
        prop_assert!((r::to64(&pw) - p).amax() < POS_TOL);
    }
}
