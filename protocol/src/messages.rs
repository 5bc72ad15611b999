//! Wire types. Field order is the byte order on the wire; see the DBC for offsets.

use postcard::experimental::max_size::MaxSize;
use serde::{Deserialize, Serialize};

pub use crate::ids::Node;

/// Carried by every message: the simulation tick it belongs to, and an alive counter that the
/// sender increments (wrapping) on every frame of that message ID, so that lost, repeated or stale
/// frames are detectable by the receiver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, MaxSize)]
pub struct Header {
    /// Control tick (1 tick = one control period; the plant owns the clock).
    #[serde(with = "postcard::fixint::le")]
    pub tick: u32,
    /// Per-ID rolling counter.
    pub alive: u8,
}

/// Why an agent (or the plant) is in fault / safe stop. `None` when healthy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, MaxSize)]
#[repr(u8)]
pub enum FaultReason {
    #[default]
    None,
    PlantSilent,
    PeerSilent,
    StaleFrame,
    RepeatedFrame,
    StrokeLimit,
    VelocityLimit,
    ForceLimit,
    Singularity,
    NonFinite,
    Unreachable,
    EmergencyStop,
    BadParameter,
    DriveFault,
    HoleNotFound,
    Timeout,
}

/// Supervisory state of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, MaxSize)]
#[repr(u8)]
pub enum AgentState {
    #[default]
    Idle,
    Ready,
    GrossMotion,
    FineMotion,
    Inserted,
    Fault,
}

/// Assembly phase in the paper's terms (Fig. 6), as the agent estimates it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, MaxSize)]
#[repr(u8)]
pub enum Phase {
    #[default]
    None,
    Approach,
    Switch,
    ChamferCrossing,
    OnePoint,
    TwoPoint,
    LineContact,
    Seated,
}

/// Supervisor commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, MaxSize)]
#[repr(u8)]
pub enum Command {
    /// Enable drives and hold the current pose (idle → ready).
    Arm,
    /// Start the assembly (ready → gross motion).
    Start,
    /// Controlled stop: hold the pose.
    Stop,
    /// Clear a fault (fault → idle) once its cause is gone.
    Reset,
}

/// Activation-function shape for the PID → impedance switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, MaxSize)]
#[repr(u8)]
pub enum ActivationKind {
    /// The paper's step at the switch distance.
    #[default]
    Step,
    /// A C¹ smoothstep over `blend_width_m` below the switch distance.
    Smoothstep,
    /// A raised-cosine blend over `blend_width_m`.
    Cosine,
}

/// 0x000: highest priority; any node may send it; every agent goes to safe stop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct EmergencyStop {
    pub header: Header,
    pub source: Node,
    pub reason: FaultReason,
}

/// 0x010: supervisor → agents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct SupervisorCommand {
    pub header: Header,
    pub command: Command,
}

/// 0x020: the scenario parameters the agents need (sent before `Start`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct ScenarioParams {
    pub header: Header,
    /// Mutual z distance at which fine motion starts \[m\].
    pub switch_distance_m: f32,
    /// Width of the smooth activation blend \[m\].
    pub blend_width_m: f32,
    /// Programmed insertion force along the hole axis \[N\].
    pub insertion_force_n: f32,
    /// Depth at which the insertion is complete \[m\].
    pub insertion_depth_m: f32,
    pub activation: ActivationKind,
    /// Watchdog limit: silence longer than this many ticks is a fault.
    pub watchdog_ticks: u8,
}

/// 0x100 / 0x101: plant → agent, the actuators' encoder counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct SensorReadings {
    pub header: Header,
    #[serde(with = "crate::frame::fixint_i32x3")]
    pub counts: [i32; 3],
    /// A drive reports a fault (over-current, end stop hit).
    pub drive_fault: bool,
}

/// 0x110 / 0x111: agent → plant, per-actuator current command as a signed fraction of the drive's
/// peak current (PWM duty with the sign from the direction pin), and the drive enable. The board
/// sends it last in its tick, so it also closes the tick: `frames` counts the frames the board sent
/// before it in the same tick (the agent's own), so a receiver that has seen that many frames of
/// the tick from this node has all of them, whatever order the bus delivered them in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct ActuatorCommand {
    pub header: Header,
    pub duty: [f32; 3],
    pub enable: bool,
    /// Frames this node sent in this tick before this one.
    pub frames: u8,
}

