//! A transport-neutral CAN FD frame and the encode/decode of [`Message`]s into it.

use crate::e2e::{self, CRC_LEN, E2eError};
use crate::ids::{MessageId, Node};
use crate::layout::{MessageKind, WireSize};
use crate::messages::*;
use crate::wire::MAX_FRAMES_BEFORE;
use serde::Serialize;

/// Largest CAN FD payload.
pub const MAX_FD_PAYLOAD: usize = 64;

/// Valid CAN FD data lengths.
pub const FD_LENGTHS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

/// Smallest valid CAN FD length ≥ `n` (`None` above 64).
pub const fn fd_padded_len(n: usize) -> Option<usize> {
    let mut i = 0;
    while i < FD_LENGTHS.len() {
        if FD_LENGTHS[i] >= n {
            return Some(FD_LENGTHS[i]);
        }
        i += 1;
    }
    None
}

/// One CAN FD frame with an 11-bit identifier. Transport adapters (SocketCAN, the in-process bus,
/// an MCU's FDCAN peripheral) convert to and from this.
// Word-aligned (the size stays 68 bytes): clearing and copying the payload are then word stores
// and loads; at the 2-byte alignment of its fields they went through the byte-wise head and tail
// of `memset` (≈ 100 instructions per frame sent on the M4F).
#[derive(Clone, Copy, Eq)]
#[repr(align(4))]
pub struct Frame {
    id: u16,
    len: u8,
    /// The payload in `..len`; the bytes after it are no part of the frame (see `PartialEq`).
    data: [u8; MAX_FD_PAYLOAD],
}

impl PartialEq for Frame {
    /// The same identifier and payload (the buffer after the payload is not compared: an
    /// encoding into a queue slot does not clear it).
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id && self.data() == other.data()
    }
}

impl Default for Frame {
    /// An empty frame: identifier 0, no payload.
    fn default() -> Self {
        Self {
            id: 0,
            len: 0,
            data: [0; MAX_FD_PAYLOAD],
        }
    }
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
        // Cannot fail after the length check; written without indexing so no panic path exists.
        for (dst, src) in buf.iter_mut().zip(data) {
            *dst = *src;
        }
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
    /// A field is outside the range its signal allows (|duty| > 1, activation outside \[0, 1\],
    /// more than 127 `frames` before an actuator command).
    OutOfRange,
}

/// Why a frame could not be decoded. Decoding never panics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// The identifier is not in the plan.
    UnknownId(u16),
    /// The frame fails its end-to-end check ([`crate::e2e`]): the CRC does not match the payload
    /// and the data ID of the identifier it arrived with. It was corrupted on the way, or arrived
    /// under another identifier than it was sent with.
    E2e { id: u16 },
    /// The payload is shorter than the message's frame length.
    Truncated { id: u16 },
    /// The payload has non-zero bytes after the message (padding must be zero).
    TrailingBytes { id: u16 },
    /// An enum or bool field has a value outside its range, or an encoding is not canonical.
    Malformed { id: u16 },
    /// A float field is NaN or infinite.
    NonFinite { id: u16 },
    /// The payload is longer than the message's frame length (a frame is exactly the message
    /// zero-padded to the next valid FD length).
    TooLong { id: u16 },
    /// A field is outside the range its signal allows (|duty| > 1).
    OutOfRange { id: u16 },
}

impl core::fmt::Display for FrameError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            FrameError::IdOutOfRange(id) => write!(f, "identifier {id:#X} does not fit 11 bits"),
            FrameError::InvalidLength(n) => write!(f, "{n} bytes is not a valid CAN FD length"),
        }
    }
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            EncodeError::NonFinite => "a float field is NaN or infinite",
            EncodeError::InvalidNode => "the node is not a valid sender of this message",
            EncodeError::Serialize => "the message does not fit a frame",
            EncodeError::OutOfRange => "a field is outside its signal's range",
        })
    }
}

impl core::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            DecodeError::UnknownId(id) => write!(f, "identifier {id:#05X} is not in the plan"),
            DecodeError::E2e { id } => write!(f, "frame {id:#05X}: end-to-end CRC mismatch"),
            DecodeError::Truncated { id } => write!(f, "frame {id:#05X}: payload too short"),
            DecodeError::TrailingBytes { id } => write!(f, "frame {id:#05X}: non-zero padding"),
            DecodeError::Malformed { id } => write!(f, "frame {id:#05X}: malformed field"),
            DecodeError::NonFinite { id } => write!(f, "frame {id:#05X}: non-finite float"),
            DecodeError::TooLong { id } => write!(f, "frame {id:#05X}: payload too long"),
            DecodeError::OutOfRange { id } => write!(f, "frame {id:#05X}: field out of range"),
        }
    }
}

