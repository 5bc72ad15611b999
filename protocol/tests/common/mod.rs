//! Shared by the protocol tests: proptest strategies for every message, one fixed sample per
//! identifier, and a hand-written map from decoded messages to DBC signal values (independent of
//! the crate's layout table, so the DBC test compares two sources).
#![allow(dead_code)]

use proptest::prelude::*;
use proptest::sample::select;
use protocol::*;

pub fn finite_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => Just(f32::MAX),
        1 => Just(f32::MIN),
        1 => Just(f32::MIN_POSITIVE),
        1 => Just(1.0e-45f32), // smallest subnormal
        10 => any::<f32>().prop_filter("finite", |x| x.is_finite()),
        10 => -1.0e3f32..1.0e3f32,
    ]
}

pub fn duty() -> impl Strategy<Value = f32> {
    prop_oneof![Just(-1.0f32), Just(1.0f32), Just(0.0f32), -1.0f32..=1.0f32]
}

pub fn unit() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(1.0f32), 0.0f32..=1.0f32]
}

pub fn f32x3() -> impl Strategy<Value = [f32; 3]> {
    [finite_f32(), finite_f32(), finite_f32()]
}

pub fn header() -> impl Strategy<Value = Header> {
    (any::<u32>(), any::<u8>()).prop_map(|(tick, alive)| Header { alive, tick })
}

pub fn state() -> impl Strategy<Value = AgentState> {
    select(AgentState::ALL)
}

pub fn phase() -> impl Strategy<Value = Phase> {
    select(Phase::ALL)
}

pub fn fault() -> impl Strategy<Value = FaultReason> {
    select(FaultReason::ALL)
}

pub fn agent() -> impl Strategy<Value = Node> {
    prop_oneof![Just(Node::Rcc), Just(Node::Cpu)]
}

/// Every message the bus carries (every identifier, every valid field value). Each arm is boxed:
/// the unboxed strategy type is deep enough to overflow a test thread's stack in debug builds.
pub fn message() -> BoxedStrategy<Message> {
    let estop = (header(), select(Node::ALL), fault())
        .prop_map(|(header, source, reason)| {
            Message::EmergencyStop(EmergencyStop {
                header,
                source,
                reason,
            })
        })
        .boxed();
    let command = (header(), select(Command::ALL))
        .prop_map(|(header, command)| {
            Message::SupervisorCommand(SupervisorCommand { header, command })
        })
        .boxed();
    let params = (
        header(),
        f32x3(),
        finite_f32(),
        select(ActivationKind::ALL),
        any::<u8>(),
    )
        .prop_map(|(header, [a, b, c], d, activation, watchdog_ms)| {
            Message::ScenarioParams(ScenarioParams {
                header,
                switch_distance_m: a,
                blend_width_m: b,
                insertion_force_n: c,
                insertion_depth_m: d,
                activation,
                watchdog_ms,
            })
        })
        .boxed();
    let sensor = (agent(), header(), any::<[i32; 3]>(), any::<bool>())
        .prop_map(|(n, header, counts, drive_fault)| {
            Message::Sensor(
                n,
                SensorReadings {
                    header,
                    counts,
                    drive_fault,
                },
            )
        })
        .boxed();
    let actuator = (
        agent(),
        header(),
        [duty(), duty(), duty()],
        any::<bool>(),
        0u8..=127,
    )
        .prop_map(|(n, header, duty, enable, frames)| {
            Message::Actuator(
                n,
                ActuatorCommand {
                    header,
                    duty,
                    enable,
                    frames,
                },
            )
        })
        .boxed();
    let hole = (header(), f32x3(), f32x3(), state(), any::<bool>())
        .prop_map(|(header, mouth, axis, state, aligned)| {
            Message::HolePose(HolePose {
                header,
                mouth,
                axis,
                state,
                aligned,
            })
        })
        .boxed();
    let peg = (header(), f32x3(), finite_f32(), state(), phase())
        .prop_map(|(header, turn, distance_z, state, phase)| {
            Message::PegState(PegState {
                header,
                turn,
                distance_z,
                state,
                phase,
            })
        })
        .boxed();
    let status = (
        agent(),
        header(),
        state(),
        phase(),
        fault(),
        any::<[u16; 3]>(),
    )
        .prop_map(
            |(n, header, state, phase, fault, [missed_frames, stale_frames, rejected_frames])| {
                Message::Status(
                    n,
                    AgentStatus {
                        header,
                        state,
                        phase,
                        fault,
                        missed_frames,
                        stale_frames,
                        rejected_frames,
                    },
                )
            },
        )
        .boxed();
    let heartbeat = (select(Node::ALL), header(), state())
        .prop_map(|(n, header, state)| Message::Heartbeat(n, Heartbeat { header, state }))
        .boxed();
    let telemetry = (agent(), header(), f32x3(), f32x3(), unit())
        .prop_map(|(n, header, error, effort, activation)| {
            Message::Telemetry(
                n,
                Telemetry {
                    header,
                    error,
                    effort,
                    activation,
                },
            )
        })
        .boxed();
    prop_oneof![
        estop, command, params, sensor, actuator, hole, peg, status, heartbeat, telemetry
    ]
    .boxed()
}

