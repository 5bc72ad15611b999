//! Drive friction compensation. The ball-screw drives have Coulomb friction (2.5–5 N on the
//! axis from preload and motor; the reference plant: 0.002 N·m → 2.5 N) and viscous friction
//! (≈ 32 N·s/m); against the low impedance gains of fine motion that is enough to freeze the
//! wrist (a 0.24 N·m two-point contact moment against three slides' friction at 0.1 m) and to
//! stall a slow peg (three limbs' friction along z vs a 10 N programmed force). Two standard remedies,
//! both per actuator and both bounded:
//! - model feedforward f = F_c·tanh(q̇ / v_s) + b·q̇ with q̇ the actuator velocity the set-point
//!   asks for (the agents pass J·ẋ_ref): smooth, free of encoder noise, and non-zero exactly
//!   when the drives must break away from rest — on the measured velocity it would be zero
//!   there, and the peg stalled in free air (measured with 5 N drives: 12.5 N of z friction >
//!   a 10 N programmed force).
//!   The nominal friction of the drive; the true one differs and is unknown;
//! - an optional dither (off by default): a square wave of amplitude A alternating every
//!   `dither_half_period` ticks, which keeps the drives out of stiction so small contact forces
//!   can move them. It averages to zero force; its position ripple is ≈ A/(m ω²). It must move
//!   the drive beyond the friction's pre-sliding range (F_c / k_bristle ≈ 0.5 µm in the
//!   reference plant) or the bristles absorb it: 6 N at 250 Hz on 33 kg (0.07 µm) did nothing,
//!   6 N at 50 Hz (1.8 µm, `dither_half_period` 10) let a 0.2°-tilted hole realign in the HIL.
//!   The feedforward does not help where the set-point is still (the compliant wrist in fine
//!   motion): that is what the dither is for.

use nalgebra::Vector3;

/// Friction compensation parameters (per actuator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionComp {
    /// Nominal Coulomb friction \[N\] (0 disables). Default: the reference drive's 0.002 N·m
    /// through the 5 mm lead (2.5 N).
    pub coulomb_n: f32,
    /// Nominal viscous friction \[N·s/m\].
    pub viscous_n_s_per_m: f32,
    /// Velocity over which the Coulomb term reaches 76 % (tanh 1) \[m/s\]. Not smaller: one
    /// encoder count per tick is 0.3 mm/s of velocity noise, which the tanh turns into force
    /// noise (≈ 0.4 N at 2 mm/s).
    pub velocity_scale_m_s: f32,
    /// Dither amplitude \[N\] (0 disables).
    pub dither_n: f32,
    /// Ticks per half period of the dither square wave (≥ 1).
    pub dither_half_period: u16,
    /// Dither only in fine motion (contact), not in free motion.
    pub dither_fine_only: bool,
}

impl Default for FrictionComp {
    fn default() -> Self {
        Self {
            coulomb_n: 2.5,
            viscous_n_s_per_m: 31.6,
            velocity_scale_m_s: 2.0e-3,
            dither_n: 0.0,
            dither_half_period: 10,
            dither_fine_only: true,
        }
    }
}

impl FrictionComp {
    pub fn is_valid(&self) -> bool {
        let nonneg = |v: f32| v.is_finite() && v >= 0.0;
        nonneg(self.coulomb_n)
            && nonneg(self.viscous_n_s_per_m)
            && self.velocity_scale_m_s.is_finite()
            && self.velocity_scale_m_s > 0.0
            && nonneg(self.dither_n)
            && self.dither_half_period > 0
    }

    /// The compensating actuator forces for (set-point) actuator velocities `q_dot` \[m/s\] at control tick
    /// `tick`, with the dither on if `dither`.
    pub fn forces(&self, q_dot: &Vector3<f32>, tick: u32, dither: bool) -> Vector3<f32> {
        let d = if dither && self.dither_n > 0.0 {
            let phase = (tick / u32::from(self.dither_half_period.max(1))) & 1;
            if phase == 0 {
                self.dither_n
            } else {
                -self.dither_n
            }
        } else {
            0.0
        };
        q_dot.map(|v| {
            let v = if v.is_finite() { v } else { 0.0 };
            self.coulomb_n * tanh(v / self.velocity_scale_m_s) + self.viscous_n_s_per_m * v + d
        })
    }
}

/// tanh x to within 10⁻⁷ (absolute, and relative below 0.625: 7.1·10⁻⁸ measured), odd, NaN for
/// NaN, ±1 beyond ±9 (tanh 9 = 1 − 3·10⁻⁸). Cephes' single-precision method: an odd polynomial
/// below 0.625, 1 − 2/(e^{2|x|} + 1) above with e^y as 2ⁿ·p(r), r = y − n ln 2 (ln 2 in two
/// parts: r is exact). For the friction feed-forward, three a tick: `libm::tanhf` (through
/// `expm1f`, which handles every range) took ≈ 55 instructions a call on the M4F, this ≈ 25.
// `!(a < 9.0)`: one comparison also takes the NaN out of the fast path.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn tanh(x: f32) -> f32 {
    let a = x.abs();
    if !(a < 9.0) {
        // ±1, and a NaN stays one.
        return if a.is_nan() { x } else { 1.0f32.copysign(x) };
    }
    let t = if a < 0.625 {
        let z = a * a;
        ((((-5.704_988_7e-3 * z + 2.063_909e-2) * z - 5.373_971_6e-2) * z + 1.333_144_2e-1) * z
            - 3.333_328e-1)
            * z
            * a
            + a
    } else {
        1.0 - 2.0 / (exp_0_18(2.0 * a) + 1.0)
    };
    t.copysign(x)
}

/// e^y for y in [1.25, 18] (Cephes `expf`, its coefficients as f32: relative error ≈ 1 ulp): n = ⌊y/ln 2 + ½⌋ ≤ 26,
/// so 2ⁿ is a normal f32 built from its exponent bits.
fn exp_0_18(y: f32) -> f32 {
    let n = (y * core::f32::consts::LOG2_E + 0.5) as u32;
    let nf = n as f32;
    let r = (y - nf * 0.693_359_4) + nf * 2.121_944_4e-4;
    let p = (((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2)
        * r
        + 1.666_666_5e-1)
        * r
        + 0.5)
        * (r * r)
        + r
        + 1.0;
    p * f32::from_bits((n + 127) << 23)
}
