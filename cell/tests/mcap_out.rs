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

/// Into the first contacts of the reference assembly (chamfer crossing at ≈ 2740 ticks).
const TICKS: u32 = 3000;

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

#[test]
fn every_payload_validates_against_its_schema() {
    let (_, bytes) = shared();
    let mut validators: BTreeMap<u16, jsonschema::Validator> = BTreeMap::new();
    let mut n = 0;
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let v = validators.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            jsonschema::validator_for(&serde_json::from_slice(&s.data).unwrap()).unwrap()
        });
        let payload: Value = serde_json::from_slice(&m.data).unwrap();
        if let Err(e) = v.validate(&payload) {
            panic!("message {} on {}: {e}", m.sequence, m.channel.topic);
        }
        n += 1;
    }
    assert!(n > 0);
}

/// The schemas name every field and every enum value: a payload with a field too many, one
/// missing, a state that is no variant or a fraction for a count does not validate.
#[test]
fn the_schemas_reject_what_the_payloads_never_are() {
    let (_, bytes) = shared();
    let m = mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .find(|m| m.channel.topic == "/can/status_rcc")
        .expect("a status frame");
    let s = m.channel.schema.as_ref().unwrap();
    let v = jsonschema::validator_for(&serde_json::from_slice(&s.data).unwrap()).unwrap();
    let good: Value = serde_json::from_slice(&m.data).unwrap();
    assert!(v.is_valid(&good));
    let mut extra = good.clone();
    extra["extra"] = Value::from(1);
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("fault");
    let mut unknown = good.clone();
    unknown["state"] = Value::from("Flying");
    let mut fraction = good;
    fraction["missed_frames"] = Value::from(1.5);
    for bad in [extra, missing, unknown, fraction] {
        assert!(!v.is_valid(&bad), "{bad}");
    }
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

/// The decoded channels' JSON is generated from the protocol's layout table; field by field it
/// is what the decoder gives for the same frame.
#[test]
fn decoded_payloads_are_the_decoders_values() {
    use protocol::{Message, MessageId};
    let (r, bytes) = shared();
    let msgs = messages(bytes);
    let mut next: BTreeMap<String, usize> = BTreeMap::new();
    let mut kinds = std::collections::HashSet::new();
    let f32s = |v: &Value| -> Vec<f32> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect()
    };
    let f = |v: &Value| v.as_f64().unwrap() as f32;
    let name = |v: &dyn std::fmt::Debug| format!("{v:?}");
    for frame in r.recorder.canonical_frames() {
        let Ok(m) = Message::decode(&frame.frame) else {
            continue;
        };
        let topic = mcap_out::message_topic(MessageId::from_raw(frame.frame.id()).unwrap());
        let i = next.entry(topic.clone()).or_default();
        let v = &msgs
            .iter()
            .filter(|x| x.0 == topic)
            .nth(*i)
            .expect("one JSON message per decoded frame")
            .3;
        *i += 1;
        assert_eq!(v["tick"], m.header().tick);
        assert_eq!(v["alive"], m.header().alive);
        kinds.insert(std::mem::discriminant(&m));
        match m {
            Message::EmergencyStop(e) => {
                assert_eq!(v["source"], name(&e.source));
                assert_eq!(v["reason"], name(&e.reason));
            }
            Message::SupervisorCommand(c) => assert_eq!(v["command"], name(&c.command)),
            Message::ScenarioParams(p) => {
                assert_eq!(f(&v["switch_distance_m"]), p.switch_distance_m);
                assert_eq!(f(&v["blend_width_m"]), p.blend_width_m);
                assert_eq!(f(&v["insertion_force_n"]), p.insertion_force_n);
                assert_eq!(f(&v["insertion_depth_m"]), p.insertion_depth_m);
                assert_eq!(v["activation"], name(&p.activation));
                assert_eq!(v["watchdog_ms"], p.watchdog_ms);
            }
            Message::Sensor(_, s) => {
                assert_eq!(v["counts"], serde_json::json!(s.counts));
                assert_eq!(v["drive_fault"], s.drive_fault);
            }
            Message::Actuator(_, a) => {
                assert_eq!(f32s(&v["duty"]), a.duty);
                assert_eq!(v["enable"], a.enable);
                assert_eq!(v["frames"], a.frames);
            }
            Message::HolePose(h) => {
                assert_eq!(f32s(&v["mouth_m"]), h.mouth);
                assert_eq!(f32s(&v["axis"]), h.axis);
                assert_eq!(v["state"], name(&h.state));
                assert_eq!(v["aligned"], h.aligned);
            }
            Message::PegState(p) => {
                assert_eq!(f32s(&v["turn_rad_per_s"]), p.turn);
                assert_eq!(f(&v["distance_z_m"]), p.distance_z);
                assert_eq!(v["state"], name(&p.state));
                assert_eq!(v["phase"], name(&p.phase));
            }
            Message::Status(_, s) => {
                assert_eq!(v["state"], name(&s.state));
                assert_eq!(v["phase"], name(&s.phase));
                assert_eq!(v["fault"], name(&s.fault));
                assert_eq!(v["missed_frames"], s.missed_frames);
                assert_eq!(v["stale_frames"], s.stale_frames);
                assert_eq!(v["rejected_frames"], s.rejected_frames);
            }
            Message::Heartbeat(_, h) => assert_eq!(v["state"], name(&h.state)),
            Message::Telemetry(_, t) => {
                assert_eq!(f32s(&v["error"]), t.error);
                assert_eq!(f32s(&v["effort_n"]), t.effort);
                assert_eq!(f(&v["activation"]), t.activation);
            }
        }
    }
    // every kind of message but the emergency stop occurs in a normal run
    assert!(kinds.len() >= 9, "{} kinds", kinds.len());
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
