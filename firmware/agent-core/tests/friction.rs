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

/// The Coulomb term's tanh (agent-core's own, not libm's) against f64's, over 0..12 in steps of
/// 10⁻⁴ plus the branch points, tiny and huge arguments: within 10⁻⁷ absolute and, below the
/// polynomial's 0.625, 1.5·10⁻⁷ relative (measured: 7.1·10⁻⁸ both); odd; ±1 beyond 9; no NaN
/// for an infinite argument.
#[test]
fn the_coulomb_tanh_is_accurate_and_odd() {
    let f = FrictionComp {
        coulomb_n: 1.0,
        viscous_n_s_per_m: 0.0,
        velocity_scale_m_s: 1.0,
        ..FrictionComp::default()
    };
    let tanh = |x: f32| f.forces(&Vector3::new(x, -x, 0.0), 0, false);
    let mut xs: Vec<f32> = (0..=120_000).map(|k| k as f32 * 1.0e-4).collect();
    for b in [0.625f32, 9.0] {
        xs.extend((-50..50).map(|k| f32::from_bits((b.to_bits() as i32 + k) as u32)));
    }
    xs.extend([1.0e-30, 1.0e-8, 1.0e-4, 1.0e3, f32::MAX]);
    let (mut worst_abs, mut worst_rel) = (0.0f64, 0.0f64);
    for x in xs {
        let t = tanh(x);
        assert_eq!(t.y, -t.x, "odd at {x}");
        let want = (x as f64).tanh();
        let err = (t.x as f64 - want).abs();
        worst_abs = worst_abs.max(err);
        if x < 0.625 && x > 0.0 {
            worst_rel = worst_rel.max(err / want);
        }
        if x >= 9.0 {
            assert_eq!(t.x, 1.0, "{x}");
        }
    }
    eprintln!("tanh: worst absolute error {worst_abs:e}, relative below 0.625 {worst_rel:e}");
    assert!(worst_abs <= 1.0e-7 && worst_rel <= 1.5e-7);
    assert_eq!(tanh(0.0).x, 0.0);
    // A velocity scale that makes v/v_s overflow: still ±1, not NaN.
    let tiny_scale = FrictionComp {
        velocity_scale_m_s: 1.0e-38,
        ..f
    };
    assert_eq!(
        tiny_scale.forces(&Vector3::new(1.0, -1.0, 0.0), 0, false).x,
        1.0
    );
}
