//! Round trips and layout properties for every message (proptest).

mod common;

use common::*;
use proptest::prelude::*;
use protocol::*;

/// The activation's wire resolution: round to the nearest 1/65535 (plus f32 rounding slack).
const ACTIVATION_TOL: f32 = 0.5 / 65535.0 + 1.0e-7;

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

    /// Every frame has its identifier's fixed length, the bytes are the documented little-endian
    /// fields at their offsets (assembled independently), and the padding is zero.
    #[test]
    fn fixed_layout(m in message()) {
        let f = m.encode().unwrap();
        let id = m.id().unwrap();
        prop_assert_eq!(f.id(), id.raw());
        let want = expected_bytes(&m);
        prop_assert!(want.len() <= 32);
        prop_assert_eq!(f.data().len(), fd_len(want.len()));
        prop_assert_eq!(f.data().len(), id.frame_len());
        prop_assert_eq!(id.layout().size, want.len());
        let (body, pad) = f.data().split_at(want.len());
        prop_assert!(pad.iter().all(|&b| b == 0));
        if let Message::Telemetry(..) = m {
            // f32 vs exact rounding of the count may differ by one at a tie.
            let n = want.len();
            prop_assert_eq!(&body[..n - 2], &want[..n - 2]);
            let got = u16::from_le_bytes([body[n - 2], body[n - 1]]);
            let exp = u16::from_le_bytes([want[n - 2], want[n - 1]]);
            prop_assert!(got.abs_diff(exp) <= 1);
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
        raw[5 + 4 * k..9 + 4 * k].copy_from_slice(&d.to_le_bytes());
        let forged = Frame::new(f.id(), &raw).unwrap();
        prop_assert_eq!(Message::decode(&forged), Err(DecodeError::OutOfRange { id: f.id() }));
    }

    /// Activation outside [0, 1] is refused by the encoder.
    #[test]
    fn activation_out_of_range(a in prop_oneof![1.000_001f32..1.0e30, -1.0e30f32..-1.0e-30]) {
        let m = Message::Telemetry(Node::Rcc, Telemetry { header: Header::default(), error: [0.0; 3], effort: [0.0; 3], activation: a });
        prop_assert_eq!(m.encode(), Err(EncodeError::OutOfRange));
    }

    /// Decoding arbitrary bytes under any identifier never panics, and whatever it accepts
    /// re-encodes to exactly the same frame (the decoder accepts only canonical frames).
    #[test]
    fn arbitrary_bytes(id in 0u16..0x800, len_i in 0usize..16, bytes in proptest::collection::vec(any::<u8>(), 64)) {
        let len = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64][len_i];
        let f = Frame::new(id, &bytes[..len]).unwrap();
        if let Ok(m) = Message::decode(&f) {
            prop_assert_eq!(m.encode().unwrap(), f);
        }
    }

    /// Near-valid frames (one byte of a valid frame changed) never panic and, when accepted,
    /// are canonical.
    #[test]
    fn mutated_frames(m in message(), pos in 0usize..32, val in any::<u8>()) {
        let f = m.encode().unwrap();
        let mut raw = f.data().to_vec();
        let pos = pos % raw.len();
        raw[pos] = val;
        let g = Frame::new(f.id(), &raw).unwrap();
        if let Ok(d) = Message::decode(&g) {
            prop_assert_eq!(d.encode().unwrap(), g);
        }
    }
}

/// The table's sizes are what the struct definitions imply (written out here independently).
#[test]
fn exact_sizes() {
    let header = 4 + 1;
    let sizes = [
        (MessageId::EmergencyStop, header + 1 + 1),
        (MessageId::SupervisorCommand, header + 1),
        (MessageId::ScenarioParams, header + 4 * 4 + 1 + 1),
        (MessageId::SensorRcc, header + 3 * 4 + 1),
        (MessageId::SensorCpu, header + 3 * 4 + 1),
        (MessageId::ActuatorRcc, header + 3 * 4 + 1 + 1),
        (MessageId::ActuatorCpu, header + 3 * 4 + 1 + 1),
        (MessageId::HolePose, header + 6 * 4 + 1 + 1),
        (MessageId::PegState, header + 4 * 4 + 1 + 1),
        (MessageId::StatusRcc, header + 3 + 3 * 2),
        (MessageId::StatusCpu, header + 3 + 3 * 2),
        (MessageId::HeartbeatPlant, header + 1),
        (MessageId::HeartbeatRcc, header + 1),
        (MessageId::HeartbeatCpu, header + 1),
        (MessageId::TelemetryRcc, header + 6 * 4 + 2),
        (MessageId::TelemetryCpu, header + 6 * 4 + 2),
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

/// `ALL` lists every variant of each wire enum in discriminant order: index i is byte i on the
/// wire, and the byte after the last one is rejected.
#[test]
fn enum_tables_complete() {
    fn check<T: Copy + PartialEq + core::fmt::Debug>(
        all: &[T],
        set: impl Fn(&mut [u8]),
        pos: usize,
        base: Message,
        get: impl Fn(&Message) -> T,
    ) {
        let f = base.encode().unwrap();
        for (i, v) in all.iter().enumerate() {
            let mut raw = f.data().to_vec();
            set(&mut raw);
            raw[pos] = i as u8;
            let m = Message::decode(&Frame::new(f.id(), &raw).unwrap()).unwrap();
            assert_eq!(get(&m), *v);
        }
        let mut raw = f.data().to_vec();
        raw[pos] = all.len() as u8;
        assert_eq!(
            Message::decode(&Frame::new(f.id(), &raw).unwrap()),
            Err(DecodeError::Malformed { id: f.id() })
        );
    }
    let s = samples();
    let estop = s[0].1;
    check(
        Node::ALL,
        |_| {},
        5,
        estop,
        |m| match m {
            Message::EmergencyStop(e) => e.source,
            _ => unreachable!(),
        },
    );
    check(
        FaultReason::ALL,
        |_| {},
        6,
        estop,
        |m| match m {
            Message::EmergencyStop(e) => e.reason,
            _ => unreachable!(),
        },
    );
    check(
        Command::ALL,
        |_| {},
        5,
        s[1].1,
        |m| match m {
            Message::SupervisorCommand(c) => c.command,
            _ => unreachable!(),
        },
    );
    check(
        ActivationKind::ALL,
        |_| {},
        21,
        s[2].1,
        |m| match m {
            Message::ScenarioParams(p) => p.activation,
            _ => unreachable!(),
        },
    );
    check(
        AgentState::ALL,
        |_| {},
        5,
        s[11].1,
        |m| match m {
            Message::Heartbeat(_, h) => h.state,
            _ => unreachable!(),
        },
    );
    check(
        Phase::ALL,
        |_| {},
        6,
        s[9].1,
        |m| match m {
            Message::Status(_, st) => st.phase,
            _ => unreachable!(),
        },
    );
    // repr(u8) discriminants agree with the wire index.
    assert!(
        FaultReason::ALL
            .iter()
            .enumerate()
            .all(|(i, v)| *v as usize == i)
    );
    assert!(
        AgentState::ALL
            .iter()
            .enumerate()
            .all(|(i, v)| *v as usize == i)
    );
    assert!(Phase::ALL.iter().enumerate().all(|(i, v)| *v as usize == i));
    assert!(
        Command::ALL
            .iter()
            .enumerate()
            .all(|(i, v)| *v as usize == i)
    );
    assert!(
        ActivationKind::ALL
            .iter()
            .enumerate()
            .all(|(i, v)| *v as usize == i)
    );
    assert!(Node::ALL.iter().enumerate().all(|(i, v)| *v as usize == i));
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
