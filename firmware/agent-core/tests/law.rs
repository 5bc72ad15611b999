//! The control law's terms by hand-computed cases (paper Eq. 19).

use agent_core::config::TaskGains;
use agent_core::law::{Law, LawGains, LawInput, actuator_efforts};
use nalgebra::{Matrix3, Vector3};

fn gains() -> LawGains {
    LawGains {
        pid: TaskGains {
            kp: [100.0, 200.0, 300.0],
            ki: [10.0, 0.0, 0.0],
            kd: [1.0, 2.0, 3.0],
        },
        impedance: TaskGains {
            kp: [100.0, 200.0, 30.0],
            ki: [0.0; 3],
            kd: [1.0, 2.0, 0.5],
        },
        integral_limit: [5.0, 5.0, 5.0],
        learn_rate: [0.0; 3],
    }
}

fn input(e: [f32; 3], ed: [f32; 3], f: f32) -> LawInput {
    LawInput {
        e: Vector3::from(e),
        e_dot: Vector3::from(ed),
        f,
        feedforward: Vector3::zeros(),
        freeze_integral: false,
        saturated: [0; 3],
        cruising: false,
    }
}

// A non-symmetric "Jᵀ" so that rows and columns cannot be confused.
fn jt() -> Matrix3<f32> {
    Matrix3::new(1.0, 2.0, 0.0, 0.0, 1.0, 0.0, 3.0, 0.0, 1.0)
}

#[test]
fn zero_error_gives_gravity_compensation_only() {
    let mut law = Law::default();
    let g = Vector3::new(12.5, -3.0, 40.0);
    for f in [0.0, 0.3, 1.0] {
        let w = law.wrench(&gains(), &input([0.0; 3], [0.0; 3], f), 0.001);
        assert_eq!(w, Vector3::zeros());
        assert_eq!(actuator_efforts(&g, &jt(), &w), g);
    }
}

#[test]
fn unit_error_gives_stiffness_through_jt() {
    // e = (0, 1, 0) m, f = 0: F = −K_P e = (0, −200, 0); τ = g + Jᵀ F = g + (−400, −200, 0).
    let mut law = Law::default();
    let g = Vector3::new(1.0, 2.0, 3.0);
    let w = law.wrench(&gains(), &input([0.0, 1.0, 0.0], [0.0; 3], 0.0), 0.001);
    assert_eq!(w, Vector3::new(0.0, -200.0, 0.0));
    let tau = actuator_efforts(&g, &jt(), &w);
    assert_eq!(tau, Vector3::new(1.0 - 400.0, 2.0 - 200.0, 3.0));
}

#[test]
fn unit_rate_gives_damping_through_jt() {
    let mut law = Law::default();
    let w = law.wrench(&gains(), &input([0.0; 3], [0.0, 0.0, 1.0], 0.0), 0.001);
    assert_eq!(w, Vector3::new(0.0, 0.0, -3.0));
    // Jᵀ column 3 = (0, 0, 1).
    assert_eq!(
        actuator_efforts(&Vector3::zeros(), &jt(), &w),
        Vector3::new(0.0, 0.0, -3.0)
    );
}

#[test]
fn activation_blends_stiffness_linearly() {
    // z: K_P(f) = (1 − f)·300 + f·30; at f = 0.5 → 165.
    let mut law = Law::default();
    let w = law.wrench(&gains(), &input([0.0, 0.0, 1.0], [0.0; 3], 0.5), 0.001);
    assert!((w.z + 165.0).abs() < 1e-4, "{w:?}");
    let w = law.wrench(&gains(), &input([0.0, 0.0, 1.0], [0.0; 3], 1.0), 0.001);
    assert!((w.z + 30.0).abs() < 1e-5);
}

