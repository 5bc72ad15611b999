//! The run as an MCAP file (`trajectory.mcap`) for Foxglove and the other MCAP tools: every
//! recorded tick, every bus frame and the phase timeline, as JSON messages with `jsonschema`
//! schemas, so every field can be plotted without a custom decoder.
//!
//! Channels:
//! - `/plant/state`: one message per recorded tick, the quantities of `trajectory.csv` (and
//!   the agents' latest telemetry), at the end of the tick: log time (tick + 1) × period, the
//!   CSV's `time_s`.
//! - `/can/frames`: every frame of `bus.log`, raw (tick, identifier, name, DLC, hex payload), at
//!   the same timestamps as `bus.log` (frames of a tick back to back from the tick's start).
//! - `/can/<message>` (e.g. `/can/telemetry_rcc`): each frame that decodes, decoded, one channel
//!   per identifier, at its frame's time: the per-message signals, in SI units.
//! - `/cell/phase`: the cell's phase transitions (the timeline), at the end of their tick.
//!
//! Times are simulated (tick × period), never the wall clock, and the writer runs single-threaded
//! with fixed options, so the same scenario gives a byte-identical file.

use crate::lockstep::RunResult;
use crate::recorder::{LoggedFrame, TickRecord};
use crate::timeline::{CellPhase, Timeline};
use hal_sim::buslen::{BitRates, fd_frame_time_ns};
use host_plant::{ContactState, DriveCommands};
use mcap::records::{MessageHeader, Metadata};
use protocol::{
    ActivationKind, AgentState, Command, FaultReason, Message, MessageId, Node, Phase,
    frame::FD_LENGTHS,
};
use serde::Serialize;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

/// What can go wrong writing the file.
#[derive(Debug, thiserror::Error)]
pub enum McapOutError {
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Topic of the per-tick plant state.
pub const PLANT_TOPIC: &str = "/plant/state";
/// Topic of the raw bus frames.
pub const FRAMES_TOPIC: &str = "/can/frames";
/// Topic of the phase timeline.
pub const PHASE_TOPIC: &str = "/cell/phase";

/// The JSON-encoded topic of the decoded messages of `id`, e.g. `/can/telemetry_rcc`.
pub fn message_topic(id: MessageId) -> String {
    format!("/can/{}", snake(&format!("{id:?}")))
}

fn snake(camel: &str) -> String {
    let mut s = String::with_capacity(camel.len() + 4);
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
        } else {
            s.push(c);
        }
    }
    s
}

/// Writes the run to `w` (an MCAP file) and returns `w`.
pub fn write<W: Write + Seek>(w: W, r: &RunResult) -> Result<W, McapOutError> {
    let frames = r.recorder.canonical_frames();
    write_parts(
        w,
        &r.recorder.ticks,
        &frames,
        &r.timeline,
        r.period_us,
        &run_metadata(r),
    )
}

/// Writes the run to the file `path` (created or truncated).
pub fn write_file(path: &Path, r: &RunResult) -> Result<(), McapOutError> {
    let file = std::fs::File::create(path)?;
    let buffered = write(std::io::BufWriter::new(file), r)?;
    buffered.into_inner().map_err(|e| e.into_error())?;
    Ok(())
}

/// The run's summary as MCAP metadata (Foxglove shows it beside the plots).
fn run_metadata(r: &RunResult) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("verdict".to_owned(), r.verdict.label().to_owned());
    m.insert("verdict_detail".to_owned(), r.verdict.to_string());
    m.insert("period_us".to_owned(), r.period_us.to_string());
    m.insert("ticks".to_owned(), r.ticks_run.to_string());
    m.insert("digest".to_owned(), format!("{:016x}", r.digest));
    m.insert(
        "phase_transitions_dropped".to_owned(),
        r.timeline.dropped.to_string(),
    );
    m
}

