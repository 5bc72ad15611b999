//! The byte layout of every message: one signal table per wire type, in field order.
//!
//! This table is the single source of truth for four things:
//! - each message's exact encoded size ([`WireSize::SIZE`]), checked at compile time to fit 32
//!   bytes and a valid CAN FD length (`const` assertions at the bottom of this file);
//! - the decoder's length check (a frame must be exactly the padded size);
//! - the routing ([`crate::routing`]): each identifier's wire type ([`MessageKind`]), sender and
//!   receivers, so which identifier a [`Message`] goes under, which variant a
//!   frame decodes to and which node takes it;
//! - the DBC file ([`crate::dbc`]), whose start bits are the running bit offsets below.
//!
//! The tests check the table against what the encoder actually writes (every encoded message is
//! exactly `SIZE` bytes; decoding sample frames bit by bit through the parsed DBC gives the values
//! the decoder gives).
//!
//! Every frame starts with the E2E header ([`crate::e2e`]): the CRC (u16) at byte 0 and the
//! counter (`alive`) at byte 2, then the tick. After that, postcard encodes `u8`, `i8`, `bool` as
//! one byte, `f32` as 4 bytes little-endian, fixed arrays element by element without a length,
//! unit enums as a varint discriminant (one byte, as every enum here has ≤ 127 variants), and
//! integers marked `fixint::le` as little-endian fixed width; [`crate::wire`] adds the byte
//! code of the command, the activation as a byte and the bytes two small fields share (bit 0 is
//! the least significant bit). So every message is a fixed sequence of little-endian fields:
//!
//! | message (IDs)                  | bytes | padded | fields (byte offset)                                                         |
//! |--------------------------------|------:|-------:|------------------------------------------------------------------------------|
//! | EmergencyStop (0x000)          | 9     | 12     | crc u16 (0), alive u8 (2), tick u32 (3), source (7), reason (8)              |
//! | SupervisorCommand (0x010)      | 8     | 8      | E2E + header (0..7), command code (7)                                        |
//! | ScenarioParams (0x020)         | 25    | 32     | E2E + header, switch_distance f32 (7), blend_width (11), insertion_force (15), insertion_depth (19), activation (23), watchdog_ms u8 (24) |
//! | SensorReadings (0x100, 0x101)  | 20    | 20     | E2E + header, counts i32×3 (7, 11, 15), drive_fault bool (19)                |
//! | ActuatorCommand (0x110, 0x111) | 20    | 20     | E2E + header, duty f32×3 (7, 11, 15), enable bit 0 + frames bits 1..8 (19)   |
//! | HolePose (0x200)               | 32    | 32     | E2E + header, mouth f32×3 (7..19), axis f32×3 (19..31), state bits 0..7 + aligned bit 7 (31) |
//! | PegState (0x210)               | 24    | 24     | E2E + header, turn f32×3 (7..19), distance_z f32 (19), state bits 0..4 + phase bits 4..8 (23) |
//! | AgentStatus (0x300, 0x301)     | 16    | 16     | E2E + header, state (7), phase (8), fault (9), missed u16 (10), stale u16 (12), rejected u16 (14) |
//! | Heartbeat (0x400..0x402)       | 8     | 8      | E2E + header, state (7)                                                      |
//! | Telemetry (0x500, 0x501)       | 32    | 32     | E2E + header, error f32×3 (7..19), effort f32×3 (19..31), activation u8/255 (31) |
//!
//! ("E2E + header" is crc u16 at 0, alive u8 at 2, tick u32 at 3 in every message.) Padding bytes
//! are zero and covered by the CRC.

use crate::e2e::CRC_LEN;
use crate::frame::{MAX_FD_PAYLOAD, fd_padded_len};
use crate::ids::{MessageId, Node};
use crate::messages::*;
use postcard::experimental::max_size::MaxSize;

