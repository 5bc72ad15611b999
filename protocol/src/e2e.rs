//! End-to-end protection of every frame, after AUTOSAR E2E Profile 5 (PRS_E2EProtocol, "P05")
//! with `Offset = 0`.
//!
//! CAN FD's own CRC covers the wire between two controllers; it says nothing about a controller,
//! a buffer, a driver or a gateway that garbles a frame, or delivers it under another identifier.
//! The E2E check is computed by the sender's code and verified by the receiver's, so it covers
//! everything in between.
//!
//! Every frame starts with the E2E header — the CRC (u16, little-endian) in bytes 0..2 and the
//! 8-bit counter in byte 2 (the message header's `alive`, which the sender increments per
//! identifier) — followed by the message. The CRC is CRC-16/CCITT-FALSE (polynomial 0x1021, init
//! 0xFFFF, not reflected, no final XOR; the catalogue's `CRC-16/IBM-3740`) over every payload
//! byte after the CRC, padding included, and then the frame's data ID, low byte first.
//!
//! The data ID is not sent: the receiver derives it from the identifier the frame arrived with,
//! so a frame delivered under a wrong identifier fails the check. It is the 11-bit CAN identifier
//! (which names the message type and, for per-machine messages, the machine) under the fixed
//! prefix [`DATA_ID_DOMAIN`]. Nothing else is folded in on purpose: an identifier that differs in
//! k bits then gives a data ID that differs in the same k bits, so an error of k bits anywhere in
//! identifier + payload is a k-bit error of the CRC's codeword. CRC-16/CCITT-FALSE has Hamming
//! distance 4 up to 32 751 bits (the generator is (x + 1) times a primitive degree-15 polynomial),
//! and a frame here is at most 64 + 2 bytes: every error of 1, 2 or 3 bits, and every error of
//! an odd number of bits, in the identifier and the payload is detected.
//!
//! The counter's sequence (repeated, skipped, stale frames) is judged by the receivers'
//! watchdogs, which keep the per-identifier state; this check is stateless.

/// CRC-16/CCITT-FALSE's polynomial and initial value.
const POLY: u16 = 0x1021;
const INIT: u16 = 0xFFFF;

/// The byte-wise table of the CRC, built at compile time (512 bytes of flash): entry i is the
/// CRC register after shifting the byte i through it from zero.
const TABLE: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = (i as u16) << 8;
        let mut k = 0;
        while k < 8 {
            c = if c & 0x8000 != 0 {
                (c << 1) ^ POLY
            } else {
                c << 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// The CRC register after `bytes`, table-driven. The register is kept in a u32 whose bits above
/// 16 are never cleared: they do not reach bits 0..16 (shifts go left), so no mask per byte, and
/// the index needs only its low byte (the `crc` crate's loop masked both: ≈ 1.5 instructions a
/// byte more, of the ~90 bytes each agent protects and checks per tick).
#[inline(always)]
fn update(mut c: u32, bytes: &[u8]) -> u32 {
    for &b in bytes {
        let i = ((c >> 8) ^ u32::from(b)) as u8;
        c = (c << 8) ^ u32::from(TABLE[usize::from(i)]);
    }
    c
}

/// Bytes of the E2E CRC at the start of every frame.
pub const CRC_LEN: usize = 2;

/// The high 5 bits of every data ID: the protocol's E2E domain (change it together with any
/// incompatible change of the protected layout, so old and new nodes reject each other's frames).
pub const DATA_ID_DOMAIN: u16 = 0b0_0001;

/// Why a payload failed the end-to-end check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum E2eError {
    /// The payload is too short to hold the CRC.
    TooShort,
    /// The received CRC is not the one computed over the payload and the data ID.
    Mismatch { received: u16, computed: u16 },
}

impl core::fmt::Display for E2eError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            E2eError::TooShort => write!(f, "payload shorter than the {CRC_LEN}-byte E2E CRC"),
            E2eError::Mismatch { received, computed } => {
                write!(f, "E2E CRC {received:#06X}, computed {computed:#06X}")
            }
        }
    }
}

impl core::error::Error for E2eError {}

/// The data ID of the frames sent with the raw 11-bit identifier `id`.
pub const fn data_id(id: u16) -> u16 {
    (DATA_ID_DOMAIN << 11) | (id & 0x7FF)
}

/// Profile 5's CRC: over the protected bytes (the payload without the CRC), then the data ID
/// low byte first.
// Out of line for the receiver (inlined into both sides, the loops took ≈ 500 bytes of each
// NUCLEO image: the boards decode in several places); the sender inlines it (`p05_crc_inline`).
#[inline(never)]
pub fn p05_crc(data_id: u16, protected: &[u8]) -> u16 {
    p05_crc_inline(data_id, protected)
}

#[inline(always)]
fn p05_crc_inline(data_id: u16, protected: &[u8]) -> u16 {
    let c = update(u32::from(INIT), protected);
    update(c, &data_id.to_le_bytes()) as u16
}

/// The CRC of a frame with identifier `id` whose bytes after the CRC are `protected`.
pub fn crc(id: u16, protected: &[u8]) -> u16 {
    p05_crc(data_id(id), protected)
}

/// Writes the CRC into the first [`CRC_LEN`] bytes of `payload` (the sender's side; the rest of
/// the payload, counter included, must be final).
pub fn protect(id: u16, payload: &mut [u8]) -> Result<(), E2eError> {
    let (head, protected) = payload
        .split_first_chunk_mut::<CRC_LEN>()
        .ok_or(E2eError::TooShort)?;
    *head = p05_crc_inline(data_id(id), protected).to_le_bytes();
    Ok(())
}

/// Checks a payload received with identifier `id` (the receiver's side).
pub fn check(id: u16, payload: &[u8]) -> Result<(), E2eError> {
    let (head, protected) = payload
        .split_first_chunk::<CRC_LEN>()
        .ok_or(E2eError::TooShort)?;
    let received = u16::from_le_bytes(*head);
    let computed = crc(id, protected);
    if received == computed {
        Ok(())
    } else {
        Err(E2eError::Mismatch { received, computed })
    }
}
