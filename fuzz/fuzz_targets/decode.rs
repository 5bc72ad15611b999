//! Fuzzes the decoder with arbitrary identifiers and payloads (through `Frame::new`, as a
//! transport would), and checks that every accepted frame re-encodes to exactly itself: the
//! decoder accepts only canonical, in-range frames, so decode ∘ encode is the identity there.
//! Each input is decoded twice: as it is (it nearly always fails the E2E check), and with a valid
//! E2E CRC written over it, so that the checks behind the CRC see arbitrary input too.
//!
//! Run: `cargo +nightly fuzz run decode` (from the repository root; see scripts/fuzz.sh).
#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::{Frame, Message, e2e};

fn check(frame: &Frame) {
    if let Ok(msg) = Message::decode(frame) {
        let again = msg.encode().expect("a decoded message must re-encode");
        assert_eq!(&again, frame, "decode/encode is not the identity");
        assert_eq!(Message::decode(&again), Ok(msg));
    }
}

fuzz_target!(|data: &[u8]| {
    // Two bytes of identifier (any u16, so out-of-range IDs are exercised too), the rest payload.
    let (id, payload) = match data {
        [a, b, rest @ ..] => (u16::from_le_bytes([*a, *b]), rest),
        _ => return,
    };
    let Ok(frame) = Frame::new(id, payload) else {
        return;
    };
    check(&frame);
    let mut sealed = payload.to_vec();
    if e2e::protect(id, &mut sealed).is_ok()
        && let Ok(frame) = Frame::new(id, &sealed)
    {
        check(&frame);
    }
});