/// The wire representation of one signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignalKind {
    /// IEEE 754 single, little-endian.
    F32,
    /// Unsigned integer (a byte, or fewer bits of one).
    U8,
    /// Little-endian fixed-width u16.
    U16,
    /// Little-endian fixed-width u32.
    U32,
    /// Little-endian fixed-width two's-complement i32.
    I32,
    /// 0 or 1 (a byte, or one bit).
    Bool,
    /// The code of a variant of the named enum (a byte, or fewer bits of one).
    Enum(EnumKind),
    /// A value in \[0, 1\] as a byte count of 1/255.
    UnitU8,
    /// The E2E CRC ([`crate::e2e`]), little-endian u16.
    E2eCrc,
}

/// The wire enums (for the DBC's value tables).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnumKind {
    Node,
    FaultReason,
    AgentState,
    Phase,
    Command,
    ActivationKind,
}

impl SignalKind {
    /// Width of a signal of this kind that has its field to itself.
    pub const fn natural_bits(self) -> u8 {
        match self {
            SignalKind::F32 | SignalKind::U32 | SignalKind::I32 => 32,
            SignalKind::U16 | SignalKind::E2eCrc => 16,
            SignalKind::U8 | SignalKind::Bool | SignalKind::Enum(_) | SignalKind::UnitU8 => 8,
        }
    }
}

/// Physical range a signal is validated against (published as the DBC's `[min|max]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// The whole range of the wire type (floats: any finite value).
    Full,
    /// \[−1, 1\] (actuator duty).
    PlusMinusOne,
    /// \[0, 1\] (activation).
    Unit,
}

/// One field on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signal {
    /// DBC signal name (unique within its message).
    pub name: &'static str,
    pub kind: SignalKind,
    /// Width on the wire in bits (the kind's natural width, or fewer for a field that shares a
    /// byte with the next one).
    pub bits: u8,
    pub range: Range,
    /// Physical unit ("" when dimensionless).
    pub unit: &'static str,
    /// One-line description (the DBC comment).
    pub comment: &'static str,
}

impl Signal {
    const fn new(
        name: &'static str,
        kind: SignalKind,
        unit: &'static str,
        comment: &'static str,
    ) -> Self {
        Self {
            name,
            kind,
            bits: kind.natural_bits(),
            range: Range::Full,
            unit,
            comment,
        }
    }

    const fn range(self, range: Range) -> Self {
        Self { range, ..self }
    }

    /// The field takes only `bits` bits of a byte it shares with its neighbours.
    const fn packed(self, bits: u8) -> Self {
        Self { bits, ..self }
    }
}

/// Sum of the signals' widths in bits.
pub const fn wire_bits(signals: &[Signal]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < signals.len() {
        n += signals[i].bits as usize;
        i += 1;
    }
    n
}

/// Sum of the signals' sizes in bytes (the proofs below check the bits fill whole bytes).
pub const fn wire_size(signals: &[Signal]) -> usize {
    wire_bits(signals) / 8
}

/// A wire type with a fixed layout.
pub trait WireSize {
    /// The [`Message`] variant this type travels in.
    const KIND: MessageKind;
    /// The fields, in wire order, starting with the E2E CRC.
    const SIGNALS: &'static [Signal];
    /// Exact encoded size in bytes, E2E CRC included.
    const SIZE: usize = wire_size(Self::SIGNALS);
    /// What postcard writes after the CRC.
    const BODY_SIZE: usize = Self::SIZE - CRC_LEN;
    /// The CAN FD frame length the message is sent with (SIZE zero-padded to a valid FD length).
    const FRAME_LEN: usize = match fd_padded_len(Self::SIZE) {
        Some(n) => n,
        None => MAX_FD_PAYLOAD,
    };
}

use SignalKind as K;

const CRC: Signal = Signal::new(
    "crc",
    K::E2eCrc,
    "",
    "E2E CRC-16/CCITT-FALSE (AUTOSAR Profile 5) over bytes 2.. and the data ID 0x0800|ID, low byte first",
);
const ALIVE: Signal = Signal::new(
    "alive",
    K::U8,
    "",
    "E2E counter: per-ID rolling counter (wraps)",
);
const TICK: Signal = Signal::new(
    "tick",
    K::U32,
    "tick",
    "Control tick the frame belongs to (1 tick = 1 ms)",
);
const STATE: Signal = Signal::new(
    "state",
    K::Enum(EnumKind::AgentState),
    "",
    "Supervisory state of the sender",
);
const PHASE: Signal = Signal::new(
    "phase",
    K::Enum(EnumKind::Phase),
    "",
    "Assembly phase as the sender estimates it",
);

