//! What differs between the two machines, as the traits the agent loop
//! ([`crate::agent_loop::AgentLoop`]) is generic over: [`Machine`] — the kinematics (pose from
//! actuator positions, the task frame, Jᵀ and gravity) and the cooperation frames — and [`Planner`]
//! — the gross and fine planners. Everything else of a tick — supervision, trips, latches, the law,
//! efforts, duties, the frames' shaping — is the loop's, written once.
//!
//! The planners get a [`PlanContext`]: the measured pose and rate, the peer's latest frame, the
//! set-point tracker (theirs to move), the activation (theirs to raise), the task parameters and
//! the mode transitions they may make. They return a [`Plan`]: what they ask of the control law
//! this tick beyond the set-point. Contact-phase control will ask for more (per-axis gain
//! changes, an admittance set-point, contact observers); those become fields of [`Plan`] and
//! methods of [`PlanContext`], so existing planners keep compiling.

use crate::config::{LoopConfig, MotionLimits};
use crate::inbox::Inbox;
use crate::io::MAX_TX_FRAMES;
use crate::supervision::{Supervision, TaskParams};
use crate::trajectory::Tracker;
use nalgebra::{Matrix3, Vector3};
use protocol::{
    AgentState, FaultReason, Frame, Header, HolePose, Message, MessageId, Node, PegState, Phase,
};

/// A machine's kinematics error as the loop needs to see it.
pub trait KinematicsError: Copy + Into<FaultReason> {
    /// The warm-started iteration ran out of iterations (the loop then solves from scratch).
    fn is_not_converged(&self) -> bool;
}

/// The peer's cooperation frame a machine acts on.
pub trait PeerFrame: Copy {
    /// This tick's frame of this kind, if one arrived (borrowed: the loop copies it only if it
    /// keeps it, straight from the inbox).
    fn take(inbox: &Inbox) -> Option<&Self>;
    /// Its header (for the peer's stream supervision).
    fn header(&self) -> Header;
    /// The peer's mode when it sent it.
    fn state(&self) -> AgentState;
}

impl PeerFrame for HolePose {
    fn take(inbox: &Inbox) -> Option<&Self> {
        inbox.hole.as_ref()
    }
    fn header(&self) -> Header {
        self.header
    }
    fn state(&self) -> AgentState {
        self.state
    }
}

impl PeerFrame for PegState {
    fn take(inbox: &Inbox) -> Option<&Self> {
        inbox.peg.as_ref()
    }
    fn header(&self) -> Header {
        self.header
    }
    fn state(&self) -> AgentState {
        self.state
    }
}

/// The axes the law acts along this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axes {
    /// The task frame (in gross and fine motion and inserted).
    Task,
    /// The machine's rest axes (holding outside a task: idle, ready, fault).
    Rest,
}

impl Axes {
    /// The axes of a mode.
    pub fn of(state: AgentState) -> Self {
        match state {
            AgentState::GrossMotion | AgentState::FineMotion | AgentState::Inserted => Axes::Task,
            AgentState::Idle | AgentState::Ready | AgentState::Fault => Axes::Rest,
        }
    }
}

/// How task wrenches become actuator forces at the measured pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceMap {
    /// The paper's Jᵀ: task wrench → actuator forces.
    pub wrench_to_forces: Matrix3<f32>,
    /// g(q): the actuator forces that hold the payload against gravity \[N\].
    pub gravity: Vector3<f32>,
    /// J: actuator velocities from velocities in the machine's own coordinates (what the friction
    /// feed-forward maps the set-point's velocity with).
    pub jacobian: Matrix3<f32>,
}

/// What a planner asks of the control law this tick, beyond the set-point it leaves in the
/// tracker. Build it as `Plan { freeze_integral: true, ..Plan::default() }`, so that fields
/// added later default to "no change".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Stop integrating this tick (the integral keeps its value).
    pub freeze_integral: bool,
    /// Feed-forward task wrench added to the law's output \[N or N·m\].
    pub feedforward: Vector3<f32>,
    /// The set-point cruises (a constant velocity): the axes with a learn rate learn
    /// ([`crate::law::LawGains::learn_rate`]).
    pub cruising: bool,
}

