//! The activation function: the paper's step and the smooth blends.

use agent_core::activation::{activation, blend};
use agent_core::config::ActivationParams;
use proptest::prelude::*;
use protocol::ActivationKind;

fn p(kind: ActivationKind) -> ActivationParams {
    ActivationParams {
        kind,
        switch_distance_m: 0.01,
        blend_width_m: 0.004,
    }
}

#[test]
fn step_switches_at_the_switch_distance() {
    let s = p(ActivationKind::Step);
    assert_eq!(activation(&s, 0.0101), 0.0);
    assert_eq!(activation(&s, 0.01), 1.0);
    assert_eq!(activation(&s, -0.02), 1.0);
}

#[test]
fn smooth_blends_have_the_right_ends_and_midpoint() {
    for k in [ActivationKind::Smoothstep, ActivationKind::Cosine] {
        let s = p(k);
        assert_eq!(activation(&s, 0.02), 0.0);
        assert_eq!(activation(&s, 0.01), 0.0);
        assert!((activation(&s, 0.008) - 0.5).abs() < 1e-6, "{k:?}");
        assert_eq!(activation(&s, 0.006), 1.0);
        assert_eq!(activation(&s, -0.01), 1.0);
    }
    // Smoothstep at a quarter: 3/16 − 2/64 = 0.15625; cosine: (1 − cos(π/4))/2 = 0.146447.
    assert!((activation(&p(ActivationKind::Smoothstep), 0.009) - 0.15625).abs() < 1e-5);
    assert!((activation(&p(ActivationKind::Cosine), 0.009) - 0.146_446_6).abs() < 1e-5);
}

#[test]
fn smooth_blends_are_c1_at_both_ends() {
    // One-sided slopes at the ends are ~0 (within finite-difference error).
    for k in [ActivationKind::Smoothstep, ActivationKind::Cosine] {
        let s = p(k);
        let h = 1e-5;
        let d_top = (activation(&s, 0.01 - h) - activation(&s, 0.01)) / h;
        let d_bot = (activation(&s, 0.006) - activation(&s, 0.006 + h)) / h;
        // Full slope in the middle is ~1.5/0.004 = 375 per metre; the ends are < 1 % of that.
        assert!(
            d_top.abs() < 3.0 && d_bot.abs() < 3.0,
            "{k:?}: {d_top} {d_bot}"
        );
    }
}

#[test]
fn non_finite_distance_is_position_mode() {
    for k in [
        ActivationKind::Step,
        ActivationKind::Smoothstep,
        ActivationKind::Cosine,
    ] {
        assert_eq!(activation(&p(k), f32::NAN), 0.0);
        assert_eq!(activation(&p(k), f32::INFINITY), 0.0);
    }
}

#[test]
fn blend_weights() {
    assert_eq!(blend(10.0, 2.0, 0.0), 10.0);
    assert_eq!(blend(10.0, 2.0, 1.0), 2.0);
    assert_eq!(blend(10.0, 2.0, 0.25), 8.0);
    assert_eq!(blend(10.0, 2.0, 7.0), 2.0);
}

proptest! {
    #[test]
    fn smooth_blends_are_monotone_and_bounded(a in -0.05f32..0.05, b in -0.05f32..0.05) {
        for k in [ActivationKind::Smoothstep, ActivationKind::Cosine, ActivationKind::Step] {
            let s = p(k);
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            let fl = activation(&s, lo);
            let fh = activation(&s, hi);
            prop_assert!((0.0..=1.0).contains(&fl) && (0.0..=1.0).contains(&fh));
            // Closer (smaller distance) never means less impedance.
            prop_assert!(fl >= fh - 1e-6);
        }
    }
}