/// What is written when, in log-time order.
#[derive(Clone, Copy)]
enum Item {
    /// Index into the tick records.
    State(usize),
    /// Index into the timeline entries.
    Phase(usize),
    /// Index into the frames (and their times).
    Frame(usize),
}

/// Writes tick records, frames (in canonical order) and the timeline. Public so the format can be
/// tested on recorded parts without a whole run.
pub fn write_parts<W: Write + Seek>(
    w: W,
    ticks: &[TickRecord],
    frames: &[LoggedFrame],
    timeline: &Timeline,
    period_us: u32,
    metadata: &BTreeMap<String, String>,
) -> Result<W, McapOutError> {
    let period_ns = u64::from(period_us) * 1000;
    // zstd single-threaded: the output must not depend on the machine's core count.
    let mut out = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .create(w)?;

    let encoding = "jsonschema";
    let plant_schema = out.add_schema(
        "cell.PlantState",
        encoding,
        &serde_json::to_vec(&plant_state_schema())?,
    )?;
    let frame_schema = out.add_schema(
        "cell.CanFrame",
        encoding,
        &serde_json::to_vec(&frame_schema())?,
    )?;
    let phase_schema = out.add_schema(
        "cell.Phase",
        encoding,
        &serde_json::to_vec(&phase_schema())?,
    )?;
    let no_meta = BTreeMap::new();
    let plant_ch = out.add_channel(plant_schema, PLANT_TOPIC, "json", &no_meta)?;
    let frame_ch = out.add_channel(frame_schema, FRAMES_TOPIC, "json", &no_meta)?;
    let phase_ch = out.add_channel(phase_schema, PHASE_TOPIC, "json", &no_meta)?;
    // One channel per identifier; the two machines' variants of a message share its schema.
    let mut schema_ids: BTreeMap<&'static str, u16> = BTreeMap::new();
    let mut msg_ch: BTreeMap<u16, u16> = BTreeMap::new();
    for id in MessageId::ALL {
        let (name, schema) = message_schema(id);
        let sid = match schema_ids.get(name) {
            Some(s) => *s,
            None => {
                let s = out.add_schema(name, encoding, &serde_json::to_vec(&schema)?)?;
                schema_ids.insert(name, s);
                s
            }
        };
        let mut meta = BTreeMap::new();
        meta.insert("can_id".to_owned(), format!("0x{:03X}", id.raw()));
        let ch = out.add_channel(sid, &message_topic(id), "json", &meta)?;
        msg_ch.insert(id.raw(), ch);
    }
    out.write_metadata(&Metadata {
        name: "cell.run".to_owned(),
        metadata: metadata.clone(),
    })?;

    let frame_times = frame_times_ns(frames, period_ns);
    // Log-time order; at equal times a tick's end (state, phase) before the next tick's frames,
    // which carry it.
    let end_of = |tick: u32| (u64::from(tick) + 1) * period_ns;
    let mut order: Vec<(u64, u8, Item)> =
        Vec::with_capacity(ticks.len() + frames.len() + timeline.entries.len());
    order.extend(
        ticks
            .iter()
            .enumerate()
            .map(|(i, t)| (end_of(t.tick), 0, Item::State(i))),
    );
    order.extend(
        timeline
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| (end_of(e.0), 1, Item::Phase(i))),
    );
    order.extend(
        frame_times
            .iter()
            .enumerate()
            .map(|(i, t)| (*t, 2, Item::Frame(i))),
    );
    order.sort_by_key(|o| (o.0, o.1));

    let mut seq: BTreeMap<u16, u32> = BTreeMap::new();
    let mut buf = Vec::with_capacity(1024);
    let mut put = |out: &mut mcap::Writer<W>, channel_id: u16, time: u64, data: &[u8]| {
        let s = seq.entry(channel_id).or_insert(0);
        *s = s.wrapping_add(1);
        out.write_to_known_channel(
            &MessageHeader {
                channel_id,
                sequence: *s,
                log_time: time,
                publish_time: time,
            },
            data,
        )
    };
    for (time, _, item) in order {
        buf.clear();
        match item {
            Item::State(i) => {
                serde_json::to_writer(&mut buf, &PlantStateMsg::new(&ticks[i], period_ns))?;
                put(&mut out, plant_ch, time, &buf)?;
            }
            Item::Phase(i) => {
                let (tick, phase) = timeline.entries[i];
                let first = timeline.first_tick(phase) == Some(tick);
                serde_json::to_writer(
                    &mut buf,
                    &PhaseMsg {
                        tick,
                        time_s: time as f64 * 1e-9,
                        phase: phase.label(),
                        index: phase_index(phase),
                        first_entry: first,
                    },
                )?;
                put(&mut out, phase_ch, time, &buf)?;
            }
            Item::Frame(i) => {
                let f = &frames[i];
                let decoded = Message::decode(&f.frame).ok();
                serde_json::to_writer(&mut buf, &FrameMsg::new(f, decoded.is_some()))?;
                put(&mut out, frame_ch, time, &buf)?;
                if let Some(m) = decoded
                    && let Some(ch) = msg_ch.get(&f.frame.id()).copied()
                {
                    buf.clear();
                    write_message(&mut buf, &m)?;
                    put(&mut out, ch, time, &buf)?;
                }
            }
        }
    }
    out.finish()?;
    Ok(out.into_inner())
}

