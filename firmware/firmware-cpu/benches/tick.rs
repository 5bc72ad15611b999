//! One full tick of the 3-CPU agent in gross motion (decode 2 frames, watchdogs, warm-started
//! forward kinematics, rotation set-point, control law, Jacobian force map, 4 frames encoded).
//! The input frames are built outside the timed routine.

#![allow(clippy::field_reassign_with_default)]

use agent_core::{Agent, TickInput};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use firmware_cpu::{CpuAgent, CpuConfig};
use protocol::{
    AgentState, Command, Frame, Header, Message, Node, PegState, Phase, SensorReadings,
    SupervisorCommand,
};

// Slightly off home (a few mrad), so the set-point has somewhere to go.
const COUNTS: [i32; 3] = [1500, -900, 700];

fn frames(k: u32, cmd: Option<Command>) -> Vec<Frame> {
    let h = Header {
        tick: k,
        alive: k as u8,
    };
    let mut v = vec![
        Message::Sensor(
            Node::Cpu,
            SensorReadings {
                header: h,
                counts: COUNTS,
                drive_fault: false,
            },
        )
        .encode()
        .unwrap(),
        Message::PegState(PegState {
            header: h,
            tip: [0.0, 0.0, 0.05],
            distance_z: 0.05,
            state: AgentState::GrossMotion,
            phase: Phase::Approach,
        })
        .encode()
        .unwrap(),
    ];
    if let Some(command) = cmd {
        v.push(
            Message::SupervisorCommand(SupervisorCommand { header: h, command })
                .encode()
                .unwrap(),
        );
    }
    v
}

fn bench(c: &mut Criterion) {
    let mut cfg = CpuConfig::default();
    cfg.timeout_ticks = u32::MAX;
    let mut agent = CpuAgent::new(cfg);
    let mut k = 0u32;
    for cmd in [None, Some(Command::Arm), None, Some(Command::Start), None] {
        let rx = frames(k, cmd);
        agent.tick(&TickInput {
            now_us: u64::from(k) * 1000,
            counts: COUNTS,
            rx: &rx,
        });
        k += 1;
    }
    assert_eq!(agent.state(), AgentState::GrossMotion);
    c.bench_function("cpu_tick_gross_motion", |b| {
        b.iter_batched(
            || {
                k += 1;
                (k, frames(k, None))
            },
            |(k, rx)| {
                agent.tick(&TickInput {
                    now_us: u64::from(k) * 1000,
                    counts: COUNTS,
                    rx: &rx,
                })
            },
            BatchSize::SmallInput,
        )
    });
    assert_eq!(
        agent.state(),
        AgentState::GrossMotion,
        "{:?}",
        agent.fault()
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
