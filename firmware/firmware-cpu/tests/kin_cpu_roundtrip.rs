//! 3-CPU: IK∘DK round trips over the whole 30° ball (grid and random) against the f64 reference,
//! and the measured f32 worst case (printed; recorded in the module docs).
mod kin_support;
use firmware_cpu::kinematics::{self as k, CpuGeometry};
use kin_support as r;
use nalgebra::Vector3;
use proptest::prelude::*;

const G: CpuGeometry = CpuGeometry::REFERENCE;
/// Accuracy goal: 0.001°.
const ANG_TOL: f64 = 0.001 * std::f64::consts::PI / 180.0;

#[test]
fn grid_round_trip_and_worst_case() {
    let (mut w_ik, mut w_dk, mut w_warm) = (0.0f64, 0.0f64, 0.0f64);
    let mut n = 0;
    for rm in r::grid(36, 18, 10) {
        if r::safe_margin(&rm) <= 1e-6 {
            continue;
        }
        n += 1;
        let a = r::ik(&rm);
        let got = k::inverse(&G, &r::to32(&rm)).unwrap();
        for i in 0..3 {
            w_ik = w_ik.max((got[i] as f64 - a[i]).abs());
        }
        let rf = k::forward(&G, &r::a32(a)).unwrap_or_else(|e| panic!("forward {e} at {rm:?}"));
        w_dk = w_dk.max(r::angle_between(&r::to64(&rf), &rm));
        // Warm Newton from a guess 2° away (a tick is ~1000× less).
        let guess = r::expm(&Vector3::new(0.02, -0.02, 0.015)) * rm;
        let rw = k::forward_warm(&G, &r::a32(a), &r::to32(&guess))
            .unwrap_or_else(|e| panic!("warm {e} at {rm:?}"));
        w_warm = w_warm.max(r::angle_between(&r::to64(&rw), &rm));
    }
    eprintln!(
        "CPU f32 worst case over {n} grid orientations in the 30 deg ball: IK |a - a_ref| {:.3e} m, DK {:.3e} deg, warm-Newton (2 deg start) {:.3e} deg",
        w_ik,
        w_dk.to_degrees(),
        w_warm.to_degrees()
    );
    assert!(n > 5000);
    assert!(w_ik < 1e-7 && w_dk < ANG_TOL && w_warm < ANG_TOL);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, max_global_rejects: 50_000, ..ProptestConfig::default() })]
    #[test]
    fn random_round_trip(az in 0.0f64..std::f64::consts::TAU, cp in -1.0f64..1.0, fr in 0.0f64..1.0) {
        let rm = r::ball_point(az, cp, fr);
        prop_assume!(r::safe_margin(&rm) > 1e-6);
        let a = r::a32(r::ik(&rm));
        let rf = k::forward(&G, &a).unwrap();
        prop_assert!(r::angle_between(&r::to64(&rf), &rm) < ANG_TOL);
        let back = k::inverse(&G, &rf).unwrap();
        for (x, y) in back.iter().zip(a.iter()) {
            prop_assert!((x - y).abs() < 2e-7);
        }
    }

    #[test]
    fn warm_start_within_3_degrees(az in 0.0f64..std::f64::consts::TAU, cp in -1.0f64..1.0, fr in 0.0f64..1.0,
                                   wx in -0.03f64..0.03, wy in -0.03f64..0.03, wz in -0.03f64..0.03) {
        let rm = r::ball_point(az, cp, fr);
        prop_assume!(r::safe_margin(&rm) > 1e-6);
        let guess = r::expm(&Vector3::new(wx, wy, wz)) * rm;
        let rw = k::forward_warm(&G, &r::a32(r::ik(&rm)), &r::to32(&guess)).unwrap();
        prop_assert!(r::angle_between(&r::to64(&rw), &rm) < ANG_TOL);
    }
}