const fn f32s(name: &'static str, unit: &'static str, comment: &'static str) -> Signal {
    Signal::new(name, K::F32, unit, comment)
}

impl WireSize for EmergencyStop {
    const KIND: MessageKind = MessageKind::EmergencyStop;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        Signal::new(
            "source",
            K::Enum(EnumKind::Node),
            "",
            "Node that raised the stop",
        ),
        Signal::new("reason", K::Enum(EnumKind::FaultReason), "", "Why"),
    ];
}

impl WireSize for SupervisorCommand {
    const KIND: MessageKind = MessageKind::SupervisorCommand;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        Signal::new(
            "command",
            K::Enum(EnumKind::Command),
            "",
            "Supervisor command (byte codes at Hamming distance >= 5; any other byte is rejected)",
        ),
    ];
}

impl WireSize for ScenarioParams {
    const KIND: MessageKind = MessageKind::ScenarioParams;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        f32s(
            "switch_distance",
            "m",
            "Mutual z distance at which fine motion starts",
        ),
        f32s("blend_width", "m", "Width of the smooth activation blend"),
        f32s(
            "insertion_force",
            "N",
            "Programmed insertion force along the hole axis",
        ),
        f32s(
            "insertion_depth",
            "m",
            "Depth at which the insertion is complete",
        ),
        Signal::new(
            "activation",
            K::Enum(EnumKind::ActivationKind),
            "",
            "Activation-function shape",
        ),
        Signal::new(
            "watchdog_ms",
            K::U8,
            "ms",
            "Silence longer than this is a fault (each agent converts it with its period)",
        ),
    ];
}

impl WireSize for SensorReadings {
    const KIND: MessageKind = MessageKind::Sensor;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        Signal::new(
            "counts_0",
            K::I32,
            "count",
            "Actuator 1 encoder counts from its zero",
        ),
        Signal::new(
            "counts_1",
            K::I32,
            "count",
            "Actuator 2 encoder counts from its zero",
        ),
        Signal::new(
            "counts_2",
            K::I32,
            "count",
            "Actuator 3 encoder counts from its zero",
        ),
        Signal::new("drive_fault", K::Bool, "", "A drive reports a fault"),
    ];
}

impl WireSize for ActuatorCommand {
    const KIND: MessageKind = MessageKind::Actuator;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        f32s("duty_0", "", "Actuator 1 current command, fraction of peak")
            .range(Range::PlusMinusOne),
        f32s("duty_1", "", "Actuator 2 current command, fraction of peak")
            .range(Range::PlusMinusOne),
        f32s("duty_2", "", "Actuator 3 current command, fraction of peak")
            .range(Range::PlusMinusOne),
        Signal::new("enable", K::Bool, "", "Drive enable").packed(1),
        Signal::new(
            "frames",
            K::U8,
            "",
            "Frames the node sent in this tick before this one (closes the tick)",
        )
        .packed(7),
    ];
}

impl WireSize for HolePose {
    const KIND: MessageKind = MessageKind::HolePose;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        f32s("mouth_x", "m", "Hole mouth centre, world x"),
        f32s("mouth_y", "m", "Hole mouth centre, world y"),
        f32s("mouth_z", "m", "Hole mouth centre, world z"),
        f32s("axis_x", "", "Unit hole axis (out of the hole), world x"),
        f32s("axis_y", "", "Unit hole axis (out of the hole), world y"),
        f32s("axis_z", "", "Unit hole axis (out of the hole), world z"),
        STATE.packed(7),
        Signal::new(
            "aligned",
            K::Bool,
            "",
            "Hole axis aligned with the peg's nominal axis",
        )
        .packed(1),
    ];
}

impl WireSize for PegState {
    const KIND: MessageKind = MessageKind::PegState;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        f32s(
            "turn_x",
            "rad/s",
            "Rotation rate asked of the wrist, world x",
        ),
        f32s(
            "turn_y",
            "rad/s",
            "Rotation rate asked of the wrist, world y",
        ),
        f32s(
            "turn_z",
            "rad/s",
            "Rotation rate asked of the wrist, world z",
        ),
        f32s(
            "distance_z",
            "m",
            "Mutual distance along the hole axis (above the mouth > 0)",
        ),
        STATE.packed(4),
        PHASE.packed(4),
    ];
}

