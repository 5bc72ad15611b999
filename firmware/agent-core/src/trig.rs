//! Single-precision sine and cosine that stay in f32. `libm::sinf`/`cosf` are ports of musl,
//! whose kernels and argument reduction compute in f64: on the M4F (single-precision FPU) that
//! pulls in the soft-float `__aeabi_d*` routines. Here: reduction by multiples of π/2 in f32
//! (Cody–Waite two-part π/2, exact for |x| < 400 rad; inputs are control angles), then Taylor
//! polynomials on [−π/4, π/4] (truncation < 2e-11, far below f32's 6e-8 ulp at 1).

// Cody–Waite split of π/2: HI has 16 significant bits (0x3FC9_0F80), so k·HI is exact for
// |k| < 2^8 and x − k·HI loses nothing; LO = π/2 − HI carries the rest.
const FRAC_PI_2_HI: f32 = 1.570_785_5;
const FRAC_PI_2_LO: f32 = 1.080_433_4e-5;
const TWO_OVER_PI: f32 = core::f32::consts::FRAC_2_PI;

fn sin_kernel(x: f32) -> f32 {
    let x2 = x * x;
    // x − x³/3! + x⁵/5! − x⁷/7! + x⁹/9!
    x * (1.0
        + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))))
}

fn cos_kernel(x: f32) -> f32 {
    let x2 = x * x;
    // 1 − x²/2! + x⁴/4! − x⁶/6! + x⁸/8! − x¹⁰/10!
    1.0 + x2
        * (-0.5
            + x2 * (1.0 / 24.0
                + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0 + x2 * (-1.0 / 3_628_800.0)))))
}

/// `libm::roundf(t)` (nearest, halves away from zero), bit for bit, in a few FPU instructions
/// instead of the library's bit manipulation: below 2^23 the truncation `t as i32` and the
/// remainder t − trunc(t) are exact, and the sign copy keeps roundf's −0 for t in (−½, −0].
fn round_half_away(t: f32) -> f32 {
    if t.is_nan() || libm::fabsf(t) >= 8_388_608.0 {
        return t; // 2^23 and beyond: already an integer (or NaN, ∞)
    }
    let i = t as i32;
    let f = t - i as f32;
    let i = if f >= 0.5 {
        i + 1
    } else if f <= -0.5 {
        i - 1
    } else {
        i
    };
    libm::copysignf(i as f32, t)
}

/// (sin x, cos x) in f32. Non-finite x gives (NaN, NaN), as `f32::sin` does.
pub fn sin_cos(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let t = x * TWO_OVER_PI;
    if libm::fabsf(t) < 0.5 {
        // Quadrant 0, the control angles' usual case: k = ±0, and the reduction below is
        // x + 0 (−0 becomes +0, every other x itself): the same bits without the rounding.
        let r = x + 0.0;
        return (sin_kernel(r), cos_kernel(r));
    }
    let k = round_half_away(t);
    let r = (x - k * FRAC_PI_2_HI) - k * FRAC_PI_2_LO;
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    // Quadrant k mod 4 (k is an integer-valued f32; `as` saturates, and & 3 keeps it in range).
    // i32, not i64: the M4F converts f32 → i32 in one instruction, f32 → i64 in a library call;
    // the two differ only beyond |x| = 2^31·π/2, far outside the reduction's exact range.
    match (k as i32) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin x in f32.
pub fn sin(x: f32) -> f32 {
    sin_cos(x).0
}

/// cos x in f32.
pub fn cos(x: f32) -> f32 {
    sin_cos(x).1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The general reduction, for the quadrant-0 shortcut to be checked against.
    fn sin_cos_reduced(x: f32) -> (f32, f32) {
        let k = round_half_away(x * TWO_OVER_PI);
        let r = (x - k * FRAC_PI_2_HI) - k * FRAC_PI_2_LO;
        let (s, c) = (sin_kernel(r), cos_kernel(r));
        match (k as i32) & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    #[test]
    fn the_quadrant_zero_shortcut_is_the_general_reduction_bit_for_bit() {
        // Every 1009th bit pattern below π/4 + a margin and every one next to π/4 (where the
        // shortcut ends), both signs (zeros and subnormals among them).
        let quarter = core::f32::consts::FRAC_PI_4.to_bits();
        let near = (quarter - 256..quarter + 256).map(f32::from_bits);
        let sweep = (0..quarter + 1_000_000).step_by(1009).map(f32::from_bits);
        for x in near.chain(sweep).flat_map(|x| [x, -x]) {
            let (a, b) = (sin_cos(x), sin_cos_reduced(x));
            assert_eq!(
                (a.0.to_bits(), a.1.to_bits()),
                (b.0.to_bits(), b.1.to_bits()),
                "{x:e}"
            );
        }
    }

    #[test]
    fn round_half_away_is_libms_roundf() {
        // Every 97th bit pattern, both signs: all exponents, the halves and the 2^23 edge among
        // them, plus the values next to the halves explicitly.
        let mut bits = 0u32;
        while bits < 0x8000_0000 {
            for t in [f32::from_bits(bits), -f32::from_bits(bits)] {
                if t.is_nan() {
                    // sin_cos never rounds a NaN (it returns first); both give a NaN.
                    assert!(round_half_away(t).is_nan());
                    continue;
                }
                assert_eq!(
                    round_half_away(t).to_bits(),
                    libm::roundf(t).to_bits(),
                    "{t:e}"
                );
            }
            bits += 97;
        }
        for h in [0.5f32, 1.5, 2.5, 8_388_607.5, 4_194_303.5] {
            for t in [
                h,
                f32::from_bits(h.to_bits() - 1),
                f32::from_bits(h.to_bits() + 1),
            ] {
                for t in [t, -t] {
                    assert_eq!(
                        round_half_away(t).to_bits(),
                        libm::roundf(t).to_bits(),
                        "{t:e}"
                    );
                }
            }
        }
    }
}
