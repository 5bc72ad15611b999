//! Hosts one agent on a simulated board: the agent's firmware code runs unchanged through
//! `agent_core::board::run_tick` over a [`SimBoard`] and a CAN port.
//!
//! The host adds what the board hardware would: the FDCAN acceptance filter (an agent does not
//! receive the other machine's control-loop frames), the latching of the plant's sensor frame
//! into the encoder registers, and the `Actuator` frame built from the drive registers after each
//! tick, sent after the agent's own frames.
//!
//! Lockstep on any transport: at tick k the agent is handed the plant's frames for ticks ≤ k and
//! its peer's frames for ticks < k (frames that arrive early are held), so what the agent sees
//! does not depend on process scheduling: the same run gives the same frames in-process and over
//! a real bus.
//!
//! Frames that arrive late are the other half: over SocketCAN on a multi-core host the plant's
//! sensor frame of tick k (sent once it has both actuator frames of k − 1) can reach this board
//! before the peer's frames of k − 1 (another sender, another CPU's receive queue; even one
//! sender's frames can swap when it moves between CPUs). So a process runner calls
//! [`AgentHost::wait_peer`] before [`AgentHost::tick`]: it waits (bounded) until the peer's tick
//! k − 1 is complete — its `Actuator` frame, which its host sends last and which counts the frames
//! sent before it, is in (read here below the acceptance filter, as a bus monitor would), and so
//! are that many of the peer's frames of k − 1 ([`TickTally`]). A peer that missed a tick is not
//! waited for again (it is silent: the watchdog's business).

use crate::board::{SimBoard, SimClock, SimDrive, SimEncoder, SimSampler};
use crate::error::TransportError;
use crate::port::BusPort;
use crate::tally::TickTally;
use agent_core::board::{BoardError, BoardIo, CanController, CanTransport, TickReport, run_tick};
use agent_core::hil_sensor::SensorLatch;
use agent_core::io::{Agent, CanState};
use core::convert::Infallible;
use protocol::{Frame, Header, Message, MessageId, Node};
use std::collections::VecDeque;
use std::time::Duration;

/// Header tick of a board's presence announcement (a heartbeat sent before lockstep starts, so
/// the plant knows the agent is on the bus). Such frames are not part of the run: hosts and the
/// plant's recorder drop them.
pub const ANNOUNCE_TICK: u32 = u32::MAX;

/// Frames further in the future than this are not held (a corrupted tick field must not park a
/// frame forever): they go to the agent at once, whose checks reject them.
const HOLD_LIMIT_TICKS: u32 = 2;

/// Most frames held between ticks; beyond this the oldest are released (bounded memory).
const HOLD_CAPACITY: usize = 256;

/// Why a hosted tick failed.
#[derive(Debug, thiserror::Error)]
pub enum HostError {
    #[error("transport: {0}")]
    Transport(#[from] TransportError),
    #[error("board: {0}")]
    Board(String),
    #[error("actuator frame does not encode: {0:?}")]
    Encode(protocol::EncodeError),
}

/// The acceptance filter of `node`'s CAN controller: the protocol's receivers of each message.
/// Unknown IDs pass: the agent's decoder counts them as rejected.
fn accepts(node: Node, id: u16) -> bool {
    MessageId::from_raw(id).is_none_or(|m| m.accepts(node))
}

fn is_sensor_of(node: Node, id: u16) -> bool {
    node.sensor_id().is_some_and(|s| s.raw() == id)
}

/// The agent's view of the bus: frames released for the current tick. The plant's sensor frames
/// among them are the board's encoder sampling and drive-fault line: what it hands over goes
/// through the latch into the board's registers (the frames still reach the agent, which
/// ignores them; a trace keeps them).
pub struct GatedPort<C> {
    inner: C,
    ready: VecDeque<Frame>,
    sensors: SensorLatch,
    board: SimBoard,
}

impl<C: BusPort> CanTransport for GatedPort<C> {
    type Error = TransportError;

    fn transmit(&mut self, frame: &Frame) -> Result<(), TransportError> {
        self.inner.transmit(frame)
    }

