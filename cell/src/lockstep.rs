//! The lockstep tick loop. The plant is the clock: at tick k it publishes its sensor frames (and
//! the supervisor's commands), the agents run tick k, the plant waits for both actuator commands
//! of tick k (in-process they are already there; over a real bus with a wall-clock deadline),
//! then integrates one tick. A command that misses the deadline is counted and the last one kept,
//! as a real drive would; after `watchdog_ms` of misses in a row the drive's own command
//! watchdog ([`DriveWatchdog`]) disables it, latched until the supervisor re-arms it, and the
//! plant reports the agent silent.

use crate::drive_watchdog::DriveWatchdog;
use crate::error::CellError;
use crate::plant_model::{PlantModel, PlantSample};
use crate::recorder::{BusLoad, Recorder};
use crate::supervisor::CellSupervisor;
use crate::timeline::{CellPhase, Timeline};
use crate::verdict::{self, AgentReport, Belief, Criteria, Ending, Truth, Verdict};
use agent_core::tx::TxCounters;
use hal_sim::{BusPort, TickTally};
use host_plant::{DriveCommands, MachineGeometry};
use protocol::{
    AgentState, FaultReason, Frame, Message, MessageId, Node, ScenarioParams, SensorReadings,
};
use std::time::{Duration, Instant};

/// Where the agents run, as the loop sees it.
pub trait AgentSide {
    /// Runs the agents' tick `tick` after the plant queued its frames (in-process: deliver, tick
    /// both, deliver). Over a real bus the agents run on their own and this does nothing.
    fn run_agents(&mut self, tick: u32) -> Result<(), CellError>;
    /// Silences an agent (fault injection). Returns false if this side cannot.
    fn silence(&mut self, node: Node) -> bool;
    /// Puts an agent's CAN controller bus-off (fault injection: deaf and mute), recovering after
    /// `recovery_us` (`None`: it stays bus-off). Returns false if this side cannot.
    fn bus_off(&mut self, _node: Node, _recovery_us: Option<u32>) -> bool {
        false
    }
    /// An agent known to be gone (its process exited), and how.
    fn exited(&mut self) -> Option<(Node, String)>;
    /// Wall-clock deadline for one tick's commands; `None` when they are in once `run_agents`
    /// returns (in-process: no wall clock at all).
    fn deadline(&self) -> Option<Duration>;
}

/// A CAN controller's bus-off recovery at 1 Mbit/s: 128 occurrences of 11 recessive bits
/// (ISO 11898-1) \[µs\]. The FDCAN starts it at once when its driver recovers automatically
/// (embassy's does).
pub const BUS_OFF_RECOVERY_US: u32 = 128 * 11;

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
    /// An agent's controller goes bus-off (neither sends nor receives) once the trigger fires.
    pub bus_off: Option<(Node, SilenceTrigger)>,
    /// How long the bus-off controller takes to recover \[µs\] (`None`: it does not; see
    /// [`BUS_OFF_RECOVERY_US`]).
    pub bus_off_recovery_us: Option<u32>,
    /// Pace ticks to the wall clock (for real hardware in the loop).
    pub paced: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            max_ticks: None,
            linger_ticks: 60,
            silence: None,
            bus_off: None,
            bus_off_recovery_us: Some(BUS_OFF_RECOVERY_US),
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
    /// How the run ended, before it was judged.
    pub ending: Ending,
    /// The plant's ground truth when the run was decided.
    pub truth: Truth,
    /// What the agents believed then.
    pub belief: Belief,
    /// What the verdict judged the truth against.
    pub criteria: Criteria,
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
    /// What drawing the cell needs, with `recorder.scene` (none for a plant without geometry).
    pub geometry: Option<MachineGeometry>,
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

/// The plant's duties and enable of `node`'s drives (`None` for the plant).
fn drive_of(cmd: &mut DriveCommands, node: Node) -> Option<(&mut [f64; 3], &mut bool)> {
    match node {
        Node::Rcc => Some((&mut cmd.rcc, &mut cmd.rcc_enable)),
        Node::Cpu => Some((&mut cmd.cpu, &mut cmd.cpu_enable)),
        Node::Plant => None,
    }
}

/// After a first wait of `deadline` for an agent that then missed, later waits for it are this
/// short (it is already late; do not stall the cell on it).
const MISSING_WAIT: Duration = Duration::from_millis(2);

