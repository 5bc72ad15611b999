//! A table of malformed inputs, each with the typed error it must produce (one row per error path).

mod common;

use common::{reference_seal, samples};
use protocol::frame::FrameError;
use protocol::*;

/// The sample message for an identifier, encoded.
fn valid(id: MessageId) -> Frame {
    let (_, m) = samples()
        .into_iter()
        .find(|(_, m)| m.id() == Ok(id))
        .unwrap();
    m.encode().unwrap()
}

/// A valid frame of `id` with `f` applied to its payload (which may change its length), and the
/// E2E CRC rewritten to match: what a sender with a bug would send.
fn forged(id: MessageId, f: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut raw = corrupted(id, f);
    if raw.len() >= 2 {
        reference_seal(id.raw(), &mut raw);
    }
    raw
}

/// A valid frame of `id` with `f` applied to its payload, the CRC left as sent: what a
/// corrupting bus, buffer or gateway would deliver.
fn corrupted(id: MessageId, f: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut raw = valid(id).data().to_vec();
    f(&mut raw);
    raw
}

fn set_f32(at: usize, v: f32) -> impl FnOnce(&mut Vec<u8>) {
    move |r| r[at..at + 4].copy_from_slice(&v.to_le_bytes())
}

#[test]
fn malformed_table() {
    use DecodeError as E;
    use MessageId as I;
    let e = |i: I| i.raw();
    let cases: Vec<(&str, u16, Vec<u8>, DecodeError)> = vec![
        // unknown identifiers (gaps in the plan, the top of the 11-bit space)
        ("unknown id 0x001", 0x001, vec![0; 8], E::UnknownId(0x001)),
        ("unknown id 0x102", 0x102, vec![0; 20], E::UnknownId(0x102)),
        ("unknown id 0x7FF", 0x7FF, vec![], E::UnknownId(0x7FF)),
        // the end-to-end check (CRC as sent, bytes or identifier changed on the way)
        (
            "tick bit flipped",
            e(I::SensorRcc),
            corrupted(I::SensorRcc, |r| r[3] ^= 0x01),
            E::E2e { id: 0x100 },
        ),
        (
            "alive counter bit flipped",
            e(I::ActuatorCpu),
            corrupted(I::ActuatorCpu, |r| r[2] ^= 0x80),
            E::E2e { id: 0x111 },
        ),
        (
            "CRC bit flipped",
            e(I::HolePose),
            corrupted(I::HolePose, |r| r[1] ^= 0x10),
            E::E2e { id: 0x200 },
        ),
        (
            "command code bit flipped",
            e(I::SupervisorCommand),
            corrupted(I::SupervisorCommand, |r| r[7] ^= 0x04),
            E::E2e { id: 0x010 },
        ),
        (
            "padding bit flipped",
            e(I::EmergencyStop),
            corrupted(I::EmergencyStop, |r| r[11] ^= 0x01),
            E::E2e { id: 0 },
        ),
        (
            "SensorRcc bytes under SensorCpu's identifier",
            e(I::SensorCpu),
            valid(I::SensorRcc).data().to_vec(),
            E::E2e { id: 0x101 },
        ),
        (
            "StatusRcc bytes under HeartbeatRcc's identifier (other length)",
            e(I::HeartbeatRcc),
            valid(I::StatusRcc).data().to_vec(),
            E::E2e { id: 0x401 },
        ),
        (
            "all zero",
            e(I::ActuatorRcc),
            vec![0; 20],
            E::E2e { id: 0x110 },
        ),
        (
            "truncated on the way",
            e(I::PegState),
            corrupted(I::PegState, |r| r.truncate(20)),
            E::E2e { id: 0x210 },
        ),
        // too short to hold the CRC
        (
            "empty e-stop",
            e(I::EmergencyStop),
            vec![],
            E::Truncated { id: 0 },
        ),
        (
            "heartbeat of 1 byte",
            e(I::HeartbeatCpu),
            vec![0x5A],
            E::Truncated { id: 0x402 },
        ),
        // short (sealed: the sender sent it so)
        (
            "e-stop 8 of 12 bytes",
            e(I::EmergencyStop),
            forged(I::EmergencyStop, |r| r.truncate(8)),
            E::Truncated { id: 0 },
        ),
        (
            "heartbeat 7 of 8",
            e(I::HeartbeatRcc),
            forged(I::HeartbeatRcc, |r| r.truncate(7)),
            E::Truncated { id: 0x401 },
        ),
        (
            "hole pose 24 of 32",
            e(I::HolePose),
            forged(I::HolePose, |r| r.truncate(24)),
            E::Truncated { id: 0x200 },
        ),
        (
            "actuator 16 of 20",
            e(I::ActuatorRcc),
            forged(I::ActuatorRcc, |r| r.truncate(16)),
            E::Truncated { id: 0x110 },
        ),
        (
            "just the CRC",
            e(I::SupervisorCommand),
            forged(I::SupervisorCommand, |r| r.truncate(2)),
            E::Truncated { id: 0x010 },
        ),
        // long (zero-padded, but longer than the message's frame length)
        (
            "heartbeat in 12 bytes",
            e(I::HeartbeatCpu),
            forged(I::HeartbeatCpu, |r| r.resize(12, 0)),
            E::TooLong { id: 0x402 },
        ),
        (
            "actuator in 24 bytes",
            e(I::ActuatorCpu),
            forged(I::ActuatorCpu, |r| r.resize(24, 0)),
            E::TooLong { id: 0x111 },
        ),
        (
            "status in 64 bytes",
            e(I::StatusRcc),
            forged(I::StatusRcc, |r| r.resize(64, 0)),
            E::TooLong { id: 0x300 },
        ),
        // non-zero padding (only these two messages are shorter than their FD length)
        (
            "e-stop padding byte",
            e(I::EmergencyStop),
            forged(I::EmergencyStop, |r| r[9] = 1),
            E::TrailingBytes { id: 0 },
        ),
        (
            "params last padding byte",
            e(I::ScenarioParams),
            forged(I::ScenarioParams, |r| r[31] = 0x80),
            E::TrailingBytes { id: 0x020 },
        ),
        // bool bytes other than 0/1
        (
            "drive_fault = 2",
            e(I::SensorCpu),
            forged(I::SensorCpu, |r| r[19] = 2),
            E::Malformed { id: 0x101 },
        ),
        // enum values out of range, also in a packed byte
        (
            "state = 6",
            e(I::HeartbeatPlant),
            forged(I::HeartbeatPlant, |r| r[7] = 6),
            E::Malformed { id: 0x400 },
        ),
        (
            "state = 0x7F",
            e(I::HeartbeatPlant),
            forged(I::HeartbeatPlant, |r| r[7] = 0x7F),
            E::Malformed { id: 0x400 },
        ),
        (
            "hole pose state bits = 0x7F, aligned",
            e(I::HolePose),
            forged(I::HolePose, |r| r[31] = 0xFF),
            E::Malformed { id: 0x200 },
        ),
        (
            "peg state bits = 6",
            e(I::PegState),
            forged(I::PegState, |r| r[23] = (r[23] & 0xF0) | 6),
            E::Malformed { id: 0x210 },
        ),
        (
            "peg phase bits = 0xF",
            e(I::PegState),
            forged(I::PegState, |r| r[23] |= 0xF0),
            E::Malformed { id: 0x210 },
        ),
        (
            "fault reason = 19",
            e(I::StatusCpu),
            forged(I::StatusCpu, |r| r[9] = 19),
            E::Malformed { id: 0x301 },
        ),
        (
            "source node = 3",
            e(I::EmergencyStop),
            forged(I::EmergencyStop, |r| r[7] = 3),
            E::Malformed { id: 0 },
        ),
        (
            "activation kind = 3",
            e(I::ScenarioParams),
            forged(I::ScenarioParams, |r| r[23] = 3),
            E::Malformed { id: 0x020 },
        ),
        // command bytes that are no command code
        (
            "command = 1 (an index, not a code)",
            e(I::SupervisorCommand),
            forged(I::SupervisorCommand, |r| r[7] = 1),
            E::Malformed { id: 0x010 },
        ),
        (
            "command = Arm with one bit flipped",
            e(I::SupervisorCommand),
            forged(I::SupervisorCommand, |r| r[7] = 0x31 ^ 0x01),
            E::Malformed { id: 0x010 },
        ),
        // a varint continuation byte running off the end of the payload
        (
            "state = 0x80 at the end",
            e(I::HeartbeatRcc),
            forged(I::HeartbeatRcc, |r| r[7] = 0x80),
            E::Malformed { id: 0x401 },
        ),
        // non-canonical varint: 0x80 0x00 also means 0 but shifts every later field by one byte
        (
            "non-canonical enum varint",
            e(I::StatusRcc),
            forged(I::StatusRcc, |r| {
                r[7] = 0x80;
                r[8] = 0x00;
            }),
            E::Malformed { id: 0x300 },
        ),
        // non-finite floats
        (
            "duty NaN",
            e(I::ActuatorRcc),
            forged(I::ActuatorRcc, set_f32(7, f32::NAN)),
            E::NonFinite { id: 0x110 },
        ),
        (
            "duty +inf",
            e(I::ActuatorCpu),
            forged(I::ActuatorCpu, set_f32(11, f32::INFINITY)),
            E::NonFinite { id: 0x111 },
        ),
        (
            "duty -inf",
            e(I::ActuatorCpu),
            forged(I::ActuatorCpu, set_f32(15, f32::NEG_INFINITY)),
            E::NonFinite { id: 0x111 },
        ),
        (
            "mouth NaN",
            e(I::HolePose),
            forged(I::HolePose, set_f32(15, f32::NAN)),
            E::NonFinite { id: 0x200 },
        ),
        (
            "axis +inf",
            e(I::HolePose),
            forged(I::HolePose, set_f32(27, f32::INFINITY)),
            E::NonFinite { id: 0x200 },
        ),
        (
            "tip NaN",
            e(I::PegState),
            forged(I::PegState, set_f32(7, f32::NAN)),
            E::NonFinite { id: 0x210 },
        ),
        (
            "distance_z -inf",
            e(I::PegState),
            forged(I::PegState, set_f32(19, f32::NEG_INFINITY)),
            E::NonFinite { id: 0x210 },
        ),
        (
            "switch distance NaN",
            e(I::ScenarioParams),
            forged(I::ScenarioParams, set_f32(7, f32::NAN)),
            E::NonFinite { id: 0x020 },
        ),
        (
            "insertion depth inf",
            e(I::ScenarioParams),
            forged(I::ScenarioParams, set_f32(19, f32::INFINITY)),
            E::NonFinite { id: 0x020 },
        ),
        (
            "error NaN",
            e(I::TelemetryRcc),
            forged(I::TelemetryRcc, set_f32(7, f32::NAN)),
            E::NonFinite { id: 0x500 },
        ),
        (
            "effort inf",
            e(I::TelemetryCpu),
            forged(I::TelemetryCpu, set_f32(27, f32::INFINITY)),
            E::NonFinite { id: 0x501 },
        ),
        // out of range
        (
            "duty 1.0000001",
            e(I::ActuatorRcc),
            forged(I::ActuatorRcc, set_f32(7, 1.000_000_1)),
            E::OutOfRange { id: 0x110 },
        ),
        (
            "duty -2",
            e(I::ActuatorCpu),
            forged(I::ActuatorCpu, set_f32(15, -2.0)),
            E::OutOfRange { id: 0x111 },
        ),
        (
            "duty f32::MAX",
            e(I::ActuatorCpu),
            forged(I::ActuatorCpu, set_f32(11, f32::MAX)),
            E::OutOfRange { id: 0x111 },
        ),
    ];
    for (what, id, raw, want) in cases {
        let f = Frame::new(id, &raw).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(Message::decode(&f), Err(want), "{what}");
    }
}

