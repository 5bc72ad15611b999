//! Fuzzes the decoder with arbitrary identifiers and payloads (through `Frame::new`, as a
//! transport would), and checks that every accepted frame re-encodes to exactly itself: the
//! decoder accepts only canonical, in-range frames, so decode ∘ encode is the identity there.
//!
//! Run: `cargo +nightly fuzz run decode` (from the repository root; see scripts/fuzz.sh).
#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::{Frame, Message};

fuzz_target!(|data: &[u8]| {
    // Two bytes of identifier (any u16, so out-of-range IDs are exercised too), the rest payload.
    let (id, payload) = match data {
        [a, b, rest @ ..] => (u16::from_le_bytes([*a, *b]), rest),
        _ => return,
    };
    let Ok(frame) = Frame::new(id, payload) else {
        return;
    };
    if let Ok(msg) = Message::decode(&frame) {
        let again = msg.encode().expect("a decoded message must re-encode");
        assert_eq!(again, frame, "decode/encode is not the identity");
        assert_eq!(Message::decode(&again), Ok(msg));
    }
});