fn h(k: u32) -> Header {
    Header {
        tick: 0x1234_5600 + k,
        alive: 0xA0 + k as u8,
    }
}

/// One fixed sample per identifier, in `MessageId::ALL` order, with distinctive field values.
pub fn samples() -> Vec<(&'static str, Message)> {
    vec![
        (
            "EmergencyStop",
            Message::EmergencyStop(EmergencyStop {
                header: h(0),
                source: Node::Cpu,
                reason: FaultReason::ForceLimit,
            }),
        ),
        (
            "SupervisorCommand",
            Message::SupervisorCommand(SupervisorCommand {
                header: h(1),
                command: Command::Reset,
            }),
        ),
        (
            "ScenarioParams",
            Message::ScenarioParams(ScenarioParams {
                header: h(2),
                switch_distance_m: 0.005,
                blend_width_m: 0.002,
                insertion_force_n: -20.0,
                insertion_depth_m: 0.025,
                activation: ActivationKind::Cosine,
                watchdog_ms: 20,
            }),
        ),
        (
            "SensorRcc",
            Message::Sensor(
                Node::Rcc,
                SensorReadings {
                    header: h(3),
                    counts: [1, -2, 0x0102_0304],
                    drive_fault: false,
                },
            ),
        ),
        (
            "SensorCpu",
            Message::Sensor(
                Node::Cpu,
                SensorReadings {
                    header: h(4),
                    counts: [i32::MIN, i32::MAX, -300_000],
                    drive_fault: true,
                },
            ),
        ),
        (
            "ActuatorRcc",
            Message::Actuator(
                Node::Rcc,
                ActuatorCommand {
                    header: h(5),
                    duty: [0.5, -0.25, 1.0],
                    enable: true,
                    frames: 4,
                },
            ),
        ),
        (
            "ActuatorCpu",
            Message::Actuator(
                Node::Cpu,
                ActuatorCommand {
                    header: h(6),
                    duty: [-1.0, 0.0, 0.125],
                    enable: false,
                    frames: 0,
                },
            ),
        ),
        (
            "HolePose",
            Message::HolePose(HolePose {
                header: h(7),
                mouth: [0.001, -0.002, 0.0],
                axis: [0.0, 0.6, 0.8],
                state: AgentState::FineMotion,
                aligned: true,
            }),
        ),
        (
            "PegState",
            Message::PegState(PegState {
                header: h(8),
                turn: [0.0015, -0.0025, 0.05],
                distance_z: 0.05,
                state: AgentState::GrossMotion,
                phase: Phase::Approach,
            }),
        ),
        (
            "StatusRcc",
            Message::Status(
                Node::Rcc,
                AgentStatus {
                    header: h(9),
                    state: AgentState::Fault,
                    phase: Phase::TwoPoint,
                    fault: FaultReason::PeerSilent,
                    missed_frames: 3,
                    stale_frames: 0x0102,
                    rejected_frames: u16::MAX,
                },
            ),
        ),
        (
            "StatusCpu",
            Message::Status(
                Node::Cpu,
                AgentStatus {
                    header: h(10),
                    state: AgentState::Inserted,
                    phase: Phase::Seated,
                    fault: FaultReason::None,
                    missed_frames: 0,
                    stale_frames: 1,
                    rejected_frames: 2,
                },
            ),
        ),
        (
            "HeartbeatPlant",
            Message::Heartbeat(
                Node::Plant,
                Heartbeat {
                    header: h(11),
                    state: AgentState::Ready,
                },
            ),
        ),
        (
            "HeartbeatRcc",
            Message::Heartbeat(
                Node::Rcc,
                Heartbeat {
                    header: h(12),
                    state: AgentState::Idle,
                },
            ),
        ),
        (
            "HeartbeatCpu",
            Message::Heartbeat(
                Node::Cpu,
                Heartbeat {
                    header: h(13),
                    state: AgentState::FineMotion,
                },
            ),
        ),
        (
            "TelemetryRcc",
            Message::Telemetry(
                Node::Rcc,
                Telemetry {
                    header: h(14),
                    error: [1.0e-5, -2.0e-5, 3.0e-4],
                    effort: [100.0, -50.5, 2160.0],
                    activation: 0.0,
                },
            ),
        ),
        (
            "TelemetryCpu",
            Message::Telemetry(
                Node::Cpu,
                Telemetry {
                    header: h(15),
                    error: [0.01, 0.0, -0.01],
                    effort: [-1.5, 0.0, 7.25],
                    activation: 1.0,
                },
            ),
        ),
    ]
}