impl WireSize for AgentStatus {
    const KIND: MessageKind = MessageKind::Status;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        STATE,
        PHASE,
        Signal::new(
            "fault",
            K::Enum(EnumKind::FaultReason),
            "",
            "Fault reason (None when healthy)",
        ),
        Signal::new(
            "missed_frames",
            K::U16,
            "frame",
            "Frames missed (saturating)",
        ),
        Signal::new("stale_frames", K::U16, "frame", "Stale frames (saturating)"),
        Signal::new(
            "rejected_frames",
            K::U16,
            "frame",
            "Frames rejected by the decoder (saturating)",
        ),
    ];
}

impl WireSize for Heartbeat {
    const KIND: MessageKind = MessageKind::Heartbeat;
    const SIGNALS: &'static [Signal] = &[CRC, ALIVE, TICK, STATE];
}

impl WireSize for Telemetry {
    const KIND: MessageKind = MessageKind::Telemetry;
    const SIGNALS: &'static [Signal] = &[
        CRC,
        ALIVE,
        TICK,
        f32s(
            "error_0",
            "m|rad",
            "Task-frame error 1 (translator: m, wrist: axis-angle rad)",
        ),
        f32s("error_1", "m|rad", "Task-frame error 2"),
        f32s("error_2", "m|rad", "Task-frame error 3"),
        f32s("effort_0", "N", "Actuator 1 force command"),
        f32s("effort_1", "N", "Actuator 2 force command"),
        f32s("effort_2", "N", "Actuator 3 force command"),
        Signal::new(
            "activation",
            K::UnitU8,
            "",
            "Activation f (0 = PID, 1 = impedance), resolution 1/255",
        )
        .range(Range::Unit),
    ];
}

/// The wire types, as the [`Message`] variants carry them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MessageKind {
    EmergencyStop,
    SupervisorCommand,
    ScenarioParams,
    Sensor,
    Actuator,
    HolePose,
    PegState,
    Status,
    Heartbeat,
    Telemetry,
}

impl MessageKind {
    /// Every kind.
    pub const ALL: [MessageKind; 10] = [
        MessageKind::EmergencyStop,
        MessageKind::SupervisorCommand,
        MessageKind::ScenarioParams,
        MessageKind::Sensor,
        MessageKind::Actuator,
        MessageKind::HolePose,
        MessageKind::PegState,
        MessageKind::Status,
        MessageKind::Heartbeat,
        MessageKind::Telemetry,
    ];

    /// Whether the [`Message`] variant of this kind names a node (there is one
    /// identifier per node).
    pub const fn is_per_node(self) -> bool {
        matches!(
            self,
            MessageKind::Sensor
                | MessageKind::Actuator
                | MessageKind::Status
                | MessageKind::Heartbeat
                | MessageKind::Telemetry
        )
    }

    /// Whether this kind goes from one machine to the other (the cooperation frames).
    pub const fn is_cooperation(self) -> bool {
        matches!(self, MessageKind::HolePose | MessageKind::PegState)
    }

    /// The node a per-node message of this kind names, from its row's sender and receivers: the
    /// machine the sensor readings are for (their one receiver), the sender of any other.
    const fn named_node(self, sender: Option<Node>, receivers: &[Node]) -> Option<Node> {
        match self {
            MessageKind::Sensor => match receivers {
                [only] => Some(*only),
                _ => None,
            },
            _ if self.is_per_node() => sender,
            _ => None,
        }
    }
}

/// What the DBC says about one identifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageLayout {
    pub id: MessageId,
    /// DBC message name.
    pub name: &'static str,
    /// The wire type's kind: which [`Message`] variant the frames decode to.
    pub kind: MessageKind,
    /// The node the variant names (see [`MessageKind::is_per_node`]); `None` for the others.
    pub node: Option<Node>,
    /// Exact encoded size.
    pub size: usize,
    /// CAN FD frame length (padded).
    pub frame_len: usize,
    /// The node that sends it; `None` when any node may.
    pub sender: Option<Node>,
    /// The nodes that act on it.
    pub receivers: &'static [Node],
    pub signals: &'static [Signal],
    pub comment: &'static str,
}