impl Default for Plan {
    fn default() -> Self {
        Self {
            freeze_integral: false,
            feedforward: Vector3::zeros(),
            cruising: false,
        }
    }
}

/// Where a machine queues its own frames at the end of a tick, each stamped with the tick and its
/// ID's next alive count (the status, heartbeat and telemetry follow them).
pub struct Outbox<'a> {
    pub(crate) supervision: &'a mut Supervision,
    pub(crate) tx: &'a mut heapless::Vec<Frame, MAX_TX_FRAMES>,
}

impl Outbox<'_> {
    /// Queues the message `build` makes with the header for `id`.
    pub fn send(&mut self, id: MessageId, build: impl FnOnce(Header) -> Message) {
        self.supervision.send(self.tx, id, build);
    }
}

/// What a planner sees and may change in one tick.
pub struct PlanContext<'a, M: Machine> {
    pub(crate) pose: &'a M::Pose,
    pub(crate) rate: &'a Vector3<f32>,
    pub(crate) peer: Option<&'a M::Peer>,
    pub(crate) dt: f32,
    pub(crate) supervision: &'a mut Supervision,
    pub(crate) tracker: &'a mut Tracker,
    pub(crate) activation: &'a mut f32,
    pub(crate) ticks_in_state: &'a mut u32,
    pub(crate) ticks_in_motion: u32,
}

impl<M: Machine> PlanContext<'_, M> {
    /// The pose measured this tick.
    pub fn pose(&self) -> &M::Pose {
        self.pose
    }

    /// The filtered velocity measured this tick (the machine's coordinates).
    pub fn rate(&self) -> &Vector3<f32> {
        self.rate
    }

    /// The peer's latest cooperation frame.
    pub fn peer(&self) -> Option<&M::Peer> {
        self.peer
    }

    /// Control period \[s\].
    pub fn dt(&self) -> f32 {
        self.dt
    }

    /// Task parameters in effect.
    pub fn task(&self) -> &TaskParams {
        self.supervision.task()
    }

    /// The current mode.
    pub fn state(&self) -> AgentState {
        self.supervision.state()
    }

    /// The set-point.
    pub fn tracker(&self) -> &Tracker {
        self.tracker
    }

    /// The set-point, to step or move.
    pub fn tracker_mut(&mut self) -> &mut Tracker {
        self.tracker
    }

    /// The activation f (0 = PID, 1 = impedance).
    pub fn activation(&self) -> f32 {
        *self.activation
    }

    /// Raises the activation to f(`distance`) (it never falls back within fine motion); returns
    /// the activation now in effect.
    pub fn raise_activation(&mut self, distance: f32) -> f32 {
        let f = crate::activation::activation(&self.supervision.task().activation, distance);
        *self.activation = crate::maxf(*self.activation, f);
        *self.activation
    }

    /// Ticks in the current mode, this one included (0 right after a planner's transition).
    pub fn ticks_in_state(&self) -> u32 {
        *self.ticks_in_state
    }

    /// Ticks since the motion started (gross and fine motion), this one included.
    pub fn ticks_in_motion(&self) -> u32 {
        self.ticks_in_motion
    }

    /// Gross → fine motion. False if not in gross motion.
    pub fn to_fine(&mut self) -> bool {
        let changed = self.supervision.to_fine();
        if changed {
            *self.ticks_in_state = 0;
        }
        changed
    }

    /// Fine motion → inserted; the loop then holds the pose measured this tick. False if not in
    /// fine motion.
    pub fn to_inserted(&mut self) -> bool {
        let changed = self.supervision.to_inserted();
        if changed {
            *self.ticks_in_state = 0;
        }
        changed
    }

    /// Enters fault (the loop then holds or disables, per the safe stop).
    pub fn trip(&mut self, reason: FaultReason) {
        self.supervision.trip(reason);
    }
}

