//! Encoder counts → positions: exact against integer arithmetic.

use agent_core::units::{CountScale, ScaleError};
use proptest::prelude::*;

proptest! {
    #[test]
    fn fixed_point_position_is_exact(c in any::<i32>()) {
        let s = CountScale::reference(0.25).unwrap();
        // Reference: counts · 5000 / 16384 µm = counts · 625 / 2048 µm, as an exact rational
        // compared through i128 in units of 2^-16 µm.
        let exact_q16 = (c as i128) * 625 * 32; // ·2^16/2048 = ·32
        let zero_q16 = 250_000i128 << 16;
        let got = s.position_um(c).to_bits() as i128;
        prop_assert_eq!(got, exact_q16 + zero_q16);
    }

    #[test]
    fn metres_match_the_f64_reference(c in -2_000_000i32..2_000_000) {
        let s = CountScale::reference(0.25).unwrap();
        let reference = 0.25 + c as f64 * 0.005 / 16384.0;
        let m = s.position_m(c) as f64;
        // f32 near 0.25–1 m: ulp ≤ 6e-8 m, far below one count (3e-7 m).
        prop_assert!((m - reference).abs() < 1.2e-7, "{m} vs {reference}");
    }
}

/// Marsaglia's xorshift64 from `seed`: reproducible pseudo-random words for the sweeps below.
fn xorshift(seed: u64) -> impl Iterator<Item = u64> {
    core::iter::successors(Some(seed), |&s| {
        let s = s ^ (s << 13);
        let s = s ^ (s >> 7);
        Some(s ^ (s << 17))
    })
    .skip(1)
}

#[test]
fn resolution_is_one_count() {
    let s = CountScale::reference(0.0).unwrap();
    let r = 0.005 / 16384.0;
    assert!((s.resolution_m() as f64 - r).abs() < 1e-6 * r);
}

#[test]
fn bad_scales_are_refused() {
    assert_eq!(CountScale::new(0, 14, 0.0), Err(ScaleError::BadParameter));
    assert_eq!(
        CountScale::new(5000, 25, 0.0),
        Err(ScaleError::BadParameter)
    );
    assert_eq!(
        CountScale::new(5000, 14, f32::NAN),
        Err(ScaleError::BadParameter)
    );
    assert_eq!(
        CountScale::new(5000, 14, 1.0e30),
        Err(ScaleError::BadParameter)
    );
}

#[test]
fn coarse_and_fine_encoders() {
    // 2^20 counts/rev (above the 16 fraction bits): rounds toward −∞ by at most 2^-16 µm.
    let s = CountScale::new(5000, 20, 0.0).unwrap();
    let c = 1_048_576; // one revolution
    assert!((s.position_m(c) - 0.005).abs() < 1e-9);
    // 2^0: one count per revolution.
    let s = CountScale::new(5000, 0, 0.0).unwrap();
    assert!((s.position_m(3) - 0.015).abs() < 1e-9);
}

/// The count scale's i64 → f32 conversion is Rust's `as f32`, bit for bit: at the edges, at
/// rounding ties and their neighbours at every exponent, and over a pseudo-random sweep.
#[test]
fn i64_to_f32_rounds_as_the_cast_does() {
    use agent_core::units::i64_to_f32;
    let mut xs = vec![
        0i64,
        1,
        -1,
        i64::MAX,
        i64::MIN,
        i64::MIN + 1,
        u32::MAX as i64,
    ];
    for e in 24..63 {
        let p = 1i64 << e;
        for base in [p, p + (p >> 23), p | (p - 1)] {
            let half = (p >> 24).max(1);
            for d in [
                -half - 1,
                -half,
                -half + 1,
                -1,
                0,
                1,
                half - 1,
                half,
                half + 1,
            ] {
                let x = base.wrapping_add(d);
                xs.extend([x, x.wrapping_neg()]);
            }
        }
    }
    xs.extend(
        xorshift(0x9E37_79B9_7F4A_7C15)
            .take(200_000)
            .map(|s| (s as i64) >> (s % 40)),
    );
    for x in xs {
        assert_eq!(i64_to_f32(x).to_bits(), (x as f32).to_bits(), "{x}");
    }
}

/// `position_m`'s one multiply-add (taken where no count saturates) gives the bits of the
/// checked, saturating fixed-point route, for scales on both sides of that bound (long leads,
/// coarse and fine encoders, large offsets) at the count range's edges and over a sweep.
#[test]
fn position_m_without_saturation_checks_is_the_checked_route() {
    use agent_core::units::i64_to_f32;
    let mut counts = vec![0i32, 1, -1, i32::MAX, i32::MIN, i32::MIN + 1, 16_384];
    counts.extend(
        xorshift(0x2545_F491_4F6C_DD1D)
            .take(2_000)
            .map(|s| (s as i32) >> (s % 31)),
    );
    for lead in [1u32, 5000, 65_535, 1 << 20, u32::MAX] {
        for bits in [0u8, 8, 14, 15, 16, 17, 24] {
            for zero in [0.0f32, 0.25, -0.25, 3.0e7, -3.0e7] {
                let Ok(scale) = CountScale::new(lead, bits, zero) else {
                    continue;
                };
                for &c in &counts {
                    let checked = i64_to_f32(scale.position_um(c).to_bits()) * (1.0 / 65536.0);
                    assert_eq!(
                        scale.position_m(c).to_bits(),
                        (checked * 1.0e-6).to_bits(),
                        "lead {lead} bits {bits} zero {zero} counts {c}"
                    );
                }
            }
        }
    }
}
