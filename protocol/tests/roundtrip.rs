//! Round trips and layout properties for every message (proptest).

mod common;

use common::*;
use proptest::prelude::*;
use protocol::*;

/// The activation's wire resolution: round to the nearest 1/255 (plus f32 rounding slack).
const ACTIVATION_TOL: f32 = 0.5 / 255.0 + 1.0e-7;

fn same_except_activation(a: &Message, b: &Message) -> bool {
    match (a, b) {
        (Message::Telemetry(na, ta), Message::Telemetry(nb, tb)) => {
            na == nb
                && ta.header == tb.header
                && ta.error == tb.error
                && ta.effort == tb.effort
                && (ta.activation - tb.activation).abs() <= ACTIVATION_TOL
        }
        _ => a == b,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    /// decode(encode(m)) == m (activation: to its wire resolution), and re-encoding is bit-exact.
    #[test]
    fn round_trip(m in message()) {
        let f = m.encode().unwrap();
        let d = Message::decode(&f).unwrap();
        prop_assert!(same_except_activation(&m, &d), "{m:?} -> {f:?} -> {d:?}");
        prop_assert_eq!(d.encode().unwrap(), f);
        prop_assert_eq!(Message::decode(&d.encode().unwrap()).unwrap(), d);
    }

    /// Every frame has its identifier's fixed length, the bytes after the CRC are the documented
    /// little-endian fields at their offsets (assembled independently), the padding is zero, and
    /// the CRC is the tests' own CRC over the documented bytes and data ID.
    #[test]
    fn fixed_layout(m in message()) {
        let f = m.encode().unwrap();
        let id = m.id().unwrap();
        prop_assert_eq!(f.id(), id.raw());
        let want = expected_body(&m);
        let size = expected_size(&m);
        prop_assert!(size <= 32);
        prop_assert_eq!(f.data().len(), fd_len(size));
        prop_assert_eq!(f.data().len(), id.frame_len());
        prop_assert_eq!(id.layout().size, size);
        prop_assert_eq!(
            u16::from_le_bytes([f.data()[0], f.data()[1]]),
            reference_e2e_crc(id.raw(), f.data())
        );
        let (body, pad) = f.data()[2..].split_at(want.len());
        prop_assert!(pad.iter().all(|&b| b == 0));
        if let Message::Telemetry(..) = m {
            // f32 vs exact rounding of the count may differ by one near a half count.
            let n = want.len();
            prop_assert_eq!(&body[..n - 1], &want[..n - 1]);
            prop_assert!(body[n - 1].abs_diff(want[n - 1]) <= 1);
        } else {
            prop_assert_eq!(body, &want[..]);
        }
    }

    /// A frame built from raw parts (as a transport receives it) decodes like the encoded one.
    #[test]
    fn via_raw_frame(m in message()) {
        let f = m.encode().unwrap();
        let g = Frame::new(f.id(), f.data()).unwrap();
        prop_assert_eq!(g, f);
        prop_assert_eq!(Message::decode(&g).unwrap(), Message::decode(&f).unwrap());
    }

    /// Any duty outside [−1, 1] is refused by the encoder, and by the decoder when a raw frame
    /// carries one.
    #[test]
    fn duty_out_of_range(node in agent(), d in prop_oneof![1.000_001f32..1.0e30, -1.0e30f32..-1.000_001], k in 0usize..3) {
        let mut duty = [0.5f32, -0.5, 0.0];
        duty[k] = d;
        let m = Message::Actuator(node, ActuatorCommand { header: Header::default(), duty, enable: true, frames: 0 });
        prop_assert_eq!(m.encode(), Err(EncodeError::OutOfRange));
        // Forge the frame from a valid one.
        let ok = Message::Actuator(node, ActuatorCommand { header: Header::default(), duty: [0.5, -0.5, 0.0], enable: true, frames: 0 });
        let f = ok.encode().unwrap();
        let mut raw = f.data().to_vec();
        raw[7 + 4 * k..11 + 4 * k].copy_from_slice(&d.to_le_bytes());
        reference_seal(f.id(), &mut raw);
        let forged = Frame::new(f.id(), &raw).unwrap();
        prop_assert_eq!(Message::decode(&forged), Err(DecodeError::OutOfRange { id: f.id() }));
    }

    /// Activation outside [0, 1] is refused by the encoder.
    #[test]
    fn activation_out_of_range(a in prop_oneof![1.000_001f32..1.0e30, -1.0e30f32..-1.0e-30]) {
        let m = Message::Telemetry(Node::Rcc, Telemetry { header: Header::default(), error: [0.0; 3], effort: [0.0; 3], activation: a });
        prop_assert_eq!(m.encode(), Err(EncodeError::OutOfRange));
    }

    /// A frame counter (`frames`) that does not fit its 7 bits is refused by the encoder.
    #[test]
    fn frames_out_of_range(node in agent(), frames in 128u8..=255) {
        let m = Message::Actuator(node, ActuatorCommand { header: Header::default(), duty: [0.0; 3], enable: true, frames });
        prop_assert_eq!(m.encode(), Err(EncodeError::OutOfRange));
    }

    /// Decoding arbitrary bytes under any identifier never panics, and whatever it accepts
    /// re-encodes to exactly the same frame (the decoder accepts only canonical frames). Once with
    /// the bytes as they come (nearly all fail the E2E check), once with a valid CRC written over
    /// them, so that the checks behind it see arbitrary input too.
    #[test]
    fn arbitrary_bytes(id in 0u16..0x800, len_i in 0usize..16, bytes in proptest::collection::vec(any::<u8>(), 64), seal in any::<bool>()) {
        let len = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64][len_i];
        let mut raw = bytes[..len].to_vec();
        if seal {
            let _ = protocol::e2e::protect(id, &mut raw);
        }
        let f = Frame::new(id, &raw).unwrap();
        if let Ok(m) = Message::decode(&f) {
            prop_assert_eq!(m.encode().unwrap(), f);
        }
    }

    /// Any change of one byte of a valid frame (a burst of at most 8 bits, which a 16-bit CRC
    /// always detects) is rejected as an E2E failure.
    #[test]
    fn mutated_frames_fail_the_e2e_check(m in message(), pos in 0usize..32, val in any::<u8>()) {
        let f = m.encode().unwrap();
        let mut raw = f.data().to_vec();
        let pos = pos % raw.len();
        prop_assume!(raw[pos] != val);
        raw[pos] = val;
        let g = Frame::new(f.id(), &raw).unwrap();
        prop_assert_eq!(Message::decode(&g), Err(DecodeError::E2e { id: f.id() }));
    }

    /// Near-valid frames (one byte of a valid frame changed, the CRC rewritten to match) never
    /// panic and, when accepted, are canonical.
    #[test]
    fn mutated_sealed_frames(m in message(), pos in 2usize..32, val in any::<u8>()) {
        let f = m.encode().unwrap();
        let mut raw = f.data().to_vec();
        let pos = 2 + pos % (raw.len() - 2);
        raw[pos] = val;
        reference_seal(f.id(), &mut raw);
        let g = Frame::new(f.id(), &raw).unwrap();
        if let Ok(d) = Message::decode(&g) {
            prop_assert_eq!(d.encode().unwrap(), g);
        }
    }
}

