//! The agents' test harness, one for both machines: a scripted bus around an agent and a toy
//! plant, one [`Cell::tick`] per control period. The bus stands in for the cell: the plant's
//! sensor frame every tick, the peer's cooperation frame of the previous tick (from a
//! [`ScriptedPeer`]), the supervisor's commands and any extra frames a test queues; each stream
//! with its own alive counter. The toy plants are the tests' own, written independently of the
//! firmware (f64, their own kinematics), so that the agents are checked against something they
//! do not share code with.
//!
//! The harness is a HIL board: the sensor frames it hands over are its encoder sampling and
//! drive-fault line ([`SensorLatch`]), as on hal-sim's board.
//!
//! Used by `firmware-rcc`'s and `firmware-cpu`'s agent tests and by this crate's tick bench.

use agent_core::hil_sensor::SensorLatch;
use agent_core::{Agent, CanState, TickInput, TickOutput};
use protocol::{
    AgentState, Command, Frame, Header, Message, Node, SensorReadings, SupervisorCommand,
};

/// Control period of the harness \[µs\] (the agents' default).
pub const PERIOD_US: u64 = 1000;

/// A toy plant for one machine: encoders in, drive commands out.
pub trait ToyPlant {
    /// Encoder counts of the three actuators now.
    fn counts(&self) -> [i32; 3];
    /// Integrates one control period under the agent's output.
    fn step(&mut self, out: &TickOutput);
}

/// The peer, scripted: the cooperation message it sends with a given header.
pub trait ScriptedPeer {
    fn message(&self, header: Header) -> Message;
}

/// Frame builder for the streams an agent receives, each ID with its own alive counter.
#[derive(Debug, Clone)]
pub struct Bus {
    node: Node,
    sensor_alive: u8,
    peer_alive: u8,
    command_alive: u8,
}

fn next(alive: &mut u8, tick: u32) -> Header {
    *alive = alive.wrapping_add(1);
    Header {
        tick,
        alive: *alive,
    }
}

fn encode(m: &Message) -> Frame {
    m.encode()
        .unwrap_or_else(|e| panic!("test frame {m:?} does not encode: {e:?}"))
}

impl Bus {
    /// The bus of the agent on `node`.
    pub fn new(node: Node) -> Self {
        Self {
            node,
            sensor_alive: 0,
            peer_alive: 0,
            command_alive: 0,
        }
    }

    /// The plant's sensor frame for this node.
    pub fn sensor(&mut self, tick: u32, counts: [i32; 3], drive_fault: bool) -> Frame {
        let header = next(&mut self.sensor_alive, tick);
        encode(&Message::Sensor(
            self.node,
            SensorReadings {
                header,
                counts,
                drive_fault,
            },
        ))
    }

    /// A supervisor command.
    pub fn command(&mut self, tick: u32, command: Command) -> Frame {
        let header = next(&mut self.command_alive, tick);
        encode(&Message::SupervisorCommand(SupervisorCommand {
            header,
            command,
        }))
    }

    /// The peer's cooperation frame `build` makes with the stream's next header.
    pub fn peer(&mut self, tick: u32, build: impl FnOnce(Header) -> Message) -> Frame {
        let header = next(&mut self.peer_alive, tick);
        encode(&build(header))
    }
}

/// Asserts that each duty is the actuator force `want_n[i]` over the drive's `peak_n`, to within
/// `tol(wanted duty)`; `what` names the case in the message.
pub fn assert_duties(
    out: &TickOutput,
    want_n: [f64; 3],
    peak_n: f64,
    tol: impl Fn(f64) -> f64,
    what: &str,
) {
    for (i, (duty, f)) in out.duty.iter().zip(want_n).enumerate() {
        let want = f / peak_n;
        assert!(
            (f64::from(*duty) - want).abs() < tol(want),
            "{what} actuator {i}: {duty} vs {want}"
        );
    }
}

/// The cell around one agent: its toy plant, the scripted peer and the bus.
pub struct Cell<A, P, S> {
    pub agent: A,
    pub plant: P,
    pub peer: S,
    pub bus: Bus,
    /// The next tick.
    pub k: u32,
    /// No sensor frames (the plant's stream is silent).
    pub plant_silent: bool,
    /// No cooperation frames from the peer.
    pub peer_silent: bool,
    /// Frames for the next tick, before the sensor and peer frames.
    pub extra: Vec<Frame>,
    /// The last tick's output.
    pub last: TickOutput,
    /// The agent's states, each change once, from the first tick.
    pub states: Vec<AgentState>,
    /// The last cooperation frame the agent sent.
    pub coop: Option<Message>,
    /// The CAN controller's state the board reports.
    pub can: CanState,
    sensors: SensorLatch,
}

