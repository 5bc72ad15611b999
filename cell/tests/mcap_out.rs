//! trajectory.mcap, read back with the mcap crate's own reader: the channel set and schemas, one
//! message per recorded tick / bus frame / phase transition, simulated log times that match the
//! CSV's time column and bus.log's timestamps, payloads that validate against their schemas and
//! carry the recorder's values, and byte-identical files for the same scenario.

use hal_sim::FaultInjection;
use pkm_cell::Scenario;
use pkm_cell::inprocess;
use pkm_cell::lockstep::{RunOptions, RunResult};
use pkm_cell::outputs::{self, candump, mcap_out};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::sync::OnceLock;

/// Into the first contacts of the reference assembly (chamfer crossing at ≈ 4090 ticks).
const TICKS: u32 = 4300;

fn short_run() -> RunResult {
    let opts = RunOptions {
        max_ticks: Some(TICKS),
        ..RunOptions::default()
    };
    inprocess::run(
        &Scenario::reference(),
        &opts,
        FaultInjection::NONE,
        &mut |_| {},
    )
    .expect("reference run")
}

fn mcap_bytes(r: &RunResult) -> Vec<u8> {
    mcap_out::write(Cursor::new(Vec::new()), r, false)
        .expect("write mcap")
        .into_inner()
}

/// The short run and its file, shared by the tests that only read them.
fn shared() -> &'static (RunResult, Vec<u8>) {
    static RUN: OnceLock<(RunResult, Vec<u8>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let r = short_run();
        let b = mcap_bytes(&r);
        (r, b)
    })
}

/// Every message: (topic, log time, publish time, payload).
fn messages(bytes: &[u8]) -> Vec<(String, u64, u64, Value)> {
    mcap::MessageStream::new(bytes)
        .expect("mcap header")
        .map(|m| {
            let m = m.expect("message");
            let v: Value = serde_json::from_slice(&m.data).expect("payload is JSON");
            (m.channel.topic.clone(), m.log_time, m.publish_time, v)
        })
        .collect()
}

/// The topics of the decoded messages, by CAN identifier (the protocol's ID plan).
const MESSAGE_TOPICS: [(u16, &str); 16] = [
    (0x000, "/can/emergency_stop"),
    (0x010, "/can/supervisor_command"),
    (0x020, "/can/scenario_params"),
    (0x100, "/can/sensor_rcc"),
    (0x101, "/can/sensor_cpu"),
    (0x110, "/can/actuator_rcc"),
    (0x111, "/can/actuator_cpu"),
    (0x200, "/can/hole_pose"),
    (0x210, "/can/peg_state"),
    (0x300, "/can/status_rcc"),
    (0x301, "/can/status_cpu"),
    (0x400, "/can/heartbeat_plant"),
    (0x401, "/can/heartbeat_rcc"),
    (0x402, "/can/heartbeat_cpu"),
    (0x500, "/can/telemetry_rcc"),
    (0x501, "/can/telemetry_cpu"),
];

#[test]
fn every_channel_has_a_json_schema() {
    let (_, bytes) = shared();
    let summary = mcap::Summary::read(bytes)
        .expect("summary")
        .expect("file has a summary");
    let mut topics: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    topics.sort();
    let mut want: Vec<String> = ["/plant/state", "/can/frames", "/cell/phase"]
        .iter()
        .chain(MESSAGE_TOPICS.iter().map(|m| &m.1))
        .map(|s| (*s).to_owned())
        .collect();
    want.sort();
    assert_eq!(topics, want);
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "json", "{}", c.topic);
        let s = c.schema.as_ref().expect("every channel has a schema");
        assert_eq!(s.encoding, "jsonschema", "{}", c.topic);
        let schema: Value = serde_json::from_slice(&s.data).expect("schema is JSON");
        assert_eq!(schema["type"], "object", "{}", c.topic);
        assert!(schema["required"].as_array().is_some_and(|r| !r.is_empty()));
    }
}

#[test]
fn nothing_recorded_is_lost() {
    let (r, bytes) = shared();
    let msgs = messages(bytes);
    let count = |topic: &str| msgs.iter().filter(|m| m.0 == topic).count();
    assert_eq!(r.recorder.ticks.len(), TICKS as usize);
    assert_eq!(count("/plant/state"), r.recorder.ticks.len());
    assert_eq!(count("/can/frames"), r.recorder.frames.len());
    assert_eq!(count("/cell/phase"), r.timeline.entries.len());
    assert!(r.timeline.entries.len() >= 5, "{:?}", r.timeline.entries);
    // Each decodable frame once more, decoded, on its identifier's channel.
    for (id, topic) in MESSAGE_TOPICS {
        let frames = r
            .recorder
            .frames
            .iter()
            .filter(|f| f.frame.id() == id && protocol::Message::decode(&f.frame).is_ok())
            .count();
        assert_eq!(count(topic), frames, "{topic}");
    }
    // The statistics record agrees with what the stream holds.
    let stats = mcap::Summary::read(bytes).unwrap().unwrap().stats.unwrap();
    assert_eq!(stats.message_count as usize, msgs.len());
}