/// The frames' timestamps, as `bus.log` lays them out: each tick's frames back to back from the
/// tick's start, each taking its worst-case bus time.
pub fn frame_times_ns(frames: &[LoggedFrame], period_ns: u64) -> Vec<u64> {
    let mut out = Vec::with_capacity(frames.len());
    let mut tick = None;
    let mut t_ns = 0u64;
    for f in frames {
        if tick != Some(f.tick) {
            tick = Some(f.tick);
            t_ns = u64::from(f.tick) * period_ns;
        }
        out.push(t_ns);
        t_ns += fd_frame_time_ns(f.frame.data().len(), true, BitRates::CELL);
    }
    out
}

fn phase_index(p: CellPhase) -> u8 {
    p as u8
}

/// The CAN FD data length code of a payload length (valid FD lengths only; others get the code
/// of the next longer length, which is what the frame is padded to).
fn dlc(len: usize) -> u8 {
    FD_LENGTHS.iter().position(|&l| l >= len).unwrap_or(15) as u8
}

// ---- payloads --------------------------------------------------------------------------------

#[derive(Serialize)]
struct Wrench {
    fx_n: f64,
    fy_n: f64,
    fz_n: f64,
    mx_nm: f64,
    my_nm: f64,
    mz_nm: f64,
}

#[derive(Serialize)]
struct MachineState {
    /// Actuator thrusts from the plant \[N\].
    forces_n: [f64; 3],
    /// Drive commands applied this tick (fraction of peak current).
    duty: [f64; 3],
    enable: bool,
    cmd_arrived: bool,
    state: AgentState,
    phase: Phase,
    fault: FaultReason,
    /// The agent's latest telemetry.
    activation: f32,
    telemetry_error: [f32; 3],
    telemetry_effort_n: [f32; 3],
}

#[derive(Serialize)]
struct PlantStateMsg {
    tick: u32,
    time_s: f64,
    err_x_m: f64,
    err_y_m: f64,
    dist_z_m: f64,
    tilt_rad: f64,
    depth_m: f64,
    peg_height_m: f64,
    contact: &'static str,
    penetration_m: f64,
    contact_force_n: f64,
    wrench: Wrench,
    rcc: MachineState,
    cpu: MachineState,
}

