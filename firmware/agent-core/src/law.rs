//! The control law, written once for both agents and any 3-DOF task (paper Eq. 19 and Fig. 8):
//!
//!   τ = g(q) + Jᵀ F,   F = −[K_P(f) e + K_D(f) ė + ∫K_I(f) e dt] + F_ff
//!
//! e = x − x_d and ė in the task frame, Jᵀ the map from a task-frame wrench to actuator forces
//! (for a parallel machine with J: q̇ → ẋ this is Jᵀ; the agents build it from their
//! kinematics), g(q) the actuator forces that hold the payload against gravity. Each gain is the
//! activation blend (1 − f)·PID + f·impedance per task axis: f = 0 is the gross-motion Cartesian
//! PID with gravity compensation, f = 1 the fine-motion impedance.
//!
//! Integral action with anti-windup: the integral term is clamped per axis to a force limit, it
//! stops integrating in the direction that would push a saturated actuator further, and it can be
//! frozen (e.g. when the peg is inside the hole, where the wall — not the set-point — decides the
//! lateral position and an integrator would only wind up against it).

use crate::activation::blend;
use crate::config::TaskGains;
use nalgebra::{Matrix3, Vector3};

/// The blended gains of the two modes and the integral clamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawGains {
    /// Gross motion (f = 0): Cartesian PID.
    pub pid: TaskGains,
    /// Fine motion (f = 1): impedance.
    pub impedance: TaskGains,
    /// Largest magnitude of the integral term per axis \[N or N·m\].
    pub integral_limit: [f32; 3],
    /// Per axis, 0 or the rate \[N/(m·s)\] at which that axis's integral learns only while the
    /// set-point cruises (moves at a constant speed), in every mode, instead of at K_I(f) always.
    /// At rest the integral learns the drives' static friction, whatever side the last motion
    /// left it on (≈ 6 N along the translator's z), and keeps it as a bias in fine motion, where
    /// the friction feed-forward supplies the friction again: the tip runs ahead of a guarded
    /// set-point. Accelerating, it learns the inertia's lag. Cruising, the error is what the
    /// model misses at speed: the gravity model's error (the limbs' weight), the friction's.
    pub learn_rate: [f32; 3],
}

impl LawGains {
    pub fn is_valid(&self) -> bool {
        self.pid.is_valid()
            && self.impedance.is_valid()
            && self
                .integral_limit
                .iter()
                .all(|l| l.is_finite() && *l >= 0.0)
            && self.learn_rate.iter().all(|r| r.is_finite() && *r >= 0.0)
    }

    /// The gains in effect at activation `f`: (K_P, K_I, K_D).
    pub fn at(&self, f: f32) -> ([f32; 3], [f32; 3], [f32; 3]) {
        let mut kp = [0.0; 3];
        let mut ki = [0.0; 3];
        let mut kd = [0.0; 3];
        for i in 0..3 {
            // Constant indices into [_; 3]: no panic path.
            kp[i] = blend(self.pid.kp[i], self.impedance.kp[i], f);
            ki[i] = blend(self.pid.ki[i], self.impedance.ki[i], f);
            kd[i] = blend(self.pid.kd[i], self.impedance.kd[i], f);
        }
        (kp, ki, kd)
    }
}

/// One tick's inputs to the law (task frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawInput {
    /// Position error e = x − x_d \[m or rad\].
    pub e: Vector3<f32>,
    /// Error rate ė \[m/s or rad/s\].
    pub e_dot: Vector3<f32>,
    /// Activation f ∈ \[0, 1\].
    pub f: f32,
    /// Feed-forward wrench (e.g. nothing; the insertion force is programmed through the
    /// reference) \[N or N·m\].
    pub feedforward: Vector3<f32>,
    /// Stop integrating this tick (the integral keeps its value).
    pub freeze_integral: bool,
    /// Per axis: the actuators were saturated last tick in the direction the integral would
    /// push (+1 / −1), 0 if not saturated. Integration that would deepen it is skipped.
    pub saturated: [i8; 3],
    /// The set-point cruises this tick (see [`LawGains::learn_rate`]).
    pub cruising: bool,
}

/// The law's state: the integral term, stored as a force (N or N·m) rather than as ∫e, so
/// that blending K_I toward an impedance mode without integral action changes how fast it
/// integrates, not what it has learned: the gravity-model correction found in gross motion
/// stays as a constant bias in fine motion instead of dropping out at the switch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Law {
    /// ∫K_I(f) e dt per task axis \[N or N·m\].
    pub integral: Vector3<f32>,
}

impl Law {
    /// Clears the integral (on mode changes that move the set-point discontinuously).
    pub fn reset(&mut self) {
        self.integral = Vector3::zeros();
    }

    /// The task-frame wrench F = −[K_P e + K_D ė + ∫K_I e] + F_ff for this tick, integrating
    /// first (with the anti-windup rules). Non-finite inputs leave the integral untouched; the
    /// caller rejects a non-finite result.
    pub fn wrench(&mut self, g: &LawGains, input: &LawInput, dt: f32) -> Vector3<f32> {
        let (kp, ki, kd) = g.at(input.f);
        let mut out = Vector3::zeros();
        for i in 0..3 {
            let e = input.e[i];
            let ed = input.e_dot[i];
            let lim = g.integral_limit[i];
            let rate = match g.learn_rate[i] {
                r if r > 0.0 && input.cruising => r,
                r if r > 0.0 => 0.0,
                _ => ki[i],
            };
            let step = rate * e * dt;
            if step.is_finite() && step != 0.0 && !input.freeze_integral {
                // The integral term −∫K_I e pushes along −sign(step); skip a step that would
                // push further into an actuator that is already saturated that way.
                let pushes = if step > 0.0 { -1 } else { 1 };
                if input.saturated[i] != pushes {
                    self.integral[i] = crate::clampf(self.integral[i] + step, -lim, lim);
                }
            }
            out[i] = -(kp[i] * e + kd[i] * ed + self.integral[i]) + input.feedforward[i];
        }
        out
    }
}

/// τ = g(q) + Jᵀ F: actuator forces from the gravity forces and the task wrench.
pub fn actuator_efforts(
    gravity: &Vector3<f32>,
    jt: &Matrix3<f32>,
    wrench: &Vector3<f32>,
) -> Vector3<f32> {
    gravity + jt * wrench
}
