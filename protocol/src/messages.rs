//! Wire types. Field order is the byte order on the wire (after the two E2E CRC bytes every frame
//! starts with: [`crate::e2e`]); see [`crate::layout`] and the DBC for offsets. Their serde
//! implementations *are* the wire format (postcard); a log or a UI that wants field names should
//! use its own view types.

use postcard::experimental::max_size::MaxSize;
use serde::{Deserialize, Serialize};

pub use crate::ids::Node;

/// Carried by every message: an alive counter that the sender increments (wrapping) on every
/// frame of that message ID, so that lost, repeated or stale frames are detectable by the
/// receiver, and the simulation tick the frame belongs to. The counter comes first: it is the
/// E2E header's counter, right after the CRC, where AUTOSAR Profile 5 puts it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, MaxSize)]
pub struct Header {
    /// Per-ID rolling counter (the E2E counter).
    pub alive: u8,
    /// Control tick (1 tick = one control period; the plant owns the clock).
    #[serde(with = "postcard::fixint::le")]
    pub tick: u32,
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
    /// Stuck in the bore: no progress at the programmed force.
    Jammed,
    /// Contact where none was expected (a fast move, above the guard band): stopped.
    Collision,
    /// The node's CAN controller went bus-off (too many bus errors): it stopped and holds;
    /// reported once the controller has recovered.
    BusOff,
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
    /// Searching for the hole (tilt-and-slide).
    Search,
}

/// Supervisor commands. On the wire each is an explicit byte code ([`Command::code`]), at least
/// five bits from every other code and three from 0x00 and 0xFF, and any other byte is rejected:
/// a command cannot turn into another by a few flipped bits even where the E2E check is not
/// applied (a bus monitor, a gateway).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, MaxSize)]
#[repr(u8)]
pub enum Command {
    /// Enable drives and hold the current pose (idle → ready).
    Arm = 0x31,
    /// Start the assembly (ready → gross motion).
    Start = 0x56,
    /// Controlled stop: hold the pose.
    Stop = 0xAA,
    /// Clear a fault (fault → idle) once its cause is gone.
    Reset = 0xCD,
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
    #[serde(with = "crate::wire::command_code")]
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
    /// Watchdog limit \[ms\]: silence longer than this is a fault (each agent converts it to
    /// ticks of its own period).
    pub watchdog_ms: u8,
}

/// 0x100 / 0x101: plant → agent, the actuators' encoder counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
pub struct SensorReadings {
    pub header: Header,
    #[serde(with = "crate::wire::fixint_i32x3")]
    pub counts: [i32; 3],
    /// A drive reports a fault (over-current, end stop hit).
    pub drive_fault: bool,
}

/// 0x110 / 0x111: agent → plant, per-actuator current command as a signed fraction of the drive's
/// peak current (PWM duty with the sign from the direction pin), and the drive enable. The board
/// sends it last in its tick, so it also closes the tick: `frames` counts the frames the board sent
/// before it in the same tick (the agent's own), so a receiver that has seen that many frames of
/// the tick from this node has all of them, whatever order the bus delivered them in. `enable`
/// and `frames` share a byte on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
#[serde(
    into = "crate::wire::ActuatorCommandWire",
    from = "crate::wire::ActuatorCommandWire"
)]
pub struct ActuatorCommand {
    pub header: Header,
    pub duty: [f32; 3],
    pub enable: bool,
    /// Frames this node sent in this tick before this one (at most
    /// [`crate::wire::MAX_FRAMES_BEFORE`]; more is refused on encode).
    pub frames: u8,
}

/// 0x200: wrist → translator. Where the wrist's kinematics says the hole mouth is, in the world
/// frame (nominal geometry). `state` and `aligned` share a byte on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
#[serde(
    into = "crate::wire::HolePoseWire",
    try_from = "crate::wire::HolePoseWire"
)]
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

/// 0x210: translator → wrist. `state` and `phase` share a byte on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, MaxSize)]
#[serde(
    into = "crate::wire::PegStateWire",
    try_from = "crate::wire::PegStateWire"
)]
pub struct PegState {
    pub header: Header,
    /// The rotation rate the translator asks of the wrist's hole part, a rotation vector per
    /// second in the world frame \[rad/s\]: in the bore its estimate of the relative tilt (turned
    /// onto the peg's axis), during a tilt-and-slide search the tilt it wants; zero otherwise.
    pub turn: [f32; 3],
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
    /// Activation value f ∈ \[0, 1\] (0 = PID, 1 = impedance). On the wire as a byte count of
    /// 1/255 (resolution ≈ 0.004: a telemetry value, plotted, never fed back) so the message and
    /// its E2E CRC fit 32 bytes; values outside \[0, 1\] are rejected on encode.
    #[serde(with = "crate::wire::unit_u8")]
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

/// Every variant of each wire enum, in discriminant order (the byte on the wire is the discriminant:
/// the index, except for [`Command`]'s explicit codes). The DBC's value tables and the tests are
/// generated from these, so a new variant is picked up everywhere.
macro_rules! all_variants {
    ($($t:ident: [$($v:ident),* $(,)?];)*) => {
        $(impl $t {
            /// Every variant, in wire order.
            pub const ALL: &'static [$t] = &[$($t::$v),*];

            /// The variant's byte on the wire (its discriminant).
            pub const fn code(self) -> u8 {
                self as u8
            }

            /// The variant a wire byte names; `None` for any other byte.
            pub fn from_code(code: u8) -> Option<Self> {
                Self::ALL.iter().copied().find(|v| v.code() == code)
            }
        }

        impl From<$t> for u8 {
            fn from(v: $t) -> u8 {
                v.code()
            }
        })*
    };
}

all_variants! {
    FaultReason: [
        None, PlantSilent, PeerSilent, StaleFrame, RepeatedFrame, StrokeLimit, VelocityLimit,
        ForceLimit, Singularity, NonFinite, Unreachable, EmergencyStop, BadParameter, DriveFault,
        HoleNotFound, Timeout, Jammed, Collision, BusOff,
    ];
    AgentState: [Idle, Ready, GrossMotion, FineMotion, Inserted, Fault];
    Phase: [None, Approach, Switch, ChamferCrossing, OnePoint, TwoPoint, LineContact, Seated, Search];
    Command: [Arm, Start, Stop, Reset];
    ActivationKind: [Step, Smoothstep, Cosine];
    Node: [Plant, Rcc, Cpu];
}