impl<A: Agent, P: ToyPlant, S: ScriptedPeer> Cell<A, P, S> {
    /// `agent` on `node`, driving `plant`, with `peer` scripted.
    pub fn new(node: Node, agent: A, plant: P, peer: S) -> Self {
        Self {
            agent,
            plant,
            peer,
            bus: Bus::new(node),
            k: 0,
            plant_silent: false,
            peer_silent: false,
            extra: Vec::new(),
            last: TickOutput::disabled(),
            states: Vec::new(),
            coop: None,
            can: CanState::ErrorActive,
            sensors: SensorLatch::new(node),
        }
    }

    /// The peer's scripted frame for `tick`.
    pub fn peer_frame(&mut self, tick: u32) -> Frame {
        let peer = &self.peer;
        self.bus.peer(tick, |h| peer.message(h))
    }

    /// This tick's frames: the queued extras, the plant's sensor frame of tick k, the peer's
    /// frame of tick k − 1.
    pub fn frames(&mut self) -> Vec<Frame> {
        let mut rx = std::mem::take(&mut self.extra);
        if !self.plant_silent {
            let counts = self.plant.counts();
            rx.push(self.bus.sensor(self.k, counts, false));
        }
        if !self.peer_silent && self.k > 0 {
            let f = self.peer_frame(self.k - 1);
            rx.push(f);
        }
        rx
    }

    /// Runs the agent on `rx` at tick k with the plant's counts; checks the duties and records
    /// the output; advances k. The plant is not stepped.
    pub fn tick_on(&mut self, rx: &[Frame]) -> TickOutput {
        self.sensors.take(rx);
        let mut out = TickOutput::disabled();
        self.agent.tick(
            &TickInput {
                now_us: u64::from(self.k) * PERIOD_US,
                counts: self.plant.counts(),
                samples: self.sensors.samples(),
                drive_fault: self.sensors.drive_fault(),
                can: self.can,
                rx,
            },
            &mut out,
        );
        for d in out.duty {
            assert!(d.is_finite() && (-1.0..=1.0).contains(&d), "duty {d}");
        }
        for f in out.tx.iter() {
            let m = Message::decode(f).unwrap_or_else(|e| panic!("sent {f:?}: {e:?}"));
            if matches!(m, Message::HolePose(_) | Message::PegState(_)) {
                self.coop = Some(m);
            }
        }
        self.k += 1;
        let s = self.agent.state();
        if self.states.last() != Some(&s) {
            self.states.push(s);
        }
        self.last = out.clone();
        out
    }

    /// One control period: frames, agent, plant.
    pub fn tick(&mut self) -> &TickOutput {
        let rx = self.frames();
        let out = self.tick_on(&rx);
        self.plant.step(&out);
        &self.last
    }

    /// One tick with the plant held where it is (not stepped).
    pub fn tick_held(&mut self) -> TickOutput {
        let rx = self.frames();
        self.tick_on(&rx)
    }

    /// Queues a supervisor command for the next tick.
    pub fn command(&mut self, c: Command) {
        let f = self.bus.command(self.k, c);
        self.extra.push(f);
    }

    /// `n` ticks.
    pub fn run(&mut self, n: u32) {
        for _ in 0..n {
            self.tick();
        }
    }

    /// Ticks until `pred` holds (at most `n`); returns the ticks taken.
    pub fn run_until(&mut self, n: u32, pred: impl Fn(&Self) -> bool) -> Option<u32> {
        for i in 0..n {
            self.tick();
            if pred(self) {
                return Some(i + 1);
            }
        }
        None
    }

    /// Three ticks of sensor frames, then `Arm`: the agent is ready.
    pub fn arm(&mut self) {
        self.run(3);
        self.command(Command::Arm);
        self.tick();
        assert_eq!(
            self.agent.state(),
            AgentState::Ready,
            "{:?}",
            self.agent.fault()
        );
    }
}
