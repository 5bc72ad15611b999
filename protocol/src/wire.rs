//! How fields that postcard would not lay out as the DBC says go on the wire: fixed-width
//! integer arrays, the activation fraction as a byte, the supervisor command as a byte code, and
//! the messages whose small fields share one byte (so that each message, with its two E2E CRC
//! bytes, still fits its CAN FD length: see [`crate::layout`]).
//!
//! Decoding a packed byte is strict like the rest of the decoder: a value that names no variant
//! fails (postcard's error, which the frame decoder reports as `Malformed`), so whatever decodes
//! re-encodes to the same byte.

use crate::messages::*;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Fixed-width little-endian `[i32; 3]` (postcard would otherwise varint-encode them).
pub(crate) mod fixint_i32x3 {
    use super::*;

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

/// An activation value in \[0, 1\] as a byte count of 1/255. Encoding rounds to the nearest
/// count (a value outside \[0, 1\] is rejected before serialisation; `as` saturates anyway);
/// decoding gives the f32 nearest count/255, which re-encodes to the same count (the round-trip
/// tests check all 256).
pub(crate) mod unit_u8 {
    use super::*;

    pub const SCALE: f32 = 255.0;

    pub fn to_count(v: f32) -> u8 {
        (v * SCALE + 0.5) as u8
    }

    pub fn from_count(c: u8) -> f32 {
        f32::from(c) / SCALE
    }

    pub fn serialize<S: Serializer>(v: &f32, s: S) -> Result<S::Ok, S::Error> {
        to_count(*v).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
        Ok(from_count(u8::deserialize(d)?))
    }
}

/// The supervisor command as its byte code ([`Command::code`]); any other byte is rejected.
pub(crate) mod command_code {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Command, s: S) -> Result<S::Ok, S::Error> {
        v.code().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Command, D::Error> {
        let c = u8::deserialize(d)?;
        Command::from_code(c).ok_or_else(|| D::Error::custom("not a command code"))
    }
}

/// A packed byte that names no valid field values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BadPackedByte;

impl core::fmt::Display for BadPackedByte {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("packed byte names no valid field values")
    }
}

/// Highest `frames` count an actuator command carries (7 bits beside the enable bit).
pub const MAX_FRAMES_BEFORE: u8 = 0x7F;

/// [`HolePose`] on the wire: `state` in bits 0..7, `aligned` in bit 7 of the last byte.
#[derive(Serialize, Deserialize)]
pub(crate) struct HolePoseWire {
    header: Header,
    mouth: [f32; 3],
    axis: [f32; 3],
    state_aligned: u8,
}

impl From<HolePose> for HolePoseWire {
    fn from(m: HolePose) -> Self {
        Self {
            header: m.header,
            mouth: m.mouth,
            axis: m.axis,
            state_aligned: m.state.code() | (u8::from(m.aligned) << 7),
        }
    }
}

impl TryFrom<HolePoseWire> for HolePose {
    type Error = BadPackedByte;
    fn try_from(w: HolePoseWire) -> Result<Self, BadPackedByte> {
        Ok(Self {
            header: w.header,
            mouth: w.mouth,
            axis: w.axis,
            state: AgentState::from_code(w.state_aligned & 0x7F).ok_or(BadPackedByte)?,
            aligned: w.state_aligned & 0x80 != 0,
        })
    }
}

/// [`PegState`] on the wire: `state` in bits 0..4, `phase` in bits 4..8 of the last byte.
#[derive(Serialize, Deserialize)]
pub(crate) struct PegStateWire {
    header: Header,
    turn: [f32; 3],
    distance_z: f32,
    state_phase: u8,
}

impl From<PegState> for PegStateWire {
    fn from(m: PegState) -> Self {
        Self {
            header: m.header,
            turn: m.turn,
            distance_z: m.distance_z,
            state_phase: m.state.code() | (m.phase.code() << 4),
        }
    }
}

impl TryFrom<PegStateWire> for PegState {
    type Error = BadPackedByte;
    fn try_from(w: PegStateWire) -> Result<Self, BadPackedByte> {
        Ok(Self {
            header: w.header,
            turn: w.turn,
            distance_z: w.distance_z,
            state: AgentState::from_code(w.state_phase & 0x0F).ok_or(BadPackedByte)?,
            phase: Phase::from_code(w.state_phase >> 4).ok_or(BadPackedByte)?,
        })
    }
}

/// [`ActuatorCommand`] on the wire: `enable` in bit 0, `frames` in bits 1..8 of the last byte
/// (the encoder refuses `frames` > [`MAX_FRAMES_BEFORE`]).
#[derive(Serialize, Deserialize)]
pub(crate) struct ActuatorCommandWire {
    header: Header,
    duty: [f32; 3],
    enable_frames: u8,
}

impl From<ActuatorCommand> for ActuatorCommandWire {
    fn from(m: ActuatorCommand) -> Self {
        Self {
            header: m.header,
            duty: m.duty,
            enable_frames: u8::from(m.enable) | (m.frames << 1),
        }
    }
}

impl From<ActuatorCommandWire> for ActuatorCommand {
    fn from(w: ActuatorCommandWire) -> Self {
        Self {
            header: w.header,
            duty: w.duty,
            enable: w.enable_frames & 1 != 0,
            frames: w.enable_frames >> 1,
        }
    }
}