/// The table's sizes are what the struct definitions imply (written out here independently):
/// the E2E CRC, the header, the fields, the packed bytes counted once.
#[test]
fn exact_sizes() {
    let header = 2 + 1 + 4;
    let sizes = [
        (MessageId::EmergencyStop, header + 1 + 1),
        (MessageId::SupervisorCommand, header + 1),
        (MessageId::ScenarioParams, header + 4 * 4 + 1 + 1),
        (MessageId::SensorRcc, header + 3 * 4 + 1),
        (MessageId::SensorCpu, header + 3 * 4 + 1),
        (MessageId::ActuatorRcc, header + 3 * 4 + 1),
        (MessageId::ActuatorCpu, header + 3 * 4 + 1),
        (MessageId::HolePose, header + 6 * 4 + 1),
        (MessageId::PegState, header + 4 * 4 + 1),
        (MessageId::StatusRcc, header + 3 + 3 * 2),
        (MessageId::StatusCpu, header + 3 + 3 * 2),
        (MessageId::HeartbeatPlant, header + 1),
        (MessageId::HeartbeatRcc, header + 1),
        (MessageId::HeartbeatCpu, header + 1),
        (MessageId::TelemetryRcc, header + 6 * 4 + 1),
        (MessageId::TelemetryCpu, header + 6 * 4 + 1),
    ];
    assert_eq!(sizes.len(), MessageId::ALL.len());
    for (id, n) in sizes {
        let l = id.layout();
        assert_eq!(l.size, n, "{id:?}");
        assert_eq!(l.frame_len, fd_len(n), "{id:?}");
        assert!(l.frame_len <= 32, "{id:?}");
    }
}