impl core::error::Error for FrameError {}
impl core::error::Error for EncodeError {}
impl core::error::Error for DecodeError {}

/// Which messages carry floats that must be finite.
trait Finite {
    fn finite(&self) -> bool;
}

/// Which messages carry fields with a range narrower than their wire type.
trait InRange {
    fn in_range(&self) -> bool;
}

impl InRange for ActuatorCommand {
    fn in_range(&self) -> bool {
        self.duty.iter().all(|d| (-1.0..=1.0).contains(d)) && self.frames <= MAX_FRAMES_BEFORE
    }
}

impl InRange for Telemetry {
    fn in_range(&self) -> bool {
        (0.0..=1.0).contains(&self.activation)
    }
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
        all_finite(&self.turn) && self.distance_z.is_finite()
    }
}
impl Finite for Telemetry {
    fn finite(&self) -> bool {
        all_finite(&self.error) && all_finite(&self.effort) && self.activation.is_finite()
    }
}

impl Message {
    /// The identifier this message is sent with: the layout table's row of its kind and node.
    pub fn id(&self) -> Result<MessageId, EncodeError> {
        MessageId::of(self.kind(), self.node()).ok_or(EncodeError::InvalidNode)
    }

    /// The wire type's kind.
    pub fn kind(&self) -> MessageKind {
        use MessageKind as K;
        match self {
            Message::EmergencyStop(_) => K::EmergencyStop,
            Message::SupervisorCommand(_) => K::SupervisorCommand,
            Message::ScenarioParams(_) => K::ScenarioParams,
            Message::Sensor(..) => K::Sensor,
            Message::Actuator(..) => K::Actuator,
            Message::HolePose(_) => K::HolePose,
            Message::PegState(_) => K::PegState,
            Message::Status(..) => K::Status,
            Message::Heartbeat(..) => K::Heartbeat,
            Message::Telemetry(..) => K::Telemetry,
        }
    }