/// A decoded field value as a DBC tool would show it.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Numeric physical value.
    Num(f64),
    /// Enum or bool: the raw byte and the name a VAL_ table should give it.
    Named(u64, String),
}

fn num(v: impl Into<f64>) -> Value {
    Value::Num(v.into())
}

fn named<T: core::fmt::Debug>(raw: u8, v: T) -> Value {
    Value::Named(u64::from(raw), format!("{v:?}"))
}

fn boolean(b: bool) -> Value {
    Value::Named(u64::from(b), if b { "true" } else { "false" }.to_string())
}

fn xyz(out: &mut Vec<(String, Value)>, prefix: &str, suffix: [&str; 3], v: [f32; 3]) {
    for (s, x) in suffix.iter().zip(v) {
        out.push((format!("{prefix}_{s}"), num(x)));
    }
}

/// The fields of a decoded message under their DBC signal names — written by hand from the
/// struct definitions, not from the crate's layout table.
pub fn signal_values(m: &Message) -> Vec<(String, Value)> {
    let hd = m.header();
    let frame = expected_frame(m);
    let crc = u16::from_le_bytes([frame[0], frame[1]]);
    let mut out = vec![
        ("crc".to_string(), num(crc)),
        ("alive".to_string(), num(hd.alive)),
        ("tick".to_string(), num(hd.tick)),
    ];
    let o = &mut out;
    let n = ["0", "1", "2"];
    match *m {
        Message::EmergencyStop(e) => {
            o.push(("source".into(), named(e.source as u8, e.source)));
            o.push(("reason".into(), named(e.reason as u8, e.reason)));
        }
        Message::SupervisorCommand(c) => {
            o.push(("command".into(), named(command_code(c.command), c.command)))
        }
        Message::ScenarioParams(p) => {
            o.push(("switch_distance".into(), num(p.switch_distance_m)));
            o.push(("blend_width".into(), num(p.blend_width_m)));
            o.push(("insertion_force".into(), num(p.insertion_force_n)));
            o.push(("insertion_depth".into(), num(p.insertion_depth_m)));
            o.push(("activation".into(), named(p.activation as u8, p.activation)));
            o.push(("watchdog_ms".into(), num(p.watchdog_ms)));
        }
        Message::Sensor(_, s) => {
            for (i, c) in s.counts.iter().enumerate() {
                o.push((format!("counts_{i}"), num(*c)));
            }
            o.push(("drive_fault".into(), boolean(s.drive_fault)));
        }
        Message::Actuator(_, a) => {
            xyz(o, "duty", n, a.duty);
            o.push(("enable".into(), boolean(a.enable)));
            o.push(("frames".into(), num(a.frames)));
        }
        Message::HolePose(p) => {
            xyz(o, "mouth", ["x", "y", "z"], p.mouth);
            xyz(o, "axis", ["x", "y", "z"], p.axis);
            o.push(("state".into(), named(p.state as u8, p.state)));
            o.push(("aligned".into(), boolean(p.aligned)));
        }
        Message::PegState(p) => {
            xyz(o, "turn", ["x", "y", "z"], p.turn);
            o.push(("distance_z".into(), num(p.distance_z)));
            o.push(("state".into(), named(p.state as u8, p.state)));
            o.push(("phase".into(), named(p.phase as u8, p.phase)));
        }
        Message::Status(_, s) => {
            o.push(("state".into(), named(s.state as u8, s.state)));
            o.push(("phase".into(), named(s.phase as u8, s.phase)));
            o.push(("fault".into(), named(s.fault as u8, s.fault)));
            o.push(("missed_frames".into(), num(s.missed_frames)));
            o.push(("stale_frames".into(), num(s.stale_frames)));
            o.push(("rejected_frames".into(), num(s.rejected_frames)));
        }
        Message::Heartbeat(_, b) => o.push(("state".into(), named(b.state as u8, b.state))),
        Message::Telemetry(_, t) => {
            xyz(o, "error", n, t.error);
            xyz(o, "effort", n, t.effort);
            o.push(("activation".into(), num(t.activation)));
        }
    }
    out
}

/// Little-endian byte builder: the wire format written out by hand (for golden bytes).
#[derive(Default)]
pub struct Bytes(pub Vec<u8>);