/// The ID plan: unique 11-bit identifiers, listed in priority (arbitration) order with the
/// emergency stop first, and `from_raw` inverts `raw`.
#[test]
fn id_plan() {
    let raws: Vec<u16> = MessageId::ALL.iter().map(|i| i.raw()).collect();
    assert!(raws.windows(2).all(|w| w[0] < w[1]), "sorted and unique");
    assert_eq!(raws[0], 0x000);
    assert_eq!(MessageId::ALL[0], MessageId::EmergencyStop);
    assert!(raws.iter().all(|&r| r <= 0x7FF));
    for id in MessageId::ALL {
        assert_eq!(MessageId::from_raw(id.raw()), Some(id));
        assert_eq!(id.standard_id().as_raw(), id.raw());
    }
    let known = (0..0x800u16)
        .filter(|&r| MessageId::from_raw(r).is_some())
        .count();
    assert_eq!(known, MessageId::ALL.len());
    // Control-loop frames outrank cooperation, which outranks status, liveness and telemetry.
    assert!(MessageId::ActuatorCpu.raw() < MessageId::HolePose.raw());
    assert!(MessageId::PegState.raw() < MessageId::StatusRcc.raw());
    assert!(MessageId::HeartbeatCpu.raw() < MessageId::TelemetryRcc.raw());
}

/// Each sample encodes under the identifier the plan gives its variant/node.
#[test]
fn samples_cover_every_id() {
    let s = samples();
    assert_eq!(s.len(), MessageId::ALL.len());
    for ((name, m), id) in s.iter().zip(MessageId::ALL) {
        assert_eq!(m.id().unwrap(), id);
        assert_eq!(id.layout().name, *name);
    }
}

/// A valid frame of `base` with byte `pos` set to `v` and the CRC rewritten, decoded.
fn with_byte(base: &Message, pos: usize, v: u8) -> (Frame, Result<Message, DecodeError>) {
    let f = base.encode().unwrap();
    let mut raw = f.data().to_vec();
    raw[pos] = v;
    reference_seal(f.id(), &mut raw);
    let g = Frame::new(f.id(), &raw).unwrap();
    (g, Message::decode(&g))
}

/// Every value of one byte of `base`: the ones `valid` names decode to what it says and
/// re-encode to the same frame; every other value is `Malformed`.
fn every_byte_value<T: PartialEq + core::fmt::Debug>(
    base: Message,
    pos: usize,
    valid: impl Fn(u8) -> Option<T>,
    get: impl Fn(&Message) -> T,
) {
    for v in 0..=255u8 {
        let (g, got) = with_byte(&base, pos, v);
        match valid(v) {
            Some(want) => {
                let m = got.unwrap_or_else(|e| panic!("{base:?} byte {pos} = {v:#04X}: {e}"));
                assert_eq!(get(&m), want, "byte {pos} = {v:#04X}");
                assert_eq!(m.encode().unwrap(), g, "canonical");
            }
            None => assert_eq!(
                got,
                Err(DecodeError::Malformed { id: g.id() }),
                "{base:?} byte {pos} = {v:#04X}"
            ),
        }
    }
}

fn nth<T: Copy>(all: &[T], i: u8) -> Option<T> {
    all.get(usize::from(i)).copied()
}

/// `ALL` lists every variant of each wire enum in code order: the byte on the wire is the
/// variant's index (the command: its documented code), and every other byte is rejected.
#[test]
fn enum_tables_complete() {
    let s = samples();
    let estop = s[0].1;
    every_byte_value(
        estop,
        7,
        |v| nth(Node::ALL, v),
        |m| match m {
            Message::EmergencyStop(e) => e.source,
            _ => unreachable!(),
        },
    );
    every_byte_value(
        estop,
        8,
        |v| nth(FaultReason::ALL, v),
        |m| match m {
            Message::EmergencyStop(e) => e.reason,
            _ => unreachable!(),
        },
    );
    every_byte_value(
        s[1].1,
        7,
        |v| Command::ALL.iter().copied().find(|c| command_code(*c) == v),
        |m| match m {
            Message::SupervisorCommand(c) => c.command,
            _ => unreachable!(),
        },
    );
    every_byte_value(
        s[2].1,
        23,
        |v| nth(ActivationKind::ALL, v),
        |m| match m {
            Message::ScenarioParams(p) => p.activation,
            _ => unreachable!(),
        },
    );
    every_byte_value(
        s[11].1,
        7,
        |v| nth(AgentState::ALL, v),
        |m| match m {
            Message::Heartbeat(_, h) => h.state,
            _ => unreachable!(),
        },
    );
    every_byte_value(
        s[9].1,
        8,
        |v| nth(Phase::ALL, v),
        |m| match m {
            Message::Status(_, st) => st.phase,
            _ => unreachable!(),
        },
    );
    // The discriminants are the wire codes.
    assert!(Command::ALL.iter().all(|c| c.code() == command_code(*c)));
    fn indexed<T: Copy + Into<u8>>(all: &[T]) -> bool {
        all.iter()
            .enumerate()
            .all(|(i, v)| usize::from((*v).into()) == i)
    }
    assert!(indexed(FaultReason::ALL));
    assert!(indexed(AgentState::ALL));
    assert!(indexed(Phase::ALL));
    assert!(indexed(ActivationKind::ALL));
    assert!(indexed(Node::ALL));
    assert_eq!(Command::ALL.len(), 4);
}