    fn receive(&mut self) -> Result<Option<Frame>, TransportError> {
        let f = self.ready.pop_front();
        if let Some(f) = &f {
            self.sensors.offer(f);
            self.board
                .set_samples(self.sensors.samples(), self.sensors.drive_fault());
        }
        Ok(f)
    }
}

impl<C: BusPort> CanController for GatedPort<C> {
    fn state(&mut self) -> CanState {
        self.inner.state()
    }
}

/// One agent on its simulated board.
pub struct AgentHost<A, C> {
    node: Node,
    agent: A,
    board: SimBoard,
    io: BoardIo<[SimDrive; 3], [SimEncoder; 3], GatedPort<C>, SimClock, SimSampler>,
    held: VecDeque<(Option<u32>, Frame)>,
    period_us: u32,
    actuator_alive: u8,
    latest_sensor_tick: Option<u32>,
    /// tick of the sensor frame in the encoder registers
    applied_sensor_tick: Option<u32>,
    last_tick: Option<u32>,
    rx_errors: u64,
    /// The controller has reported bus-off.
    bus_off: bool,
    /// newest tick of the peer's `Actuator` frame seen (the peer's tick is complete)
    peer_done: Option<u32>,
    /// the peer's frames per tick
    peer_tally: TickTally,
    peer_wait_timeouts: u64,
    /// the first tick run
    first_tick: Option<u32>,
}

impl<A: Agent, C: BusPort> AgentHost<A, C> {
    /// Hosts `agent` as machine `node` on `port`; one tick is `period_us`.
    pub fn new(node: Node, agent: A, port: C, period_us: u32) -> Self {
        let board = SimBoard::new();
        let drives: [SimDrive; 3] = board.drives();
        let io = BoardIo {
            drives,
            encoders: board.encoders(),
            can: GatedPort {
                inner: port,
                ready: VecDeque::new(),
                sensors: SensorLatch::new(node),
                board: board.clone(),
            },
            clock: board.clock(),
            sampler: board.sampler(),
        };
        Self {
            node,
            agent,
            board,
            io,
            held: VecDeque::new(),
            period_us,
            actuator_alive: 0,
            latest_sensor_tick: None,
            applied_sensor_tick: None,
            last_tick: None,
            rx_errors: 0,
            bus_off: false,
            peer_done: None,
            peer_tally: TickTally::default(),
            peer_wait_timeouts: 0,
            first_tick: None,
        }
    }

    pub fn node(&self) -> Node {
        self.node
    }

    pub fn agent(&self) -> &A {
        &self.agent
    }

    pub fn board(&self) -> &SimBoard {
        &self.board
    }

    /// The raw port (e.g. to wait on it).
    pub fn port_mut(&mut self) -> &mut C {
        &mut self.io.can.inner
    }

    /// The raw port.
    pub fn port_ref(&self) -> &C {
        &self.io.can.inner
    }

    /// Sends this board's presence announcement (see [`ANNOUNCE_TICK`]).
    pub fn announce(&mut self) -> Result<(), HostError> {
        let frame = Message::Heartbeat(
            self.node,
            protocol::Heartbeat {
                header: Header {
                    tick: ANNOUNCE_TICK,
                    alive: 0,
                },
                state: protocol::AgentState::Idle,
            },
        )
        .encode()
        .map_err(HostError::Encode)?;
        self.io.can.inner.transmit(&frame)?;
        Ok(())
    }

    /// The last tick run.
    pub fn last_tick(&self) -> Option<u32> {
        self.last_tick
    }

    /// Receive errors seen (bus error frames, foreign frames).
    pub fn rx_errors(&self) -> u64 {
        self.rx_errors
    }

    /// The controller has reported bus-off (it may have recovered since): while bus-off the
    /// agent hears and sends nothing; the controller state it reads through the board stops it
    /// with `BusOff`.
    pub fn bus_off(&self) -> bool {
        self.bus_off
    }

    fn rx_error(&mut self, e: &TransportError) {
        self.rx_errors += 1;
        if matches!(e, TransportError::BusOff(_)) {
            self.bus_off = true;
        }
    }

    /// Times [`AgentHost::wait_peer`] gave up on a peer frame it expected.
    pub fn peer_wait_timeouts(&self) -> u64 {
        self.peer_wait_timeouts
    }

