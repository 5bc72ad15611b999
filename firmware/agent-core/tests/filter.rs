//! Velocity from quantised positions.

use agent_core::filter::DiffFilter;
use nalgebra::Vector3;

#[test]
fn constant_velocity_of_a_quantised_ramp_is_recovered() {
    // 20 mm/s along x, sampled at 1 kHz and quantised to 0.305 µm counts.
    let q = 0.005 / 16384.0;
    let dt = 0.001f32;
    let v = 0.02f64;
    let mut f = DiffFilter::new(100.0, dt);
    let mut est = Vector3::zeros();
    for k in 0..2000 {
        let x = (v * k as f64 * 1e-3 / q).floor() * q;
        est = f.update(&Vector3::new(x as f32, 0.0, 0.0), dt);
    }
    assert!((est.x as f64 - v).abs() < 0.01 * v, "{est:?}");
    assert!(est.y == 0.0 && est.z == 0.0);
}

#[test]
fn first_sample_and_reset_start_from_rest() {
    let mut f = DiffFilter::new(100.0, 0.001);
    assert_eq!(
        f.update(&Vector3::new(1.0, 2.0, 3.0), 0.001),
        Vector3::zeros()
    );
    f.update(&Vector3::new(1.1, 2.0, 3.0), 0.001);
    assert!(f.vel.x > 0.0);
    f.reset();
    assert_eq!(
        f.update(&Vector3::new(5.0, 5.0, 5.0), 0.001),
        Vector3::zeros()
    );
}

#[test]
fn filter_step_response_matches_first_order_lag() {
    // A unit velocity step: after n samples the estimate is 1 − αⁿ, α = exp(−2π f_c dt).
    let dt = 0.001f32;
    let fc = 50.0f32;
    let alpha = (-2.0 * std::f64::consts::PI * fc as f64 * dt as f64).exp();
    let mut f = DiffFilter::new(fc, dt);
    f.update(&Vector3::zeros(), dt);
    let mut x = 0.0f32;
    for n in 1..=10 {
        x += 1.0 * dt;
        let e = f.update(&Vector3::new(x, 0.0, 0.0), dt);
        let expected = 1.0 - alpha.powi(n);
        assert!(
            (e.x as f64 - expected).abs() < 1e-3,
            "n={n}: {} vs {expected}",
            e.x
        );
    }
}
