//! Every public firmware-facing entry point of the `protocol` crate, with opaque inputs.

use core::hint::black_box;
use protocol::frame::fd_padded_len;
use protocol::*;

fn header() -> Header {
    black_box(Header { tick: 0, alive: 0 })
}

/// One message of every variant (every identifier once the node is opaque too).
fn messages() -> [Message; 10] {
    let h = header();
    let node = black_box(Node::Rcc);
    black_box([
        Message::EmergencyStop(EmergencyStop {
            header: h,
            source: node,
            reason: black_box(FaultReason::None),
        }),
        Message::SupervisorCommand(SupervisorCommand {
            header: h,
            command: black_box(Command::Arm),
        }),
        Message::ScenarioParams(ScenarioParams {
            header: h,
            switch_distance_m: super::f(0.005),
            blend_width_m: super::f(0.002),
            insertion_force_n: super::f(10.0),
            insertion_depth_m: super::f(0.02),
            activation: black_box(ActivationKind::Step),
            watchdog_ms: black_box(10),
        }),
        Message::Sensor(
            node,
            SensorReadings {
                header: h,
                counts: black_box([0; 3]),
                drive_fault: black_box(false),
            },
        ),
        Message::Actuator(
            node,
            ActuatorCommand {
                header: h,
                duty: black_box([0.0; 3]),
                enable: black_box(false),
                frames: black_box(0),
            },
        ),
        Message::HolePose(HolePose {
            header: h,
            mouth: black_box([0.0; 3]),
            axis: black_box([0.0, 0.0, 1.0]),
            state: black_box(AgentState::Idle),
            aligned: black_box(false),
        }),
        Message::PegState(PegState {
            header: h,
            turn: black_box([0.0; 3]),
            distance_z: super::f(0.05),
            state: black_box(AgentState::Idle),
            phase: black_box(Phase::None),
        }),
        Message::Status(
            node,
            AgentStatus {
                header: h,
                state: black_box(AgentState::Idle),
                phase: black_box(Phase::None),
                fault: black_box(FaultReason::None),
                missed_frames: black_box(0),
                stale_frames: black_box(0),
                rejected_frames: black_box(0),
            },
        ),
        Message::Heartbeat(
            node,
            Heartbeat {
                header: h,
                state: black_box(AgentState::Idle),
            },
        ),
        Message::Telemetry(
            node,
            Telemetry {
                header: h,
                error: black_box([0.0; 3]),
                effort: black_box([0.0; 3]),
                activation: super::f(0.5),
            },
        ),
    ])
}

pub fn audit() {
    // Encode every message, and decode what comes out.
    for m in messages() {
        black_box(m.id());
        black_box(m.header());
        if let Ok(frame) = black_box(m.encode()) {
            black_box(frame.id());
            black_box(frame.data());
            black_box(Message::decode(&frame));
        }
    }

    // Decode a raw frame as a transport hands it over: any id, any length, any bytes.
    let id: u16 = black_box(0x110);
    let len: usize = black_box(20);
    let bytes: [u8; MAX_FD_PAYLOAD] = black_box([0; MAX_FD_PAYLOAD]);
    if let Some(payload) = bytes.get(..len) {
        match black_box(Frame::new(id, payload)) {
            Ok(frame) => {
                black_box(Message::decode(&frame));
            }
            Err(e) => {
                black_box(e);
            }
        }
    }

    // The end-to-end check on its own (a gateway or a driver that checks or re-protects frames).
    let mut raw: [u8; MAX_FD_PAYLOAD] = black_box([0; MAX_FD_PAYLOAD]);
    if let Some(payload) = raw.get_mut(..len) {
        black_box(e2e::protect(id, payload));
        black_box(e2e::check(id, payload));
        black_box(e2e::crc(id, payload));
    }
    black_box(e2e::data_id(black_box(id)));
    black_box(Command::from_code(black_box(0x56)));

    // The ID plan and layout helpers.
    let raw: u16 = black_box(0x200);
    if let Some(mid) = black_box(MessageId::from_raw(raw)) {
        black_box(mid.raw());
        black_box(mid.standard_id());
        black_box(mid.frame_len());
        black_box(mid.layout());
    }
    black_box(fd_padded_len(black_box(31)));
}