    /// Whether the peer's tick `k − 1` is complete here, if it is expected: from the first tick
    /// on (both boards start at the same sensor frame) while the peer completed `k − 2`.
    fn peer_complete(&self, k: u32) -> bool {
        let (Some(prev), Some(first)) = (k.checked_sub(1), self.first_tick) else {
            return true;
        };
        if prev < first {
            return true;
        }
        // the peer counts as having completed the tick before this board's first one
        let done = self.peer_done.unwrap_or(first.wrapping_sub(1));
        let alive = (done.wrapping_add(1) >= prev && done < prev)
            || (self.peer_done.is_none() && prev == first);
        match self.peer_tally.complete(prev) {
            Some(all_in) => all_in,
            // not closed: missing if the peer is alive, else not waited for
            None => !alive,
        }
    }

    /// Waits up to `timeout` until the peer's frames of tick `k − 1` are in (see the module
    /// docs); true if they are, false on timeout (counted in [`AgentHost::peer_wait_timeouts`]).
    /// Over the in-process bus everything is delivered before a tick: this returns at once.
    pub fn wait_peer(&mut self, k: u32, timeout: Duration) -> bool {
        let deadline = std::time::Instant::now() + timeout;
        loop {
            self.poll();
            if self.peer_complete(k) {
                return true;
            }
            let now = std::time::Instant::now();
            if now >= deadline {
                self.peer_wait_timeouts += 1;
                return false;
            }
            match self.io.can.inner.receive_timeout(deadline - now) {
                Ok(Some(f)) => self.hold(f),
                Ok(None) => {}
                Err(e) => self.rx_error(&e),
            }
        }
    }

    /// Moves everything the port has into the hold queue. Returns the newest sensor tick for this
    /// node seen so far.
    pub fn poll(&mut self) -> Option<u32> {
        loop {
            match self.io.can.inner.receive() {
                Ok(Some(f)) => self.hold(f),
                Ok(None) => break,
                Err(e) => self.rx_error(&e),
            }
        }
        self.latest_sensor_tick
    }

    /// Waits up to `timeout` for this node's sensor frame of a tick ≥ `tick`. Returns the newest
    /// sensor tick seen (which may be older than `tick` on timeout).
    pub fn wait_sensor(&mut self, tick: u32, timeout: Duration) -> Option<u32> {
        let deadline = std::time::Instant::now() + timeout;
        loop {
            if self.poll().is_some_and(|t| t >= tick) {
                return self.latest_sensor_tick;
            }
            let now = std::time::Instant::now();
            if now >= deadline {
                return self.latest_sensor_tick;
            }
            match self.io.can.inner.receive_timeout(deadline - now) {
                Ok(Some(f)) => self.hold(f),
                Ok(None) => {}
                Err(e) => self.rx_error(&e),
            }
        }
    }

    fn hold(&mut self, f: Frame) {
        let msg = Message::decode(&f).ok();
        let tick = msg.as_ref().map(|m| m.header().tick);
        if tick == Some(ANNOUNCE_TICK) {
            return;
        }
        if let (Some(m), Some(t)) = (&msg, tick)
            && MessageId::sender_of_raw(f.id()).is_some_and(|n| self.node.peer() == Some(n))
        {
            if let Message::Actuator(_, a) = m {
                self.peer_tally.close(t, a.frames);
                self.peer_done = Some(self.peer_done.map_or(t, |l| l.max(t)));
            } else {
                self.peer_tally.frame(t);
            }
        }
        if !accepts(self.node, f.id()) {
            return;
        }
        if is_sensor_of(self.node, f.id())
            && let Some(t) = tick
        {
            self.latest_sensor_tick = Some(self.latest_sensor_tick.map_or(t, |l| l.max(t)));
        }
        if self.held.len() >= HOLD_CAPACITY
            && let Some((_, old)) = self.held.pop_front()
        {
            self.io.can.ready.push_back(old);
        }
        self.held.push_back((tick, f));
    }

