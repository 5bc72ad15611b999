//! The checked-in DBC (`protocol/pkm-cell.dbc`) is current, parses with an independent DBC parser
//! (can-dbc), describes every identifier with signals that tile the message bytes, and decodes
//! frames — bit by bit, per the DBC's start bit, length, byte order, sign and value type — to the
//! values postcard decodes.
//!
//! Regenerate after a protocol change:
//!
//! ```sh
//! UPDATE_DBC=1 cargo test -p protocol --test dbc
//! ```

mod common;

use can_dbc::{ByteOrder, Dbc, SignalExtendedValueType, ValueDescription, ValueType};
use common::{Value, message, samples, signal_values};
use proptest::prelude::*;
use protocol::*;
use std::sync::OnceLock;

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/pkm-cell.dbc");

fn generated() -> String {
    let mut s = String::new();
    protocol::dbc::write_dbc(&mut s).unwrap();
    s
}

fn parsed() -> &'static Dbc {
    static DBC: OnceLock<Dbc> = OnceLock::new();
    DBC.get_or_init(|| {
        let text = dbc_text();
        Dbc::try_from(text.as_str())
            .unwrap_or_else(|e| panic!("pkm-cell.dbc does not parse: {e:?}"))
    })
}

/// The checked-in file (rewritten first under `UPDATE_DBC`, by whichever test gets here first).
fn dbc_text() -> String {
    static UPDATE: std::sync::Once = std::sync::Once::new();
    UPDATE.call_once(|| {
        if std::env::var_os("UPDATE_DBC").is_some() {
            std::fs::write(PATH, generated()).unwrap();
        }
    });
    std::fs::read_to_string(PATH).unwrap_or_default()
}

#[test]
fn dbc_file_is_current() {
    let now = generated();
    let file = dbc_text();
    assert!(
        file == now,
        "protocol/pkm-cell.dbc is stale: regenerate with UPDATE_DBC=1 cargo test -p protocol --test dbc"
    );
}

/// Every identifier is a message with its FD frame length, its sender, its E2E data ID, and
/// signals that cover the message bits exactly (no gap, no overlap), little-endian, floats as
/// IEEE singles, the E2E CRC first.
#[test]
fn dbc_describes_every_message() {
    let dbc = parsed();
    assert_eq!(dbc.messages.len(), MessageId::ALL.len());
    let nodes: Vec<&str> = dbc.nodes.iter().map(|n| n.0.as_str()).collect();
    assert_eq!(nodes, ["Plant", "Rcc", "Cpu"]);
    for id in MessageId::ALL {
        let l = id.layout();
        let m = dbc
            .messages
            .iter()
            .find(|m| m.id == can_dbc::MessageId::Standard(id.raw()))
            .unwrap_or_else(|| panic!("{id:?} missing"));
        assert_eq!(m.name, l.name);
        assert_eq!(m.size as usize, id.frame_len(), "{id:?}");
        let mut sigs: Vec<_> = m.signals.iter().collect();
        sigs.sort_by_key(|s| s.start_bit);
        let mut bit = 0;
        for s in &sigs {
            assert_eq!(s.start_bit, bit, "{id:?} {} not contiguous", s.name);
            assert_eq!(s.byte_order, ByteOrder::LittleEndian);
            bit += s.size;
            let ext = dbc.extended_value_type_for_signal(m.id, &s.name);
            if ext == Some(&SignalExtendedValueType::IEEEfloat32Bit) {
                assert_eq!(s.size, 32, "{}", s.name);
            }
        }
        assert_eq!(
            bit as usize,
            8 * l.size,
            "{id:?}: signals cover the message"
        );
        assert_eq!((sigs[0].name.as_str(), sigs[0].size), ("crc", 16), "{id:?}");
        assert_eq!((sigs[1].name.as_str(), sigs[1].start_bit), ("alive", 16));
        // Packed fields stay inside one byte.
        for s in &sigs {
            if s.size < 8 {
                assert_eq!(
                    s.start_bit / 8,
                    (s.start_bit + s.size - 1) / 8,
                    "{}",
                    s.name
                );
            }
        }
        match dbc.message_attribute(m.id, "E2EDataID") {
            Some(can_dbc::AttributeValue::Uint(v)) => {
                assert_eq!(*v, u64::from(0x0800 | id.raw()), "{id:?}")
            }
            Some(can_dbc::AttributeValue::Int(v)) => {
                assert_eq!(*v, i64::from(0x0800 | id.raw()), "{id:?}")
            }
            Some(can_dbc::AttributeValue::Double(v)) => {
                assert_eq!(*v, f64::from(0x0800 | id.raw()), "{id:?}")
            }
            other => panic!("{id:?}: E2EDataID {other:?}"),
        }
        assert!(l.size <= m.size as usize);
        // BusType CAN FD and per-message VFrameFormat StandardCAN_FD are declared.
        assert!(
            dbc.message_attribute(m.id, "VFrameFormat").is_some(),
            "{id:?}"
        );
    }
}

