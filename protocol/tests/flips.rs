//! No single or double bit flip of any golden frame is accepted as a message: every flip of one
//! bit and every flip of two bits, anywhere in the 11-bit identifier and the payload, of every
//! frame in `tests/golden/frames.txt`, enumerated. Each is rejected by the E2E check itself:
//! `E2e` when the identifier is still in the plan, `UnknownId` otherwise — and then the CRC would
//! have rejected it too, had the plan held that identifier. Triple flips are enumerated for the
//! short frames (the CRC's Hamming distance is 4, so they are caught as well).

use proptest::prelude::*;
use protocol::e2e::{self, E2eError};
use protocol::{DecodeError, Frame, Message, MessageId};

const GOLDEN: &str = include_str!("golden/frames.txt");

/// Bits 0..11 are the identifier's, bit 11 + 8·i + j is bit j of payload byte i.
const ID_BITS: usize = 11;

struct Golden {
    name: String,
    id: u16,
    payload: Vec<u8>,
}

impl Golden {
    fn bits(&self) -> usize {
        ID_BITS + 8 * self.payload.len()
    }

    fn flipped(&self, bits: &[usize]) -> (u16, Vec<u8>) {
        let (mut id, mut p) = (self.id, self.payload.clone());
        for &b in bits {
            if b < ID_BITS {
                id ^= 1 << b;
            } else {
                p[(b - ID_BITS) / 8] ^= 1 << ((b - ID_BITS) % 8);
            }
        }
        (id, p)
    }
}

fn golden() -> Vec<Golden> {
    GOLDEN
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let (name, frame) = l.split_once(' ').unwrap();
            let (id, data) = frame.split_once("##0").unwrap();
            let payload = (0..data.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&data[i..i + 2], 16).unwrap())
                .collect();
            Golden {
                name: name.into(),
                id: u16::from_str_radix(id, 16).unwrap(),
                payload,
            }
        })
        .collect()
}

/// How a flipped frame was rejected.
#[derive(Default, Debug)]
struct Tally {
    /// Identifier still in the plan: rejected as `E2e`.
    e2e: usize,
    /// Identifier left the plan: `UnknownId` (and the CRC fails under that identifier too).
    unknown_id: usize,
}

/// Asserts the flipped frame is rejected for the right reason, and counts how.
fn assert_rejected(g: &Golden, bits: &[usize], tally: &mut Tally) {
    let (id, p) = g.flipped(bits);
    let frame = Frame::new(id, &p).unwrap();
    let got = Message::decode(&frame);
    // The CRC alone rejects it, whatever the plan says about the identifier.
    assert!(
        matches!(e2e::check(id, &p), Err(E2eError::Mismatch { .. })),
        "{} bits {bits:?}: the CRC accepts it",
        g.name
    );
    if MessageId::from_raw(id).is_some() {
        assert_eq!(
            got,
            Err(DecodeError::E2e { id }),
            "{} bits {bits:?}",
            g.name
        );
        tally.e2e += 1;
    } else {
        assert_eq!(
            got,
            Err(DecodeError::UnknownId(id)),
            "{} bits {bits:?}",
            g.name
        );
        tally.unknown_id += 1;
    }
}

#[test]
fn the_golden_frames_decode() {
    let g = golden();
    assert_eq!(g.len(), MessageId::ALL.len());
    for f in &g {
        let frame = Frame::new(f.id, &f.payload).unwrap();
        assert!(Message::decode(&frame).is_ok(), "{}", f.name);
    }
}

#[test]
fn every_single_bit_flip_is_rejected() {
    let (mut tally, mut n) = (Tally::default(), 0);
    for g in golden() {
        for b in 0..g.bits() {
            assert_rejected(&g, &[b], &mut tally);
            n += 1;
        }
    }
    // 16 identifiers × 11 bits + 308 payload bytes × 8 bits.
    assert_eq!(n, 16 * 11 + 308 * 8);
    assert_eq!(tally.e2e + tally.unknown_id, n);
    eprintln!("single flips: {n} enumerated, all rejected ({tally:?})");
}

#[test]
fn every_double_bit_flip_is_rejected() {
    let (mut tally, mut n, mut id_only, mut mixed) = (Tally::default(), 0usize, 0usize, 0usize);
    let mut expected = 0;
    for g in golden() {
        let bits = g.bits();
        expected += bits * (bits - 1) / 2;
        for a in 0..bits {
            for b in a + 1..bits {
                assert_rejected(&g, &[a, b], &mut tally);
                n += 1;
                if b < ID_BITS {
                    id_only += 1;
                } else if a < ID_BITS {
                    mixed += 1;
                }
            }
        }
    }
    assert_eq!(n, expected);
    assert_eq!(tally.e2e + tally.unknown_id, n);
    eprintln!(
        "double flips: {n} enumerated ({id_only} in the identifier, {mixed} identifier + payload, \
         {} payload), all rejected ({tally:?})",
        n - id_only - mixed
    );
}

#[test]
fn every_triple_bit_flip_of_the_short_frames_is_rejected() {
    let (mut tally, mut n) = (Tally::default(), 0usize);
    for g in golden().into_iter().filter(|g| g.payload.len() <= 8) {
        let bits = g.bits();
        for a in 0..bits {
            for b in a + 1..bits {
                for c in b + 1..bits {
                    assert_rejected(&g, &[a, b, c], &mut tally);
                    n += 1;
                }
            }
        }
    }
    // SupervisorCommand and the three heartbeats: 11 + 64 bits each.
    assert_eq!(n, 4 * (75 * 74 * 73 / 6));
    eprintln!("triple flips of the 8-byte frames: {n} enumerated, all rejected ({tally:?})");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Three flips anywhere in any golden frame.
    #[test]
    fn triple_bit_flips_are_rejected(k in 0usize..16, a in 0usize..267, b in 0usize..267, c in 0usize..267) {
        let g = &golden()[k];
        let n = g.bits();
        let (a, b, c) = (a % n, b % n, c % n);
        prop_assume!(a != b && b != c && a != c);
        assert_rejected(g, &[a, b, c], &mut Tally::default());
    }
}
