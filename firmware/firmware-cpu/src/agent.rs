//! The 3-CPU agent (wrist, carries the hole part): the shared agent loop around [`CpuMachine`],
//! which adds the wrist's kinematics, its planners ([`crate::plan`]) and its `HolePose` frames:
//! the hole mouth pose in W from its nominal kinematics, every tick.
//!
//! The set-point is a rotation vector φ relative to the orientation latched last, R_ref =
//! exp(φ) R_start. The orientation error is the axis-angle vector of R R_refᵀ, expressed in the
//! platform frame (u, v: pitch and yaw about axes normal to the hole axis; w: roll about it),
//! never Euler-angle differences; the platform frame is the task frame in every mode.

use crate::config::{CpuAgentConfig, G};
use crate::kinematics::{self, KinError};
use agent_core::AgentLoop;
use agent_core::config::LoopConfig;
use agent_core::machine::{Axes, ForceMap, Machine, Outbox};
use agent_core::trajectory::Tracker;
use core::cell::Cell;
use nalgebra::{Matrix3, Vector3};
use protocol::{AgentState, FaultReason, HolePose, Message, MessageId, Node, PegState, Phase};

/// The 3-CPU agent: one `Agent::tick` per control period.
pub type CpuAgent = AgentLoop<CpuMachine>;

/// Rotation exp(\[φ\]×) (Rodrigues), for a rotation vector φ \[rad\].
pub fn exp_rotation(phi: &Vector3<f32>) -> Matrix3<f32> {
    let th = agent_core::norm(phi);
    if th.is_nan() || th <= 1.0e-9 {
        return Matrix3::identity();
    }
    let k = phi / th;
    let kx = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    let (s, c) = agent_core::trig::sin_cos(th);
    Matrix3::identity() + kx * s + kx * kx * (1.0 - c)
}

/// The orientation whose w axis is `n` (unit) reached from home by the smallest rotation.
pub fn align_w_to(n: &Vector3<f32>) -> Matrix3<f32> {
    let z = Vector3::z();
    let c = z.dot(n).clamp(-1.0, 1.0);
    let ax = z.cross(n);
    let s = agent_core::norm(&ax);
    if s.is_nan() || s <= 1.0e-9 {
        return Matrix3::identity();
    }
    exp_rotation(&(ax * (libm::atan2f(s, c) / s)))
}

/// What the 3-CPU adds to the agent loop.
pub struct CpuMachine {
    pub(crate) config: CpuAgentConfig,
    /// The orientation latched last: the set-point is relative to it.
    pub(crate) start: Matrix3<f32>,
    /// The aligned orientation the wrist steers to.
    pub(crate) target: Matrix3<f32>,
    /// The set-point's goal: the orientation error of `target` from `start` (an axis-angle
    /// with an atan2), kept with them rather than recomputed every tick.
    pub(crate) goal: Vector3<f32>,
    /// Whether the last `HolePose` reported the hole aligned.
    pub(crate) aligned: bool,
    /// The last set-point's orientation and the bits of the rotation vector it stands for
    /// (relative to `start`, cleared when that moves): a set-point at rest (reached, held,
    /// inserted) is not exponentiated again every tick.
    setpoint_memo: Cell<Option<([u32; 3], Matrix3<f32>)>>,
    /// The bits of the rotation the warm Newton built last (a NaN matrix's before the first: no
    /// guess matches them).
    euler_key: Cell<[[u32; 3]; 3]>,
    /// That rotation's Euler angles and their sines and cosines: the next tick's Newton starts
    /// from them when its guess is that rotation, instead of re-deriving them from it (separate
    /// cells, no `Option`: ≈ 60 instructions a tick less on the M4F).
    euler_memo: Cell<(Vector3<f32>, kinematics::EulerTrig)>,
}

impl CpuMachine {
    /// The configuration in use.
    pub fn config(&self) -> &CpuAgentConfig {
        &self.config
    }

    /// The aligned orientation the wrist steers to.
    pub fn target(&self) -> Matrix3<f32> {
        self.target
    }

    /// The orientation a set-point stands for.
    pub fn setpoint(&self, sp: &Tracker) -> Matrix3<f32> {
        let key = sp.pos.data.0[0].map(f32::to_bits);
        // Word by word: `==` on the arrays is a `memcmp` call (≈ 85 instructions on the M4F).
        if let Some((k, r_ref)) = self.setpoint_memo.get()
            && k.iter().zip(key.iter()).all(|(a, b)| a == b)
        {
            return r_ref;
        }
        let r_ref = exp_rotation(&sp.pos) * self.start;
        self.setpoint_memo.set(Some((key, r_ref)));
        r_ref
    }

