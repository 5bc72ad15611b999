//! The `/can/<message>` channels of `trajectory.mcap`: each decoded frame as JSON, and its JSON
//! schema, both generated from the protocol's layout table (`protocol::layout`), not written per
//! message. A signal's value is read from the frame's bytes as the table (and the DBC generated
//! from it) lays them out: little-endian at the running bit offset, interpreted by its kind.
//!
//! Field names: a run of signals `<base>_0`, `<base>_1`, … (or `_x`, `_y`, `_z`) of one kind
//! and unit is one array field `<base>`; a field whose unit is an SI unit ends in it
//! (`switch_distance` in m → `switch_distance_m`, `effort_*` in N → `effort_n`); counts (tick,
//! count, frame), dimensionless and mixed units ("m|rad") add nothing. Enums are their
//! variants' names. Messages with the same signal table (one per machine) share one schema,
//! named after what their names share (`TelemetryRcc`, `TelemetryCpu` → `cell.Telemetry`).
//! Only frames that decode are written here, so every value read is in range.

use protocol::layout::{EnumKind, MessageLayout, Signal, SignalKind};
use protocol::{ActivationKind, AgentState, Command, FaultReason, MessageId, Node, Phase};
use serde::{Serialize, Serializer};
use serde_json::{Map, Value, json};
use std::fmt::Debug;

/// Width of a signal on the wire \[bits\].
fn width(s: &Signal) -> usize {
    usize::from(s.bits)
}

/// Whether a signal is one of the message's data, rather than framing. The E2E CRC is not: only
/// frames that decode (so whose CRC checked) are written. The E2E counter (`alive`) is: a gap in
/// it shows a lost frame.
fn is_data(k: SignalKind) -> bool {
    match k {
        SignalKind::F32
        | SignalKind::U8
        | SignalKind::U16
        | SignalKind::U32
        | SignalKind::I32
        | SignalKind::Bool
        | SignalKind::Enum(_)
        | SignalKind::UnitU8 => true,
        SignalKind::E2eCrc => false,
    }
}

/// The JSON name suffix of an SI unit.
fn unit_suffix(unit: &str) -> Option<&'static str> {
    match unit {
        "m" => Some("_m"),
        "N" => Some("_n"),
        "rad" => Some("_rad"),
        "s" => Some("_s"),
        "N·m" | "Nm" => Some("_nm"),
        "m/s" => Some("_m_per_s"),
        "rad/s" => Some("_rad_per_s"),
        _ => None,
    }
}

/// One JSON field: one signal, or a run of array elements.
#[derive(Debug, Clone, PartialEq)]
struct Field {
    name: String,
    /// The signals (more than one: an array), with their start bits.
    signals: Vec<(usize, Signal)>,
}

/// The element suffixes of an array run, in order.
const ELEMENTS: [[&str; 3]; 2] = [["0", "1", "2"], ["x", "y", "z"]];

/// `name` as `(base, element index)` if it ends in an array element suffix.
fn element(name: &str) -> Option<(&str, usize, usize)> {
    let (base, suffix) = name.rsplit_once('_')?;
    ELEMENTS
        .iter()
        .enumerate()
        .find_map(|(set, s)| s.iter().position(|&e| e == suffix).map(|i| (base, set, i)))
}

/// The message's fields, in wire order.
fn fields(layout: &MessageLayout) -> Vec<Field> {
    let mut out: Vec<Field> = Vec::new();
    let mut bit = 0;
    for s in layout.signals {
        let start = bit;
        bit += width(s);
        if !is_data(s.kind) {
            continue;
        }
        let el = element(s.name);
        // Continue the last field's array if this is its next element.
        if let (Some((base, set, i)), Some(last)) = (el, out.last_mut()) {
            let prev = last.signals.last().map(|p| p.1);
            let continues = prev.is_some_and(|p| {
                p.kind == s.kind
                    && p.unit == s.unit
                    && element(p.name) == Some((base, set, i.wrapping_sub(1)))
            });
            if i > 0 && continues {
                last.signals.push((start, *s));
                continue;
            }
        }
        let base = match el {
            Some((base, _, 0)) => base,
            _ => s.name,
        };
        let name = match unit_suffix(s.unit) {
            Some(sfx) if !base.ends_with(sfx) => format!("{base}{sfx}"),
            _ => base.to_owned(),
        };
        out.push(Field {
            name,
            signals: vec![(start, *s)],
        });
    }
    out
}