impl PlantStateMsg {
    fn new(t: &TickRecord, period_ns: u64) -> Self {
        let p = &t.plant;
        let w = p.wrench_task;
        let DriveCommands {
            rcc,
            rcc_enable,
            cpu,
            cpu_enable,
        } = t.cmd;
        PlantStateMsg {
            tick: t.tick,
            time_s: ((u64::from(t.tick) + 1) * period_ns) as f64 * 1e-9,
            err_x_m: p.tip_task[0],
            err_y_m: p.tip_task[1],
            dist_z_m: p.tip_task[2],
            tilt_rad: p.tilt_rad,
            depth_m: p.depth_m,
            peg_height_m: p.peg_height_m,
            contact: p.contact.label(),
            penetration_m: p.penetration_m,
            contact_force_n: p.contact_force_n(),
            wrench: Wrench {
                fx_n: w[0],
                fy_n: w[1],
                fz_n: w[2],
                mx_nm: w[3],
                my_nm: w[4],
                mz_nm: w[5],
            },
            rcc: MachineState {
                forces_n: p.rcc_forces,
                duty: rcc,
                enable: rcc_enable,
                cmd_arrived: t.arrived[0],
                state: t.rcc.state,
                phase: t.rcc.phase,
                fault: t.rcc.fault,
                activation: t.rcc_tel.activation,
                telemetry_error: t.rcc_tel.error,
                telemetry_effort_n: t.rcc_tel.effort,
            },
            cpu: MachineState {
                forces_n: p.cpu_forces,
                duty: cpu,
                enable: cpu_enable,
                cmd_arrived: t.arrived[1],
                state: t.cpu.state,
                phase: t.cpu.phase,
                fault: t.cpu.fault,
                activation: t.cpu_tel.activation,
                telemetry_error: t.cpu_tel.error,
                telemetry_effort_n: t.cpu_tel.effort,
            },
        }
    }
}

#[derive(Serialize)]
struct PhaseMsg {
    tick: u32,
    time_s: f64,
    phase: &'static str,
    index: u8,
    first_entry: bool,
}

#[derive(Serialize)]
struct FrameMsg {
    tick: u32,
    id: u16,
    name: String,
    dlc: u8,
    len: usize,
    data: String,
    decoded: bool,
}

impl FrameMsg {
    fn new(f: &LoggedFrame, decoded: bool) -> Self {
        let data = f.frame.data();
        let mut hex = String::with_capacity(2 * data.len());
        for b in data {
            use std::fmt::Write as _;
            let _ = write!(hex, "{b:02X}");
        }
        let id = f.frame.id();
        FrameMsg {
            tick: f.tick,
            id,
            name: MessageId::from_raw(id)
                .map_or_else(|| "unknown".to_owned(), |m| format!("{m:?}")),
            dlc: dlc(data.len()),
            len: data.len(),
            data: hex,
            decoded,
        }
    }
}

