//! The lockstep tick loop. The plant is the clock: at tick k it publishes its sensor frames (and
//! the supervisor's commands), the agents run tick k, the plant waits for both actuator commands
//! of tick k (in-process they are already there; over a real bus with a wall-clock deadline),
//! then integrates one tick. A command that misses the deadline is counted and the last one kept,
//! as a real drive would; after `watchdog_ticks` misses in a row the drive's own command
//! watchdog disables it and the plant reports the agent silent.

use super::error::CellError;
use super::plant_model::{DriveCmd, PlantModel, PlantSample};
use super::recorder::{BusLoad, Recorder};
use super::supervisor::Supervisor;
use super::timeline::{CellPhase, Timeline};
use super::verdict::Verdict;
use agent_core::tx::TxCounters;
use hal_sim::{BusPort, TickTally};
use protocol::{AgentState, FaultReason, Message, MessageId, Node, ScenarioParams, SensorReadings};
use std::time::{Duration, Instant};

/// Where the agents run, as the loop sees it.
pub trait AgentSide {
    /// Runs the agents' tick `tick` after the plant queued its frames (in-process: deliver, tick
    /// both, deliver). Over a real bus the agents run on their own and this does nothing.
    fn run_agents(&mut self, tick: u32) -> Result<(), CellError>;
    /// Silences an agent (fault injection). Returns false if this side cannot.
    fn silence(&mut self, node: Node) -> bool;
    /// An agent known to be gone (its process exited), and how.
    fn exited(&mut self) -> Option<(Node, String)>;
    /// Wall-clock deadline for one tick's commands; `None` when they are in once `run_agents`
    /// returns (in-process: no wall clock at all).
    fn deadline(&self) -> Option<Duration>;
}

/// When to silence an agent (fault injection).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SilenceTrigger {
    AtTick(u32),
    /// Once the insertion depth reaches this \[m\] (mid-insertion).
    AtDepth(f64),
}

/// Options of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Overrides the scenario's tick budget.
    pub max_ticks: Option<u32>,
    /// Ticks to keep running after the outcome is known (records the stop).
    pub linger_ticks: u32,
    pub silence: Option<(Node, SilenceTrigger)>,
    /// Pace ticks to the wall clock (for real hardware in the loop).
    pub paced: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            max_ticks: None,
            linger_ticks: 60,
            silence: None,
            paced: false,
        }
    }
}

/// Progress events.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// A phase entered for the first time.
    Phase { tick: u32, phase: CellPhase },
    /// Every 50 ticks.
    Tick { tick: u32, max_ticks: u32 },
    /// The plant stopped hearing an agent.
    Silent { tick: u32, node: Node },
}

/// What a run produced.
#[derive(Debug)]
pub struct RunResult {
    pub verdict: Verdict,
    pub recorder: Recorder,
    pub timeline: Timeline,
    pub period_us: u32,
    pub ticks_run: u32,
    pub start_tick: Option<u32>,
    pub inserted_tick: Option<u32>,
    /// Actuator commands that missed their tick (rcc, cpu).
    pub missed: [u64; 2],
    /// Actuator commands that arrived after their tick (rcc, cpu).
    pub late: [u64; 2],
    /// The agent the plant reported silent, and when.
    pub silent: Option<(Node, u32)>,
    /// When the fault injection silenced an agent.
    pub silenced_at: Option<u32>,
    pub exited: Option<(Node, String)>,
    pub peak_force_n: f64,
    pub digest: u64,
    pub bus: BusLoad,
}

impl RunResult {
    /// Time from `Start` to both agents reporting the insertion complete \[s\].
    pub fn insertion_time_s(&self) -> Option<f64> {
        let (s, i) = (self.start_tick?, self.inserted_tick?);
        // µs → s by division: an exact integer over 1e6 rounds to the nearest decimal (1.949, not
        // 1.9489999999999998)
        Some(f64::from(i.saturating_sub(s)) * f64::from(self.period_us) / 1e6)
    }