const fn layout<T: WireSize>(
    id: MessageId,
    name: &'static str,
    sender: Option<Node>,
    receivers: &'static [Node],
    comment: &'static str,
) -> MessageLayout {
    MessageLayout {
        id,
        name,
        kind: T::KIND,
        node: T::KIND.named_node(sender, receivers),
        size: T::SIZE,
        frame_len: T::FRAME_LEN,
        sender,
        receivers,
        signals: T::SIGNALS,
        comment,
    }
}

const AGENTS: &[Node] = &Node::MACHINES;
const ALL_NODES: &[Node] = &[Node::Plant, Node::Rcc, Node::Cpu];
const PLANT: &[Node] = &[Node::Plant];
const RCC: &[Node] = &[Node::Rcc];
const CPU: &[Node] = &[Node::Cpu];

impl MessageId {
    /// The layout of the message sent with this identifier.
    pub const fn layout(self) -> MessageLayout {
        use MessageId as I;
        use Node::{Cpu, Plant, Rcc};
        match self {
            I::EmergencyStop => layout::<EmergencyStop>(
                self,
                "EmergencyStop",
                None,
                ALL_NODES,
                "Any node: every agent goes to safe stop",
            ),
            I::SupervisorCommand => layout::<SupervisorCommand>(
                self,
                "SupervisorCommand",
                Some(Plant),
                AGENTS,
                "Supervisor command to both agents",
            ),
            I::ScenarioParams => layout::<ScenarioParams>(
                self,
                "ScenarioParams",
                Some(Plant),
                AGENTS,
                "Scenario parameters (sent before Start)",
            ),
            I::SensorRcc => layout::<SensorReadings>(
                self,
                "SensorRcc",
                Some(Plant),
                RCC,
                "Encoder counts of the 3-RCC actuators",
            ),
            I::SensorCpu => layout::<SensorReadings>(
                self,
                "SensorCpu",
                Some(Plant),
                CPU,
                "Encoder counts of the 3-CPU actuators",
            ),
            I::ActuatorRcc => layout::<ActuatorCommand>(
                self,
                "ActuatorRcc",
                Some(Rcc),
                PLANT,
                "3-RCC drive commands",
            ),
            I::ActuatorCpu => layout::<ActuatorCommand>(
                self,
                "ActuatorCpu",
                Some(Cpu),
                PLANT,
                "3-CPU drive commands",
            ),
            I::HolePose => layout::<HolePose>(
                self,
                "HolePose",
                Some(Cpu),
                &[Rcc, Plant],
                "Hole mouth pose from the wrist",
            ),
            I::PegState => layout::<PegState>(
                self,
                "PegState",
                Some(Rcc),
                &[Cpu, Plant],
                "Peg state from the translator",
            ),
            I::StatusRcc => layout::<AgentStatus>(
                self,
                "StatusRcc",
                Some(Rcc),
                &[Plant, Cpu],
                "3-RCC agent status",
            ),
            I::StatusCpu => layout::<AgentStatus>(
                self,
                "StatusCpu",
                Some(Cpu),
                &[Plant, Rcc],
                "3-CPU agent status",
            ),
            I::HeartbeatPlant => layout::<Heartbeat>(
                self,
                "HeartbeatPlant",
                Some(Plant),
                AGENTS,
                "Plant liveness",
            ),
            I::HeartbeatRcc => layout::<Heartbeat>(
                self,
                "HeartbeatRcc",
                Some(Rcc),
                &[Plant, Cpu],
                "3-RCC liveness",
            ),
            I::HeartbeatCpu => layout::<Heartbeat>(
                self,
                "HeartbeatCpu",
                Some(Cpu),
                &[Plant, Rcc],
                "3-CPU liveness",
            ),
            I::TelemetryRcc => {
                layout::<Telemetry>(self, "TelemetryRcc", Some(Rcc), PLANT, "3-RCC telemetry")
            }
            I::TelemetryCpu => {
                layout::<Telemetry>(self, "TelemetryCpu", Some(Cpu), PLANT, "3-CPU telemetry")
            }
        }
    }