/// The variants' names of a wire enum, with their wire codes.
fn variants(e: EnumKind) -> Vec<(u8, String)> {
    // The wire code is the discriminant (`as u8`), Command's its explicit code.
    fn each<T: Debug + Copy>(all: &[T], code: fn(T) -> u8) -> Vec<(u8, String)> {
        all.iter().map(|v| (code(*v), format!("{v:?}"))).collect()
    }
    match e {
        EnumKind::Node => each(Node::ALL, |v| v as u8),
        EnumKind::FaultReason => each(FaultReason::ALL, |v| v as u8),
        EnumKind::AgentState => each(AgentState::ALL, |v| v as u8),
        EnumKind::Phase => each(Phase::ALL, |v| v as u8),
        EnumKind::Command => each(Command::ALL, Command::code),
        EnumKind::ActivationKind => each(ActivationKind::ALL, |v| v as u8),
    }
}

/// The JSON schema of one signal's value.
fn signal_schema(s: &Signal) -> Value {
    match s.kind {
        SignalKind::F32 | SignalKind::UnitU8 => json!({"type": "number"}),
        SignalKind::U8
        | SignalKind::U16
        | SignalKind::U32
        | SignalKind::I32
        | SignalKind::E2eCrc => {
            json!({"type": "integer"})
        }
        SignalKind::Bool => json!({"type": "boolean"}),
        SignalKind::Enum(e) => {
            let names: Vec<String> = variants(e).into_iter().map(|v| v.1).collect();
            json!({"type": "string", "enum": names})
        }
    }
}

fn field_schema(f: &Field) -> Value {
    let first = &f.signals[0].1;
    let mut v = if f.signals.len() == 1 {
        signal_schema(first)
    } else {
        let n = f.signals.len();
        json!({"type": "array", "items": signal_schema(first), "minItems": n, "maxItems": n})
    };
    let unit = if first.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", first.unit)
    };
    v["description"] = json!(format!("{}{unit}", first.comment));
    v
}

/// The identifiers of `id`'s message kind (the layout table's kind column: one wire type, one
/// signal table).
fn sharing(id: MessageId) -> Vec<MessageLayout> {
    let kind = id.layout().kind;
    MessageId::ALL
        .iter()
        .map(|i| i.layout())
        .filter(|l| l.kind == kind)
        .collect()
}

/// The schema name of `id`'s decoded messages: its message kind's.
pub fn schema_name(id: MessageId) -> String {
    format!("cell.{:?}", id.layout().kind)
}

/// The JSON schema of `id`'s decoded messages.
pub fn schema(id: MessageId) -> Value {
    let layout = id.layout();
    let fs = fields(&layout);
    let props: Map<String, Value> = fs
        .iter()
        .map(|f| (f.name.clone(), field_schema(f)))
        .collect();
    let required: Vec<&str> = fs.iter().map(|f| f.name.as_str()).collect();
    let of: Vec<String> = sharing(id)
        .iter()
        .map(|l| format!("{} (0x{:03X}): {}", l.name, l.id.raw(), l.comment))
        .collect();
    json!({
        "title": schema_name(id),
        "description": format!("Decoded CAN frame. {}", of.join("; ")),
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": false,
    })
}

