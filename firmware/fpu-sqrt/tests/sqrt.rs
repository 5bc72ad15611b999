//! The host path is libm's; these pin down the IEEE cases both paths must give.

use fpu_sqrt::{norm3, sqrtf};

#[test]
fn special_values_are_ieee() {
    assert_eq!(sqrtf(0.0).to_bits(), 0.0f32.to_bits());
    assert_eq!(sqrtf(-0.0).to_bits(), (-0.0f32).to_bits());
    assert_eq!(sqrtf(f32::INFINITY), f32::INFINITY);
    assert!(sqrtf(-1.0).is_nan());
    assert!(sqrtf(f32::NAN).is_nan());
    assert!(sqrtf(f32::NEG_INFINITY).is_nan());
    assert_eq!(sqrtf(4.0), 2.0);
}

#[test]
fn it_is_the_correctly_rounded_root() {
    // r = sqrt(x) correctly rounded iff (r − ½ulp)² ≤ x ≤ (r + ½ulp)², checked in f64 (exact
    // for these products).
    let mut bits = 1u32;
    while bits < 0x7F80_0000 {
        let x = f32::from_bits(bits);
        let r = sqrtf(x);
        let (lo, hi) = (
            (f64::from(r) + f64::from(f32::from_bits(r.to_bits() - 1))) / 2.0,
            (f64::from(r) + f64::from(f32::from_bits(r.to_bits() + 1))) / 2.0,
        );
        let x = f64::from(x);
        assert!(lo * lo <= x && x <= hi * hi, "sqrt({x:e}) = {r:e}");
        bits += 0x1357;
    }
}

#[test]
fn norm3_gives_nalgebras_bits() {
    // A deterministic spread of magnitudes and signs (xorshift).
    let mut state = 0x2545_F491u32;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        let e = (state >> 24) as i32 % 40 - 20;
        (state as f32 / u32::MAX as f32 - 0.5) * 2.0f32.powi(e)
    };
    for _ in 0..100_000 {
        let (x, y, z) = (next(), next(), next());
        let want = nalgebra::Vector3::new(x, y, z).norm();
        assert_eq!(
            norm3(x, y, z).to_bits(),
            want.to_bits(),
            "({x:e}, {y:e}, {z:e})"
        );
    }
}
