//! A transport-neutral CAN FD frame and the encode/decode of [`Message`]s into it.

use crate::ids::{MessageId, Node};
use crate::messages::*;
use serde::Serialize;

/// Largest CAN FD payload.
pub const MAX_FD_PAYLOAD: usize = 64;

/// Valid CAN FD data lengths.
pub const FD_LENGTHS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

/// Smallest valid CAN FD length ≥ `n` (`None` above 64).
pub fn fd_padded_len(n: usize) -> Option<usize> {
    FD_LENGTHS.iter().copied().find(|&l| l >= n)
}

/// One CAN FD frame with an 11-bit identifier. Transport adapters (SocketCAN, the in-process bus,
/// an MCU's FDCAN peripheral) convert to and from this.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Frame {
    id: u16,
    len: u8,
    data: [u8; MAX_FD_PAYLOAD],
}

impl core::fmt::Debug for Frame {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Frame({:03X}#", self.id)?;
        for b in self.data() {
            write!(f, "{b:02X}")?;
        }
        write!(f, ")")
    }
}

/// Why a frame could not be built from raw parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// The identifier does not fit in 11 bits.
    IdOutOfRange(u16),
    /// The length is not a valid CAN FD length.
    InvalidLength(usize),
}

impl Frame {
    /// Builds a frame from raw parts (as received by a transport). The id must be 11-bit and the
    /// length a valid CAN FD length.
    pub fn new(id: u16, data: &[u8]) -> Result<Self, FrameError> {
        if id > 0x7FF {
            return Err(FrameError::IdOutOfRange(id));
        }
        if !FD_LENGTHS.contains(&data.len()) {
            return Err(FrameError::InvalidLength(data.len()));
        }
        let mut buf = [0u8; MAX_FD_PAYLOAD];
        buf[..data.len()].copy_from_slice(data);
        Ok(Self {
            id,
            len: data.len() as u8,
            data: buf,
        })
    }

    /// The raw 11-bit identifier.
    pub fn id(&self) -> u16 {
        self.id
    }

    /// The payload (a valid CAN FD length).
    pub fn data(&self) -> &[u8] {
        self.data.get(..self.len as usize).unwrap_or(&[])
    }
}

/// Why a message could not be encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// A float field is NaN or infinite.
    NonFinite,
    /// The node is not a valid sender for this message kind.
    InvalidNode,
    /// Serialization failed (the payload would not fit a frame).
    Serialize,
}

/// Why a frame could not be decoded. Decoding never panics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// The identifier is not in the plan.
    UnknownId(u16),
    /// The payload is shorter than the message.
    Truncated { id: u16 },
    /// The payload has non-zero bytes after the message (padding must be zero).
    TrailingBytes { id: u16 },
    /// An enum or bool field has a value outside its range.
    Malformed { id: u16 },
    /// A float field is NaN or infinite.
    NonFinite { id: u16 },
}