#[test]
fn integral_accumulates_then_clamps_at_its_limit() {
    let mut law = Law::default();
    let g = gains();
    let dt = 0.01;
    // e_x = 0.5: each tick adds K_I e dt = 10·0.5·0.01 = 0.05 N to the integral term.
    for n in 1..=20 {
        let w = law.wrench(&g, &input([0.5, 0.0, 0.0], [0.0; 3], 0.0), dt);
        let expected = -(100.0 * 0.5 + 0.05 * n as f32);
        assert!(
            (w.x - expected).abs() < 1e-4,
            "tick {n}: {} vs {expected}",
            w.x
        );
    }
    // Keep pushing far longer: the integral term never exceeds the 5 N limit (anti-windup) …
    for _ in 0..10_000 {
        law.wrench(&g, &input([0.5, 0.0, 0.0], [0.0; 3], 0.0), dt);
    }
    let w = law.wrench(&g, &input([0.5, 0.0, 0.0], [0.0; 3], 0.0), dt);
    assert!((w.x + (50.0 + 5.0)).abs() < 1e-3, "{}", w.x);
    // … and it unwinds at once when the error reverses (no stored excess).
    let w = law.wrench(&g, &input([-0.5, 0.0, 0.0], [0.0; 3], 0.0), dt);
    assert!((w.x - (50.0 - 5.0 + 0.05)).abs() < 1e-3, "{}", w.x);
}

#[test]
fn frozen_or_saturated_integrator_does_not_grow() {
    let g = gains();
    let mut law = Law::default();
    let mut inp = input([0.5, 0.0, 0.0], [0.0; 3], 0.0);
    inp.freeze_integral = true;
    for _ in 0..100 {
        law.wrench(&g, &inp, 0.01);
    }
    assert_eq!(law.integral, Vector3::zeros());
    // Saturated toward −x (where −K_I∫e pushes for e > 0): integration skipped.
    inp.freeze_integral = false;
    inp.saturated = [-1, 0, 0];
    for _ in 0..100 {
        law.wrench(&g, &inp, 0.01);
    }
    assert_eq!(law.integral, Vector3::zeros());
    // Saturated the other way: integrating is allowed (it pulls out of saturation).
    inp.saturated = [1, 0, 0];
    law.wrench(&g, &inp, 0.01);
    assert!(law.integral.x > 0.0);
}

#[test]
fn learned_integral_force_survives_the_switch_to_impedance() {
    // Gross motion learns 2 N of bias on x; at f = 1 (K_I = 0) it stays as a constant force
    // instead of vanishing (a step in force at the switch).
    let g = gains();
    let mut law = Law::default();
    // 40 ticks × K_I e dt = 40 × 10 · 0.5 · 0.01 = 2 N.
    for _ in 0..40 {
        law.wrench(&g, &input([0.5, 0.0, 0.0], [0.0; 3], 0.0), 0.01);
    }
    let learned = law.integral.x;
    assert!((learned - 2.0).abs() < 1e-3, "{learned}");
    let w = law.wrench(&g, &input([0.0; 3], [0.0; 3], 1.0), 0.01);
    assert!((w.x + learned).abs() < 1e-6);
    assert_eq!(law.integral.x, learned);
}

#[test]
fn impedance_mode_has_no_integral_where_ki_is_zero() {
    let mut law = Law::default();
    for _ in 0..100 {
        law.wrench(&gains(), &input([1.0, 1.0, 1.0], [0.0; 3], 1.0), 0.01);
    }
    let w = law.wrench(&gains(), &input([1.0, 1.0, 1.0], [0.0; 3], 1.0), 0.01);
    assert_eq!(w, Vector3::new(-100.0, -200.0, -30.0));
}

#[test]
fn validity_rejects_negative_or_nan_gains() {
    let mut g = gains();
    assert!(g.is_valid());
    g.pid.kp[1] = -1.0;
    assert!(!g.is_valid());
    let mut g = gains();
    g.impedance.kd[2] = f32::NAN;
    assert!(!g.is_valid());
    let mut g = gains();
    g.integral_limit[0] = f32::INFINITY;
    assert!(!g.is_valid());
}

#[test]
fn critical_damping_formula() {
    // D = 2ζ√(K m): K = 5e4 N/m, m = 18 kg, ζ = 1 → 2·√9e5 = 1897.37 N·s/m.
    let g = TaskGains::with_damping_ratio([5.0e4; 3], [0.0; 3], [18.0; 3], 1.0);
    assert!((g.kd[0] - 1897.367).abs() < 0.01);
}