/// Runs the cell until a verdict (plus `linger_ticks`) or the tick budget.
pub fn run<P: PlantModel, B: BusPort, A: AgentSide>(
    plant: &mut P,
    port: &mut B,
    agents: &mut A,
    params: ScenarioParams,
    max_ticks: u32,
    opts: &RunOptions,
    on_event: &mut dyn FnMut(Event),
) -> Result<RunResult, CellError> {
    let max_ticks = opts.max_ticks.unwrap_or(max_ticks);
    let mut run = Lockstep::new(plant, port, agents, params, max_ticks, opts, on_event);
    for k in 0..max_ticks {
        run.ticks_run = k + 1;
        run.publish(k)?;
        run.inject_silence(k);
        // Step 2: the agents run tick k.
        run.agents.run_agents(k)?;
        let arrived = run.collect(k)?;
        run.account_misses(k, arrived);
        if !run.integrate(k, arrived) || run.decided(k) {
            break;
        }
        run.pace(k);
    }
    Ok(run.finish())
}

/// What decides the verdict, as the run goes.
#[derive(Debug, Default)]
struct Outcome {
    /// The plant's state stopped being finite.
    non_finite: bool,
    /// The agent the plant stopped hearing, and when.
    silent: Option<(Node, u32)>,
    /// An agent process that exited, and how.
    exited: Option<(Node, String)>,
    /// The first agent seen in `Fault` (by any of its frames).
    first_fault: Option<Node>,
    /// Each agent's first fault reason from a status frame (rcc, cpu): only the status frame
    /// carries it, and it may come after a heartbeat or cooperation frame already said `Fault`.
    reasons: [Option<FaultReason>; 2],
    /// Both agents report the insertion complete.
    inserted_tick: Option<u32>,
    /// The tick the outcome was known.
    at: Option<u32>,
    /// The truth and the belief at that tick.
    truth: Option<Truth>,
    belief: Option<Belief>,
}

impl Outcome {
    /// The first fault, with its reason (`None` if no status frame gave it).
    fn fault(&self) -> Option<(Node, FaultReason)> {
        self.first_fault.map(|n| (n, self.reason(n)))
    }

    /// The first fault reason `node`'s status frames gave (`None` if none did).
    fn reason(&self, node: Node) -> FaultReason {
        node.machine_index()
            .and_then(|i| self.reasons.get(i).copied().flatten())
            .unwrap_or(FaultReason::None)
    }

    /// How the run ended, most severe cause first; `stuck`: the agent the supervisor gave up on.
    fn ending(&self, stuck: Option<Node>) -> Ending {
        if self.non_finite {
            Ending::PlantNonFinite
        } else if let Some((node, _)) = self.silent {
            Ending::Silent(node)
        } else if let Some((node, _)) = &self.exited {
            Ending::Silent(*node)
        } else if let Some((node, reason)) = self.fault() {
            Ending::Fault { node, reason }
        } else if self.inserted_tick.is_some() {
            Ending::Inserted
        } else if let Some(node) = stuck {
            Ending::NeverStarted(node)
        } else {
            Ending::TimeRanOut
        }
    }
}

/// One run of the loop: the plant, the bus and the agents, and what the run has seen so far.
/// Each tick k: [`publish`](Self::publish) → the agents run → [`collect`](Self::collect) →
/// [`account_misses`](Self::account_misses) → [`integrate`](Self::integrate) →
/// [`decided`](Self::decided).
struct Lockstep<'r, P, B, A> {
    plant: &'r mut P,
    port: &'r mut B,
    agents: &'r mut A,
    opts: &'r RunOptions,
    on_event: &'r mut dyn FnMut(Event),
    period_us: u32,
    max_ticks: u32,
    /// The watchdog limit \[ticks\] (`watchdog_ms` at this period).
    watchdog: u32,
    /// Each machine's drive command watchdog (rcc, cpu).
    drive_watchdogs: [DriveWatchdog; 2],
    /// The tick of the command in force per machine, and whether a late one newer than it was
    /// applied in the tick being collected.
    applied_tick: [Option<u32>; 2],
    fed_late: [bool; 2],
    sup: CellSupervisor,
    rec: Recorder,
    timeline: Timeline,
    tx: TxCounters,
    /// The drive commands in force (a missed one keeps the last).
    cmd: DriveCommands,
    /// Each agent's frames per tick, to know when a tick's are all in (rcc, cpu).
    tally: [TickTally; 2],
    /// Commands that missed their tick, and that came after it.
    missed: [u64; 2],
    late: [u64; 2],
    silenced_at: Option<u32>,
    outcome: Outcome,
    /// What "inserted" means for this run.
    criteria: Criteria,
    /// The translator's believed insertion depth, from its latest `PegState`.
    believed_depth: Option<f64>,
    peak_force: f64,
    wall_start: Instant,
    ticks_run: u32,
}