#[test]
fn log_times_are_simulated_time() {
    let (r, bytes) = shared();
    let period_ns = u64::from(r.period_us) * 1000;
    let msgs = messages(bytes);
    for w in msgs.windows(2) {
        assert!(
            w[0].1 <= w[1].1,
            "log time went back: {} → {}",
            w[0].1,
            w[1].1
        );
    }
    for m in &msgs {
        assert_eq!(m.1, m.2, "publish time = log time");
    }
    // The plant state: at the end of its tick, the CSV's time_s; in the recorder's order.
    let states: Vec<_> = msgs.iter().filter(|m| m.0 == "/plant/state").collect();
    for (m, rec) in states.iter().zip(&r.recorder.ticks) {
        assert_eq!(m.3["tick"], rec.tick);
        assert_eq!(m.1, (u64::from(rec.tick) + 1) * period_ns);
    }
    // The frames: bus.log's timestamps (µs), inside their header tick's period.
    let canonical = r.recorder.canonical_frames();
    let log = candump::log(&canonical, r.period_us, "can0");
    let frames: Vec<_> = msgs.iter().filter(|m| m.0 == "/can/frames").collect();
    assert_eq!(frames.len(), log.lines().count());
    for ((m, line), f) in frames.iter().zip(log.lines()).zip(&canonical) {
        let stamp = &line[1..line.find(')').unwrap()];
        let (s, us) = stamp.split_once('.').unwrap();
        let us_total = s.parse::<u64>().unwrap() * 1_000_000 + us.parse::<u64>().unwrap();
        assert_eq!(m.1 / 1000, us_total, "{line}");
        let tick = m.3["tick"].as_u64().unwrap();
        assert_eq!(tick, u64::from(f.tick));
        assert!(m.1 >= tick * period_ns && m.1 < (tick + 1) * period_ns);
    }
    // The phase transitions: at the end of their tick.
    let phases: Vec<_> = msgs.iter().filter(|m| m.0 == "/cell/phase").collect();
    for (m, (tick, phase)) in phases.iter().zip(&r.timeline.entries) {
        assert_eq!(m.1, (u64::from(*tick) + 1) * period_ns);
        assert_eq!(m.3["phase"], phase.label());
    }
}