/// A decoded message's JSON: the header's tick and alive counter, then its fields (typed, so
/// f32 values print as their shortest decimal, not widened to f64 digits).
fn write_message(buf: &mut Vec<u8>, m: &Message) -> Result<(), serde_json::Error> {
    #[derive(Serialize)]
    struct With<T: Serialize> {
        tick: u32,
        alive: u8,
        #[serde(flatten)]
        body: T,
    }
    #[derive(Serialize)]
    struct EStop {
        source: Node,
        reason: FaultReason,
    }
    #[derive(Serialize)]
    struct Cmd {
        command: Command,
    }
    #[derive(Serialize)]
    struct Params {
        switch_distance_m: f32,
        blend_width_m: f32,
        insertion_force_n: f32,
        insertion_depth_m: f32,
        activation: ActivationKind,
        watchdog_ms: u8,
    }
    #[derive(Serialize)]
    struct Sensor {
        counts: [i32; 3],
        drive_fault: bool,
    }
    #[derive(Serialize)]
    struct Actuator {
        duty: [f32; 3],
        enable: bool,
        /// frames the agent sent in the tick before this one (it closes the tick)
        frames: u8,
    }
    #[derive(Serialize)]
    struct Hole {
        mouth_m: [f32; 3],
        axis: [f32; 3],
        state: AgentState,
        aligned: bool,
    }
    #[derive(Serialize)]
    struct Peg {
        tip_m: [f32; 3],
        distance_z_m: f32,
        state: AgentState,
        phase: Phase,
    }
    #[derive(Serialize)]
    struct Status {
        state: AgentState,
        phase: Phase,
        fault: FaultReason,
        missed_frames: u16,
        stale_frames: u16,
        rejected_frames: u16,
    }
    #[derive(Serialize)]
    struct Beat {
        state: AgentState,
    }
    #[derive(Serialize)]
    struct Tel {
        error: [f32; 3],
        effort_n: [f32; 3],
        activation: f32,
    }
    fn put<T: Serialize>(
        buf: &mut Vec<u8>,
        h: protocol::Header,
        body: T,
    ) -> Result<(), serde_json::Error> {
        serde_json::to_writer(
            buf,
            &With {
                tick: h.tick,
                alive: h.alive,
                body,
            },
        )
    }
    let h = m.header();
    match *m {
        Message::EmergencyStop(e) => put(
            buf,
            h,
            EStop {
                source: e.source,
                reason: e.reason,
            },
        ),
        Message::SupervisorCommand(c) => put(buf, h, Cmd { command: c.command }),
        Message::ScenarioParams(p) => put(
            buf,
            h,
            Params {
                switch_distance_m: p.switch_distance_m,
                blend_width_m: p.blend_width_m,
                insertion_force_n: p.insertion_force_n,
                insertion_depth_m: p.insertion_depth_m,
                activation: p.activation,
                watchdog_ms: p.watchdog_ms,
            },
        ),
        Message::Sensor(_, s) => put(
            buf,
            h,
            Sensor {
                counts: s.counts,
                drive_fault: s.drive_fault,
            },
        ),
        Message::Actuator(_, a) => put(
            buf,
            h,
            Actuator {
                duty: a.duty,
                enable: a.enable,
                frames: a.frames,
            },
        ),
        Message::HolePose(p) => put(
            buf,
            h,
            Hole {
                mouth_m: p.mouth,
                axis: p.axis,
                state: p.state,
                aligned: p.aligned,
            },
        ),
        Message::PegState(p) => put(
            buf,
            h,
            Peg {
                tip_m: p.tip,
                distance_z_m: p.distance_z,
                state: p.state,
                phase: p.phase,
            },
        ),
        Message::Status(_, s) => put(
            buf,
            h,
            Status {
                state: s.state,
                phase: s.phase,
                fault: s.fault,
                missed_frames: s.missed_frames,
                stale_frames: s.stale_frames,
                rejected_frames: s.rejected_frames,
            },
        ),
        Message::Heartbeat(_, b) => put(buf, h, Beat { state: b.state }),
        Message::Telemetry(_, t) => put(
            buf,
            h,
            Tel {
                error: t.error,
                effort_n: t.effort,
                activation: t.activation,
            },
        ),
    }
}

// ---- schemas ---------------------------------------------------------------------------------

fn int() -> Value {
    json!({"type": "integer"})
}
fn num() -> Value {
    json!({"type": "number"})
}
fn boolean() -> Value {
    json!({"type": "boolean"})
}
fn string() -> Value {
    json!({"type": "string"})
}
fn vec3(item: Value) -> Value {
    json!({"type": "array", "items": item, "minItems": 3, "maxItems": 3})
}
/// A wire enum, as its variant names.
fn variants<T: Serialize>(all: &[T]) -> Value {
    let names: Vec<Value> = all
        .iter()
        .filter_map(|v| serde_json::to_value(v).ok())
        .collect();
    json!({"type": "string", "enum": names})
}
/// An object with exactly these properties, all required.
fn object(title: &str, fields: &[(&str, Value)]) -> Value {
    let props: serde_json::Map<String, Value> = fields
        .iter()
        .map(|(k, v)| ((*k).to_owned(), v.clone()))
        .collect();
    let req: Vec<&str> = fields.iter().map(|f| f.0).collect();
    json!({"title": title, "type": "object", "properties": props, "required": req,
           "additionalProperties": false})
}

