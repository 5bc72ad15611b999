//! 3-CPU: J_s and J_s·T against central finite differences of the f64 reference IK; the torque
//! map against statics; the axis-angle orientation error against Rodrigues' formula.
#![allow(clippy::needless_range_loop)]
mod kin_support;
use firmware_cpu::kinematics::{self as k, CpuGeometry};
use kin_support as r;
use nalgebra::Vector3;
use proptest::prelude::*;

const G: CpuGeometry = CpuGeometry::REFERENCE;

#[test]
fn jacobian_matches_finite_differences() {
    let mut worst = 0.0f64;
    for rm in r::grid(16, 8, 5) {
        let j = k::jacobian(&G, &r::to32(&rm));
        worst = worst.max((r::to64(&j) - r::jacobian_fd(&rm)).amax());
    }
    eprintln!("CPU J_s vs FD: worst entry error {worst:.2e} m/rad");
    assert!(worst < 1e-7);
}

#[test]
fn euler_jacobian_matches_finite_differences() {
    let mut worst = 0.0f64;
    for a in [-25.0f64, -10.0, 0.0, 7.0, 25.0] {
        for b in [-25.0f64, 0.0, 15.0, 25.0] {
            for c in [-25.0f64, -5.0, 0.0, 20.0] {
                let e = Vector3::new(a, b, c).map(f64::to_radians);
                let got = k::jacobian_euler(&G, &e.map(|x| x as f32));
                worst = worst.max((r::to64(&got) - r::euler_jacobian_fd(&e)).amax());
            }
        }
    }
    assert!(worst < 1e-7, "{worst}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    #[test]
    fn torque_map_is_statics(az in 0.0f64..std::f64::consts::TAU, cp in -1.0f64..1.0, fr in 0.0f64..1.0,
                             tx in -10.0f64..10.0, ty in -10.0f64..10.0, tz in -10.0f64..10.0) {
        let rm = r::ball_point(az, cp, fr);
        prop_assume!(r::safe_margin(&rm) > 1e-6);
        let tau = Vector3::new(tx, ty, tz);
        let fa = k::actuator_forces(&G, &r::to32(&rm), &tau.map(|x| x as f32)).unwrap().map(|x| x as f64);
        // τ = J_sᵀ f_a, and virtual work f_a·ȧ = τ·ω.
        let j = r::jacobian_fd(&rm);
        prop_assert!((j.transpose() * fa - tau).amax() < 1e-4, "{:?}", j.transpose() * fa - tau);
        let w = Vector3::new(0.2, -0.4, 0.1);
        prop_assert!((fa.dot(&(j * w)) - tau.dot(&w)).abs() < 1e-4);
    }

    #[test]
    fn orientation_error_is_the_rotation_vector(az in 0.0f64..std::f64::consts::TAU, cp in -1.0f64..1.0, fr in 0.0f64..1.0,
                                                wx in -2.0f64..2.0, wy in -2.0f64..2.0, wz in -2.0f64..2.0) {
        let rd = r::ball_point(az, cp, fr);
        let w = Vector3::new(wx, wy, wz);
        prop_assume!(w.norm() < 3.1);
        let rm = r::expm(&w) * rd;
        let err = k::orientation_error(&r::to32(&rm), &r::to32(&rd)).map(|x| x as f64);
        prop_assert!((err - w).amax() < 2e-5 * (1.0 + w.norm()), "{err:?} vs {w:?}");
    }
}

#[test]
fn orientation_error_small_and_near_pi() {
    let rd = r::ball_point(1.0, 0.3, 0.5);
    for w in [
        Vector3::new(1e-6, -2e-6, 0.5e-6),
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, 3.1),
    ] {
        let err =
            k::orientation_error(&r::to32(&(r::expm(&w) * rd)), &r::to32(&rd)).map(|x| x as f64);
        assert!((err - w).amax() < 2e-6, "{err:?} vs {w:?}");
    }
    // Exactly π: the axis is determined up to sign; the angle must be π and the result finite.
    let err = k::orientation_error(
        &r::to32(&r::rx(std::f64::consts::PI)),
        &nalgebra::Matrix3::identity(),
    );
    assert!(((err.norm() as f64) - std::f64::consts::PI).abs() < 1e-5);
    assert!((err.x.abs() as f64 - std::f64::consts::PI).abs() < 1e-5);
}
