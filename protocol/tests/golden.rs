//! Golden bytes: one sample message per identifier, frozen in `tests/golden/frames.txt`
//! (candump notation, `ID##0DATA` for CAN FD). A change to the wire format fails this test.
//!
//! Regenerate (only when the wire format is meant to change, and say so in the commit):
//!
//! ```sh
//! UPDATE_GOLDEN=1 cargo test -p protocol --test golden
//! ```

mod common;

use common::{expected_bytes, fd_len, samples};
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
/// independently of postcard), and decode back to the sample.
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
        let mut want = expected_bytes(&m);
        want.resize(fd_len(want.len()), 0);
        assert_eq!(data, want, "{name}");
        assert_eq!(id, m.id().unwrap().raw(), "{name}");
        let f = Frame::new(id, &data).unwrap();
        assert_eq!(Message::decode(&f).unwrap(), m, "{name}");
    }
}

/// A few frames spelled out byte by byte, as a reader of the DBC would write them.
#[test]
fn hand_written_frames() {
    // Heartbeat from the plant: tick 0x12345678, alive 7, state Ready (1).
    let f = Frame::new(0x400, &[0x78, 0x56, 0x34, 0x12, 0x07, 0x01]).unwrap();
    assert_eq!(
        Message::decode(&f).unwrap(),
        Message::Heartbeat(
            Node::Plant,
            Heartbeat {
                header: Header {
                    tick: 0x1234_5678,
                    alive: 7
                },
                state: AgentState::Ready
            }
        )
    );
    // Actuator command of the 3-RCC: tick 1, alive 2, duty (1.0, -0.5, 0.0), enabled, 3 frames
    // before it in its tick; 19 bytes → 20.
    let mut raw = vec![1, 0, 0, 0, 2];
    raw.extend_from_slice(&[0x00, 0x00, 0x80, 0x3F]); // 1.0f32
    raw.extend_from_slice(&[0x00, 0x00, 0x00, 0xBF]); // -0.5f32
    raw.extend_from_slice(&[0x00, 0x00, 0x00, 0x00]); // 0.0f32
    raw.extend_from_slice(&[0x01, 0x03, 0x00]); // enable, frames, padding
    let f = Frame::new(0x110, &raw).unwrap();
    assert_eq!(
        Message::decode(&f).unwrap(),
        Message::Actuator(
            Node::Rcc,
            ActuatorCommand {
                header: Header { tick: 1, alive: 2 },
                duty: [1.0, -0.5, 0.0],
                enable: true,
                frames: 3
            }
        )
    );
    // Telemetry activation 0.5 → count round(32767.5) = 32768 = 0x8000.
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
    assert_eq!(&f.data()[29..32], &[0x00, 0x80, 0x00]);
}
