//! Golden bytes: one sample message per identifier, frozen in `tests/golden/frames.txt`
//! (candump notation, `ID##0DATA` for CAN FD). A change to the wire format fails this test.
//!
//! Regenerate (only when the wire format is meant to change, and say so in the commit):
//!
//! ```sh
//! UPDATE_GOLDEN=1 cargo test -p protocol --test golden
//! ```

mod common;

use common::{expected_frame, reference_seal, samples};
use protocol::*;
use std::fmt::Write;

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/frames.txt");

fn hex(b: &[u8]) -> String {
    b.iter().fold(String::new(), |mut s, x| {
        let _ = write!(s, "{x:02X}");
        s
    })
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

fn render() -> String {
    let mut out = String::from(
        "# Golden frames: one sample per identifier (protocol/tests/common/mod.rs), candump FD notation\n\
         # NAME ID##0PAYLOAD. Regenerate only for an intended wire change:\n\
         #   UPDATE_GOLDEN=1 cargo test -p protocol --test golden\n",
    );
    for (name, m) in samples() {
        let f = m.encode().unwrap();
        writeln!(out, "{name} {:03X}##0{}", f.id(), hex(f.data())).unwrap();
    }
    out
}

/// The golden file (rewritten first under `UPDATE_GOLDEN`, by whichever test gets here first).
fn golden_text() -> String {
    static UPDATE: std::sync::Once = std::sync::Once::new();
    UPDATE.call_once(|| {
        if std::env::var_os("UPDATE_GOLDEN").is_some() {
            std::fs::write(PATH, render()).unwrap();
        }
    });
    std::fs::read_to_string(PATH)
        .expect("golden file missing: UPDATE_GOLDEN=1 cargo test -p protocol --test golden")
}

/// The golden file is what the encoder produces now.
#[test]
fn golden_file_current() {
    let now = render();
    let file = golden_text();
    assert_eq!(
        file, now,
        "wire format changed; if intended: UPDATE_GOLDEN=1 cargo test -p protocol --test golden"
    );
}

/// The golden bytes are the documented layout (assembled field by field from `to_le_bytes`,
/// independently of postcard, with the CRC from the tests' own CRC), and decode back to the
/// sample.
#[test]
fn golden_bytes_are_the_documented_layout() {
    let file = golden_text();
    let lines: Vec<&str> = file.lines().filter(|l| !l.starts_with('#')).collect();
    let s = samples();
    assert_eq!(lines.len(), s.len());
    for (line, (name, m)) in lines.iter().zip(s) {
        let (n, frame) = line.split_once(' ').unwrap();
        assert_eq!(n, name);
        let (id, data) = frame.split_once("##0").unwrap();
        let id = u16::from_str_radix(id, 16).unwrap();
        let data = unhex(data);
        assert_eq!(data, expected_frame(&m), "{name}");
        assert_eq!(id, m.id().unwrap().raw(), "{name}");
        let f = Frame::new(id, &data).unwrap();
        assert_eq!(Message::decode(&f).unwrap(), m, "{name}");
    }
}

/// A few frames spelled out byte by byte, as a reader of the DBC would write them.
#[test]
fn hand_written_frames() {
    // Heartbeat from the plant: CRC, alive 7, tick 0x12345678, state Ready (1); 8 bytes.
    let mut raw = [0, 0, 0x07, 0x78, 0x56, 0x34, 0x12, 0x01];
    reference_seal(0x400, &mut raw);
    let f = Frame::new(0x400, &raw).unwrap();
    let hb = Message::Heartbeat(
        Node::Plant,
        Heartbeat {
            header: Header {
                alive: 7,
                tick: 0x1234_5678,
            },
            state: AgentState::Ready,
        },
    );
    assert_eq!(Message::decode(&f).unwrap(), hb);
    assert_eq!(hb.encode().unwrap(), f);
    // Actuator command of the 3-RCC: alive 2, tick 1, duty (1.0, -0.5, 0.0), enabled, 3 frames
    // before it in its tick (enable bit 0, frames bits 1..8: 0b0000_0111); 20 bytes.
    let mut raw = vec![0, 0, 2, 1, 0, 0, 0];
    raw.extend_from_slice(&[0x00, 0x00, 0x80, 0x3F]); // 1.0f32
    raw.extend_from_slice(&[0x00, 0x00, 0x00, 0xBF]); // -0.5f32
    raw.extend_from_slice(&[0x00, 0x00, 0x00, 0x00]); // 0.0f32
    raw.push(0x07);
    reference_seal(0x110, &mut raw);
    let f = Frame::new(0x110, &raw).unwrap();
    assert_eq!(
        Message::decode(&f).unwrap(),
        Message::Actuator(
            Node::Rcc,
            ActuatorCommand {
                header: Header { alive: 2, tick: 1 },
                duty: [1.0, -0.5, 0.0],
                enable: true,
                frames: 3
            }
        )
    );
    // Supervisor command Start: code 0x56 in byte 7.
    let mut raw = [0, 0, 0, 0, 0, 0, 0, 0x56];
    reference_seal(0x010, &mut raw);
    assert_eq!(
        Message::decode(&Frame::new(0x010, &raw).unwrap()).unwrap(),
        Message::SupervisorCommand(SupervisorCommand {
            header: Header::default(),
            command: Command::Start
        })
    );
    // Telemetry activation 0.5 → count round(127.5) = 128 = 0x80, the last byte.
    let m = Message::Telemetry(
        Node::Rcc,
        Telemetry {
            header: Header::default(),
            error: [0.0; 3],
            effort: [0.0; 3],
            activation: 0.5,
        },
    );
    let f = m.encode().unwrap();
    assert_eq!(f.data().len(), 32);
    assert_eq!(f.data()[31], 0x80);
}