impl<'r, P: PlantModel, B: BusPort, A: AgentSide> Lockstep<'r, P, B, A> {
    fn new(
        plant: &'r mut P,
        port: &'r mut B,
        agents: &'r mut A,
        params: ScenarioParams,
        max_ticks: u32,
        opts: &'r RunOptions,
        on_event: &'r mut dyn FnMut(Event),
    ) -> Self {
        let criteria = Criteria::new(f64::from(params.insertion_depth_m), plant.bore());
        let period_us = plant.period_us();
        let watchdog =
            agent_core::config::ticks_in(u32::from(params.watchdog_ms) * 1000, period_us);
        Self {
            period_us,
            criteria,
            believed_depth: None,
            plant,
            port,
            agents,
            opts,
            on_event,
            max_ticks,
            watchdog,
            drive_watchdogs: [DriveWatchdog::new(watchdog); 2],
            applied_tick: [None; 2],
            fed_late: [false; 2],
            sup: CellSupervisor::new(params, period_us),
            rec: Recorder::default(),
            timeline: Timeline::default(),
            tx: TxCounters::default(),
            cmd: DriveCommands::default(),
            tally: [TickTally::default(), TickTally::default()],
            missed: [0; 2],
            late: [0; 2],
            silenced_at: None,
            outcome: Outcome::default(),
            peak_force: 0.0,
            wall_start: Instant::now(),
            ticks_run: 0,
        }
    }

    /// Step 1: the supervisor's commands, then the sensor frames. An agent process runs tick k as
    /// soon as its sensor frame of k is in, so that frame goes last: every other plant frame of
    /// k is then already on its way (one sender's frames stay in order). In process the order is
    /// immaterial (the board hands frames over by identifier).
    fn publish(&mut self, k: u32) -> Result<(), CellError> {
        let s = self.plant.sensors();
        let mut msgs = self.sup.messages(k, &self.rec.rcc, &self.rec.cpu);
        if msgs.iter().any(
            |m| matches!(m, Message::SupervisorCommand(c) if c.command == protocol::Command::Arm),
        ) {
            // Arming is the supervisor's explicit re-arm of the drive watchdogs.
            self.drive_watchdogs
                .iter_mut()
                .for_each(DriveWatchdog::rearm);
        }
        msgs.extend([
            Message::Sensor(
                Node::Rcc,
                SensorReadings {
                    header: self.tx.header(MessageId::SensorRcc, k),
                    counts: s.rcc_counts,
                    drive_fault: s.rcc_drive_fault,
                },
            ),
            Message::Sensor(
                Node::Cpu,
                SensorReadings {
                    header: self.tx.header(MessageId::SensorCpu, k),
                    counts: s.cpu_counts,
                    drive_fault: s.cpu_drive_fault,
                },
            ),
        ]);
        for m in &msgs {
            let f = m
                .encode()
                .map_err(|e| CellError::Plant(format!("cannot encode {m:?}: {e:?}")))?;
            self.port.transmit(&f)?;
            self.rec.frame(k, f);
        }
        Ok(())
    }

    /// Fault injection: silences the agent of `opts.silence` (or puts that of `opts.bus_off`
    /// bus-off) once its trigger fires.
    fn inject_silence(&mut self, k: u32) {
        if self.silenced_at.is_some() {
            return;
        }
        let fired = |trig: SilenceTrigger| match trig {
            SilenceTrigger::AtTick(t) => k >= t,
            SilenceTrigger::AtDepth(d) => {
                self.rec.ticks.last().is_some_and(|t| t.plant.depth_m >= d)
            }
        };
        let silence = self.opts.silence.filter(|(_, t)| fired(*t));
        let bus_off = self.opts.bus_off.filter(|(_, t)| fired(*t));
        let done = match (silence, bus_off) {
            (Some((node, _)), _) => self.agents.silence(node),
            (None, Some((node, _))) => self.agents.bus_off(node, self.opts.bus_off_recovery_us),
            (None, None) => false,
        };
        if done {
            self.silenced_at = Some(k);
        }
    }