    /// The CAN FD frame length this identifier's message is sent with.
    pub const fn frame_len(self) -> usize {
        self.layout().frame_len
    }
}

/// Bus-load target for one message.
pub const MAX_MESSAGE_SIZE: usize = 32;

/// Highest wire code of an enum's variants.
pub const fn max_code(e: EnumKind) -> u8 {
    macro_rules! max {
        ($t:ty) => {{
            let mut m = 0;
            let mut i = 0;
            while i < <$t>::ALL.len() {
                if <$t>::ALL[i].code() > m {
                    m = <$t>::ALL[i].code();
                }
                i += 1;
            }
            m
        }};
    }
    match e {
        EnumKind::Node => max!(Node),
        EnumKind::FaultReason => max!(FaultReason),
        EnumKind::AgentState => max!(AgentState),
        EnumKind::Phase => max!(Phase),
        EnumKind::Command => max!(Command),
        EnumKind::ActivationKind => max!(ActivationKind),
    }
}

/// Whether every value a signal can carry fits its width.
const fn fits(s: &Signal) -> bool {
    if s.bits >= s.kind.natural_bits() {
        return s.bits == s.kind.natural_bits();
    }
    match s.kind {
        SignalKind::Bool => s.bits >= 1,
        SignalKind::Enum(e) => (max_code(e) as u16) < (1u16 << s.bits),
        // a narrowed integer: its encoder refuses what does not fit (see `wire`)
        SignalKind::U8 => s.bits >= 1,
        _ => false,
    }
}

const fn all_fit(signals: &[Signal]) -> bool {
    let mut i = 0;
    while i < signals.len() {
        if !fits(&signals[i]) {
            return false;
        }
        i += 1;
    }
    true
}

// Compile-time size proofs. For each wire type:
// - the structural upper bound postcard derives from the field types (`MaxSize`, pessimistic:
//   it counts fixint fields as varints and packed bytes as their fields) fits one frame after the
//   CRC, so serialising into the 64-byte frame buffer cannot fail;
// - the table starts with the E2E CRC, its fields fill whole bytes, each packed field's values
//   fit its bits, the exact size is no larger than the bound and fits 32 bytes, and padding it
//   gives a valid FD length (the tests check every encoded message is exactly SIZE).
macro_rules! prove_sizes {
    ($($t:ty),* $(,)?) => {
        $(const _: () = {
            assert!(<$t as MaxSize>::POSTCARD_MAX_SIZE + CRC_LEN <= MAX_FD_PAYLOAD);
            assert!(matches!(<$t as WireSize>::SIGNALS[0].kind, SignalKind::E2eCrc));
            assert!(wire_bits(<$t as WireSize>::SIGNALS) % 8 == 0);
            assert!(all_fit(<$t as WireSize>::SIGNALS));
            assert!(<$t as WireSize>::BODY_SIZE <= <$t as MaxSize>::POSTCARD_MAX_SIZE);
            assert!(<$t as WireSize>::SIZE <= MAX_MESSAGE_SIZE);
            assert!(fd_padded_len(<$t as WireSize>::SIZE).is_some());
            assert!(<$t as WireSize>::FRAME_LEN <= MAX_MESSAGE_SIZE);
        };)*
    };
}

prove_sizes!(
    EmergencyStop,
    SupervisorCommand,
    ScenarioParams,
    SensorReadings,
    ActuatorCommand,
    HolePose,
    PegState,
    AgentStatus,
    Heartbeat,
    Telemetry,
);

// Every enum postcard writes as a varint has codes that fit its one byte (the command goes as
// its byte code instead: `wire::command_code`).
const _: () = {
    assert!(max_code(EnumKind::FaultReason) <= 127);
    assert!(max_code(EnumKind::AgentState) <= 127);
    assert!(max_code(EnumKind::Phase) <= 127);
    assert!(max_code(EnumKind::ActivationKind) <= 127);
    assert!(max_code(EnumKind::Node) <= 127);
};
