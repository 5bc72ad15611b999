//! Configuration types shared by both agents. Every gain and limit is a parameter with a
//! documented unit; each agent's `config` module gives the reference cell's defaults and why.

use crate::friction::FrictionComp;
use crate::law::LawGains;
use crate::supervision::TaskParams;
use protocol::{ActivationKind, FaultReason};

/// Diagonal task-space gains for one control mode, per task axis (x, y, z of the task frame).
/// Units: translator N/m, N/(m·s), N·s/m; wrist N·m/rad, N·m/(rad·s), N·m·s/rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskGains {
    /// Stiffness K_P.
    pub kp: [f32; 3],
    /// Integral gain K_I (0 disables the integrator on that axis).
    pub ki: [f32; 3],
    /// Damping K_D.
    pub kd: [f32; 3],
}

impl TaskGains {
    /// Gains of a mass-spring-damper with stiffness `kp`, damping ratio `zeta` on the (reflected)
    /// task-space mass `m_eq`: K_D = 2ζ√(K m_eq).
    pub fn with_damping_ratio(kp: [f32; 3], ki: [f32; 3], m_eq: [f32; 3], zeta: f32) -> Self {
        let mut kd = [0.0; 3];
        for ((d, k), m) in kd.iter_mut().zip(kp.iter()).zip(m_eq.iter()) {
            *d = critical_damping(*k, *m, zeta);
        }
        Self { kp, ki, kd }
    }

    /// True if every gain is finite and non-negative.
    pub fn is_valid(&self) -> bool {
        self.kp
            .iter()
            .chain(self.ki.iter())
            .chain(self.kd.iter())
            .all(|g| g.is_finite() && *g >= 0.0)
    }
}

/// D = 2ζ√(K m): the damping that gives ratio ζ to stiffness K acting on mass m.
pub fn critical_damping(k: f32, m: f32, zeta: f32) -> f32 {
    2.0 * zeta * libm::sqrtf((k * m).max(0.0))
}

/// Encoder and screw scaling of a machine's three actuators (all alike).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorEncoders {
    /// Screw lead \[µm\] (5 mm).
    pub lead_um: u32,
    /// Encoder counts per revolution as a power of two (2^14).
    pub counts_per_rev_log2: u8,
    /// Actuator position at count 0 \[m\] (the 3-RCC: a limb length; the 3-CPU: a slide position).
    pub zero_m: f32,
}

impl ActuatorEncoders {
    /// The reference actuators: 5 mm lead, 2^14 counts/rev, position `zero_m` at count 0.
    pub fn reference(zero_m: f32) -> Self {
        Self {
            lead_um: 5000,
            counts_per_rev_log2: 14,
            zero_m,
        }
    }
}

/// Velocity/acceleration limits of a set-point trajectory (m/s, m/s² or rad/s, rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    pub v_max: f32,
    pub a_max: f32,
}

impl MotionLimits {
    pub fn is_valid(&self) -> bool {
        self.v_max.is_finite() && self.a_max.is_finite() && self.v_max > 0.0 && self.a_max > 0.0
    }
}

/// The activation function f that blends PID (f = 0) into impedance (f = 1) as the mutual z
/// distance falls below the switch distance. The scenario's `ScenarioParams` overrides it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivationParams {
    pub kind: ActivationKind,
    /// Mutual z distance where fine motion starts \[m\] (paper: 0.01).
    pub switch_distance_m: f32,
    /// Width of the smooth blends below the switch distance \[m\] (unused by `Step`).
    pub blend_width_m: f32,
}

impl Default for ActivationParams {
    fn default() -> Self {
        Self {
            kind: ActivationKind::Step,
            switch_distance_m: 0.01,
            blend_width_m: 0.004,
        }
    }
}

impl ActivationParams {
    pub fn is_valid(&self) -> bool {
        self.switch_distance_m.is_finite()
            && self.switch_distance_m > 0.0
            && self.blend_width_m.is_finite()
            && (self.blend_width_m > 0.0 || self.kind == ActivationKind::Step)
    }
}

/// What a safe stop does with the drives.
///
/// The ball screws are back-drivable and the plant has no brakes, so a de-energised translator
/// drops onto whatever is below it (the part, at up to 140 N). A fault the agent can still control
/// — its sensors and drives work, its numbers are finite — is therefore a controlled stop that
/// stays energised (IEC 60204-1 category 2): back off from the contact, then hold. A fault that
/// leaves it blind or its drives in doubt removes the power (category 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SafeStop {
    /// De-energise the drives (duty 0, enable low) on every fault.
    Disable,
    /// Hold the pose at the fault (position loop + gravity compensation) on a fault the agent
    /// can still control ([`SafeStop::holds_on`]); disable on the others.
    Hold,
    /// As `Hold`, but first back off to where the machine says contact is released (the
    /// translator: along the hole axis, out of the part).
    #[default]
    RetractAndHold,
}

impl SafeStop {
    /// Whether the drives stay energised after a fault for `reason`.
    pub fn holds_on(self, reason: FaultReason) -> bool {
        use FaultReason as F;
        let controllable = match reason {
            // Blind, or the drives or the numbers in doubt: power off.
            F::PlantSilent
            | F::StaleFrame
            | F::RepeatedFrame
            | F::DriveFault
            | F::NonFinite
            | F::EmergencyStop
            | F::BadParameter => false,
            // The machine still measures itself: hold the last measured pose.
            F::None
            | F::Singularity
            | F::StrokeLimit
            | F::VelocityLimit
            | F::ForceLimit
            | F::PeerSilent
            | F::Unreachable
            | F::HoleNotFound
            | F::Timeout
            | F::Jammed
            | F::Collision
            // The encoders and drives are the board's own, not on the bus.
            | F::BusOff => true,
        };
        self != SafeStop::Disable && controllable
    }
}