/// The command codes are far apart: at least 5 bits between any two (Arm↔Start and Stop↔Reset
/// were one bit apart as indices), and at least 3 from 0x00 and 0xFF (a stuck bus).
#[test]
fn command_codes_are_far_apart() {
    let codes: Vec<u8> = Command::ALL.iter().map(|c| c.code()).collect();
    for (i, a) in codes.iter().enumerate() {
        for b in &codes[i + 1..] {
            assert!((a ^ b).count_ones() >= 5, "{a:#04X} vs {b:#04X}");
        }
        assert!(a.count_ones() >= 3 && (!a).count_ones() >= 3, "{a:#04X}");
    }
}

/// The bytes two fields share: every value decodes to the fields the documented bits name and
/// re-encodes to itself, and a value naming no variant is rejected.
#[test]
fn packed_bytes() {
    let s = samples();
    // actuator: enable bit 0, frames bits 1..8 — every byte is valid
    every_byte_value(
        s[5].1,
        19,
        |v| Some((v & 1 != 0, v >> 1)),
        |m| match m {
            Message::Actuator(_, a) => (a.enable, a.frames),
            _ => unreachable!(),
        },
    );
    // hole pose: state bits 0..7, aligned bit 7
    every_byte_value(
        s[7].1,
        31,
        |v| nth(AgentState::ALL, v & 0x7F).map(|st| (st, v & 0x80 != 0)),
        |m| match m {
            Message::HolePose(h) => (h.state, h.aligned),
            _ => unreachable!(),
        },
    );
    // peg state: state bits 0..4, phase bits 4..8
    every_byte_value(
        s[8].1,
        23,
        |v| Some((nth(AgentState::ALL, v & 0x0F)?, nth(Phase::ALL, v >> 4)?)),
        |m| match m {
            Message::PegState(p) => (p.state, p.phase),
            _ => unreachable!(),
        },
    );
}

/// Every activation byte decodes to count/255 and re-encodes to the same byte.
#[test]
fn activation_counts_round_trip() {
    let base = samples()[14].1;
    for c in 0..=255u8 {
        let (g, got) = with_byte(&base, 31, c);
        let m = got.unwrap();
        let Message::Telemetry(_, t) = m else {
            unreachable!()
        };
        assert!((f64::from(t.activation) - f64::from(c) / 255.0).abs() < 1e-7);
        assert_eq!(activation_count(t.activation), c);
        assert_eq!(m.encode().unwrap(), g);
    }
}

/// Messages the plant may not send as a machine are refused.
#[test]
fn invalid_node() {
    let h = Header::default();
    let bad = [
        Message::Sensor(
            Node::Plant,
            SensorReadings {
                header: h,
                counts: [0; 3],
                drive_fault: false,
            },
        ),
        Message::Actuator(
            Node::Plant,
            ActuatorCommand {
                header: h,
                duty: [0.0; 3],
                enable: false,
                frames: 0,
            },
        ),
        Message::Status(
            Node::Plant,
            AgentStatus {
                header: h,
                state: AgentState::Idle,
                phase: Phase::None,
                fault: FaultReason::None,
                missed_frames: 0,
                stale_frames: 0,
                rejected_frames: 0,
            },
        ),
        Message::Telemetry(
            Node::Plant,
            Telemetry {
                header: h,
                error: [0.0; 3],
                effort: [0.0; 3],
                activation: 0.0,
            },
        ),
    ];
    for m in bad {
        assert_eq!(m.id(), Err(EncodeError::InvalidNode));
        assert_eq!(m.encode(), Err(EncodeError::InvalidNode));
    }
}
