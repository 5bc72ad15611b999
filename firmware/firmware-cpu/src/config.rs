//! The 3-CPU agent's configuration: every gain and limit with its unit and a documented default
//! for the reference cell (shared/spec/mechanics.md §2, §4–5). The HIL overrides fields from the
//! scenario: `CpuAgentConfig { payload_mass_kg: .., ..CpuAgentConfig::default() }`.
//!
//! Why the default gains are what they are:
//! - Reflected inertia. Each slide actuator reflects ≈ 33 kg; at home J_s = d·(permutation), so
//!   every axis sees I ≈ 33 kg · d² = 0.33 kg·m² (+ ≈ 0.01 kg·m² of platform and part).
//!   Damping D = 2ζ√(K I), ζ = 1.
//! - Gross motion: 500 N·m/rad (ω_n ≈ 38 rad/s) on all three axes with integral 2500
//!   N·m/(rad·s) (corner 5 rad/s, well inside the Routh bound K_P K_D / I), clamped to 2 N·m.
//! - Fine motion: as stiff as gross motion, with the integral. A compliant wrist would lag its
//!   set-point by its drive friction over its stiffness (0.25 N·m at 30 N·m/rad is 0.5°, more
//!   than the whole fit at depth), and the contact moments it should yield to are below that
//!   friction: the accommodation is the translator's estimate turned into the wrist's
//!   set-point (`PegState::turn`), which only a stiff wrist follows. In the bore that stiffness
//!   is capped: the goal leads the measured orientation by ≤ 1 mrad (0.5 N·m, twice the drive
//!   friction) with the integral frozen — a two-point contact holding the hole would otherwise
//!   meet the full integral (2 N·m), a moment that jams the peg.

use crate::kinematics::CpuGeometry;
use agent_core::config::{ActuatorEncoders, LoopConfig, MotionLimits, TaskGains};
use agent_core::law::LawGains;

/// Everything the 3-CPU agent needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpuAgentConfig {
    /// Nominal geometry (the true calibration errors are unknown to the agent).
    pub geometry: CpuGeometry,
    /// The loop's parameters. Encoders: `zero_m` is the slide position at count 0 (home,
    /// a = c = 0.15 m); gains in the platform frame (u, v pitch/yaw; w roll); the velocity limit
    /// is on the angular speed \[rad/s\].
    pub control: LoopConfig,
    /// Set-point limits of the alignment rotation \[rad/s, rad/s²\].
    pub gross_limits: MotionLimits,
    /// The peg's nominal axis in W (pointing from the platform to the tip: down).
    pub peg_axis: [f32; 3],
    /// Hole mouth offset h along the platform w axis from P \[m\] (reference: 0).
    pub hole_mouth_offset_m: f32,
    /// Aligned: orientation error below this \[rad\] ...
    pub align_tolerance_rad: f32,
    /// ... and angular speed below this \[rad/s\].
    pub align_speed_rad_s: f32,
    /// Payload (platform + part) mass \[kg\] and centre of mass in the platform frame \[m\].
    pub payload_mass_kg: f32,
    pub payload_com_m: [f32; 3],
    /// Inertia each actuator reflects onto its slide axis \[kg\].
    pub reflected_mass_kg: f32,
    /// Gross + fine motion longer than this is a `Timeout` \[s\] (time, not ticks: the control
    /// period is the scenario's).
    pub timeout_s: f32,
    /// The fastest turn the translator may ask for in fine motion \[rad/s\].
    pub max_turn_rad_s: f32,
    /// In the bore the goal leads the measured orientation by at most this \[rad\] (see the
    /// module's notes and `plan`).
    pub bore_yield_rad: f32,
}

/// Gravity \[m/s²\].
pub const G: f32 = 9.81;

impl Default for CpuAgentConfig {
    fn default() -> Self {
        let geometry = CpuGeometry::REFERENCE;
        let reflected_mass_kg = 33.0;
        let inertia = reflected_mass_kg * geometry.d * geometry.d + 0.01;
        let i_eq = [inertia; 3];
        let zeta = 1.0;
        let pid = TaskGains::with_damping_ratio([500.0; 3], [2500.0; 3], i_eq, zeta);
        let impedance = pid;
        Self {
            geometry,
            control: LoopConfig::reference(
                ActuatorEncoders::reference(geometry.c),
                LawGains {
                    pid,
                    impedance,
                    integral_limit: [2.0; 3],
                    learn_rate: [0.0; 3],
                },
                1.0,
            ),
            gross_limits: MotionLimits {
                v_max: 0.2,
                a_max: 1.0,
            },
            peg_axis: [0.0, 0.0, -1.0],
            hole_mouth_offset_m: 0.0,
            align_tolerance_rad: 1.0e-3,
            align_speed_rad_s: 5.0e-3,
            payload_mass_kg: 1.0,
            payload_com_m: [0.0, 0.0, -0.02],
            reflected_mass_kg,
            timeout_s: 60.0,
            max_turn_rad_s: 0.2,
            bore_yield_rad: 1.0e-3,
        }
    }
}

impl CpuAgentConfig {
    /// True if every parameter is usable.
    pub fn is_valid(&self) -> bool {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        let n2: f32 = self.peg_axis.iter().map(|x| x * x).sum();
        self.control.is_valid()
            && self.gross_limits.is_valid()
            && self.peg_axis.iter().all(|x| x.is_finite())
            && n2 > 0.25
            && self.hole_mouth_offset_m.is_finite()
            && pos(self.align_tolerance_rad)
            && pos(self.align_speed_rad_s)
            && self.payload_mass_kg.is_finite()
            && self.payload_mass_kg >= 0.0
            && self.payload_com_m.iter().all(|x| x.is_finite())
            && pos(self.max_turn_rad_s)
            && pos(self.bore_yield_rad)
    }
}