fn plant_state_schema() -> Value {
    let machine = |title: &str| {
        object(
            title,
            &[
                ("forces_n", vec3(num())),
                ("duty", vec3(num())),
                ("enable", boolean()),
                ("cmd_arrived", boolean()),
                ("state", variants(AgentState::ALL)),
                ("phase", variants(Phase::ALL)),
                ("fault", variants(FaultReason::ALL)),
                ("activation", num()),
                ("telemetry_error", vec3(num())),
                ("telemetry_effort_n", vec3(num())),
            ],
        )
    };
    let contacts: Vec<&str> = ContactState::ALL.iter().map(|c| c.label()).collect();
    let mut s = object(
        "cell.PlantState",
        &[
            ("tick", int()),
            ("time_s", num()),
            ("err_x_m", num()),
            ("err_y_m", num()),
            ("dist_z_m", num()),
            ("tilt_rad", num()),
            ("depth_m", num()),
            ("peg_height_m", num()),
            ("contact", json!({"type": "string", "enum": contacts})),
            ("penetration_m", num()),
            ("contact_force_n", num()),
            (
                "wrench",
                object(
                    "cell.Wrench",
                    &[
                        ("fx_n", num()),
                        ("fy_n", num()),
                        ("fz_n", num()),
                        ("mx_nm", num()),
                        ("my_nm", num()),
                        ("mz_nm", num()),
                    ],
                ),
            ),
            ("rcc", machine("cell.Rcc")),
            ("cpu", machine("cell.Cpu")),
        ],
    );
    s["description"] = json!(
        "Plant state at the end of a tick (task frame at the hole mouth; SI units). \
         Non-finite values (a diverged plant's last tick) are null."
    );
    s
}

fn frame_schema() -> Value {
    object(
        "cell.CanFrame",
        &[
            ("tick", int()),
            ("id", int()),
            ("name", string()),
            ("dlc", int()),
            ("len", int()),
            ("data", string()),
            ("decoded", boolean()),
        ],
    )
}

fn phase_schema() -> Value {
    object(
        "cell.Phase",
        &[
            ("tick", int()),
            ("time_s", num()),
            ("phase", string()),
            ("index", int()),
            ("first_entry", boolean()),
        ],
    )
}

