//! One ball-screw actuator: current-mode servo drive + motor + ball screw, on the actuator's axis
//! coordinate q (limb length of the 3-RCC, slide of the 3-CPU).
//!
//! - Command: duty ∈ [−1, 1] = fraction of the peak current, plus enable. Disabled → the bridge
//!   is off, zero current at once. A non-finite duty latches a drive fault (zero current) until the
//!   drive is disabled.
//! - Current loop: first order, di/dt = (i_cmd − i)/τ; integrated exactly over each sub-step (the
//!   command is constant over a control tick), and the sub-step uses the exact mean current.
//! - Thrust: f = k_t i · 2π η / lead. Speed limit: above 90 % of the maximum speed the current in
//!   the direction of motion tapers to zero at the maximum (the drive's velocity limiter; braking
//!   current is always allowed).
//! - Inertia: (J_rotor + J_screw)(2π/lead)² on the axis (≈ 56.7 kg for the reference drive).
//! - Friction: viscous b v plus Coulomb F_c with a pre-sliding spring (stick: −k ξ − c v, slip:
//!   ±F_c), so a drive at rest holds a load below F_c exactly (elasto-plastic / Cundall–Strack).
//! - End stops: stiff spring + damper beyond the stroke, one-sided (never pulls), finite always.
//! - Encoder: counts = floor((q − q_zero)/(lead/counts_per_rev)), saturated to i32.
use crate::params::{DriveParams, EncoderParams};
use std::f64::consts::PI;

/// One drive reduced to its actuator axis: the quantities the integrator uses, derived from the
/// drive's [`DriveParams`], its stroke and the mass on its axis.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveAxis {
    /// peak current (duty = 1)
    pub i_peak: f64,
    /// thrust per ampere: k_t · 2π η / lead
    pub thrust_per_amp: f64,
    /// reflected rotor + screw inertia on the axis
    pub m_reflected: f64,
    /// current-loop time constant
    pub tau: f64,
    /// maximum axis speed
    pub v_max: f64,
    /// Coulomb friction force on the axis
    pub coulomb: f64,
    /// viscous friction on the axis
    pub viscous: f64,
    /// pre-sliding stiffness
    pub k_fric: f64,
    /// pre-sliding damping (critically damped on the reflected mass)
    pub c_fric: f64,
    /// stroke [min, max]
    pub stroke: [f64; 2],
    /// end stop stiffness
    pub k_stop: f64,
    /// end stop damping
    pub c_stop: f64,
}

impl DriveAxis {
    /// Parameters for an axis with stroke `stroke` and `m_axis` (total mass on the axis, for the
    /// damping of the stop and the friction spring); `friction_scale` = 1 + friction error.
    pub fn new(c: &DriveParams, stroke: [f64; 2], m_axis: f64, friction_scale: f64) -> DriveAxis {
        let g = 2.0 * PI / c.lead_m; // rad per metre
        let k_fric = c.friction_stiffness_n_per_m;
        DriveAxis {
            i_peak: c.peak_torque_n_m / c.torque_constant_n_m_per_a,
            thrust_per_amp: c.torque_constant_n_m_per_a * g * c.efficiency,
            m_reflected: Self::reflected_mass(c),
            tau: c.current_loop_time_constant_s,
            v_max: c.max_speed_rpm / 60.0 * c.lead_m,
            coulomb: c.coulomb_torque_n_m * g * friction_scale,
            viscous: c.viscous_n_m_s_per_rad * g * g * friction_scale,
            k_fric,
            c_fric: 2.0 * (k_fric * m_axis).sqrt(),
            stroke,
            k_stop: c.end_stop_stiffness_n_per_m,
            c_stop: 2.0 * c.end_stop_damping_ratio * (c.end_stop_stiffness_n_per_m * m_axis).sqrt(),
        }
    }

    /// (J_rotor + J_screw)(2π/lead)².
    pub fn reflected_mass(c: &DriveParams) -> f64 {
        let g = 2.0 * PI / c.lead_m;
        (c.rotor_inertia_kg_m2 + c.screw_inertia_kg_m2) * g * g
    }

    /// Peak thrust.
    pub fn peak_thrust(&self) -> f64 {
        self.i_peak * self.thrust_per_amp
    }
}

/// Per-tick exponential factors of the current loop for a sub-step dt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentStep {
    /// e^{−dt/τ}
    pub decay: f64,
    /// mean over the sub-step of (1 − e^{−t/τ}): i_mean = i_cmd + (i − i_cmd)·mean_decay
    pub mean_decay: f64,
}