    /// The plant's state at the end.
    pub fn final_sample(&self) -> Option<&PlantSample> {
        self.recorder.ticks.last().map(|t| &t.plant)
    }
}

fn idx(node: Node) -> usize {
    match node {
        Node::Cpu => 1,
        _ => 0,
    }
}

const NODES: [Node; 2] = [Node::Rcc, Node::Cpu];

/// After a first wait of `deadline` for an agent that then missed, later waits for it are this
/// short (it is already late; do not stall the cell on it).
const MISSING_WAIT: Duration = Duration::from_millis(2);

/// Runs the cell until a verdict (plus `linger_ticks`) or the tick budget.
#[allow(clippy::too_many_arguments)]
pub fn run<P: PlantModel, B: BusPort, A: AgentSide>(
    plant: &mut P,
    port: &mut B,
    agents: &mut A,
    params: ScenarioParams,
    max_ticks: u32,
    opts: &RunOptions,
    on_event: &mut dyn FnMut(Event),
) -> Result<RunResult, CellError> {
    let period_us = plant.period_us();
    let max_ticks = opts.max_ticks.unwrap_or(max_ticks);
    let watchdog = u32::from(params.watchdog_ticks.max(1));
    let mut sup = Supervisor::new(params);
    let mut rec = Recorder::default();
    let mut timeline = Timeline::default();
    let mut tx = TxCounters::default();
    let mut cmd = DriveCmd::default();
    // each agent's frames per tick, to know when a tick's are all in
    let mut tally = [TickTally::default(), TickTally::default()];
    let mut missed = [0u64; 2];
    let mut late = [0u64; 2];
    let mut run_of_misses = [0u32; 2];
    let mut silent: Option<(Node, u32)> = None;
    let mut silenced_at = None;
    let mut exited: Option<(Node, String)> = None;
    let mut outcome_at: Option<u32> = None;
    let mut first_fault: Option<(Node, FaultReason)> = None;
    let mut inserted_tick = None;
    let mut peak_force: f64 = 0.0;
    let mut non_finite = false;
    let wall_start = Instant::now();
    let mut ticks_run = 0;

    for k in 0..max_ticks {
        ticks_run = k + 1;
        // 1. Publish: the supervisor's commands, then the sensor frames. An agent process runs
        //    tick k as soon as its sensor frame of k is in, so that frame goes last: every other
        //    plant frame of k is then already on its way (one sender's frames stay in order).
        //    In process the order is immaterial (the board hands frames over by identifier).
        let s = plant.sensors();
        let mut msgs = sup.messages(k, &rec.rcc, &rec.cpu);
        msgs.extend([
            Message::Sensor(
                Node::Rcc,
                SensorReadings {
                    header: tx.header(MessageId::SensorRcc, k),
                    counts: s.rcc_counts,
                    drive_fault: s.rcc_drive_fault,
                },
            ),
            Message::Sensor(
                Node::Cpu,
                SensorReadings {
                    header: tx.header(MessageId::SensorCpu, k),
                    counts: s.cpu_counts,
                    drive_fault: s.cpu_drive_fault,
                },
            ),
        ]);
        for m in &msgs {
            let f = m
                .encode()
                .map_err(|e| CellError::Plant(format!("cannot encode {m:?}: {e:?}")))?;
            port.transmit(&f)?;
            rec.frame(k, f);
        }

        // Fault injection.
        if silenced_at.is_none()
            && let Some((node, trig)) = opts.silence
        {
            let fire = match trig {
                SilenceTrigger::AtTick(t) => k >= t,
                SilenceTrigger::AtDepth(d) => {
                    rec.ticks.last().is_some_and(|t| t.plant.depth_m >= d)
                }
            };
            if fire && agents.silence(node) {
                silenced_at = Some(k);
            }
        }

        // 2. The agents run tick k.
        agents.run_agents(k)?;

        // 3. Collect both actuator commands of tick k — and, as each closes its agent's tick
        //    with the number of frames sent before it, those frames too (over a real bus they
        //    may arrive after it: the supervisor must see the same status frames in the same
        //    tick as in process).
        let mut got = [false; 2];
        let started = Instant::now();
        loop {
            let all_in = got == [true, true]
                && NODES
                    .iter()
                    .all(|n| tally[idx(*n)].complete(k) != Some(false));
            let frame = match agents.deadline() {
                None => port.receive()?,
                Some(d) => {
                    if all_in {
                        // Drain what is already there.
                        port.receive()?
                    } else if got == [true, true] {
                        let left = d.saturating_sub(started.elapsed());
                        if left.is_zero() {
                            break;
                        }
                        match port.receive_timeout(left)? {
                            Some(f) => Some(f),
                            None => continue,
                        }
                    } else {
                        let limit = if NODES
                            .iter()
                            .any(|n| !got[idx(*n)] && run_of_misses[idx(*n)] == 0)
                        {
                            d
                        } else {
                            MISSING_WAIT
                        };
                        let left = limit.saturating_sub(started.elapsed());
                        if left.is_zero() {
                            break;
                        }
                        match port.receive_timeout(left)? {
                            Some(f) => Some(f),
                            None => continue,
                        }
                    }
                }
            };
            let Some(frame) = frame else { break };
            let from = MessageId::sender_of_raw(frame.id());
            let msg = rec.frame(k, frame);
            if let (Some(m), Some(n @ (Node::Rcc | Node::Cpu))) = (&msg, from) {
                let t = m.header().tick;
                match m {
                    Message::Actuator(_, a) => tally[idx(n)].close(t, a.frames),
                    _ => tally[idx(n)].frame(t),
                }
            }
            if let Some(Message::Actuator(node, a)) = msg {
                let i = idx(node);
                if a.header.tick == k && !got[i] {
                    got[i] = true;
                    let duty = a.duty.map(f64::from);
                    match node {
                        Node::Cpu => {
                            cmd.cpu = duty;
                            cmd.cpu_enable = a.enable;
                        }
                        _ => {
                            cmd.rcc = duty;
                            cmd.rcc_enable = a.enable;
                        }
                    }
                } else {
                    late[i] += 1;
                }
            }
        }
        for node in NODES {
            let i = idx(node);
            if got[i] {
                run_of_misses[i] = 0;
                continue;
            }
            missed[i] += 1;
            run_of_misses[i] += 1;
            if run_of_misses[i] >= watchdog {
                // The drive's own command watchdog de-energises it.
                match node {
                    Node::Cpu => cmd.cpu_enable = false,
                    _ => cmd.rcc_enable = false,
                }
                if silent.is_none() {
                    silent = Some((node, k));
                    on_event(Event::Silent { tick: k, node });
                }
            }
        }
        if exited.is_none() {
            exited = agents.exited();
        }

        // 4. Integrate one tick.
        plant.step(&cmd);
        let sample = plant.sample();
        rec.tick(k, sample, plant.digest(), cmd, got);
        if !sample.is_finite() {
            non_finite = true;
            outcome_at.get_or_insert(k);
            break;
        }
        if sample.contact_force_n() > peak_force {
            peak_force = sample.contact_force_n();
        }
        if let Some(phase) = timeline.update(k, &rec.rcc, &rec.cpu, sample.contact) {
            on_event(Event::Phase { tick: k, phase });
        }
        if k.is_multiple_of(50) {
            on_event(Event::Tick { tick: k, max_ticks });
        }

        // 5. Outcome.
        for (node, v) in [(Node::Rcc, rec.rcc), (Node::Cpu, rec.cpu)] {
            if v.state == AgentState::Fault && first_fault.is_none() {
                first_fault = Some((node, v.fault));
            }
        }
        if inserted_tick.is_none()
            && rec.rcc.state == AgentState::Inserted
            && rec.cpu.state == AgentState::Inserted
        {
            inserted_tick = Some(k);
        }
        if outcome_at.is_none()
            && (inserted_tick.is_some()
                || first_fault.is_some()
                || silent.is_some()
                || exited.is_some()
                || sup.stuck.is_some())
        {
            outcome_at = Some(k);
        }
        // Give a silence time to be detected by the plant before calling it.
        let linger = if first_fault.is_some_and(|f| f.1 == FaultReason::PeerSilent) {
            opts.linger_ticks.max(2 * watchdog)
        } else {
            opts.linger_ticks
        };
        if outcome_at.is_some_and(|t| k >= t + linger) {
            break;
        }
        if opts.paced {
            let due = Duration::from_micros(u64::from(k + 1) * u64::from(period_us));
            if let Some(wait) = due.checked_sub(wall_start.elapsed()) {
                std::thread::sleep(wait);
            }
        }
    }

    let verdict = if non_finite {
        Verdict::Fault {
            node: Node::Plant,
            reason: FaultReason::NonFinite,
        }
    } else if let Some((node, _)) = silent {
        Verdict::AgentSilent { node }
    } else if let Some((node, _)) = &exited {
        Verdict::AgentSilent { node: *node }
    } else if let Some((node, reason)) = first_fault {
        if reason == FaultReason::HoleNotFound {
            Verdict::HoleNotFound
        } else {
            Verdict::Fault { node, reason }
        }
    } else if inserted_tick.is_some() {
        Verdict::Inserted
    } else if let Some(node) = sup.stuck {
        Verdict::Fault {
            node,
            reason: FaultReason::Timeout,
        }
    } else {
        Verdict::Timeout
    };
    let digest = rec.digest();
    let bus = rec.bus_load(period_us);
    Ok(RunResult {
        verdict,
        timeline,
        period_us,
        ticks_run,
        start_tick: sup.start_tick(),
        inserted_tick,
        missed,
        late,
        silent,
        silenced_at,
        exited,
        peak_force_n: peak_force,
        digest,
        bus,
        recorder: rec,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::plant_model::{Contact, SensorSample};
    use agent_core::io::{Agent, TickInput, TickOutput};
    use hal_sim::{AgentHost, FaultInjection, InProcessBus, InProcessPort};
    use protocol::{ActivationKind, AgentStatus, Command, Header, Phase};

    /// A toy plant: each actuator integrates its duty into counts (1000 counts per unit duty per
    /// tick); its digest is the sum of the counts.
    #[derive(Default)]
    struct Toy {
        counts: [i64; 6],
        tick: u32,
    }

    impl PlantModel for Toy {
        fn period_us(&self) -> u32 {
            1000
        }
        fn sensors(&self) -> SensorSample {
            let c = |i: usize| self.counts[i] as i32;
            SensorSample {
                rcc_counts: [c(0), c(1), c(2)],
                cpu_counts: [c(3), c(4), c(5)],
                ..SensorSample::default()
            }
        }
        fn step(&mut self, cmd: &DriveCmd) {
            for i in 0..3 {
                if cmd.rcc_enable {
                    self.counts[i] += (cmd.rcc[i] * 1000.0).round() as i64;
                }
                if cmd.cpu_enable {
                    self.counts[3 + i] += (cmd.cpu[i] * 1000.0).round() as i64;
                }
            }
            self.tick += 1;
        }
        fn sample(&self) -> PlantSample {
            PlantSample {
                time_us: u64::from(self.tick) * 1000,
                depth_m: self.counts[0] as f64 * 1e-6,
                contact: if self.counts[0] > 50_000 {
                    Contact::OnePoint
                } else {
                    Contact::Free
                },
                ..PlantSample::default()
            }
        }
        fn digest(&self) -> u64 {
            self.counts.iter().sum::<i64>() as u64
        }
    }

    /// Idle → Ready on Arm → GrossMotion on Start → FineMotion after 20 ticks → Inserted after
    /// 100; duty 0.1 while moving; status every tick; faults PeerSilent when the peer's status
    /// is missing for `watchdog` ticks.
    struct Echo {
        node: Node,
        state: AgentState,
        fault: FaultReason,
        since: u32,
        last_peer: Option<u32>,
        alive: u8,
        watchdog: u32,
    }

    impl Echo {
        fn new(node: Node) -> Self {
            Self {
                node,
                state: AgentState::Idle,
                fault: FaultReason::None,
                since: 0,
                last_peer: None,
                alive: 0,
                watchdog: 20,
            }
        }
    }

    impl Agent for Echo {
        fn tick(&mut self, input: &TickInput<'_>) -> TickOutput {
            let k = (input.now_us / 1000) as u32;
            for f in input.rx {
                match Message::decode(f) {
                    Ok(Message::SupervisorCommand(c)) => match (c.command, self.state) {
                        (Command::Arm, AgentState::Idle) => self.state = AgentState::Ready,
                        (Command::Start, AgentState::Ready) => {
                            self.state = AgentState::GrossMotion;
                            self.since = k;
                        }
                        _ => {}
                    },
                    Ok(Message::Status(n, _)) if n != self.node => self.last_peer = Some(k),
                    _ => {}
                }
            }
            if self.state != AgentState::Fault
                && self.last_peer.is_some_and(|t| k > t + self.watchdog)
            {
                self.state = AgentState::Fault;
                self.fault = FaultReason::PeerSilent;
            }
            match self.state {
                AgentState::GrossMotion if k >= self.since + 20 => {
                    self.state = AgentState::FineMotion
                }
                AgentState::FineMotion if k >= self.since + 100 => {
                    self.state = AgentState::Inserted
                }
                _ => {}
            }
            let mut out = TickOutput::disabled();
            if matches!(self.state, AgentState::GrossMotion | AgentState::FineMotion) {
                out.duty = [0.1; 3];
                out.enable = true;
            }
            let status = Message::Status(
                self.node,
                AgentStatus {
                    header: Header {
                        tick: k,
                        alive: self.alive,
                    },
                    state: self.state,
                    phase: Phase::None,
                    fault: self.fault,
                    missed_frames: 0,
                    stale_frames: 0,
                    rejected_frames: 0,
                },
            );
            self.alive = self.alive.wrapping_add(1);
            let _ = out.tx.push(status.encode().unwrap());
            out
        }
        fn state(&self) -> AgentState {
            self.state
        }
        fn phase(&self) -> Phase {
            Phase::None
        }
        fn fault(&self) -> FaultReason {
            self.fault
        }
    }

    struct EchoSide {
        bus: InProcessBus,
        hosts: [AgentHost<Echo, InProcessPort>; 2],
    }

    impl AgentSide for EchoSide {
        fn run_agents(&mut self, tick: u32) -> Result<(), CellError> {
            self.bus.deliver();
            for h in &mut self.hosts {
                h.tick(tick)?;
            }
            self.bus.deliver();
            Ok(())
        }
        fn silence(&mut self, node: Node) -> bool {
            self.bus
                .set_silenced(if node == Node::Rcc { "rcc" } else { "cpu" }, true)
        }
        fn exited(&mut self) -> Option<(Node, String)> {
            None
        }
        fn deadline(&self) -> Option<Duration> {
            None
        }
    }

    fn params() -> ScenarioParams {
        ScenarioParams {
            header: Header::default(),
            switch_distance_m: 0.01,
            blend_width_m: 0.004,
            insertion_force_n: 10.0,
            insertion_depth_m: 0.02,
            activation: ActivationKind::Step,
            watchdog_ticks: 20,
        }
    }

    fn run_echo(opts: &RunOptions, faults: FaultInjection) -> RunResult {
        let bus = InProcessBus::new(faults);
        let mut port = bus.attach("plant");
        let hosts = [
            AgentHost::new(Node::Rcc, Echo::new(Node::Rcc), bus.attach("rcc"), 1000),
            AgentHost::new(Node::Cpu, Echo::new(Node::Cpu), bus.attach("cpu"), 1000),
        ];
        let mut side = EchoSide { bus, hosts };
        let mut plant = Toy::default();
        run(
            &mut plant,
            &mut port,
            &mut side,
            params(),
            2000,
            opts,
            &mut |_| {},
        )
        .unwrap()
    }

    #[test]
    fn lockstep_runs_the_supervisor_sequence_to_a_verdict_with_no_missed_commands() {
        let r = run_echo(&RunOptions::default(), FaultInjection::NONE);
        assert_eq!(r.verdict, Verdict::Inserted);
        assert_eq!(r.missed, [0, 0]);
        assert_eq!(r.late, [0, 0]);
        // Arm at 0 → the agents are Ready in their tick 0 (plant frames of tick k reach them at
        // k) → the plant hears it at 0 and sends Start at 1; Inserted 100 ticks later.
        assert_eq!(r.start_tick, Some(1));
        assert_eq!(r.inserted_tick, Some(101));
        assert_eq!(r.ticks_run, 101 + RunOptions::default().linger_ticks + 1);
        // Toy plant: duty 0.1 → 100 counts per tick on each of the six actuators, from the tick
        // the agents start moving (1) to the tick they report inserted (101, exclusive).
        assert_eq!(r.final_sample().unwrap().depth_m, 100.0 * 100.0 * 1e-6);
        let phases: Vec<CellPhase> = r.timeline.first_entries().iter().map(|e| e.1).collect();
        assert_eq!(
            phases,
            vec![
                CellPhase::Setup,
                CellPhase::GrossMotion,
                CellPhase::Switch,
                CellPhase::Approach,
                CellPhase::Inserted
            ]
        );
    }

    #[test]
    fn same_run_same_digest_and_a_different_run_a_different_one() {
        let a = run_echo(&RunOptions::default(), FaultInjection::NONE);
        let b = run_echo(&RunOptions::default(), FaultInjection::NONE);
        assert_eq!(a.digest, b.digest);
        let c = run_echo(
            &RunOptions {
                max_ticks: Some(50),
                ..RunOptions::default()
            },
            FaultInjection::NONE,
        );
        assert_ne!(a.digest, c.digest);
    }

    #[test]
    fn a_silenced_agent_is_reported_and_its_drives_cut_after_the_watchdog() {
        let opts = RunOptions {
            silence: Some((Node::Rcc, SilenceTrigger::AtTick(30))),
            ..RunOptions::default()
        };
        let r = run_echo(&opts, FaultInjection::NONE);
        assert_eq!(r.silenced_at, Some(30));
        assert_eq!(r.verdict, Verdict::AgentSilent { node: Node::Rcc });
        // Misses start at tick 30; the 20th in a row is tick 49.
        assert_eq!(r.silent, Some((Node::Rcc, 49)));
        let t49 = &r.recorder.ticks[49];
        assert!(!t49.cmd.rcc_enable, "drive watchdog cut the drives");
        assert!(
            r.recorder.ticks[48].cmd.rcc_enable,
            "last command kept until then"
        );
        // The peer noticed: its status says PeerSilent.
        assert_eq!(r.recorder.cpu.fault, FaultReason::PeerSilent);
    }

    #[test]
    fn lost_frames_are_counted_as_missed_commands_and_the_last_command_is_kept() {
        let r = run_echo(
            &RunOptions::default(),
            FaultInjection {
                seed: 5,
                loss: 0.05,
                ..FaultInjection::NONE
            },
        );
        assert!(r.missed[0] + r.missed[1] > 0);
        for t in &r.recorder.ticks {
            if !t.arrived[0] && t.tick > 0 {
                let prev = &r.recorder.ticks[t.tick as usize - 1];
                assert_eq!(t.cmd.rcc, prev.cmd.rcc);
            }
        }
    }
}
