//! The 3-RCC agent (translator, carries the peg): the shared agent loop around [`RccMachine`],
//! which adds the translator's kinematics, its task frame from the wrist's hole pose, its
//! planners ([`crate::plan`]) and its `PegState` frames.
//!
//! Frames. World W (z up, origin at the wrist centre P); base frame = W rotated 180° about x and
//! lifted by H: a base vector (x, y, z) is (x, −y, −z) in W, the platform centre p maps to
//! (p_x, −p_y, H − p_z), the peg tip is at p + (0, 0, L) in the base frame. Task frame: origin
//! at the hole mouth, z along the hole axis (out of the hole). The set-point is the tip in W.

use crate::config::{G, RccAgentConfig};
use crate::kinematics::{self, KinError, LegFrame};
use crate::plan::{FineState, RccStage};
use crate::task_frame::TaskFrame;
use agent_core::AgentLoop;
use agent_core::config::{LoopConfig, MotionLimits};
use agent_core::machine::{Axes, ForceMap, Machine, Outbox};
use agent_core::trajectory::Tracker;
use nalgebra::{Matrix3, Vector3};
use protocol::{AgentState, FaultReason, HolePose, Message, MessageId, Node, PegState, Phase};

/// The 3-RCC agent: one `Agent::tick` per control period.
pub type RccAgent = AgentLoop<RccMachine>;

/// The translator's measured pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RccPose {
    /// Platform centre (base frame) \[m\].
    pub platform: Vector3<f32>,
    /// Peg tip (W) \[m\].
    pub tip: Vector3<f32>,
    /// J_t at `platform`, from the forward kinematics' last Newton step (the force map's).
    pub jacobian: Matrix3<f32>,
}

/// What the 3-RCC adds to the agent loop.
pub struct RccMachine {
    pub(crate) config: RccAgentConfig,
    /// The hole frame in use: the latest hole pose, latched once fine motion starts.
    pub(crate) frame: TaskFrame,
    pub(crate) stage: RccStage,
    /// Tip held in ready / inserted / fault, and the target of the controlled stop (W).
    pub(crate) hold: Vector3<f32>,
    /// Mutual z distance of the last tick \[m\].
    pub(crate) distance: f32,
    /// The fine-motion planner's memory.
    pub(crate) fine: FineState,
    /// The legs' unit vectors of `config.geometry` (three sin/cos), computed once.
    pub(crate) legs: [LegFrame; 3],
    /// The gross-motion path's ends (platform positions) last found inside the safe set: the
    /// check is a pure function of them, so it runs again only when the hole frame moves them.
    pub(crate) safe_goals: Option<[Vector3<f32>; 2]>,
    /// The fast moves' impact detector.
    pub(crate) impact: crate::plan::ImpactWatch,
    /// The set-point's velocity after the last plan (W) \[m/s\]: its acceleration is fed forward.
    pub(crate) setpoint_vel: Vector3<f32>,
}

impl RccMachine {
    /// The configuration in use.
    pub fn config(&self) -> &RccAgentConfig {
        &self.config
    }

    /// Stage of the approach / insertion.
    pub fn stage(&self) -> RccStage {
        self.stage
    }

    /// Mutual z distance of the last tick \[m\].
    pub fn distance(&self) -> f32 {
        self.distance
    }

    /// The hole frame in use.
    pub fn task_frame(&self) -> &TaskFrame {
        &self.frame
    }

    /// The relative tilt the translator estimates in the bore (W, the rotation vector that turns
    /// the hole onto the peg) \[rad\]; zero without an estimate.
    pub fn tilt_estimate(&self) -> Vector3<f32> {
        self.fine.tilt
    }

    /// The rotation rate asked of the wrist (W) \[rad/s\].
    pub fn turn(&self) -> Vector3<f32> {
        self.fine.turn
    }

    /// The mouth's centre as the translator knows it (task frame, lateral) \[m\].
    pub fn mouth_centre(&self) -> Vector3<f32> {
        self.fine.centre
    }

    /// Peg tip in W for a platform position (base frame).
    pub fn tip_of(&self, p: &Vector3<f32>) -> Vector3<f32> {
        Vector3::new(
            p.x,
            -p.y,
            self.config.base_height_m - p.z - self.config.peg_length_m,
        )
    }

    /// Platform position (base frame) that puts the tip at `tip` (W).
    pub fn platform_of(&self, tip: &Vector3<f32>) -> Vector3<f32> {
        Vector3::new(
            tip.x,
            -tip.y,
            self.config.base_height_m - self.config.peg_length_m - tip.z,
        )
    }

    fn pose_of(&self, s: kinematics::DirectSolution) -> RccPose {
        RccPose {
            platform: s.p,
            tip: self.tip_of(&s.p),
            jacobian: s.jacobian,
        }
    }

    /// The frame the law acts in: the hole's in a task, W at rest.
    fn axes_frame(&self, axes: Axes) -> TaskFrame {
        match axes {
            Axes::Task => self.frame,
            Axes::Rest => TaskFrame::world(),
        }
    }
}