/// What a machine's agent adds to the agent loop: its kinematics, task frame and cooperation
/// frames. How it moves through the task is its [`Planner`].
pub trait Machine: Sized {
    /// The node the agent is on the bus.
    const NODE: Node;
    /// The machine's configuration.
    type Config;
    /// The measured pose (what the forward kinematics gives).
    type Pose: Copy;
    /// Why the kinematics refused.
    type KinError: KinematicsError;
    /// The peer's cooperation frame it takes.
    type Peer: PeerFrame;

    /// The machine for `config` (validity is reported through [`Machine::config_valid`]).
    fn new(config: Self::Config) -> Self;

    /// The loop's part of the configuration.
    fn control(&self) -> &LoopConfig;

    /// The whole configuration is usable (an invalid one is a permanent `BadParameter` fault).
    fn config_valid(&self) -> bool;

    /// Forward kinematics from actuator positions \[m\], solved from scratch.
    fn forward(&self, q: &[f32; 3]) -> Result<Self::Pose, Self::KinError>;

    /// Forward kinematics from actuator positions, warm-started at `guess` (last tick's pose).
    fn forward_warm(&self, q: &[f32; 3], guess: &Self::Pose) -> Result<Self::Pose, Self::KinError>;

    /// The unfiltered velocity between two consecutive poses `dt` apart (the coordinates the
    /// set-point tracker uses).
    fn raw_rate(&self, pose: &Self::Pose, prev: &Self::Pose, dt: f32) -> Vector3<f32>;

    /// Called once per tick after the measurement, before anything acts on it: `here` is this
    /// tick's pose (the last measured one if this tick's measurement failed). Default: nothing.
    fn observe(
        &mut self,
        _here: Option<&Self::Pose>,
        _state: AgentState,
        _peer: Option<&Self::Peer>,
    ) {
    }

    /// Holds the machine at `pose`: returns the tracker position that does.
    fn latch(&mut self, pose: &Self::Pose) -> Vector3<f32>;

    /// Where a safe stop at `pose` backs off to before it holds, and how fast (the tracker's
    /// coordinates); `None` holds where it is. Called once, when the fault is latched.
    /// Default: hold in place.
    fn retreat(&self, _pose: &Self::Pose) -> Option<(Vector3<f32>, MotionLimits)> {
        None
    }

    /// The control error e = x − x_d and its rate, in the task frame of `axes`.
    fn task_error(
        &self,
        pose: &Self::Pose,
        rate: &Vector3<f32>,
        setpoint: &Tracker,
        axes: Axes,
    ) -> (Vector3<f32>, Vector3<f32>);

    /// Jᵀ, gravity and J at `pose`, for a wrench along `axes`.
    fn force_map(&self, pose: &Self::Pose, axes: Axes) -> Result<ForceMap, FaultReason>;

    /// The actuator velocities the set-point asks for (the friction feed-forward's input).
    fn setpoint_actuator_velocity(&self, map: &ForceMap, setpoint: &Tracker) -> Vector3<f32>;

    /// The cooperation frames for the peer, queued in `out` at the end of the tick (only on a
    /// tick whose measurement succeeded).
    fn cooperation(
        &mut self,
        out: &mut Outbox<'_>,
        pose: &Self::Pose,
        rate: &Vector3<f32>,
        state: AgentState,
        phase: Phase,
    );
}

/// How a machine moves through the task: its planners, one per motion mode, and its phase
/// estimate.
pub trait Planner: Machine {
    /// A mode was entered by a command, a trip or the peer (not by a planner). Default: nothing.
    fn enter(&mut self, _state: AgentState) {}

    /// One tick of gross motion.
    fn gross(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan;

    /// One tick of fine motion.
    fn fine(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan;

    /// The assembly phase as this agent estimates it.
    fn phase(&self, state: AgentState, activation: f32, peer: Option<&Self::Peer>) -> Phase;
}