#[test]
fn frame_new_rejects_bad_parts() {
    assert_eq!(Frame::new(0x800, &[]), Err(FrameError::IdOutOfRange(0x800)));
    assert_eq!(
        Frame::new(u16::MAX, &[0; 8]),
        Err(FrameError::IdOutOfRange(u16::MAX))
    );
    for n in [9, 10, 11, 13, 31, 33, 63, 65, 100] {
        assert_eq!(
            Frame::new(0x100, &vec![0; n]),
            Err(FrameError::InvalidLength(n))
        );
    }
    for n in [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64] {
        let f = Frame::new(0x7FF, &vec![0xAB; n]).unwrap();
        assert_eq!(f.data(), &vec![0xAB; n][..]);
        assert_eq!(f.id(), 0x7FF);
    }
}

#[test]
fn encode_rejects_bad_messages() {
    let h = Header::default();
    let act = |duty| {
        Message::Actuator(
            Node::Rcc,
            ActuatorCommand {
                header: h,
                duty,
                enable: true,
                frames: 2,
            },
        )
    };
    assert_eq!(
        act([f32::NAN, 0.0, 0.0]).encode(),
        Err(EncodeError::NonFinite)
    );
    assert_eq!(
        act([0.0, f32::INFINITY, 0.0]).encode(),
        Err(EncodeError::NonFinite)
    );
    assert_eq!(act([0.0, 0.0, 1.5]).encode(), Err(EncodeError::OutOfRange));
    assert_eq!(act([-1.0, 0.0, 1.0]).encode().map(|_| ()), Ok(()));
    let frames = |frames| {
        Message::Actuator(
            Node::Cpu,
            ActuatorCommand {
                header: h,
                duty: [0.0; 3],
                enable: false,
                frames,
            },
        )
        .encode()
        .map(|_| ())
    };
    assert_eq!(frames(127), Ok(()));
    assert_eq!(frames(128), Err(EncodeError::OutOfRange));
    let tel = |activation| {
        Message::Telemetry(
            Node::Cpu,
            Telemetry {
                header: h,
                error: [0.0; 3],
                effort: [0.0; 3],
                activation,
            },
        )
    };
    assert_eq!(tel(f32::NAN).encode(), Err(EncodeError::NonFinite));
    assert_eq!(tel(-0.01).encode(), Err(EncodeError::OutOfRange));
    assert_eq!(tel(1.01).encode(), Err(EncodeError::OutOfRange));
    let hole = Message::HolePose(HolePose {
        header: h,
        mouth: [0.0, f32::NEG_INFINITY, 0.0],
        axis: [0.0, 0.0, 1.0],
        state: AgentState::Ready,
        aligned: false,
    });
    assert_eq!(hole.encode(), Err(EncodeError::NonFinite));
    let peg = Message::PegState(PegState {
        header: h,
        turn: [0.0; 3],
        distance_z: f32::NAN,
        state: AgentState::Ready,
        phase: Phase::None,
    });
    assert_eq!(peg.encode(), Err(EncodeError::NonFinite));
    let params = Message::ScenarioParams(ScenarioParams {
        header: h,
        switch_distance_m: 0.005,
        blend_width_m: f32::INFINITY,
        insertion_force_n: 20.0,
        insertion_depth_m: 0.02,
        activation: ActivationKind::Step,
        watchdog_ms: 10,
    });
    assert_eq!(params.encode(), Err(EncodeError::NonFinite));
}

