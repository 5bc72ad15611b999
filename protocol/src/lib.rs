//! The one definition of every frame on the cell's CAN FD bus.
//!
//! Wire types use only `f32`, `u8`, `i8`, `bool`, fixed-width little-endian integers and fixed
//! arrays, so each message's bytes sit at fixed offsets (postcard encodes them that way), and a DBC
//! file can describe the bus. Decoding returns validated types or a typed error: never a panic,
//! never a non-finite float.
//!
//! - [`ids`]: the 11-bit identifier plan (priority order, emergency stop highest).
//! - [`messages`]: the wire types.
//! - [`layout`]: every message's byte layout, exact size and the compile-time proofs that each
//!   fits 32 bytes and a valid FD length.
//! - [`frame`]: the transport-neutral CAN FD [`Frame`] and [`Message::encode`] /
//!   [`Message::decode`].
//! - [`dbc`]: the DBC generator (`protocol/pkm-cell.dbc`; regenerate with
//!   `UPDATE_DBC=1 cargo test -p protocol --test dbc`).
//!
//! The decoder is strict, so that whatever it accepts re-encodes to the identical frame: the
//! payload must be exactly the message's padded FD length (shorter: `Truncated`, longer:
//! `TooLong`), enum and bool bytes in range and canonical (`Malformed`), padding zero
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

pub use frame::{DecodeError, EncodeError, Frame, FrameError, MAX_FD_PAYLOAD};
pub use ids::MessageId;
pub use layout::WireSize;
pub use messages::*;