/// The little-endian unsigned value of `bits` bits from bit `start` of `data` (bit 0 is the
/// least significant bit of byte 0); bits past the end read as zero.
fn read_bits(data: &[u8], start: usize, bits: usize) -> u64 {
    if start.is_multiple_of(8) && bits.is_multiple_of(8) && bits <= 64 {
        let bytes = data.get(start / 8..).unwrap_or(&[]);
        return bytes
            .iter()
            .take(bits / 8)
            .rev()
            .fold(0u64, |v, b| (v << 8) | u64::from(*b));
    }
    (0..bits.min(64)).fold(0u64, |v, i| {
        let b = start + i;
        let set = data.get(b / 8).is_some_and(|byte| byte >> (b % 8) & 1 == 1);
        v | (u64::from(set) << i)
    })
}

/// One signal's value, typed (an f32 prints as its shortest decimal, not widened to f64's).
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar<'a> {
    F32(f32),
    Int(i64),
    Bool(bool),
    Name(&'a str),
}

impl Serialize for Scalar<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Scalar::F32(v) => s.serialize_f32(*v),
            Scalar::Int(v) => s.serialize_i64(*v),
            Scalar::Bool(v) => s.serialize_bool(*v),
            Scalar::Name(v) => s.serialize_str(v),
        }
    }
}

/// A field's value: one signal's, or an array's.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValue<'a> {
    One(Scalar<'a>),
    Many(Vec<Scalar<'a>>),
}

impl Serialize for FieldValue<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            FieldValue::One(v) => v.serialize(s),
            FieldValue::Many(v) => v.serialize(s),
        }
    }
}

/// A decoded frame's fields, serialised as one JSON object in wire order.
#[derive(Debug, Clone, PartialEq)]
pub struct Fields<'a>(pub Vec<(&'a str, FieldValue<'a>)>);

impl Serialize for Fields<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

/// The encoding of every identifier's decoded frames, worked out once from the layout table.
#[derive(Debug, Clone)]
pub struct Encoder {
    /// The fields of each identifier, in `MessageId::ALL` order.
    fields: Vec<Vec<Field>>,
    /// Each wire enum's variants (code, name).
    enums: Vec<(EnumKind, Vec<(u8, String)>)>,
}

impl Default for Encoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Encoder {
    pub fn new() -> Encoder {
        let fields: Vec<Vec<Field>> = MessageId::ALL
            .iter()
            .map(|id| fields(&id.layout()))
            .collect();
        let mut enums: Vec<(EnumKind, Vec<(u8, String)>)> = Vec::new();
        for f in fields.iter().flatten() {
            for (_, s) in &f.signals {
                if let SignalKind::Enum(e) = s.kind
                    && !enums.iter().any(|x| x.0 == e)
                {
                    enums.push((e, variants(e)));
                }
            }
        }
        Encoder { fields, enums }
    }

