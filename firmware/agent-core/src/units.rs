//! Encoder counts → actuator positions.
//!
//! Why `fixed` here: with a 5 mm lead and 2^14 counts/rev one count is exactly 5·2^-14 mm, so
//! `counts · lead_µm / 2^bits` is exact in binary fixed point (a multiply and a shift, no
//! division, no rounding) over the whole i32 count range, and the result is bit-identical on the
//! host and the MCU. f32 would round at every count beyond 2^24 µm·counts and a float product
//! hides where precision is lost. The exact value is converted to f32 metres once, for the
//! control math (f32 is the right tool there: the M4F has a single-precision FPU while fixed
//! division calls a 64-bit software routine).

use fixed::types::I48F16;

/// Why a scale cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleError {
    /// Lead 0, counts-per-rev exponent above 24, or a non-finite/out-of-range zero offset.
    BadParameter,
}

/// Linear actuator scaling: q = q_zero + counts · lead / 2^counts_per_rev_log2.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CountScale {
    lead_um: i64,
    bits: u32,
    /// Zero offset in µm (fixed point).
    zero_um: I48F16,
    /// lead·2^(16 − bits), the Q48.16 µm of one count, where no i32 count can make
    /// [`CountScale::position_um`] saturate (then it is one multiply-add); 0 where one can.
    exact_step: i64,
}

impl CountScale {
    /// `lead_um`: screw lead \[µm\]; `counts_per_rev_log2`: encoder resolution as a power of two;
    /// `q_zero_m`: actuator position at count 0 \[m\].
    pub fn new(lead_um: u32, counts_per_rev_log2: u8, q_zero_m: f32) -> Result<Self, ScaleError> {
        if lead_um == 0 || counts_per_rev_log2 > 24 || !q_zero_m.is_finite() {
            return Err(ScaleError::BadParameter);
        }
        let zero_um = I48F16::checked_from_num(q_zero_m * 1.0e6).ok_or(ScaleError::BadParameter)?;
        let bits = u32::from(counts_per_rev_log2);
        Ok(Self {
            lead_um: i64::from(lead_um),
            bits,
            zero_um,
            exact_step: exact_step(lead_um, bits, zero_um),
        })
    }

    /// The reference actuator: 5 mm lead, 2^14 counts/rev.
    pub fn reference(q_zero_m: f32) -> Result<Self, ScaleError> {
        Self::new(5000, 14, q_zero_m)
    }

    /// Position for `counts`, exact in fixed point \[µm\]. |counts·lead| < 2^63 always (i32 × u32),
    /// and the quotient by 2^bits keeps 16 fraction bits ≥ bits − 8… so for bits ≤ 16 it is
    /// exact; saturates rather than overflowing.
    pub fn position_um(&self, counts: i32) -> I48F16 {
        // counts·lead / 2^bits as a Q48.16 number: (counts·lead) << (16 − bits) when bits ≤ 16.
        // |i32 · u32| < 2^63: the product cannot overflow (no saturation needed).
        let raw = i64::from(counts).wrapping_mul(self.lead_um);
        let bits_q = if self.bits <= 16 {
            raw.checked_shl(16 - self.bits)
                .filter(|v| v >> (16 - self.bits) == raw)
                .unwrap_or(if raw < 0 { i64::MIN } else { i64::MAX })
        } else {
            raw >> (self.bits - 16)
        };
        I48F16::from_bits(bits_q).saturating_add(self.zero_um)
    }

    /// [`CountScale::position_um`]'s bits: one 64-bit multiply-add where no count saturates
    /// (the reference actuator's case: |counts·lead·4| < 2^47), instead of the checked shift
    /// and the saturating add (≈ 40 instructions a count on the M4F).
    #[inline(always)]
    fn position_bits(&self, counts: i32) -> i64 {
        if self.exact_step != 0 {
            // |counts·exact_step| + |zero| ≤ i64::MAX (`exact_step`): neither wraps.
            i64::from(counts)
                .wrapping_mul(self.exact_step)
                .wrapping_add(self.zero_um.to_bits())
        } else {
            self.position_um(counts).to_bits()
        }
    }

    /// Position for `counts` \[m\], f32 for the control math.
    pub fn position_m(&self, counts: i32) -> f32 {
        // `to_num::<f32>()`'s value — the Q48.16 number rounded to nearest, ties to even — as
        // the raw integer's conversion (Rust's `as` rounds the same way) scaled by 2^-16, which
        // is exact: the same bits for a fraction of the generic routine's instructions.
        let um = i64_to_f32(self.position_bits(counts)) * (1.0 / 65536.0);
        um * 1.0e-6
    }

    /// One count \[m\].
    pub fn resolution_m(&self) -> f32 {
        self.lead_um as f32 * 1.0e-6 / (1u32 << self.bits) as f32
    }
}

/// lead·2^(16 − bits) if bits ≤ 16 and |i32::MIN·lead·2^(16 − bits)| + |zero| ≤ i64::MAX (no
/// count saturates [`CountScale::position_um`], whose shift is then this product), else 0.
fn exact_step(lead_um: u32, bits: u32, zero_um: I48F16) -> i64 {
    let Some(shift) = 16u32.checked_sub(bits) else {
        return 0;
    };
    let step = u64::from(lead_um) << shift; // < 2^48
    let fits = step
        .checked_mul(1 << 31)
        .and_then(|m| m.checked_add(zero_um.to_bits().unsigned_abs()))
        .is_some_and(|m| m <= i64::MAX as u64);
    if fits { step as i64 } else { 0 }
}

/// `x as f32` (round to nearest, ties to even), bit for bit, in a third of the instructions of
/// the M4F's 64-bit software routine (`__aeabi_l2f`, ≈ 37 a call, three calls a tick): the
/// magnitude's top 32 significant bits, with the bits below them ORed into bit 0 (a sticky bit
/// under the rounding position: 24 + 2 of the 32 bits decide it), converted by the FPU's correctly
/// rounded u32 → f32, and scaled back by an exact power of two. In 32-bit words: shifts of a
/// u64 by a variable count are a dozen instructions each on the M4.
#[inline(always)]
pub fn i64_to_f32(x: i64) -> f32 {
    let m = x.unsigned_abs();
    let (high, low) = ((m >> 32) as u32, m as u32);
    let f = if high == 0 {
        low as f32
    } else {
        // m = high·2^32 + low with s = clz(high) ∈ 0..=31: its top 32 bits are m >> (32 − s).
        let s = high.leading_zeros();
        let top = (high << s) | ((low >> 1) >> (31 - s));
        let v = top | u32::from(low << s != 0);
        // 2^(32 − s), exact.
        v as f32 * f32::from_bits((127 + 32 - s) << 23)
    };
    if x < 0 { -f } else { f }
}