/// The schema name and schema of the decoded messages of `id`.
fn message_schema(id: MessageId) -> (&'static str, Value) {
    use MessageId as I;
    let (name, fields): (&'static str, Vec<(&str, Value)>) = match id {
        I::EmergencyStop => (
            "cell.EmergencyStop",
            vec![
                ("source", variants(Node::ALL)),
                ("reason", variants(FaultReason::ALL)),
            ],
        ),
        I::SupervisorCommand => (
            "cell.SupervisorCommand",
            vec![("command", variants(Command::ALL))],
        ),
        I::ScenarioParams => (
            "cell.ScenarioParams",
            vec![
                ("switch_distance_m", num()),
                ("blend_width_m", num()),
                ("insertion_force_n", num()),
                ("insertion_depth_m", num()),
                ("activation", variants(ActivationKind::ALL)),
                ("watchdog_ms", int()),
            ],
        ),
        I::SensorRcc | I::SensorCpu => (
            "cell.SensorReadings",
            vec![("counts", vec3(int())), ("drive_fault", boolean())],
        ),
        I::ActuatorRcc | I::ActuatorCpu => (
            "cell.ActuatorCommand",
            vec![
                ("duty", vec3(num())),
                ("enable", boolean()),
                ("frames", int()),
            ],
        ),
        I::HolePose => (
            "cell.HolePose",
            vec![
                ("mouth_m", vec3(num())),
                ("axis", vec3(num())),
                ("state", variants(AgentState::ALL)),
                ("aligned", boolean()),
            ],
        ),
        I::PegState => (
            "cell.PegState",
            vec![
                ("tip_m", vec3(num())),
                ("distance_z_m", num()),
                ("state", variants(AgentState::ALL)),
                ("phase", variants(Phase::ALL)),
            ],
        ),
        I::StatusRcc | I::StatusCpu => (
            "cell.AgentStatus",
            vec![
                ("state", variants(AgentState::ALL)),
                ("phase", variants(Phase::ALL)),
                ("fault", variants(FaultReason::ALL)),
                ("missed_frames", int()),
                ("stale_frames", int()),
                ("rejected_frames", int()),
            ],
        ),
        I::HeartbeatPlant | I::HeartbeatRcc | I::HeartbeatCpu => {
            ("cell.Heartbeat", vec![("state", variants(AgentState::ALL))])
        }
        I::TelemetryRcc | I::TelemetryCpu => (
            "cell.Telemetry",
            vec![
                ("error", vec3(num())),
                ("effort_n", vec3(num())),
                ("activation", num()),
            ],
        ),
    };
    let mut all = vec![("tick", int()), ("alive", int())];
    all.extend(fields);
    (name, object(name, &all))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_are_snake_case_under_can() {
        assert_eq!(message_topic(MessageId::TelemetryRcc), "/can/telemetry_rcc");
        assert_eq!(message_topic(MessageId::HolePose), "/can/hole_pose");
        assert_eq!(
            message_topic(MessageId::HeartbeatPlant),
            "/can/heartbeat_plant"
        );
    }

    fn read_back(bytes: &[u8]) -> Vec<(String, Value)> {
        mcap::MessageStream::new(bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (
                    m.channel.topic.clone(),
                    serde_json::from_slice(&m.data).unwrap(),
                )
            })
            .collect()
    }

    #[test]
    fn a_diverged_tick_and_an_undecodable_frame_are_written_not_refused() {
        use crate::plant_model::PlantSample;
        use crate::recorder::TelemetryView;
        use crate::timeline::AgentView;
        let rec = TickRecord {
            tick: 3,
            plant: PlantSample {
                depth_m: f64::NAN,
                tilt_rad: f64::INFINITY,
                ..PlantSample::default()
            },
            cmd: DriveCommands::default(),
            arrived: [true, true],
            rcc: AgentView::default(),
            cpu: AgentView::default(),
            rcc_tel: TelemetryView::default(),
            cpu_tel: TelemetryView::default(),
        };
        // 0x7FF is not in the ID plan.
        let junk = LoggedFrame {
            tick: 3,
            seq: 1,
            frame: protocol::Frame::new(0x7FF, &[0xAB; 12]).unwrap(),
        };
        let bytes = write_parts(
            std::io::Cursor::new(Vec::new()),
            &[rec],
            &[junk],
            &Timeline::default(),
            1000,
            &BTreeMap::new(),
        )
        .unwrap()
        .into_inner();
        let msgs = read_back(&bytes);
        assert_eq!(msgs.len(), 2, "{msgs:?}");
        let state = &msgs.iter().find(|m| m.0 == PLANT_TOPIC).unwrap().1;
        // JSON has no NaN/inf: null, the rest of the message intact.
        assert!(state["depth_m"].is_null() && state["tilt_rad"].is_null());
        assert_eq!(state["tick"], 3);
        let frame = &msgs.iter().find(|m| m.0 == FRAMES_TOPIC).unwrap().1;
        assert_eq!(frame["name"], "unknown");
        assert_eq!(frame["decoded"], false);
        assert_eq!(frame["dlc"], 9);
        assert_eq!(frame["data"], "AB".repeat(12));
    }

    #[test]
    fn dlc_codes_follow_iso_11898_fd() {
        // ISO 11898-1 FD: codes 0..8 are the length, then 12, 16, 20, 24, 32, 48, 64.
        let want = [
            (0, 0),
            (8, 8),
            (12, 9),
            (16, 10),
            (20, 11),
            (24, 12),
            (32, 13),
            (48, 14),
            (64, 15),
        ];
        for (len, code) in want {
            assert_eq!(dlc(len), code, "len {len}");
        }
    }
}