/// Fixed-width little-endian `[i32; 3]` (postcard would otherwise varint-encode them).
pub(crate) mod fixint_i32x3 {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Le(#[serde(with = "postcard::fixint::le")] i32);

    pub fn serialize<S: Serializer>(v: &[i32; 3], s: S) -> Result<S::Ok, S::Error> {
        [Le(v[0]), Le(v[1]), Le(v[2])].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[i32; 3], D::Error> {
        let [Le(a), Le(b), Le(c)] = <[Le; 3]>::deserialize(d)?;
        Ok([a, b, c])
    }
}

/// Which messages carry floats that must be finite.
trait Finite {
    fn finite(&self) -> bool;
}

fn all_finite(v: &[f32]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Finite for ScenarioParams {
    fn finite(&self) -> bool {
        all_finite(&[
            self.switch_distance_m,
            self.blend_width_m,
            self.insertion_force_n,
            self.insertion_depth_m,
        ])
    }
}
impl Finite for ActuatorCommand {
    fn finite(&self) -> bool {
        all_finite(&self.duty)
    }
}
impl Finite for HolePose {
    fn finite(&self) -> bool {
        all_finite(&self.mouth) && all_finite(&self.axis)
    }
}
impl Finite for PegState {
    fn finite(&self) -> bool {
        all_finite(&self.tip) && self.distance_z.is_finite()
    }
}
impl Finite for Telemetry {
    fn finite(&self) -> bool {
        all_finite(&self.error) && all_finite(&self.effort) && self.activation.is_finite()
    }
}

impl Message {
    /// The identifier this message is sent with.
    pub fn id(&self) -> Result<MessageId, EncodeError> {
        use MessageId as I;
        Ok(match *self {
            Message::EmergencyStop(_) => I::EmergencyStop,
            Message::SupervisorCommand(_) => I::SupervisorCommand,
            Message::ScenarioParams(_) => I::ScenarioParams,
            Message::Sensor(Node::Rcc, _) => I::SensorRcc,
            Message::Sensor(Node::Cpu, _) => I::SensorCpu,
            Message::Actuator(Node::Rcc, _) => I::ActuatorRcc,
            Message::Actuator(Node::Cpu, _) => I::ActuatorCpu,
            Message::HolePose(_) => I::HolePose,
            Message::PegState(_) => I::PegState,
            Message::Status(Node::Rcc, _) => I::StatusRcc,
            Message::Status(Node::Cpu, _) => I::StatusCpu,
            Message::Heartbeat(Node::Plant, _) => I::HeartbeatPlant,
            Message::Heartbeat(Node::Rcc, _) => I::HeartbeatRcc,
            Message::Heartbeat(Node::Cpu, _) => I::HeartbeatCpu,
            Message::Telemetry(Node::Rcc, _) => I::TelemetryRcc,
            Message::Telemetry(Node::Cpu, _) => I::TelemetryCpu,
            Message::Sensor(Node::Plant, _)
            | Message::Actuator(Node::Plant, _)
            | Message::Status(Node::Plant, _)
            | Message::Telemetry(Node::Plant, _) => return Err(EncodeError::InvalidNode),
        })
    }

    /// The header every message carries.
    pub fn header(&self) -> Header {
        match self {
            Message::EmergencyStop(m) => m.header,
            Message::SupervisorCommand(m) => m.header,
            Message::ScenarioParams(m) => m.header,
            Message::Sensor(_, m) => m.header,
            Message::Actuator(_, m) => m.header,
            Message::HolePose(m) => m.header,
            Message::PegState(m) => m.header,
            Message::Status(_, m) => m.header,
            Message::Heartbeat(_, m) => m.header,
            Message::Telemetry(_, m) => m.header,
        }
    }

    /// Encodes into a CAN FD frame, zero-padded to a valid FD length.
    pub fn encode(&self) -> Result<Frame, EncodeError> {
        let id = self.id()?;
        let finite = match self {
            Message::ScenarioParams(m) => m.finite(),
            Message::Actuator(_, m) => m.finite(),
            Message::HolePose(m) => m.finite(),
            Message::PegState(m) => m.finite(),
            Message::Telemetry(_, m) => m.finite(),
            _ => true,
        };
        if !finite {
            return Err(EncodeError::NonFinite);
        }
        let mut buf = [0u8; MAX_FD_PAYLOAD];
        let n = match self {
            Message::EmergencyStop(m) => ser(m, &mut buf)?,
            Message::SupervisorCommand(m) => ser(m, &mut buf)?,
            Message::ScenarioParams(m) => ser(m, &mut buf)?,
            Message::Sensor(_, m) => ser(m, &mut buf)?,
            Message::Actuator(_, m) => ser(m, &mut buf)?,
            Message::HolePose(m) => ser(m, &mut buf)?,
            Message::PegState(m) => ser(m, &mut buf)?,
            Message::Status(_, m) => ser(m, &mut buf)?,
            Message::Heartbeat(_, m) => ser(m, &mut buf)?,
            Message::Telemetry(_, m) => ser(m, &mut buf)?,
        };
        let len = fd_padded_len(n).ok_or(EncodeError::Serialize)?;
        Ok(Frame {
            id: id.raw(),
            len: len as u8,
            data: buf,
        })
    }

    /// Decodes and validates a frame.
    pub fn decode(frame: &Frame) -> Result<Message, DecodeError> {
        use MessageId as I;
        let raw = frame.id();
        let id = MessageId::from_raw(raw).ok_or(DecodeError::UnknownId(raw))?;
        let b = frame.data();
        Ok(match id {
            I::EmergencyStop => Message::EmergencyStop(de(raw, b)?),
            I::SupervisorCommand => Message::SupervisorCommand(de(raw, b)?),
            I::ScenarioParams => Message::ScenarioParams(finite(raw, de(raw, b)?)?),
            I::SensorRcc => Message::Sensor(Node::Rcc, de(raw, b)?),
            I::SensorCpu => Message::Sensor(Node::Cpu, de(raw, b)?),
            I::ActuatorRcc => Message::Actuator(Node::Rcc, finite(raw, de(raw, b)?)?),
            I::ActuatorCpu => Message::Actuator(Node::Cpu, finite(raw, de(raw, b)?)?),
            I::HolePose => Message::HolePose(finite(raw, de(raw, b)?)?),
            I::PegState => Message::PegState(finite(raw, de(raw, b)?)?),
            I::StatusRcc => Message::Status(Node::Rcc, de(raw, b)?),
            I::StatusCpu => Message::Status(Node::Cpu, de(raw, b)?),
            I::HeartbeatPlant => Message::Heartbeat(Node::Plant, de(raw, b)?),
            I::HeartbeatRcc => Message::Heartbeat(Node::Rcc, de(raw, b)?),
            I::HeartbeatCpu => Message::Heartbeat(Node::Cpu, de(raw, b)?),
            I::TelemetryRcc => Message::Telemetry(Node::Rcc, finite(raw, de(raw, b)?)?),
            I::TelemetryCpu => Message::Telemetry(Node::Cpu, finite(raw, de(raw, b)?)?),
        })
    }
}

fn ser<T: Serialize>(m: &T, buf: &mut [u8; MAX_FD_PAYLOAD]) -> Result<usize, EncodeError> {
    postcard::to_slice(m, buf)
        .map(|s| s.len())
        .map_err(|_| EncodeError::Serialize)
}

fn de<'a, T: serde::Deserialize<'a>>(id: u16, b: &'a [u8]) -> Result<T, DecodeError> {
    match postcard::take_from_bytes::<T>(b) {
        Ok((v, rest)) => {
            if rest.iter().any(|&x| x != 0) {
                Err(DecodeError::TrailingBytes { id })
            } else {
                Ok(v)
            }
        }
        Err(postcard::Error::DeserializeUnexpectedEnd) => Err(DecodeError::Truncated { id }),
        Err(_) => Err(DecodeError::Malformed { id }),
    }
}

fn finite<T: Finite>(id: u16, m: T) -> Result<T, DecodeError> {
    if m.finite() {
        Ok(m)
    } else {
        Err(DecodeError::NonFinite { id })
    }
}