    /// Whether the last `HolePose` reported the hole aligned.
    pub fn aligned(&self) -> bool {
        self.aligned
    }
}

impl Machine for CpuMachine {
    const NODE: Node = Node::Cpu;
    type Config = CpuAgentConfig;
    type Pose = Matrix3<f32>;
    type KinError = KinError;
    type Peer = PegState;

    fn new(config: CpuAgentConfig) -> Self {
        let n = -Vector3::new(config.peg_axis[0], config.peg_axis[1], config.peg_axis[2]);
        let target = agent_core::try_normalize(&n, 1.0e-6)
            .map(|n| align_w_to(&n))
            .unwrap_or_else(Matrix3::identity);
        let start = Matrix3::identity();
        Self {
            config,
            start,
            target,
            goal: kinematics::orientation_error(&target, &start),
            aligned: false,
            setpoint_memo: Cell::new(None),
            euler_key: Cell::new([[f32::NAN.to_bits(); 3]; 3]),
            euler_memo: Cell::new((
                Vector3::zeros(),
                kinematics::EulerTrig::of(&Vector3::zeros()),
            )),
        }
    }

    fn control(&self) -> &LoopConfig {
        &self.config.control
    }

    fn config_valid(&self) -> bool {
        self.config.is_valid()
    }

    fn forward(&self, a: &[f32; 3]) -> Result<Matrix3<f32>, KinError> {
        kinematics::forward(&self.config.geometry, a)
    }

    fn forward_warm(&self, a: &[f32; 3], guess: &Matrix3<f32>) -> Result<Matrix3<f32>, KinError> {
        let key = self.euler_key.get();
        // Word by word: `==` on the arrays is a `memcmp` call.
        let hit = key
            .as_flattened()
            .iter()
            .zip(guess.data.0.as_flattened().iter())
            .all(|(k, v)| *k == v.to_bits());
        let start = if hit {
            Some(self.euler_memo.get())
        } else {
            None
        };
        let w = kinematics::forward_warm_from(&self.config.geometry, a, guess, start)?;
        self.euler_key.set(w.r.data.0.map(|c| c.map(f32::to_bits)));
        self.euler_memo.set((w.e, w.trig));
        Ok(w.r)
    }

    fn raw_rate(&self, r: &Matrix3<f32>, prev: &Matrix3<f32>, dt: f32) -> Vector3<f32> {
        kinematics::orientation_error(r, prev) / dt
    }

    fn latch(&mut self, r: &Matrix3<f32>) -> Vector3<f32> {
        self.start = *r;
        self.setpoint_memo.set(None);
        self.goal = kinematics::orientation_error(&self.target, &self.start);
        Vector3::zeros()
    }

    fn task_error(
        &self,
        r: &Matrix3<f32>,
        w: &Vector3<f32>,
        sp: &Tracker,
        _axes: Axes,
    ) -> (Vector3<f32>, Vector3<f32>) {
        let r_ref = self.setpoint(sp);
        let rt = r.transpose();
        (
            rt * kinematics::orientation_error(r, &r_ref),
            rt * (w - sp.vel),
        )
    }