/// A JSON Schema subset validator (type, properties, required, additionalProperties: false,
/// items, minItems/maxItems, enum): the keywords the file's schemas use.
fn validate(v: &Value, s: &Value, path: &str) -> Result<(), String> {
    if let Some(e) = s.get("enum").and_then(Value::as_array)
        && !e.contains(v)
    {
        return Err(format!("{path}: {v} not in {e:?}"));
    }
    let ty = s["type"]
        .as_str()
        .ok_or(format!("{path}: schema has no type"))?;
    let ok = match ty {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "integer" => v.is_i64() || v.is_u64(),
        "number" => v.is_number(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        other => return Err(format!("{path}: unknown type {other}")),
    };
    if !ok {
        return Err(format!("{path}: {v} is not {ty}"));
    }
    if let Some(obj) = v.as_object() {
        let props = s["properties"].as_object().cloned().unwrap_or_default();
        for req in s["required"].as_array().into_iter().flatten() {
            let k = req.as_str().unwrap();
            if !obj.contains_key(k) {
                return Err(format!("{path}: missing required {k}"));
            }
        }
        for (k, val) in obj {
            match props.get(k) {
                Some(ps) => validate(val, ps, &format!("{path}.{k}"))?,
                None if s["additionalProperties"] == false => {
                    return Err(format!("{path}: unexpected field {k}"));
                }
                None => {}
            }
        }
    }
    if let Some(a) = v.as_array() {
        if let Some(n) = s["minItems"].as_u64()
            && (a.len() as u64) < n
        {
            return Err(format!("{path}: {} < {n} items", a.len()));
        }
        if let Some(n) = s["maxItems"].as_u64()
            && (a.len() as u64) > n
        {
            return Err(format!("{path}: {} > {n} items", a.len()));
        }
        for (i, x) in a.iter().enumerate() {
            validate(x, &s["items"], &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

#[test]
fn the_validator_rejects_what_it_should() {
    let s: Value = serde_json::json!({"type": "object", "properties": {
        "a": {"type": "integer"}, "b": {"type": "array", "items": {"type": "number"}, "maxItems": 2},
        "c": {"type": "string", "enum": ["x"]}}, "required": ["a"], "additionalProperties": false});
    assert!(validate(&serde_json::json!({"a": 1, "b": [1.5], "c": "x"}), &s, "").is_ok());
    for bad in [
        serde_json::json!({"b": [1.0]}),
        serde_json::json!({"a": 1.5}),
        serde_json::json!({"a": 1, "b": [1, 2, 3]}),
        serde_json::json!({"a": 1, "c": "y"}),
        serde_json::json!({"a": 1, "d": 0}),
        serde_json::json!({"a": 1, "b": ["s"]}),
    ] {
        assert!(validate(&bad, &s, "").is_err(), "{bad}");
    }
}

#[test]
fn every_payload_validates_against_its_schema() {
    let (_, bytes) = shared();
    let mut schemas: BTreeMap<u16, Value> = BTreeMap::new();
    let mut n = 0;
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let schema = schemas.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            serde_json::from_slice(&s.data).unwrap()
        });
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        if let Err(e) = validate(&v, schema, &m.channel.topic) {
            panic!("message {} on {}: {e}", m.sequence, m.channel.topic);
        }
        n += 1;
    }
    assert!(n > 0);
}

fn close(a: &Value, b: f64) -> bool {
    let a = a.as_f64().unwrap();
    (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
}

#[test]
fn payloads_carry_the_recorded_values() {
    let (r, bytes) = shared();
    let msgs = messages(bytes);
    let states = msgs.iter().filter(|m| m.0 == "/plant/state");
    for (m, rec) in states.zip(&r.recorder.ticks) {
        let v = &m.3;
        let p = &rec.plant;
        assert!(close(&v["err_x_m"], p.tip_task[0]));
        assert!(close(&v["err_y_m"], p.tip_task[1]));
        assert!(close(&v["dist_z_m"], p.tip_task[2]));
        assert!(close(&v["depth_m"], p.depth_m));
        assert!(close(&v["peg_height_m"], p.peg_height_m));
        assert!(close(&v["wrench"]["fz_n"], p.wrench_task[2]));
        assert!(close(&v["rcc"]["forces_n"][2], p.rcc_forces[2]));
        assert!(close(&v["cpu"]["duty"][0], rec.cmd.cpu[0]));
        assert_eq!(v["contact"], p.contact.label());
        assert_eq!(v["rcc"]["state"], format!("{:?}", rec.rcc.state));
        assert_eq!(v["cpu"]["cmd_arrived"], rec.arrived[1]);
        // The CSV's time column (end of the tick).
        assert!(close(
            &v["time_s"],
            f64::from(rec.tick + 1) * f64::from(r.period_us) * 1e-6
        ));
    }
    // Raw frames: identifier and payload bytes as on the bus, in canonical order.
    let frames = msgs.iter().filter(|m| m.0 == "/can/frames");
    for (m, f) in frames.zip(r.recorder.canonical_frames()) {
        assert_eq!(m.3["id"], f.frame.id());
        let hex = m.3["data"].as_str().unwrap();
        let data: Vec<u8> = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
            .collect();
        assert_eq!(data, f.frame.data());
        assert_eq!(m.3["len"], f.frame.data().len());
    }
    // Decoded telemetry: the agent's own numbers (f32, printed as their shortest decimal).
    let tel: Vec<protocol::Telemetry> = r
        .recorder
        .canonical_frames()
        .iter()
        .filter_map(|f| match protocol::Message::decode(&f.frame) {
            Ok(protocol::Message::Telemetry(protocol::Node::Rcc, t)) => Some(t),
            _ => None,
        })
        .collect();
    let got: Vec<_> = msgs
        .iter()
        .filter(|m| m.0 == "/can/telemetry_rcc")
        .collect();
    assert_eq!(got.len(), tel.len());
    assert!(!tel.is_empty());
    for (m, t) in got.iter().zip(&tel) {
        assert_eq!(m.3["tick"], t.header.tick);
        for i in 0..3 {
            assert_eq!(m.3["effort_n"][i].as_f64().unwrap() as f32, t.effort[i]);
            assert_eq!(m.3["error"][i].as_f64().unwrap() as f32, t.error[i]);
        }
    }
}

#[test]
fn same_scenario_gives_a_byte_identical_file() {
    let (_, a) = shared();
    let b = mcap_bytes(&short_run());
    assert_eq!(a.len(), b.len());
    assert!(a == &b, "the two files differ");
}

#[test]
fn write_all_writes_the_mcap_and_lists_it() {
    let (r, bytes) = shared();
    let dir = std::env::temp_dir().join(format!("host-plant-mcap-{}", std::process::id()));
    let files = outputs::write_all(&dir, r, "can0", &outputs::OutputOptions { scene: false })
        .expect("outputs");
    assert!(files.iter().any(|f| f == "trajectory.mcap"), "{files:?}");
    let on_disk = std::fs::read(dir.join("trajectory.mcap")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        on_disk == *bytes,
        "the file differs from the in-memory write"
    );
}

#[test]
fn an_unwritable_path_is_an_error_not_a_panic() {
    let (r, _) = shared();
    let path = std::env::temp_dir()
        .join(format!("host-plant-mcap-missing-{}", std::process::id()))
        .join("no-such-dir")
        .join("trajectory.mcap");
    let err = mcap_out::write_file(&path, r, false).unwrap_err();
    assert!(matches!(err, mcap_out::McapOutError::Io(_)), "{err}");
}
