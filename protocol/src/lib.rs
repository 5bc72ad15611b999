//! The one definition of every frame on the cell's CAN FD bus.
//!
//! Wire types use only `f32`, `u8`, `i8`, `bool`, fixed-width little-endian integers and fixed
//! arrays, so each message's bytes sit at fixed offsets (postcard encodes them that way), and a DBC
//! file can describe the bus. Decoding returns validated types or a typed error: never a panic,
//! never a non-finite float.
//!
//! - [`ids`]: the 11-bit identifier plan (priority order, emergency stop highest).
//! - [`e2e`]: the end-to-end protection every frame carries (AUTOSAR Profile 5 style: a
//!   CRC-16/CCITT-FALSE over the payload and a data ID derived from the identifier, with the
//!   header's alive counter as the E2E counter).
//! - [`messages`]: the wire types.
//! - [`wire`]: the fields that need more than postcard's defaults (byte codes, packed bytes).
//! - [`layout`]: every message's byte layout, exact size and the compile-time proofs that each
//!   fits 32 bytes and a valid FD length.
//! - [`frame`]: the transport-neutral CAN FD [`Frame`] and [`Message::encode`] /
//!   [`Message::decode`].
//! - [`routing`]: who sends and who takes each message, the identifier of each message and
//!   each node's own identifiers — all from the layout table.
//! - [`dbc`]: the DBC generator (`protocol/pkm-cell.dbc`; regenerate with
//!   `UPDATE_DBC=1 cargo test -p protocol --test dbc`).
//!
//! The decoder is strict, so that whatever it accepts re-encodes to the identical frame: the E2E
//! CRC must match the payload and the identifier (`E2e`), the payload must be exactly the
//! message's padded FD length (shorter: `Truncated`, longer: `TooLong`), enum, command and bool
//! values in range and canonical (`Malformed`), padding zero
//! (`TrailingBytes`), floats finite (`NonFinite`) and actuator duty within \[−1, 1\]
//! (`OutOfRange`). The encoder refuses the same values (`EncodeError::NonFinite`/`OutOfRange`),
//! so a control law must saturate its duty before sending, not rely on the drive to clip it.
#![no_std]
#![forbid(unsafe_code)]

pub mod dbc;
pub mod e2e;
pub mod frame;
pub mod ids;
pub mod layout;
pub mod messages;
pub mod routing;
pub mod wire;

pub use frame::{DecodeError, EncodeError, Frame, FrameError, MAX_FD_PAYLOAD};
pub use ids::MessageId;
pub use layout::WireSize;
pub use messages::*;