    fn value(&self, s: &Signal, raw: u64) -> Scalar<'_> {
        match s.kind {
            SignalKind::F32 => Scalar::F32(f32::from_bits(raw as u32)),
            SignalKind::U8 | SignalKind::U16 | SignalKind::U32 | SignalKind::E2eCrc => {
                Scalar::Int(raw as i64)
            }
            SignalKind::I32 => Scalar::Int(i64::from(raw as u32 as i32)),
            SignalKind::Bool => Scalar::Bool(raw != 0),
            // A count of 1/255, as the decoder computes it (in f32).
            SignalKind::UnitU8 => Scalar::F32(f32::from(raw as u8) / 255.0),
            SignalKind::Enum(e) => self
                .enums
                .iter()
                .find(|x| x.0 == e)
                .and_then(|x| x.1.iter().find(|v| u64::from(v.0) == raw))
                .map_or(Scalar::Int(raw as i64), |v| Scalar::Name(&v.1)),
        }
    }

    /// One decoded frame of `id`: its fields in wire order.
    pub fn message(&self, id: MessageId, data: &[u8]) -> Fields<'_> {
        let Some(fs) = MessageId::ALL
            .iter()
            .position(|i| *i == id)
            .and_then(|i| self.fields.get(i))
        else {
            return Fields(Vec::new());
        };
        let out = fs
            .iter()
            .map(|f| {
                let mut vals: Vec<Scalar<'_>> = f
                    .signals
                    .iter()
                    .map(|(start, s)| self.value(s, read_bits(data, *start, width(s))))
                    .collect();
                let v = match vals.len() {
                    1 => FieldValue::One(vals.remove(0)),
                    _ => FieldValue::Many(vals),
                };
                (f.name.as_str(), v)
            })
            .collect();
        Fields(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(id: MessageId) -> Vec<String> {
        fields(&id.layout()).into_iter().map(|f| f.name).collect()
    }

    /// The field names the decoded channels have always had.
    #[test]
    fn field_names_are_the_ones_users_know() {
        let want: [(MessageId, &[&str]); 8] = [
            (MessageId::EmergencyStop, &["source", "reason"]),
            (MessageId::SupervisorCommand, &["command"]),
            (
                MessageId::ScenarioParams,
                &[
                    "switch_distance_m",
                    "blend_width_m",
                    "insertion_force_n",
                    "insertion_depth_m",
                    "activation",
                    "watchdog_ms",
                ],
            ),
            (MessageId::SensorCpu, &["counts", "drive_fault"]),
            (MessageId::ActuatorRcc, &["duty", "enable", "frames"]),
            (
                MessageId::HolePose,
                &["mouth_m", "axis", "state", "aligned"],
            ),
            (
                MessageId::PegState,
                &["turn_rad_per_s", "distance_z_m", "state", "phase"],
            ),
            (
                MessageId::TelemetryCpu,
                &["error", "effort_n", "activation"],
            ),
        ];
        for (id, fields) in want {
            let mut got = names(id);
            got.retain(|n| n != "tick" && n != "alive");
            assert_eq!(got, fields.to_vec(), "{id:?}");
            assert!(names(id).contains(&"tick".to_owned()));
            assert!(names(id).contains(&"alive".to_owned()));
        }
    }

    #[test]
    fn the_machines_variants_share_the_schema_of_their_message_kind() {
        assert_eq!(schema_name(MessageId::TelemetryRcc), "cell.Telemetry");
        assert_eq!(schema_name(MessageId::TelemetryCpu), "cell.Telemetry");
        assert_eq!(schema_name(MessageId::HeartbeatPlant), "cell.Heartbeat");
        assert_eq!(schema_name(MessageId::HolePose), "cell.HolePose");
        assert_eq!(
            schema(MessageId::StatusRcc),
            schema(MessageId::StatusCpu),
            "one table, one schema"
        );
    }

    #[test]
    fn arrays_take_their_length_from_the_table() {
        let s = schema(MessageId::HolePose);
        assert_eq!(s["properties"]["mouth_m"]["maxItems"], 3);
        assert_eq!(s["properties"]["mouth_m"]["items"]["type"], "number");
        assert_eq!(s["properties"]["state"]["type"], "string");
        assert!(
            s["properties"]["mouth_m"]["description"]
                .as_str()
                .is_some_and(|d| d.ends_with("[m]"))
        );
    }

    #[test]
    fn bits_read_little_endian_across_bytes() {
        let data = [0b1010_0000, 0b0000_0101, 0xFF];
        assert_eq!(read_bits(&data, 0, 8), 0xA0);
        assert_eq!(read_bits(&data, 4, 8), 0x5A);
        assert_eq!(read_bits(&data, 0, 16), 0x05A0);
        assert_eq!(read_bits(&data, 16, 16), 0xFF, "past the end is zero");
        // the byte-aligned shortcut reads what bit by bit reads
        let data: Vec<u8> = (0..12u8).map(|i| i.wrapping_mul(37) ^ 0x5C).collect();
        for start in [0, 8, 16, 40] {
            for bits in [8, 16, 32] {
                let slow = (0..bits).fold(0u64, |v, i| {
                    let b = start + i;
                    v | (u64::from(data[b / 8] >> (b % 8) & 1) << i)
                });
                assert_eq!(read_bits(&data, start, bits), slow, "{start} {bits}");
            }
        }
    }
}
