//! One full agent tick in gross motion, for each machine (decode 2 frames, watchdogs,
//! warm-started forward kinematics, set-point, control law, Jacobian force map, 4 frames
//! encoded). The input frames are built outside the timed routine.

use agent_core::hil_sensor::SensorLatch;
use agent_core::{Agent, CanState, SampleStamp, TickInput, TickOutput};
use agent_harness::Bus;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use firmware_cpu::{CpuAgent, CpuAgentConfig};
use firmware_rcc::{RccAgent, RccAgentConfig};
use protocol::{AgentState, Command, Frame, Header, HolePose, Message, Node, PegState, Phase};

/// What differs between the machines' benches: the node, fixed encoder counts, the peer's frame.
struct Setup {
    node: Node,
    counts: [i32; 3],
    peer: fn(Header) -> Message,
}

/// The input of tick `k` as a HIL board gives it: the frames, and the sample stamps and
/// drive-fault level its sensor frame makes.
struct Input {
    k: u32,
    rx: Vec<Frame>,
    samples: Vec<SampleStamp>,
    drive_fault: bool,
}

impl Input {
    fn new(latch: &mut SensorLatch, k: u32, rx: Vec<Frame>) -> Self {
        latch.take(&rx);
        Self {
            k,
            samples: latch.samples().to_vec(),
            drive_fault: latch.drive_fault(),
            rx,
        }
    }

    fn tick(&self, agent: &mut impl Agent, counts: [i32; 3], out: &mut TickOutput) {
        agent.tick(
            &TickInput {
                now_us: u64::from(self.k) * 1000,
                counts,
                samples: &self.samples,
                drive_fault: self.drive_fault,
                can: CanState::ErrorActive,
                rx: &self.rx,
            },
            out,
        );
    }
}

fn frames(bus: &mut Bus, s: &Setup, k: u32, cmd: Option<Command>) -> Vec<Frame> {
    let mut v = vec![bus.sensor(k, s.counts, false), bus.peer(k, s.peer)];
    if let Some(c) = cmd {
        v.push(bus.command(k, c));
    }
    v
}

/// Arms and starts `agent`, then times its ticks in gross motion.
fn bench_gross_motion(c: &mut Criterion, name: &str, mut agent: impl Agent, s: &Setup) {
    let mut bus = Bus::new(s.node);
    let mut latch = SensorLatch::new(s.node);
    let mut k = 0u32;
    let mut out = TickOutput::disabled();
    for cmd in [None, Some(Command::Arm), None, Some(Command::Start), None] {
        let rx = frames(&mut bus, s, k, cmd);
        Input::new(&mut latch, k, rx).tick(&mut agent, s.counts, &mut out);
        k += 1;
    }
    assert_eq!(
        agent.state(),
        AgentState::GrossMotion,
        "{:?}",
        agent.fault()
    );
    c.bench_function(name, |b| {
        b.iter_batched(
            || {
                k += 1;
                let rx = frames(&mut bus, s, k, None);
                Input::new(&mut latch, k, rx)
            },
            |input| input.tick(&mut agent, s.counts, &mut out),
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

fn bench(c: &mut Criterion) {
    let rcc = Setup {
        node: Node::Rcc,
        // Limb lengths 0.32 m at p = (0, 0, 0.25): (0.32 − 0.25) / (5 mm / 2^14) counts.
        counts: [229_376; 3],
        peer: |header| {
            Message::HolePose(HolePose {
                header,
                mouth: [0.0; 3],
                axis: [0.0, 0.0, 1.0],
                state: AgentState::GrossMotion,
                aligned: true,
            })
        },
    };
    let mut config = RccAgentConfig {
        gross_timeout_s: f32::MAX,
        ..RccAgentConfig::default()
    };
    // The encoders never move here, so the set-point runs away from the platform: the gross
    // motion's collision guard would (rightly) trip and the bench time faulted ticks.
    config.guard.collision_lag_m = f32::MAX;
    bench_gross_motion(c, "rcc_tick_gross_motion", RccAgent::new(config), &rcc);

    let cpu = Setup {
        node: Node::Cpu,
        // Slightly off home (a few mrad), so the set-point has somewhere to go.
        counts: [1500, -900, 700],
        peer: |header| {
            Message::PegState(PegState {
                header,
                turn: [0.0, 0.0, 0.05],
                distance_z: 0.05,
                state: AgentState::GrossMotion,
                phase: Phase::Approach,
            })
        },
    };
    let config = CpuAgentConfig {
        timeout_s: f32::INFINITY,
        ..CpuAgentConfig::default()
    };
    bench_gross_motion(c, "cpu_tick_gross_motion", CpuAgent::new(config), &cpu);
}

criterion_group!(benches, bench);
criterion_main!(benches);
