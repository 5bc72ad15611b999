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
            self.coulomb_n * libm::tanhf(v / self.velocity_scale_m_s)
                + self.viscous_n_s_per_m * v
                + d
        })
    }
}