    /// Step 3: both actuator commands of tick k — and, as each closes its agent's tick with the
    /// number of frames sent before it, those frames too (over a real bus they may arrive after
    /// it: the supervisor must see the same status frames in the same tick as in process).
    /// Returns which commands arrived (rcc, cpu).
    fn collect(&mut self, k: u32) -> Result<[bool; 2], CellError> {
        let mut got = [false; 2];
        self.fed_late = [false; 2];
        let started = Instant::now();
        while let Some(frame) = self.next_frame(k, got, started)? {
            self.take(k, frame, &mut got);
        }
        Ok(got)
    }

    /// The next frame on the bus, or `None` once there is nothing (more) to wait for: in process
    /// when the bus is empty; over a real bus when tick k is complete and drained, or the wait
    /// for what is missing is over (the deadline, or [`MISSING_WAIT`] if every missing command's
    /// agent already missed the last tick).
    fn next_frame(
        &mut self,
        k: u32,
        got: [bool; 2],
        started: Instant,
    ) -> Result<Option<Frame>, CellError> {
        let Some(deadline) = self.agents.deadline() else {
            return Ok(self.port.receive()?);
        };
        let both = got == [true, true];
        if both && self.tally.iter().all(|t| t.complete(k) != Some(false)) {
            return Ok(self.port.receive()?);
        }
        let first_miss = (got.iter().zip(&self.drive_watchdogs))
            .any(|(got, watchdog)| !got && watchdog.run_of_misses() == 0);
        let limit = if both || first_miss {
            deadline
        } else {
            MISSING_WAIT
        };
        loop {
            let left = limit.saturating_sub(started.elapsed());
            if left.is_zero() {
                return Ok(None);
            }
            if let Some(f) = self.port.receive_timeout(left)? {
                return Ok(Some(f));
            }
        }
    }

    /// Records a frame seen while collecting tick k, counts it for its sender's tick, and takes
    /// an actuator command of tick k (a second one, or one of another tick, is late).
    fn take(&mut self, k: u32, frame: Frame, got: &mut [bool; 2]) {
        let from = protocol::MessageId::sender_of_raw(frame.id());
        let msg = self.rec.frame(k, frame);
        match &msg {
            Some(Message::Status(n, st)) if st.state == AgentState::Fault => {
                if let Some(reason) = n
                    .machine_index()
                    .and_then(|i| self.outcome.reasons.get_mut(i))
                {
                    reason.get_or_insert(st.fault);
                }
            }
            Some(Message::PegState(p)) => {
                self.believed_depth = Some(Belief::depth_from_distance(p.distance_z));
            }
            _ => {}
        }
        if let (Some(m), Some(tally)) = (
            &msg,
            from.and_then(Node::machine_index)
                .and_then(|i| self.tally.get_mut(i)),
        ) {
            let t = m.header().tick;
            match m {
                Message::Actuator(_, a) => tally.close(t, a.frames),
                _ => tally.frame(t),
            }
        }
        let Some(Message::Actuator(node, a)) = msg else {
            return;
        };
        let Some(i) = node.machine_index() else {
            return;
        };
        if a.header.tick != k || got[i] {
            self.late[i] += 1;
            // A drive takes the newest command it receives: a late one newer than the one in
            // force is applied (and feeds the watchdog); an older one is dropped.
            if a.header.tick < k && self.applied_tick[i].is_none_or(|t| a.header.tick > t) {
                self.fed_late[i] = true;
                self.apply(node, i, &a);
            }
            return;
        }
        got[i] = true;
        self.apply(node, i, &a);
    }

