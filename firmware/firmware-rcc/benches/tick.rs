//! One full tick of the 3-RCC agent in gross motion (decode 2 frames, watchdogs, warm-started
//! forward kinematics, trajectory, control law, Jacobian force map, 4 frames encoded). The input
//! frames are built outside the timed routine.

#![allow(clippy::field_reassign_with_default)]

use agent_core::{Agent, TickInput};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use firmware_rcc::{RccAgent, RccConfig};
use protocol::{
    AgentState, Command, Frame, Header, HolePose, Message, Node, SensorReadings, SupervisorCommand,
};

// Limb lengths 0.32 m at p = (0, 0, 0.25): (0.32 − 0.25) / (5 mm / 2^14) counts.
const COUNTS: [i32; 3] = [229_376, 229_376, 229_376];

fn frames(k: u32, cmd: Option<Command>) -> Vec<Frame> {
    let h = Header {
        tick: k,
        alive: k as u8,
    };
    let mut v = vec![
        Message::Sensor(
            Node::Rcc,
            SensorReadings {
                header: h,
                counts: COUNTS,
                drive_fault: false,
            },
        )
        .encode()
        .unwrap(),
        Message::HolePose(HolePose {
            header: h,
            mouth: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            state: AgentState::GrossMotion,
            aligned: true,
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
    let mut cfg = RccConfig::default();
    cfg.gross_timeout_ticks = u32::MAX;
    let mut agent = RccAgent::new(cfg);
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
    c.bench_function("rcc_tick_gross_motion", |b| {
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