/// Supervision: timing, watchdogs and what a fault does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisionConfig {
    /// Control period \[µs\] (the plant's tick).
    pub period_us: u32,
    /// Plant or peer silence longer than this is a fault \[ms\] (Franka: 20 ms), converted to
    /// ticks of `period_us` ([`SupervisionConfig::watchdog_ticks`]).
    pub watchdog_ms: u8,
    /// This many consecutive ticks whose encoder sample is stale or repeated is a fault.
    pub max_stale_ticks: u8,
    /// What the drives do in fault.
    pub safe_stop: SafeStop,
    /// Status frame every N ticks (and on every state change).
    pub status_every: u16,
    /// Heartbeat every N ticks.
    pub heartbeat_every: u16,
    /// Telemetry every N ticks (0 = never).
    pub telemetry_every: u16,
}

impl Default for SupervisionConfig {
    fn default() -> Self {
        Self {
            period_us: 1000,
            watchdog_ms: 20,
            max_stale_ticks: 3,
            safe_stop: SafeStop::RetractAndHold,
            status_every: 10,
            heartbeat_every: 10,
            telemetry_every: 1,
        }
    }
}

impl SupervisionConfig {
    pub fn is_valid(&self) -> bool {
        self.period_us > 0
            && self.watchdog_ms > 0
            && u32::from(self.watchdog_ms) * 1000 >= self.period_us
            && self.max_stale_ticks > 0
            && self.status_every > 0
            && self.heartbeat_every > 0
    }

    /// Control period \[s\].
    pub fn dt(&self) -> f32 {
        self.period_us as f32 * 1e-6
    }

    /// The watchdog limit in ticks of this period.
    pub fn watchdog_ticks(&self) -> u32 {
        ticks_in(u32::from(self.watchdog_ms) * 1000, self.period_us)
    }
}

/// Whole ticks of `period_us` in `duration_us`, at least 1: how a limit given in time becomes
/// the tick count the loop counts, so it means the same time at any period.
pub fn ticks_in(duration_us: u32, period_us: u32) -> u32 {
    (duration_us / period_us.max(1)).max(1)
}

/// Whole ticks of the control period `dt_s` in `seconds`, at least 1: [`ticks_in`] for the
/// limits the machines' configurations give in seconds (f32 on the target: the quotient is
/// truncated, so a limit of n periods may count n − 1 ticks). An infinite time is `u32::MAX`
/// ticks (never reached by a counter compared with `>`); a NaN or non-positive time or period, 1.
pub fn ticks_in_s(seconds: f32, dt_s: f32) -> u32 {
    if dt_s > 0.0 && seconds > 0.0 {
        // `as` saturates: +∞ → u32::MAX
        ((seconds / dt_s) as u32).max(1)
    } else {
        1
    }
}

/// The drives: force ↔ duty scaling and the force limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveConfig {
    /// Actuator thrust at duty 1 (peak current) \[N\]: 1.91 N·m · 2π·0.9 / 5 mm ≈ 2160 N.
    pub peak_force_n: f32,
    /// Commands above this are clamped \[N\].
    pub force_limit_n: f32,
    /// Clamped for this long \[ms\] (consecutive ticks) is a `ForceLimit` fault.
    pub force_saturation_ms: u16,
}

impl Default for DriveConfig {
    fn default() -> Self {
        Self {
            peak_force_n: 2160.0,
            force_limit_n: 1500.0,
            force_saturation_ms: 50,
        }
    }
}

impl DriveConfig {
    pub fn is_valid(&self) -> bool {
        self.peak_force_n.is_finite()
            && self.peak_force_n > 0.0
            && self.force_limit_n.is_finite()
            && self.force_limit_n > 0.0
            && self.force_limit_n <= self.peak_force_n
    }
}

/// The agent loop's part of a machine's configuration: what every agent is configured with,
/// whichever machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    pub encoder: ActuatorEncoders,
    pub supervision: SupervisionConfig,
    pub drive: DriveConfig,
    /// Activation, insertion force and depth (the scenario's `ScenarioParams` overrides them).
    pub task: TaskParams,
    /// PID (gross) and impedance (fine) gains in the machine's task frame.
    pub gains: LawGains,
    /// Velocity filter cut-off \[Hz\].
    pub velocity_cutoff_hz: f32,
    /// A measured speed above this is a `VelocityLimit` fault \[m/s or rad/s: the machine's
    /// velocity coordinates\].
    pub velocity_limit: f32,
    /// Drive friction compensation (nominal drive friction; optional dither).
    pub friction: FrictionComp,
}

impl LoopConfig {
    /// The reference cell's loop parameters with the machine's `encoder`, `gains` and
    /// `velocity_limit`: 1 kHz supervision, the reference drives and task, a 100 Hz velocity
    /// filter, the reference drives' friction.
    pub fn reference(encoder: ActuatorEncoders, gains: LawGains, velocity_limit: f32) -> Self {
        Self {
            encoder,
            supervision: SupervisionConfig::default(),
            drive: DriveConfig::default(),
            task: TaskParams::default(),
            gains,
            velocity_cutoff_hz: 100.0,
            velocity_limit,
            friction: FrictionComp::default(),
        }
    }

    /// True if the gains, filter, limit, friction and encoder zero are usable (supervision,
    /// drive and task are checked by the supervision).
    pub fn is_valid(&self) -> bool {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        self.gains.is_valid()
            && pos(self.velocity_cutoff_hz)
            && self.friction.is_valid()
            && pos(self.velocity_limit)
            && self.encoder.zero_m.is_finite()
    }
}