    /// The node the variant names (`None` for the messages there is one of).
    pub fn node(&self) -> Option<Node> {
        match *self {
            Message::Sensor(n, _)
            | Message::Actuator(n, _)
            | Message::Status(n, _)
            | Message::Heartbeat(n, _)
            | Message::Telemetry(n, _) => Some(n),
            Message::EmergencyStop(_)
            | Message::SupervisorCommand(_)
            | Message::ScenarioParams(_)
            | Message::HolePose(_)
            | Message::PegState(_) => None,
        }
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

    /// Encodes into a CAN FD frame, zero-padded to a valid FD length, with the E2E CRC over it
    /// in the first two bytes. Refuses values the decoder would reject (non-finite floats,
    /// out-of-range fields), so a frame this returns always decodes back to the message.
    pub fn encode(&self) -> Result<Frame, EncodeError> {
        let mut frame = Frame::default();
        self.encode_into(&mut frame)?;
        Ok(frame)
    }

    /// [`encode`](Self::encode) into a frame in place (e.g. a transmit queue's slot, saving the
    /// copies of a returned frame). On an error `frame` holds no valid encoding: drop it.
    pub fn encode_into(&self, frame: &mut Frame) -> Result<(), EncodeError> {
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
        let in_range = match self {
            Message::Actuator(_, m) => m.in_range(),
            Message::Telemetry(_, m) => m.in_range(),
            _ => true,
        };
        if !in_range {
            return Err(EncodeError::OutOfRange);
        }
        // Not cleared first: `ser` writes the message's bytes after the CRC and zeroes its
        // padding, and the buffer beyond the frame length is no part of the frame (the queue
        // slots come cleared; clearing them again was a `memclr` per frame sent).
        let body = frame
            .data
            .get_mut(CRC_LEN..)
            .ok_or(EncodeError::Serialize)?;
        match self {
            Message::EmergencyStop(m) => ser(m, body)?,
            Message::SupervisorCommand(m) => ser(m, body)?,
            Message::ScenarioParams(m) => ser(m, body)?,
            Message::Sensor(_, m) => ser(m, body)?,
            Message::Actuator(_, m) => ser(m, body)?,
            Message::HolePose(m) => ser(m, body)?,
            Message::PegState(m) => ser(m, body)?,
            Message::Status(_, m) => ser(m, body)?,
            Message::Heartbeat(_, m) => ser(m, body)?,
            Message::Telemetry(_, m) => ser(m, body)?,
        }
        let len = id.frame_len();
        let payload = frame.data.get_mut(..len).ok_or(EncodeError::Serialize)?;
        e2e::protect(id.raw(), payload).map_err(|_| EncodeError::Serialize)?;
        frame.id = id.raw();
        frame.len = len as u8;
        Ok(())
    }

    /// Decodes and validates a frame. First the end-to-end check, over whatever arrived: it says
    /// whether these are the bytes the sender sent under this identifier, so a corrupted frame is
    /// an `E2e` error whatever else is wrong with it. Then whether the sender sent something
    /// valid: the payload exactly the message's frame length, the message's bytes canonical, the
    /// padding zero, floats finite and ranged fields in range.
    pub fn decode(frame: &Frame) -> Result<Message, DecodeError> {
        let raw = frame.id();
        let id = MessageId::from_raw(raw).ok_or(DecodeError::UnknownId(raw))?;
        let b = frame.data();
        match e2e::check(raw, b) {
            Ok(()) => {}
            Err(E2eError::TooShort) => return Err(DecodeError::Truncated { id: raw }),
            Err(E2eError::Mismatch { .. }) => return Err(DecodeError::E2e { id: raw }),
        }
        let layout = id.layout();
        // The table proves every per-node row names its node (routing.rs): `UnknownId` is never
        // returned here.
        let node = || layout.node.ok_or(DecodeError::UnknownId(raw));
        use MessageKind as K;
        Ok(match layout.kind {
            K::EmergencyStop => Message::EmergencyStop(de(raw, b)?),
            K::SupervisorCommand => Message::SupervisorCommand(de(raw, b)?),
            K::ScenarioParams => Message::ScenarioParams(finite(raw, de(raw, b)?)?),
            K::Sensor => Message::Sensor(node()?, de(raw, b)?),
            K::Actuator => Message::Actuator(node()?, ranged(raw, de(raw, b)?)?),
            K::HolePose => Message::HolePose(finite(raw, de(raw, b)?)?),
            K::PegState => Message::PegState(finite(raw, de(raw, b)?)?),
            K::Status => Message::Status(node()?, de(raw, b)?),
            K::Heartbeat => Message::Heartbeat(node()?, de(raw, b)?),
            K::Telemetry => Message::Telemetry(node()?, ranged(raw, de(raw, b)?)?),
        })
    }
}

/// Serialises the message after the CRC bytes (`body` is the frame buffer from byte 2 on) and
/// zeroes the padding after it, up to the frame length (none for most messages: the length is
/// a constant of the type).
fn ser<T: Serialize + WireSize>(m: &T, body: &mut [u8]) -> Result<(), EncodeError> {
    // `MaxSize` proves (layout.rs) this cannot overflow the buffer; the length check keeps the
    // layout table honest at run time as well.
    match postcard::to_slice(m, body) {
        Ok(s) if s.len() == T::BODY_SIZE => {}
        _ => return Err(EncodeError::Serialize),
    }
    let padding = body
        .get_mut(T::BODY_SIZE..T::FRAME_LEN - CRC_LEN)
        .ok_or(EncodeError::Serialize)?;
    padding.fill(0);
    Ok(())
}

/// Deserialises a payload that passed the E2E check: exact length, then the body after the CRC.
fn de<'a, T: serde::Deserialize<'a> + WireSize>(id: u16, b: &'a [u8]) -> Result<T, DecodeError> {
    if b.len() < T::FRAME_LEN {
        return Err(DecodeError::Truncated { id });
    }
    if b.len() > T::FRAME_LEN {
        return Err(DecodeError::TooLong { id });
    }
    let body = b.get(CRC_LEN..).ok_or(DecodeError::Truncated { id })?;
    match postcard::take_from_bytes::<T>(body) {
        // A non-canonical varint (e.g. 0x80 0x00 for 0) would shift the layout: reject it.
        Ok((_, rest)) if body.len().checked_sub(rest.len()) != Some(T::BODY_SIZE) => {
            Err(DecodeError::Malformed { id })
        }
        Ok((v, rest)) => {
            if rest.iter().any(|&x| x != 0) {
                Err(DecodeError::TrailingBytes { id })
            } else {
                Ok(v)
            }
        }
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

/// Finite and in range (the range check on a NaN would also fail, but NonFinite is the better
/// diagnosis).
fn ranged<T: Finite + InRange>(id: u16, m: T) -> Result<T, DecodeError> {
    let m = finite(id, m)?;
    if m.in_range() {
        Ok(m)
    } else {
        Err(DecodeError::OutOfRange { id })
    }
}