impl CurrentStep {
    /// Factors for sub-step `dt`.
    pub fn new(tau: f64, dt: f64) -> CurrentStep {
        let x = dt / tau;
        let decay = libm::exp(-x);
        CurrentStep {
            decay,
            mean_decay: (1.0 - decay) / x,
        }
    }
}

/// State of one drive.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveState {
    /// motor current
    pub current: f64,
    /// commanded current this tick
    pub i_cmd: f64,
    /// pre-sliding deflection of the Coulomb friction
    pub xi: f64,
    /// latched fault
    pub fault: bool,
    /// enabled
    pub enabled: bool,
}

impl DriveState {
    /// Apply a command for the coming tick.
    pub fn command(&mut self, p: &DriveAxis, duty: f64, enable: bool) {
        if !enable {
            self.enabled = false;
            self.fault = false;
            self.current = 0.0;
            self.i_cmd = 0.0;
            return;
        }
        self.enabled = true;
        if !duty.is_finite() {
            self.fault = true;
        }
        if self.fault {
            self.current = 0.0;
            self.i_cmd = 0.0;
        } else {
            self.i_cmd = duty.clamp(-1.0, 1.0) * p.i_peak;
        }
    }

    /// Axis force over a sub-step at position q, velocity v (drive thrust + friction + end stop),
    /// advancing the current loop and the friction state.
    pub fn force(&mut self, p: &DriveAxis, cs: &CurrentStep, q: f64, v: f64, dt: f64) -> f64 {
        let i_mean = self.i_cmd + (self.current - self.i_cmd) * cs.mean_decay;
        self.current = self.i_cmd + (self.current - self.i_cmd) * cs.decay;
        let mut i_eff = i_mean;
        if i_eff * v > 0.0 {
            let taper = ((p.v_max - v.abs()) / (0.1 * p.v_max)).clamp(0.0, 1.0);
            i_eff *= taper;
        }
        let thrust = i_eff * p.thrust_per_amp;
        self.friction(p, v, dt) + thrust + end_stop(p, q, v)
    }

    /// Friction force (advances the pre-sliding state).
    pub fn friction(&mut self, p: &DriveAxis, v: f64, dt: f64) -> f64 {
        let mut f = -p.viscous * v;
        if p.coulomb > 0.0 {
            self.xi += v * dt;
            let lim = p.coulomb / p.k_fric;
            if self.xi.abs() >= lim {
                self.xi = lim.copysign(self.xi);
                f -= p.coulomb.copysign(self.xi);
            } else {
                f += (-p.k_fric * self.xi - p.c_fric * v).clamp(-p.coulomb, p.coulomb);
            }
        } else {
            self.xi = 0.0;
        }
        f
    }

    /// Energy stored in the friction spring.
    pub fn spring_energy(&self, p: &DriveAxis) -> f64 {
        if p.coulomb > 0.0 {
            0.5 * p.k_fric * self.xi * self.xi
        } else {
            0.0
        }
    }
}

/// End-stop force (one-sided spring + damper beyond the stroke).
pub fn end_stop(p: &DriveAxis, q: f64, v: f64) -> f64 {
    if q < p.stroke[0] {
        (p.k_stop * (p.stroke[0] - q) - p.c_stop * v).max(0.0)
    } else if q > p.stroke[1] {
        (-p.k_stop * (q - p.stroke[1]) - p.c_stop * v).min(0.0)
    } else {
        0.0
    }
}

/// Elastic energy in an end stop.
pub fn end_stop_energy(p: &DriveAxis, q: f64) -> f64 {
    let x = if q < p.stroke[0] {
        p.stroke[0] - q
    } else if q > p.stroke[1] {
        q - p.stroke[1]
    } else {
        0.0
    };
    0.5 * p.k_stop * x * x
}

/// Incremental encoder on an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoder {
    /// axis position at count 0
    pub zero: f64,
    /// axis travel per count
    pub count: f64,
}

impl Encoder {
    /// Encoder with the given resolution and zero.
    pub fn new(e: &EncoderParams, lead: f64, zero: f64) -> Encoder {
        Encoder {
            zero,
            count: lead / f64::from(e.counts_per_rev),
        }
    }

    /// Counts a real encoder would show at axis position q (floor, saturating).
    pub fn counts(&self, q: f64) -> i32 {
        let c = ((q - self.zero) / self.count).floor();
        if c.is_nan() { 0 } else { c as i32 }
    }
}