    /// Runs tick `k`: releases the frames due at k, latches this node's sensor frame for k into
    /// the encoders (without one the registers keep their last values, as a missed sample
    /// would), ticks the agent, sends its frames and then the `Actuator` frame.
    pub fn tick(&mut self, k: u32) -> Result<TickReport, HostError> {
        self.poll();
        let mut keep = VecDeque::with_capacity(self.held.len());
        let mut due_now: Vec<Frame> = Vec::new();
        for (tick, f) in self.held.drain(..) {
            let sender = MessageId::sender_of_raw(f.id());
            let from_plant = sender == Some(Node::Plant);
            let due = match tick {
                None => true,
                Some(t) if t > k.saturating_add(HOLD_LIMIT_TICKS) => true,
                Some(t) if sender.is_none() => t <= k,
                Some(t) => {
                    if from_plant {
                        t <= k
                    } else {
                        t < k
                    }
                }
            };
            if !due {
                keep.push_back((tick, f));
                continue;
            }
            if is_sensor_of(self.node, f.id())
                && let Ok(Message::Sensor(_, s)) = Message::decode(&f)
                && s.header.tick <= k
                && self.applied_sensor_tick.is_none_or(|t| s.header.tick > t)
            {
                // The registers latch the newest reading, also one that arrived late.
                self.board.latch_counts(s.counts);
                self.applied_sensor_tick = Some(s.header.tick);
            }
            due_now.push(f);
        }
        self.held = keep;
        // Hand them over in identifier order (stable), as arbitration would have serialised
        // them: the agent sees the same order whatever the transport's arrival order was.
        due_now.sort_by_key(|f| f.id());
        self.io.can.ready.extend(due_now);
        self.io.can.sensors.begin_tick();

        self.first_tick.get_or_insert(k);
        self.board
            .set_time(u64::from(k) * u64::from(self.period_us));
        let report = run_tick(&mut self.io, &mut self.agent).map_err(board_error)?;
        // Anything the agent left unread (drain limit) stays for the next tick.
        self.last_tick = Some(k);

        let header = Header {
            tick: k,
            alive: self.actuator_alive,
        };
        self.actuator_alive = self.actuator_alive.wrapping_add(1);
        // the frame closes the tick: it counts the agent's frames sent before it
        let cmd = self.board.actuator_command(header, report.tx_frames);
        let frame = Message::Actuator(self.node, cmd)
            .encode()
            .map_err(HostError::Encode)?;
        self.io.can.inner.transmit(&frame)?;
        Ok(report)
    }
}

fn board_error(e: BoardError<Infallible>) -> HostError {
    HostError::Board(format!("{e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inproc::InProcessBus;
    use agent_core::io::{TickInput, TickOutput};
    use protocol::{AgentState, FaultReason, Phase, SensorReadings};

    /// Records what it is given; commands duty = counts[0] / 1000.
    #[derive(Default)]
    struct Probe {
        seen: Vec<(u64, [i32; 3], Vec<u16>)>,
    }

    impl Agent for Probe {
        fn tick(&mut self, input: &TickInput<'_>, out: &mut TickOutput) {
            self.seen.push((
                input.now_us,
                input.counts,
                input.rx.iter().map(|f| f.id()).collect(),
            ));
            out.clear();
            out.duty = [input.counts[0] as f32 / 1000.0, 0.0, 0.0];
            out.enable = true;
            let peg = Message::PegState(protocol::PegState {
                header: Header {
                    tick: (input.now_us / 1000) as u32,
                    alive: 0,
                },
                turn: [0.0; 3],
                distance_z: 0.0,
                state: AgentState::Idle,
                phase: Phase::None,
            });
            let _ = out.tx.push(peg.encode().unwrap());
        }
        fn state(&self) -> AgentState {
            AgentState::Idle
        }
        fn phase(&self) -> Phase {
            Phase::None
        }
        fn fault(&self) -> FaultReason {
            FaultReason::None
        }
    }

    fn sensor(node: Node, tick: u32, c0: i32) -> Frame {
        Message::Sensor(
            node,
            SensorReadings {
                header: Header { tick, alive: 0 },
                counts: [c0, 2, 3],
                drive_fault: false,
            },
        )
        .encode()
        .unwrap()
    }

    #[test]
    fn a_tick_latches_the_sensor_frame_and_sends_the_actuator_frame() {
        let bus = InProcessBus::default();
        let mut plant = bus.attach("plant");
        let mut host = AgentHost::new(Node::Rcc, Probe::default(), bus.attach("rcc"), 1000);
        plant.transmit(&sensor(Node::Rcc, 5, 500)).unwrap();
        plant.transmit(&sensor(Node::Cpu, 5, 9)).unwrap();
        bus.deliver();
        host.tick(5).unwrap();
        bus.deliver();
        let (now, counts, rx) = &host.agent().seen[0];
        assert_eq!(*now, 5000);
        assert_eq!(*counts, [500, 2, 3]);
        assert_eq!(
            rx,
            &vec![0x100],
            "the other machine's sensor frame is filtered"
        );
        let got: Vec<Frame> = std::iter::from_fn(|| plant.receive().unwrap()).collect();
        // Both were pending in the same round: arbitration puts the actuator frame first.
        assert_eq!(got.len(), 2);
        assert_eq!(got[1].id(), MessageId::PegState.raw());
        match Message::decode(&got[0]).unwrap() {
            Message::Actuator(Node::Rcc, a) => {
                assert_eq!(a.header.tick, 5);
                assert!((a.duty[0] - 0.5).abs() < 1e-3);
                assert!(a.enable);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_acceptance_filter_is_the_protocols_receivers_and_unknown_ids_pass() {
        for node in [Node::Rcc, Node::Cpu] {
            assert!(!accepts(node, MessageId::ActuatorRcc.raw()));
            assert!(!accepts(node, MessageId::ActuatorCpu.raw()));
            assert!(accepts(node, MessageId::SupervisorCommand.raw()));
            assert!(accepts(node, 0x7FF), "unknown: the decoder counts it");
        }
        assert!(accepts(Node::Rcc, MessageId::HolePose.raw()));
        assert!(!accepts(Node::Cpu, MessageId::HolePose.raw()));
        assert!(!accepts(Node::Rcc, MessageId::TelemetryCpu.raw()));
    }

    #[test]
    fn peer_frames_of_the_same_tick_wait_for_the_next_tick() {
        let bus = InProcessBus::default();
        let mut plant = bus.attach("plant");
        let mut rcc = AgentHost::new(Node::Rcc, Probe::default(), bus.attach("rcc"), 1000);
        let mut cpu = AgentHost::new(Node::Cpu, Probe::default(), bus.attach("cpu"), 1000);
        for k in 0..3 {
            plant.transmit(&sensor(Node::Rcc, k, 1)).unwrap();
            plant.transmit(&sensor(Node::Cpu, k, 1)).unwrap();
            bus.deliver();
            rcc.tick(k).unwrap();
            // Deliver rcc's frames before cpu ticks: cpu must still not see tick-k peer frames.
            bus.deliver();
            cpu.tick(k).unwrap();
            bus.deliver();
            while plant.receive().unwrap().is_some() {}
        }
        let peg = MessageId::PegState.raw();
        let cpu_seen: Vec<bool> = cpu
            .agent()
            .seen
            .iter()
            .map(|s| s.2.contains(&peg))
            .collect();
        assert_eq!(cpu_seen, vec![false, true, true]);
    }

    #[test]
    fn without_a_sensor_frame_the_encoders_keep_their_last_values() {
        let bus = InProcessBus::default();
        let mut plant = bus.attach("plant");
        let mut host = AgentHost::new(Node::Rcc, Probe::default(), bus.attach("rcc"), 1000);
        plant.transmit(&sensor(Node::Rcc, 0, 7)).unwrap();
        bus.deliver();
        host.tick(0).unwrap();
        host.tick(1).unwrap();
        assert_eq!(host.agent().seen[1].0, 1000);
        assert_eq!(host.agent().seen[1].1, [7, 2, 3]);
    }

    #[test]
    fn frames_far_in_the_future_are_not_held_forever() {
        let bus = InProcessBus::default();
        let mut plant = bus.attach("plant");
        let mut host = AgentHost::new(Node::Rcc, Probe::default(), bus.attach("rcc"), 1000);
        plant.transmit(&sensor(Node::Rcc, 1_000_000, 7)).unwrap();
        bus.deliver();
        host.tick(0).unwrap();
        assert_eq!(host.agent().seen[0].2, vec![0x100]);
        assert_eq!(host.agent().seen[0].1, [0, 0, 0], "not latched: wrong tick");
    }

    /// A port whose arrivals the test scripts (frames arrive when pushed, in push order).
    #[derive(Clone, Default)]
    struct Scripted(std::rc::Rc<std::cell::RefCell<VecDeque<Frame>>>);

    impl CanTransport for Scripted {
        type Error = TransportError;
        fn transmit(&mut self, _: &Frame) -> Result<(), TransportError> {
            Ok(())
        }
        fn receive(&mut self) -> Result<Option<Frame>, TransportError> {
            Ok(self.0.borrow_mut().pop_front())
        }
    }

    impl CanController for Scripted {
        fn state(&mut self) -> CanState {
            CanState::ErrorActive
        }
    }

    impl BusPort for Scripted {
        fn receive_timeout(&mut self, _: Duration) -> Result<Option<Frame>, TransportError> {
            self.receive()
        }
    }

    impl Scripted {
        fn arrive(&self, f: Frame) {
            self.0.borrow_mut().push_back(f);
        }
    }

    /// The translator host's closing frame of `tick`, announcing `frames` before it.
    fn rcc_done(tick: u32, frames: u8) -> Frame {
        Message::Actuator(
            Node::Rcc,
            protocol::ActuatorCommand {
                header: Header { tick, alive: 0 },
                duty: [0.0; 3],
                enable: false,
                frames,
            },
        )
        .encode()
        .unwrap()
    }

    fn peg_state(tick: u32) -> Frame {
        Message::PegState(protocol::PegState {
            header: Header { tick, alive: 0 },
            turn: [0.0; 3],
            distance_z: 0.0,
            state: AgentState::Idle,
            phase: Phase::None,
        })
        .encode()
        .unwrap()
    }

    const SHORT: Duration = Duration::from_millis(5);

    #[test]
    fn a_late_peer_frame_is_waited_for_and_seen_in_its_tick() {
        let port = Scripted::default();
        let mut cpu = AgentHost::new(Node::Cpu, Probe::default(), port.clone(), 1000);
        port.arrive(sensor(Node::Cpu, 0, 1));
        assert!(
            cpu.wait_peer(0, SHORT),
            "nothing is expected before the first tick"
        );
        cpu.tick(0).unwrap();
        // the plant's sensor frame of tick 1 overtakes the translator's frames of tick 0
        port.arrive(sensor(Node::Cpu, 1, 1));
        assert!(
            !cpu.wait_peer(1, SHORT),
            "the peer's tick 0 is not complete yet"
        );
        assert_eq!(cpu.peer_wait_timeouts(), 1);
        port.arrive(peg_state(0));
        port.arrive(rcc_done(0, 1));
        assert!(cpu.wait_peer(1, SHORT));
        cpu.tick(1).unwrap();
        let peg = MessageId::PegState.raw();
        assert!(
            cpu.agent().seen[1].2.contains(&peg),
            "the late PegState of tick 0 is handed over at tick 1, as in process"
        );
        assert_eq!(cpu.peer_wait_timeouts(), 1);
    }

    #[test]
    fn frames_behind_their_closing_frame_are_waited_for() {
        let port = Scripted::default();
        let mut cpu = AgentHost::new(Node::Cpu, Probe::default(), port.clone(), 1000);
        port.arrive(sensor(Node::Cpu, 0, 1));
        cpu.tick(0).unwrap();
        // tick 0's closing frame announces two frames and overtakes both of them
        port.arrive(rcc_done(0, 2));
        port.arrive(sensor(Node::Cpu, 1, 1));
        assert!(!cpu.wait_peer(1, SHORT));
        port.arrive(peg_state(0));
        assert!(!cpu.wait_peer(1, SHORT), "one of two");
        port.arrive(peg_state(0));
        assert!(cpu.wait_peer(1, SHORT));
        cpu.tick(1).unwrap();
        // a tick in which the peer sent nothing but its closing frame is complete with it
        port.arrive(rcc_done(1, 0));
        port.arrive(sensor(Node::Cpu, 2, 1));
        assert!(cpu.wait_peer(2, SHORT));
        // a frame of the wrong tick does not complete one
        cpu.tick(2).unwrap();
        port.arrive(rcc_done(2, 1));
        port.arrive(peg_state(3));
        assert!(!cpu.wait_peer(3, SHORT));
        assert_eq!(cpu.peer_wait_timeouts(), 3);
    }

    #[test]
    fn a_silent_peer_is_waited_for_once_only() {
        let port = Scripted::default();
        let mut rcc = AgentHost::new(Node::Rcc, Probe::default(), port.clone(), 1000);
        for k in 0..5 {
            port.arrive(sensor(Node::Rcc, k, 1));
            rcc.wait_peer(k, SHORT);
            rcc.tick(k).unwrap();
        }
        assert_eq!(
            rcc.peer_wait_timeouts(),
            1,
            "tick 1 waits for the wrist's tick 0; after that it counts as silent"
        );
    }
}
