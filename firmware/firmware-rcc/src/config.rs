//! The 3-RCC agent's configuration: every gain and limit with its unit and a documented default
//! for the reference cell (shared/spec/mechanics.md §4–5). The HIL overrides fields from the
//! scenario: `RccAgentConfig { moving_mass_kg: .., ..RccAgentConfig::default() }`.
//!
//! Why the default gains are what they are:
//! - Reflected masses. Each ball-screw actuator reflects ≈ 33 kg onto its limb axis (rotor and
//!   screw inertia through the 5 mm lead). In task space M = J_tᵀ diag(33 kg) J_t + m_platform;
//!   at the working pose p = (0, 0, 0.30) m that is ≈ 18 kg laterally and ≈ 72 kg along z (the
//!   limbs lean 56° so z sees most of it). Damping is sized on these, D = 2ζ√(K m_eq), ζ = 1.
//! - Lateral (x, y) stiffness 5e4 N/m in both modes: RCC-like (5 N per 0.1 mm of calibration
//!   error pushed into the wall, which keeps a Ø20 H7/g6 insertion in the sliding region of §3),
//!   ω_n ≈ 53 rad/s, far below the 1 kHz loop.
//! - Integral 5e5 N/(m·s): a corner ≈ K_I/K_P = 10 rad/s, 5× inside the Routh bound
//!   K_I < K_P K_D / m; clamped to 20 N laterally and 50 N in z (gravity-model error) and frozen
//!   once the tip is inside the hole (it would only wind up against the wall).
//! - z in gross motion 5e4 N/m (stiff tracking); in fine motion 1000 N/m: a 10 N insertion
//!   force is 10 mm of reference offset, so a ±1 mm position uncertainty changes the force by
//!   only ±1 N (Franka's examples use 150–200 N/m on much lighter arms).

use crate::kinematics::{self, RccGeometry};
use agent_core::config::{ActuatorEncoders, LoopConfig, MotionLimits, TaskGains};
use agent_core::law::LawGains;
use nalgebra::Vector3;

/// When the insertion is complete, and when it is stuck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndDetection {
    /// Depth counts as reached within this of the target \[m\].
    pub depth_tolerance_m: f32,
    /// Settled: speed along the axis below this \[m/s\] ...
    pub settle_speed_m_s: f32,
    /// ... for this many consecutive ticks.
    pub settle_ticks: u16,
    /// Stuck: less than `progress_min_m` of depth gained while pushing for this many ticks.
    pub stall_ticks: u16,
    /// \[m\]
    pub progress_min_m: f32,
    /// A peg stuck less deep than this below the mouth is on the face: hole not found \[m\]
    /// (deeper: jammed inside, a timeout). Larger than a 0.5 mm chamfer.
    pub entry_depth_m: f32,
    /// Stuck inside the bore: the insertion force is raised up to this factor over one stall
    /// period before the jam is declared (1 disables). In the reference cell the drives'
    /// friction holds the compliant wrist at its 0.2° calibration tilt until the two-point
    /// contact moment grows with a ≈ 20 N push.
    pub jam_force_factor: f32,
}

/// Everything the 3-RCC agent needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RccAgentConfig {
    /// Nominal geometry (the true calibration errors are unknown to the agent).
    pub geometry: RccGeometry,
    /// The loop's parameters. Encoders: `zero_m` is the limb length at count 0 (the stroke
    /// start, 0.25 m); gains in the task frame (x, y lateral, z hole axis); the velocity limit
    /// is on the tip speed \[m/s\].
    pub control: LoopConfig,
    /// Set-point limits in gross motion \[m/s, m/s²\].
    pub gross_limits: MotionLimits,
    /// Set-point limits of the descent from the pre-mate point to the switch distance.
    pub approach_limits: MotionLimits,
    /// Set-point limits in fine motion (insertion speed).
    pub insertion_limits: MotionLimits,
    /// Set-point limits near the mouth, where first contact happens: the impact force of the
    /// reflected mass is ≈ v·√(k_contact·m) (≈ 85 N at 1 mm/s on 72 kg and 1e8 N/m steel,
    /// 420 N at 5 mm/s). Default: the insertion limits. Slower is gentler but, against the
    /// drives' Coulomb friction (≈ 12 N along z in total), a slow reference builds the
    /// programmed force slowly (offset F/K_z at v_max): tune together with `end.stall_ticks`.
    pub contact_limits: MotionLimits,
    /// The contact zone: from this far above the mouth down to `end.entry_depth_m` below it \[m\].
    pub contact_zone_m: f32,
    /// Pre-mate point: this far above the hole mouth along its axis \[m\] (at least the switch
    /// distance + 5 mm is used).
    pub approach_height_m: f32,
    /// Descend once the tip is within this of the pre-mate point \[m\] ...
    pub premate_tolerance_m: f32,
    /// ... and slower than this \[m/s\].
    pub premate_speed_m_s: f32,
    /// World-frame height of the base origin \[m\] (0.38).
    pub base_height_m: f32,
    /// Peg length from the platform centre to the tip face \[m\] (0.08).
    pub peg_length_m: f32,
    /// Moving mass carried against gravity (platform + peg) \[kg\].
    pub moving_mass_kg: f32,
    /// Inertia each actuator reflects onto its limb axis \[kg\].
    pub reflected_mass_kg: f32,
    pub end: EndDetection,
    /// Gross motion longer than this is a `Timeout` \[ticks\].
    pub gross_timeout_ticks: u32,
    /// Fine motion longer than this is a `Timeout` \[ticks\].
    pub fine_timeout_ticks: u32,
}