    /// `r` is a measured pose: the forward kinematics checked it is a rotation in the safe set,
    /// so J_s and its inverse are built once here, for the gravity forces and the wrench map
    /// alike (`kinematics::actuator_forces` would check the rotation and invert J_s again).
    // `!(det >= min)`: a NaN fails the guard.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn force_map(&self, r: &Matrix3<f32>, _axes: Axes) -> Result<ForceMap, FaultReason> {
        let c = &self.config;
        // g(q): cancel the payload's gravity torque about P, τ_g = −(R c) × m g.
        let com = r * Vector3::new(c.payload_com_m[0], c.payload_com_m[1], c.payload_com_m[2]);
        let tau_g = -com.cross(&Vector3::new(0.0, 0.0, -c.payload_mass_kg * G));
        if !tau_g.iter().all(|v| v.is_finite()) {
            return Err(KinError::NonFinite.into());
        }
        if !(kinematics::jacobian_det_ratio(r) >= c.geometry.det_min) {
            return Err(KinError::Singular.into());
        }
        let js = kinematics::jacobian(&c.geometry, r);
        let js_inv_t = js
            .transpose()
            .try_inverse()
            .ok_or(FaultReason::from(KinError::Singular))?;
        // τ = J_sᵀ f_a.
        let gravity = js_inv_t * tau_g;
        if !gravity.iter().all(|v| v.is_finite()) {
            return Err(KinError::Singular.into());
        }
        Ok(ForceMap {
            // Paper's Jᵀ: platform-frame torque → actuator forces = J_s⁻ᵀ R.
            wrench_to_forces: js_inv_t * r,
            gravity,
            jacobian: js,
        })
    }

    fn setpoint_actuator_velocity(&self, map: &ForceMap, sp: &Tracker) -> Vector3<f32> {
        // ȧ = J_s ω_ref.
        map.jacobian * sp.vel
    }

    fn cooperation(
        &mut self,
        out: &mut Outbox<'_>,
        r: &Matrix3<f32>,
        w: &Vector3<f32>,
        state: AgentState,
        _phase: Phase,
    ) {
        let axis = r.column(2).into_owned();
        let mouth = axis * self.config.hole_mouth_offset_m;
        let moving = matches!(
            state,
            AgentState::GrossMotion | AgentState::FineMotion | AgentState::Inserted
        );
        // The orientation error (an axis-angle, ≈ 110 instructions on the M4F) last: only
        // when the rest holds.
        self.aligned = moving
            && agent_core::norm(w) <= self.config.align_speed_rad_s
            && agent_core::norm(&kinematics::orientation_error(r, &self.target))
                <= self.config.align_tolerance_rad;
        let aligned = self.aligned;
        out.send(MessageId::HolePose, |header| {
            Message::HolePose(HolePose {
                header,
                mouth: [mouth.x, mouth.y, mouth.z],
                axis: [axis.x, axis.y, axis.z],
                state,
                aligned,
            })
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kept set-point orientation is exp(φ) R_start bit for bit: for a repeated φ, a new one,
    /// and after a latch has moved R_start under an unchanged φ.
    #[test]
    fn the_kept_setpoint_is_the_one_computed_again() {
        let mut m = CpuMachine::new(CpuAgentConfig::default());
        let fresh = |m: &CpuMachine, sp: &Tracker| exp_rotation(&sp.pos) * m.start;
        let a = Tracker::at(Vector3::new(0.01, -0.02, 0.003));
        let b = Tracker::at(Vector3::new(0.011, -0.02, 0.003));
        for sp in [&a, &a, &b, &b, &a] {
            assert_eq!(m.setpoint(sp), fresh(&m, sp));
        }
        m.latch(&exp_rotation(&Vector3::new(0.1, 0.0, -0.05)));
        assert_eq!(m.setpoint(&a), fresh(&m, &a));
        assert_ne!(m.setpoint(&a), exp_rotation(&a.pos));
    }

    /// The warm Newton started from the last result's kept Euler angles lands where the one
    /// from the guess's own angles does (to f32 rounding, the slides' residual within Newton's
    /// tolerance), tick after tick along a turn; a guess that is not the last result is solved
    /// from its own angles, bit for bit as `kinematics::forward_warm`.
    #[test]
    fn the_kept_euler_angles_start_the_newton_of_the_last_result() {
        let m = CpuMachine::new(CpuAgentConfig::default());
        let g = m.config.geometry;
        let mut pose = Matrix3::identity();
        for i in 0..1_500 {
            let t = i as f32 * 1.0e-3;
            let phi = Vector3::new(
                0.2 * (3.0 * t).sin(),
                -0.15 * t,
                0.1 * (2.0 * t).cos() - 0.1,
            );
            let a = kinematics::inverse(&g, &exp_rotation(&phi)).expect("inside the ball");
            if i > 0 {
                // The guess is the last result: its kept angles start the Newton.
                assert_eq!(m.euler_key.get(), pose.data.0.map(|c| c.map(f32::to_bits)));
            }
            let kept = m.forward_warm(&a, &pose).expect("kept angles");
            let fresh = kinematics::forward_warm(&g, &a, &pose).expect("guess's angles");
            assert!((kept - fresh).amax() <= 2.0e-6, "tick {i}");
            let back = kinematics::inverse(&g, &kept).expect("a measured pose");
            let res = back.iter().zip(a.iter()).map(|(x, y)| (x - y).abs());
            assert!(res.fold(0.0, f32::max) <= 1.0e-7, "tick {i}");
            pose = kept;
        }
        let a = kinematics::inverse(&g, &exp_rotation(&Vector3::new(0.05, 0.0, 0.0))).unwrap();
        let other = exp_rotation(&Vector3::new(0.04, 0.01, 0.0));
        assert_eq!(
            m.forward_warm(&a, &other),
            kinematics::forward_warm(&g, &a, &other)
        );
    }
}