    /// Puts an actuator command in force (the enable only while the drive watchdog is armed).
    fn apply(&mut self, node: Node, i: usize, a: &protocol::ActuatorCommand) {
        self.applied_tick[i] = Some(a.header.tick);
        let duty = a.duty.map(f64::from);
        // A tripped drive watchdog keeps the drives off until the supervisor re-arms it.
        let enable = self.drive_watchdogs[i].command() && a.enable;
        if let Some((d, e)) = drive_of(&mut self.cmd, node) {
            *d = duty;
            *e = enable;
        }
    }

    /// Counts the commands that missed tick k; after `watchdog` misses in a row the drive's own
    /// command watchdog de-energises it and the plant reports the agent silent. Notes an agent
    /// process that exited.
    fn account_misses(&mut self, k: u32, got: [bool; 2]) {
        for (i, node) in Node::MACHINES.into_iter().enumerate() {
            if got[i] {
                continue;
            }
            self.missed[i] += 1;
            if self.fed_late[i] {
                continue;
            }
            if self.drive_watchdogs[i].miss() {
                if let Some((_, enable)) = drive_of(&mut self.cmd, node) {
                    *enable = false;
                }
                if self.outcome.silent.is_none() {
                    self.outcome.silent = Some((node, k));
                    (self.on_event)(Event::Silent { tick: k, node });
                }
            }
        }
        if self.outcome.exited.is_none() {
            self.outcome.exited = self.agents.exited();
        }
    }

    /// Step 4: integrates one tick with the commands in force and records it. False if the plant's
    /// state is no longer finite (the run ends).
    fn integrate(&mut self, k: u32, got: [bool; 2]) -> bool {
        self.plant.step(&self.cmd);
        let sample = self.plant.sample();
        self.rec.tick(k, sample, self.plant.digest(), self.cmd, got);
        self.plant.record_scene(k, &mut self.rec.scene);
        if !sample.is_finite() {
            self.outcome.non_finite = true;
            self.outcome.at.get_or_insert(k);
            return false;
        }
        let peak = sample.peak_force_n.max(sample.contact_force_n());
        if peak > self.peak_force {
            self.peak_force = peak;
        }
        let (rcc, cpu) = (&self.rec.rcc, &self.rec.cpu);
        if let Some(phase) = self.timeline.update(k, rcc, cpu, sample.contact) {
            (self.on_event)(Event::Phase { tick: k, phase });
        }
        if k.is_multiple_of(50) {
            (self.on_event)(Event::Tick {
                tick: k,
                max_ticks: self.max_ticks,
            });
        }
        true
    }

    /// Step 5: notes the outcome once it is known; true once the run has lingered after it long
    /// enough (a peer-silence fault lingers at least two watchdog periods, for the plant to
    /// detect the silence before the verdict is called).
    fn decided(&mut self, k: u32) -> bool {
        let o = &mut self.outcome;
        for (node, v) in [(Node::Rcc, self.rec.rcc), (Node::Cpu, self.rec.cpu)] {
            if v.state == AgentState::Fault && o.first_fault.is_none() {
                o.first_fault = Some(node);
            }
        }
        if o.inserted_tick.is_none()
            && self.rec.rcc.state == AgentState::Inserted
            && self.rec.cpu.state == AgentState::Inserted
        {
            o.inserted_tick = Some(k);
        }
        if o.at.is_none()
            && (o.inserted_tick.is_some()
                || o.first_fault.is_some()
                || o.silent.is_some()
                || o.exited.is_some()
                || self.sup.stuck.is_some())
        {
            o.at = Some(k);
            self.snapshot(k);
        }
        let o = &self.outcome;
        let linger = if o.fault().is_some_and(|f| f.1 == FaultReason::PeerSilent) {
            self.opts.linger_ticks.max(2 * self.watchdog)
        } else {
            self.opts.linger_ticks
        };
        o.at.is_some_and(|t| k >= t + linger)
    }

    /// The plant's truth and the agents' belief after tick k (the tick the run was decided).
    fn snapshot(&mut self, k: u32) {
        let sample = self.rec.ticks.last().map(|t| t.plant).unwrap_or_default();
        self.outcome.truth = Some(Truth::of(k, &sample, self.peak_force));
        self.outcome.belief = Some(self.belief());
    }

    /// What the agents report and believe now.
    fn belief(&self) -> Belief {
        let report = |v: &crate::timeline::AgentView, n: Node| AgentReport {
            state: v.state,
            fault: self.outcome.reason(n),
        };
        Belief {
            rcc: report(&self.rec.rcc, Node::Rcc),
            cpu: report(&self.rec.cpu, Node::Cpu),
            depth_m: self.believed_depth,
        }
    }