/// 0x200: wrist → translator. Where the wrist's kinematics says the hole mouth is, in the world
/// frame (nominal geometry).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct HolePose {
    pub header: Header,
    /// Hole mouth centre, world frame \[m\].
    pub mouth: [f32; 3],
    /// Unit hole axis (pointing out of the hole), world frame.
    pub axis: [f32; 3],
    pub state: AgentState,
    /// True once the hole axis is aligned with the peg's nominal axis.
    pub aligned: bool,
}

/// 0x210: translator → wrist.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct PegState {
    pub header: Header,
    /// Peg tip centre, world frame \[m\].
    pub tip: [f32; 3],
    /// Mutual distance along the hole axis (tip above mouth is positive) \[m\].
    pub distance_z: f32,
    pub state: AgentState,
    pub phase: Phase,
}

/// 0x300 / 0x301: agent status.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct AgentStatus {
    pub header: Header,
    pub state: AgentState,
    pub phase: Phase,
    pub fault: FaultReason,
    /// Watchdog / sequence counters (saturating).
    #[serde(with = "postcard::fixint::le")]
    pub missed_frames: u16,
    #[serde(with = "postcard::fixint::le")]
    pub stale_frames: u16,
    #[serde(with = "postcard::fixint::le")]
    pub rejected_frames: u16,
}

/// 0x400..0x402: liveness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct Heartbeat {
    pub header: Header,
    pub state: AgentState,
}

/// 0x500 / 0x501: telemetry stream (task-frame error and actuator effort).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct Telemetry {
    pub header: Header,
    /// Task-frame error: position \[m\] (translator) or axis-angle \[rad\] (wrist).
    pub error: [f32; 3],
    /// Actuator force commands \[N\].
    pub effort: [f32; 3],
    /// Activation value f ∈ \[0, 1\] (0 = PID, 1 = impedance). On the wire as a u16 fraction
    /// (resolution 1/65535 ≈ 1.5e-5) so the message fits 32 bytes; values outside \[0, 1\] are
    /// rejected on encode.
    #[serde(with = "crate::frame::unit_u16")]
    pub activation: f32,
}

/// Any frame on the bus, decoded and validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message {
    EmergencyStop(EmergencyStop),
    SupervisorCommand(SupervisorCommand),
    ScenarioParams(ScenarioParams),
    /// Sensor readings for the given machine.
    Sensor(Node, SensorReadings),
    /// Actuator command from the given machine.
    Actuator(Node, ActuatorCommand),
    HolePose(HolePose),
    PegState(PegState),
    /// Status of the given machine.
    Status(Node, AgentStatus),
    Heartbeat(Node, Heartbeat),
    Telemetry(Node, Telemetry),
}

/// Every variant of each wire enum, in discriminant order (index = the byte on the wire). The DBC's
/// value tables and the tests are generated from these, so a new variant is picked up everywhere.
macro_rules! all_variants {
    ($($t:ident: [$($v:ident),* $(,)?];)*) => {
        $(impl $t {
            /// Every variant, in wire order.
            pub const ALL: &'static [$t] = &[$($t::$v),*];
        })*
    };
}

all_variants! {
    FaultReason: [
        None, PlantSilent, PeerSilent, StaleFrame, RepeatedFrame, StrokeLimit, VelocityLimit,
        ForceLimit, Singularity, NonFinite, Unreachable, EmergencyStop, BadParameter, DriveFault,
        HoleNotFound, Timeout,
    ];
    AgentState: [Idle, Ready, GrossMotion, FineMotion, Inserted, Fault];
    Phase: [None, Approach, Switch, ChamferCrossing, OnePoint, TwoPoint, LineContact, Seated];
    Command: [Arm, Start, Stop, Reset];
    ActivationKind: [Step, Smoothstep, Cosine];
    Node: [Plant, Rcc, Cpu];
}