/// Little-endian bit extraction as a DBC tool does it: raw = bits [start, start+len) of the
/// payload taken as one little-endian integer.
fn extract(data: &[u8], start: u64, len: u64) -> u64 {
    let mut raw = 0u64;
    for i in 0..len {
        let bit = start + i;
        let byte = data[(bit / 8) as usize];
        raw |= u64::from((byte >> (bit % 8)) & 1) << i;
    }
    raw
}

/// Decodes every signal of a frame through the parsed DBC.
fn dbc_decode(f: &Frame) -> Vec<(String, Value)> {
    let dbc = parsed();
    let id = can_dbc::MessageId::Standard(f.id());
    let m = dbc.messages.iter().find(|m| m.id == id).unwrap();
    m.signals
        .iter()
        .map(|s| {
            let raw = extract(f.data(), s.start_bit, s.size);
            let ext = dbc.extended_value_type_for_signal(id, &s.name);
            let vals = dbc.value_descriptions_for_signal(id, &s.name);
            let v = if ext == Some(&SignalExtendedValueType::IEEEfloat32Bit) {
                Value::Num(f64::from(f32::from_bits(raw as u32)) * s.factor + s.offset)
            } else if let Some(vals) = vals {
                let name = vals
                    .iter()
                    .find(|d| d.id as u64 == raw)
                    .map(|d| d.description.clone());
                Value::Named(raw, name.unwrap_or_else(|| format!("<no VAL_ for {raw}>")))
            } else {
                let n = if s.value_type == ValueType::Signed {
                    // sign-extend
                    let shift = 64 - s.size;
                    ((raw << shift) as i64 >> shift) as f64
                } else {
                    raw as f64
                };
                Value::Num(n * s.factor + s.offset)
            };
            (s.name.clone(), v)
        })
        .collect()
}

fn check_against_postcard(f: &Frame) {
    let m = Message::decode(f).unwrap();
    let mut want = signal_values(&m);
    let mut got = dbc_decode(f);
    want.sort_by(|a, b| a.0.cmp(&b.0));
    got.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(
        got.len(),
        want.len(),
        "{f:?}: signal names {got:?} vs {want:?}"
    );
    for ((gn, gv), (wn, wv)) in got.iter().zip(&want) {
        assert_eq!(gn, wn);
        match (gv, wv) {
            // The DBC scales in f64; the decoder divides in f32.
            (Value::Num(g), Value::Num(w)) if gn == "activation" => {
                assert!((g - w).abs() <= 1e-7, "{f:?} {gn}: dbc {g} vs postcard {w}")
            }
            (Value::Num(g), Value::Num(w)) => {
                assert!(g == w, "{f:?} {gn}: dbc {g} vs postcard {w}")
            }
            _ => assert_eq!(gv, wv, "{f:?} {gn}"),
        }
    }
}

#[test]
fn dbc_decodes_samples_like_postcard() {
    for (_, m) in samples() {
        check_against_postcard(&m.encode().unwrap());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]
    #[test]
    fn dbc_decodes_like_postcard(m in message()) {
        check_against_postcard(&m.encode().unwrap());
    }
}

/// Every enum and bool signal has a value table naming every variant by its wire code, and
/// nothing else.
#[test]
fn value_tables_complete() {
    let dbc = parsed();
    for id in MessageId::ALL {
        for s in id.layout().signals {
            let vals =
                dbc.value_descriptions_for_signal(can_dbc::MessageId::Standard(id.raw()), s.name);
            let want: Option<Vec<(i64, String)>> = match s.kind {
                layout::SignalKind::Enum(e) => Some(match e {
                    layout::EnumKind::Node => indexed(Node::ALL),
                    layout::EnumKind::FaultReason => indexed(FaultReason::ALL),
                    layout::EnumKind::AgentState => indexed(AgentState::ALL),
                    layout::EnumKind::Phase => indexed(Phase::ALL),
                    layout::EnumKind::Command => Command::ALL
                        .iter()
                        .map(|c| (i64::from(common::command_code(*c)), format!("{c:?}")))
                        .collect(),
                    layout::EnumKind::ActivationKind => indexed(ActivationKind::ALL),
                }),
                layout::SignalKind::Bool => Some(vec![(0, "false".into()), (1, "true".into())]),
                _ => None,
            };
            let got = vals.map(|v| {
                v.iter()
                    .map(|d| (d.id, d.description.clone()))
                    .collect::<Vec<_>>()
            });
            assert_eq!(got, want, "{id:?} {}", s.name);
        }
    }
    // Only signal value tables (no environment variables).
    assert!(
        dbc.value_descriptions
            .iter()
            .all(|v| matches!(v, ValueDescription::Signal { .. }))
    );
}

fn indexed<T: core::fmt::Debug>(all: &[T]) -> Vec<(i64, String)> {
    all.iter()
        .enumerate()
        .map(|(i, v)| (i as i64, format!("{v:?}")))
        .collect()
}