/// Gravity \[m/s²\].
pub const G: f32 = 9.81;

/// The working pose the default gains are sized at (base frame) \[m\].
pub const WORKING_POSE: [f32; 3] = [0.0, 0.0, 0.30];

/// Task-space reflected mass diag(J_tᵀ diag(m_a) J_t) + m_p at `p` (base axes; the task axes
/// of the reference cell are the same up to sign) \[kg\]. Falls back to m_a + m_p if the pose is
/// outside the workspace.
pub fn task_mass(g: &RccGeometry, p: &Vector3<f32>, m_act: f32, m_platform: f32) -> [f32; 3] {
    match kinematics::jacobian(g, p) {
        Ok(j) => {
            let mut m = [m_platform; 3];
            for (k, mk) in m.iter_mut().enumerate() {
                let col = j.column(k);
                *mk += m_act * col.norm_squared();
            }
            m
        }
        Err(_) => [m_act + m_platform; 3],
    }
}

impl Default for RccAgentConfig {
    fn default() -> Self {
        let geometry = RccGeometry::REFERENCE;
        let moving_mass_kg = 3.0;
        let reflected_mass_kg = 33.0;
        let p = Vector3::new(WORKING_POSE[0], WORKING_POSE[1], WORKING_POSE[2]);
        let m_eq = task_mass(&geometry, &p, reflected_mass_kg, moving_mass_kg);
        let zeta = 1.0;
        let pid = TaskGains::with_damping_ratio([5.0e4; 3], [5.0e5; 3], m_eq, zeta);
        let impedance =
            TaskGains::with_damping_ratio([5.0e4, 5.0e4, 1.0e3], [5.0e5, 5.0e5, 0.0], m_eq, zeta);
        Self {
            geometry,
            control: LoopConfig::reference(
                ActuatorEncoders::reference(0.25),
                LawGains {
                    pid,
                    impedance,
                    integral_limit: [20.0, 20.0, 50.0],
                },
                0.25,
            ),
            gross_limits: MotionLimits {
                v_max: 0.05,
                a_max: 0.2,
            },
            approach_limits: MotionLimits {
                v_max: 0.01,
                a_max: 0.05,
            },
            insertion_limits: MotionLimits {
                v_max: 0.005,
                a_max: 0.05,
            },
            contact_limits: MotionLimits {
                v_max: 0.005,
                a_max: 0.05,
            },
            contact_zone_m: 1.0e-3,
            approach_height_m: 0.02,
            premate_tolerance_m: 5.0e-4,
            premate_speed_m_s: 5.0e-3,
            base_height_m: 0.38,
            peg_length_m: 0.08,
            moving_mass_kg,
            reflected_mass_kg,
            end: EndDetection {
                depth_tolerance_m: 5.0e-4,
                settle_speed_m_s: 1.0e-3,
                settle_ticks: 50,
                stall_ticks: 500,
                progress_min_m: 1.0e-4,
                entry_depth_m: 1.0e-3,
                jam_force_factor: 2.0,
            },
            gross_timeout_ticks: 30_000,
            fine_timeout_ticks: 30_000,
        }
    }
}

impl RccAgentConfig {
    /// True if every parameter is usable (finite, positive where it must be).
    pub fn is_valid(&self) -> bool {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        let e = &self.end;
        self.control.is_valid()
            && self.gross_limits.is_valid()
            && self.approach_limits.is_valid()
            && self.insertion_limits.is_valid()
            && self.contact_limits.is_valid()
            && self.contact_zone_m.is_finite()
            && self.contact_zone_m >= 0.0
            && pos(self.approach_height_m)
            && pos(self.premate_tolerance_m)
            && pos(self.premate_speed_m_s)
            && pos(self.base_height_m)
            && self.peg_length_m.is_finite()
            && self.moving_mass_kg.is_finite()
            && self.moving_mass_kg >= 0.0
            && pos(e.depth_tolerance_m)
            && pos(e.settle_speed_m_s)
            && pos(e.progress_min_m)
            && pos(e.entry_depth_m)
            && e.jam_force_factor.is_finite()
            && e.jam_force_factor >= 1.0
            && e.jam_force_factor <= 5.0
            && e.settle_ticks > 0
            && e.stall_ticks > 0
    }
}