/// Every error has a human-readable message that names the identifier where there is one.
#[test]
fn errors_display() {
    let decode = [
        (DecodeError::UnknownId(0x123), "0x123"),
        (DecodeError::E2e { id: 0x111 }, "0x111"),
        (DecodeError::Truncated { id: 0x100 }, "0x100"),
        (DecodeError::TrailingBytes { id: 0x101 }, "0x101"),
        (DecodeError::Malformed { id: 0x200 }, "0x200"),
        (DecodeError::NonFinite { id: 0x210 }, "0x210"),
        (DecodeError::TooLong { id: 0x300 }, "0x300"),
        (DecodeError::OutOfRange { id: 0x110 }, "0x110"),
    ];
    let mut seen = std::collections::HashSet::new();
    for (e, id) in decode {
        let s = e.to_string();
        assert!(s.contains(id), "{s}");
        assert!(seen.insert(s.replace(id, "")), "distinct messages: {s}");
    }
    for e in [
        EncodeError::NonFinite,
        EncodeError::InvalidNode,
        EncodeError::Serialize,
        EncodeError::OutOfRange,
    ] {
        assert!(!e.to_string().is_empty());
    }
    assert!(
        FrameError::IdOutOfRange(0x800)
            .to_string()
            .contains("0x800")
    );
    assert!(FrameError::InvalidLength(9).to_string().contains('9'));
    // Usable as std errors.
    let _: Box<dyn std::error::Error> = Box::new(DecodeError::UnknownId(1));
}
