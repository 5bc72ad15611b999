//! f32 sine/cosine against the f64 reference.

use agent_core::trig::{cos, sin, sin_cos};
use proptest::prelude::*;

proptest! {
    #[test]
    fn matches_f64_to_a_few_ulp(x in -100.0f32..100.0) {
        let (s, c) = sin_cos(x);
        let xs = x as f64;
        prop_assert!((s as f64 - xs.sin()).abs() < 2.5e-7, "sin {x}: {s} vs {}", xs.sin());
        prop_assert!((c as f64 - xs.cos()).abs() < 2.5e-7, "cos {x}: {c} vs {}", xs.cos());
    }
}

#[test]
fn special_values() {
    assert_eq!(sin(0.0), 0.0);
    assert_eq!(cos(0.0), 1.0);
    assert!(sin(f32::NAN).is_nan() && cos(f32::INFINITY).is_nan());
    assert!((sin(core::f32::consts::FRAC_PI_2) - 1.0).abs() < 1e-7);
    assert!((cos(core::f32::consts::PI) + 1.0).abs() < 1e-7);
}
