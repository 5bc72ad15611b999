//! Friction compensation: the model term and the dither.

use agent_core::friction::FrictionComp;
use nalgebra::Vector3;

#[test]
fn model_term_is_coulomb_tanh_plus_viscous() {
    let f = FrictionComp::default();
    let v = Vector3::new(0.0, 2.0e-3, -0.02);
    let out = f.forces(&v, 0, false);
    assert_eq!(out.x, 0.0);
    // At v = v_s: 2.5·tanh(1) + 31.6·0.002 = 1.90399 + 0.0632.
    assert!((out.y - (2.5 * 1f64.tanh() as f32 + 0.0632)).abs() < 1e-5);
    // Far above v_s the Coulomb term is saturated: −2.5 − 0.632.
    assert!((out.z + 3.132).abs() < 1e-4);
}

#[test]
fn dither_alternates_every_half_period_and_averages_to_zero() {
    let f = FrictionComp {
        dither_n: 6.0,
        dither_half_period: 10,
        ..FrictionComp::default()
    };
    let mut sum = 0.0;
    for k in 0..200u32 {
        let d = f.forces(&Vector3::zeros(), k, true).x;
        let expected = if (k / 10) % 2 == 0 { 6.0 } else { -6.0 };
        assert_eq!(d, expected, "tick {k}");
        sum += d;
    }
    assert_eq!(sum, 0.0);
    // Off when not asked for.
    assert_eq!(f.forces(&Vector3::zeros(), 3, false), Vector3::zeros());
}

#[test]
fn non_finite_velocity_gives_no_compensation() {
    let f = FrictionComp::default();
    let out = f.forces(&Vector3::new(f32::NAN, f32::INFINITY, 0.0), 0, false);
    assert!(out.iter().all(|x| x.is_finite()));
    assert_eq!(out, Vector3::zeros());
}

#[test]
fn validity() {
    assert!(FrictionComp::default().is_valid());
    let bad = [
        FrictionComp {
            coulomb_n: -1.0,
            ..FrictionComp::default()
        },
        FrictionComp {
            velocity_scale_m_s: 0.0,
            ..FrictionComp::default()
        },
        FrictionComp {
            dither_half_period: 0,
            ..FrictionComp::default()
        },
        FrictionComp {
            viscous_n_s_per_m: f32::NAN,
            ..FrictionComp::default()
        },
    ];
    for b in bad {
        assert!(!b.is_valid(), "{b:?}");
    }
}