    /// With `opts.paced`, sleeps until tick k + 1 is due on the wall clock.
    fn pace(&self, k: u32) {
        if !self.opts.paced {
            return;
        }
        let due = Duration::from_micros(u64::from(k + 1) * u64::from(self.period_us));
        if let Some(wait) = due.checked_sub(self.wall_start.elapsed()) {
            std::thread::sleep(wait);
        }
    }

    /// The verdict and everything recorded.
    fn finish(mut self) -> RunResult {
        if self.outcome.truth.is_none() {
            self.snapshot(self.ticks_run.saturating_sub(1));
        }
        let ending = self.outcome.ending(self.sup.stuck);
        let truth = self
            .outcome
            .truth
            .unwrap_or_else(|| Truth::of(0, &PlantSample::default(), 0.0));
        // The states when it was decided; the reasons as the status frames gave them, also
        // those that came in after.
        let mut belief = self.outcome.belief.unwrap_or_default();
        for (r, n) in [(&mut belief.rcc, Node::Rcc), (&mut belief.cpu, Node::Cpu)] {
            r.fault = self.outcome.reason(n);
        }
        let verdict = verdict::judge(&self.criteria, ending, &truth, &belief);
        let digest = self.rec.digest();
        let bus = self.rec.bus_load(self.period_us);
        RunResult {
            verdict,
            ending,
            truth,
            belief,
            criteria: self.criteria,
            timeline: self.timeline,
            period_us: self.period_us,
            ticks_run: self.ticks_run,
            start_tick: self.sup.start_tick(),
            inserted_tick: self.outcome.inserted_tick,
            missed: self.missed,
            late: self.late,
            silent: self.outcome.silent,
            silenced_at: self.silenced_at,
            exited: self.outcome.exited,
            peak_force_n: self.peak_force,
            digest,
            bus,
            geometry: self.plant.machine_geometry(),
            recorder: self.rec,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agent_core::io::{Agent, TickInput, TickOutput};
    use hal_sim::{AgentHost, FaultInjection, InProcessBus, InProcessPort};
    use host_plant::{ContactState, PlantSensors};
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
        fn sensors(&self) -> PlantSensors {
            let c = |i: usize| self.counts[i] as i32;
            PlantSensors {
                rcc_counts: [c(0), c(1), c(2)],
                cpu_counts: [c(3), c(4), c(5)],
                ..PlantSensors::default()
            }
        }
        fn step(&mut self, cmd: &DriveCommands) {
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
                    ContactState::OnePoint
                } else {
                    ContactState::Free
                },
                ..PlantSample::default()
            }
        }
        fn digest(&self) -> u64 {
            self.counts.iter().sum::<i64>() as u64
        }
        fn bore(&self) -> verdict::Bore {
            verdict::Bore {
                radius_m: 1.0,
                entry_depth_m: 0.0,
            }
        }
    }

    /// Idle → Ready on Arm → GrossMotion on Start → FineMotion after 20 ticks → Inserted after
    /// 100; duty 0.1 while moving; status every tick; faults PeerSilent when the peer's status
    /// is missing for `watchdog` ticks, or `fault_at`'s reason at its tick — then, with
    /// `reason_late`, it says so first in a heartbeat and gives the reason in the next tick's
    /// status.
    struct Echo {
        node: Node,
        state: AgentState,
        fault: FaultReason,
        since: u32,
        last_peer: Option<u32>,
        alive: u8,
        watchdog: u32,
        fault_at: Option<(u32, FaultReason)>,
        reason_late: bool,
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
                fault_at: None,
                reason_late: false,
            }
        }
    }

    impl Agent for Echo {
        fn tick(&mut self, input: &TickInput<'_>, out: &mut TickOutput) {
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
            let mut faulted_now = false;
            if let Some((t, reason)) = self.fault_at
                && k == t
                && self.state != AgentState::Fault
            {
                self.state = AgentState::Fault;
                self.fault = reason;
                faulted_now = true;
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
            out.clear();
            if matches!(self.state, AgentState::GrossMotion | AgentState::FineMotion) {
                out.duty = [0.1; 3];
                out.enable = true;
            }
            let header = Header {
                tick: k,
                alive: self.alive,
            };
            if faulted_now && self.reason_late {
                let hb = Message::Heartbeat(
                    self.node,
                    protocol::Heartbeat {
                        header,
                        state: self.state,
                    },
                );
                let _ = out.tx.push(hb.encode().unwrap());
                return;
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
        /// The tick a silenced agent speaks again.
        resume_at: Option<u32>,
    }

    impl AgentSide for EchoSide {
        fn run_agents(&mut self, tick: u32) -> Result<(), CellError> {
            if self.resume_at == Some(tick) {
                self.bus.set_silenced("rcc", false);
                self.bus.set_silenced("cpu", false);
            }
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
            // the toy plant's depth when the echoes report inserted
            insertion_depth_m: 0.01,
            activation: ActivationKind::Step,
            watchdog_ms: 20,
        }
    }

    fn run_echo(opts: &RunOptions, faults: FaultInjection) -> RunResult {
        run_echoes(opts, faults, Echo::new(Node::Rcc), Echo::new(Node::Cpu))
    }

    fn run_echoes(opts: &RunOptions, faults: FaultInjection, rcc: Echo, cpu: Echo) -> RunResult {
        run_echoes_resuming(opts, faults, rcc, cpu, None)
    }

    fn run_echoes_resuming(
        opts: &RunOptions,
        faults: FaultInjection,
        rcc: Echo,
        cpu: Echo,
        resume_at: Option<u32>,
    ) -> RunResult {
        let bus = InProcessBus::new(faults);
        let mut port = bus.attach("plant");
        let hosts = [
            AgentHost::new(Node::Rcc, rcc, bus.attach("rcc"), 1000),
            AgentHost::new(Node::Cpu, cpu, bus.attach("cpu"), 1000),
        ];
        let mut side = EchoSide {
            bus,
            hosts,
            resume_at,
        };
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
        assert_eq!(r.verdict, Verdict::Inserted { depth_m: 0.01 });
        assert_eq!(r.ending, Ending::Inserted);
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

    /// Issue 11: the plant's drive watchdog did not latch: after "agent silent" the next timely
    /// command re-energised the drives.
    #[test]
    fn the_drive_watchdog_stays_latched_when_a_silent_agent_speaks_again() {
        let opts = RunOptions {
            silence: Some((Node::Rcc, SilenceTrigger::AtTick(30))),
            linger_ticks: 100,
            ..RunOptions::default()
        };
        let r = run_echoes_resuming(
            &opts,
            FaultInjection::NONE,
            Echo::new(Node::Rcc),
            Echo::new(Node::Cpu),
            Some(60),
        );
        assert_eq!(r.silent, Some((Node::Rcc, 49)));
        let t = &r.recorder.ticks;
        assert!(t[48].cmd.rcc_enable);
        // Commands arrive again from tick 60 (tallied as the translator's, not missed) ...
        assert!(r.ticks_run > 100, "{}", r.ticks_run);
        assert!(r.missed[0] < 40, "missed {}", r.missed[0]);
        // ... and the drives stay off to the end: no re-arm was sent.
        for rec in &t[49..] {
            assert!(!rec.cmd.rcc_enable, "re-energised at tick {}", rec.tick);
        }
        assert_eq!(r.verdict, Verdict::AgentSilent { node: Node::Rcc });
    }

    /// Issue 11: the verdict's reason was `None` when a frame other than the status (a
    /// heartbeat, a cooperation frame) said `Fault` before the status frame with the reason.
    #[test]
    fn the_fault_reason_comes_from_the_status_frame_not_an_earlier_heartbeat() {
        let mut cpu = Echo::new(Node::Cpu);
        cpu.fault_at = Some((40, FaultReason::ForceLimit));
        cpu.reason_late = true;
        let r = run_echoes(
            &RunOptions::default(),
            FaultInjection::NONE,
            Echo::new(Node::Rcc),
            cpu,
        );
        assert_eq!(
            r.verdict,
            Verdict::Fault {
                node: Node::Cpu,
                reason: FaultReason::ForceLimit
            }
        );
        assert_eq!(r.belief.cpu.fault, FaultReason::ForceLimit);
        // Decided at the heartbeat's tick.
        assert_eq!(r.truth.tick, 40);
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
