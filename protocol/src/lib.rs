//! The one definition of every frame on the cell's CAN FD bus.
//!
//! Wire types use only `f32`, `u8`, `i8`, `bool`, fixed-width little-endian integers and fixed
//! arrays, so each message's bytes sit at fixed offsets (postcard encodes them that way), and a DBC
//! file can describe the bus. Decoding returns validated types or a typed error: never a panic,
//! never a non-finite float.
#![no_std]
#![forbid(unsafe_code)]

pub mod dbc;
pub mod frame;
pub mod ids;
pub mod layout;
pub mod messages;

pub use frame::{DecodeError, EncodeError, Frame, FrameError, MAX_FD_PAYLOAD};
pub use ids::MessageId;
pub use layout::WireSize;
pub use messages::*;