impl Machine for RccMachine {
    const NODE: Node = Node::Rcc;
    type Config = RccAgentConfig;
    type Pose = RccPose;
    type KinError = KinError;
    type Peer = HolePose;

    fn new(config: RccAgentConfig) -> Self {
        Self {
            legs: config.geometry.legs(),
            config,
            frame: TaskFrame::world(),
            stage: RccStage::PreMate,
            hold: Vector3::zeros(),
            distance: 0.0,
            fine: FineState::default(),
            safe_goals: None,
            impact: crate::plan::ImpactWatch::default(),
            setpoint_vel: Vector3::zeros(),
        }
    }

    fn control(&self) -> &LoopConfig {
        &self.config.control
    }

    fn config_valid(&self) -> bool {
        self.config.is_valid()
    }

    fn forward(&self, d: &[f32; 3]) -> Result<RccPose, KinError> {
        kinematics::forward_solution(&self.config.geometry, &self.legs, d).map(|s| self.pose_of(s))
    }

    fn forward_warm(&self, d: &[f32; 3], guess: &RccPose) -> Result<RccPose, KinError> {
        kinematics::forward_warm_solution(&self.config.geometry, &self.legs, d, &guess.platform)
            .map(|s| self.pose_of(s))
    }

    fn raw_rate(&self, pose: &RccPose, prev: &RccPose, dt: f32) -> Vector3<f32> {
        (pose.tip - prev.tip) / dt
    }

    fn observe(&mut self, here: Option<&RccPose>, state: AgentState, hole: Option<&HolePose>) {
        let latched = matches!(state, AgentState::FineMotion | AgentState::Inserted);
        if let (false, Some(h)) = (latched, hole) {
            let m = Vector3::new(h.mouth[0], h.mouth[1], h.mouth[2]);
            let a = Vector3::new(h.axis[0], h.axis[1], h.axis[2]);
            if let Some(fr) = TaskFrame::from_axis(m, a) {
                self.frame = fr;
            }
        }
        if let Some(p) = here {
            self.distance = (p.tip - self.frame.mouth).dot(&self.frame.axis());
        }
    }

    fn latch(&mut self, pose: &RccPose) -> Vector3<f32> {
        self.hold = pose.tip;
        pose.tip
    }

    /// A safe stop in (or near) contact backs off along the hole axis, out of the part, so the
    /// held peg no longer rests on it.
    fn retreat(&self, pose: &RccPose) -> Option<(Vector3<f32>, MotionLimits)> {
        let near = matches!(
            self.stage,
            RccStage::Guarded
                | RccStage::Contact
                | RccStage::Bore
                | RccStage::Stopping
                | RccStage::Cone
                | RccStage::Search(_)
        );
        let e = &self.config.end;
        near.then(|| (pose.tip + self.frame.axis() * e.retract_m, e.retract_limits))
    }

    fn task_error(
        &self,
        pose: &RccPose,
        v: &Vector3<f32>,
        sp: &Tracker,
        axes: Axes,
    ) -> (Vector3<f32>, Vector3<f32>) {
        let rt = self.axes_frame(axes).r.transpose();
        (rt * (pose.tip - sp.pos), rt * (v - sp.vel))
    }

    /// `pose` is a measured pose: the forward kinematics checked it is in the safe set and
    /// computed J_t there.
    fn force_map(&self, pose: &RccPose, axes: Axes) -> Result<ForceMap, FaultReason> {
        let c = &self.config;
        let jt = pose.jacobian;
        let jt_inv_t = jt
            .transpose()
            .try_inverse()
            .ok_or(FaultReason::Singularity)?;
        // Paper's Jᵀ: task wrench → actuator forces = J_t⁻ᵀ · (W → base) · (task → W).
        let flip_m = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        Ok(ForceMap {
            wrench_to_forces: jt_inv_t * flip_m * self.axes_frame(axes).r,
            // g(q): hold the moving mass up (a force along +z_W = −z_base).
            gravity: jt_inv_t * Vector3::new(0.0, 0.0, -c.moving_mass_kg * G),
            jacobian: jt,
        })
    }

    fn setpoint_actuator_velocity(&self, map: &ForceMap, sp: &Tracker) -> Vector3<f32> {
        // J_t maps base-frame platform velocities; the set-point moves the tip in W.
        map.jacobian * Vector3::new(sp.vel.x, -sp.vel.y, -sp.vel.z)
    }

    fn cooperation(
        &mut self,
        out: &mut Outbox<'_>,
        _pose: &RccPose,
        _v: &Vector3<f32>,
        state: AgentState,
        phase: Phase,
    ) {
        let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
        // Only fine motion asks the wrist to turn.
        let turn = if state == AgentState::FineMotion {
            self.fine.turn
        } else {
            Vector3::zeros()
        };
        let distance = self.distance;
        out.send(MessageId::PegState, |header| {
            Message::PegState(PegState {
                header,
                turn: [finite(turn.x), finite(turn.y), finite(turn.z)],
                distance_z: finite(distance),
                state,
                phase,
            })
        });
    }
}