impl Bytes {
    pub fn header(self, h: Header) -> Self {
        self.u8(h.alive).u32(h.tick)
    }
    pub fn u8(mut self, v: u8) -> Self {
        self.0.push(v);
        self
    }
    pub fn u16(mut self, v: u16) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn u32(mut self, v: u32) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn i32(mut self, v: i32) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn f32(mut self, v: f32) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn f32s(self, v: [f32; 3]) -> Self {
        self.f32(v[0]).f32(v[1]).f32(v[2])
    }
    /// Zero-pads to `len`.
    pub fn pad(mut self, len: usize) -> Vec<u8> {
        assert!(self.0.len() <= len);
        self.0.resize(len, 0);
        self.0
    }
}

/// The supervisor commands' byte codes, as the protocol documents them.
pub fn command_code(c: Command) -> u8 {
    match c {
        Command::Arm => 0x31,
        Command::Start => 0x56,
        Command::Stop => 0xAA,
        Command::Reset => 0xCD,
    }
}

/// The activation's byte: round(f · 255).
pub fn activation_count(a: f32) -> u8 {
    (f64::from(a) * 255.0).round() as u8
}

/// The expected bytes of a message after its E2E CRC (counter, tick, fields; unpadded),
/// assembled field by field from the documented layout.
pub fn expected_body(m: &Message) -> Vec<u8> {
    let b = Bytes::default().header(m.header());
    match *m {
        Message::EmergencyStop(e) => b.u8(e.source as u8).u8(e.reason as u8),
        Message::SupervisorCommand(c) => b.u8(command_code(c.command)),
        Message::ScenarioParams(p) => b
            .f32(p.switch_distance_m)
            .f32(p.blend_width_m)
            .f32(p.insertion_force_n)
            .f32(p.insertion_depth_m)
            .u8(p.activation as u8)
            .u8(p.watchdog_ms),
        Message::Sensor(_, s) => b
            .i32(s.counts[0])
            .i32(s.counts[1])
            .i32(s.counts[2])
            .u8(s.drive_fault as u8),
        // enable in bit 0, frames in bits 1..8
        Message::Actuator(_, a) => b.f32s(a.duty).u8(a.enable as u8 | (a.frames << 1)),
        // state in bits 0..7, aligned in bit 7
        Message::HolePose(p) => b
            .f32s(p.mouth)
            .f32s(p.axis)
            .u8(p.state as u8 | ((p.aligned as u8) << 7)),
        // state in bits 0..4, phase in bits 4..8
        Message::PegState(p) => b
            .f32s(p.turn)
            .f32(p.distance_z)
            .u8(p.state as u8 | ((p.phase as u8) << 4)),
        Message::Status(_, s) => b
            .u8(s.state as u8)
            .u8(s.phase as u8)
            .u8(s.fault as u8)
            .u16(s.missed_frames)
            .u16(s.stale_frames)
            .u16(s.rejected_frames),
        Message::Heartbeat(_, hb) => b.u8(hb.state as u8),
        Message::Telemetry(_, t) => b
            .f32s(t.error)
            .f32s(t.effort)
            .u8(activation_count(t.activation)),
    }
    .0
}

/// The message's exact size: the two CRC bytes and the body.
pub fn expected_size(m: &Message) -> usize {
    2 + expected_body(m).len()
}

/// The expected frame payload: CRC, body, zero padding to the FD length, with the CRC from the
/// tests' own CRC over the documented bytes and data ID.
pub fn expected_frame(m: &Message) -> Vec<u8> {
    let mut f = vec![0, 0];
    f.extend(expected_body(m));
    f.resize(fd_len(f.len()), 0);
    reference_seal(m.id().unwrap().raw(), &mut f);
    f
}

/// Smallest valid CAN FD length ≥ n (written out independently of the crate).
pub fn fd_len(n: usize) -> usize {
    [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64]
        .into_iter()
        .find(|&l| l >= n)
        .unwrap()
}

/// CRC-16/CCITT-FALSE computed bit by bit from the algorithm's definition (polynomial 0x1021,
/// init 0xFFFF, not reflected, no final XOR): the tests' oracle, independent of the `crc` crate.
pub fn reference_crc(bytes: &[u8]) -> u16 {
    let mut crc = 0xFFFFu16;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// The E2E CRC of a payload under identifier `id`, written out from the documented rule: over
/// the payload after the CRC bytes, then the data ID 0x0800 | id, low byte first.
pub fn reference_e2e_crc(id: u16, payload: &[u8]) -> u16 {
    let mut v = payload[2..].to_vec();
    v.extend_from_slice(&(0x0800 | id).to_le_bytes());
    reference_crc(&v)
}

/// Writes the reference CRC into bytes 0..2 of `payload`.
pub fn reference_seal(id: u16, payload: &mut [u8]) {
    let c = reference_e2e_crc(id, payload);
    payload[..2].copy_from_slice(&c.to_le_bytes());
}
