//! The agent's supervision, the same for both machines: watchdogs on the plant's and the peer's
//! streams, the cell supervisor's commands, scenario parameters, emergency stop, the mode machine,
//! force → duty scaling with the force limit, and the status / heartbeat / telemetry frames.
//! The agent loop ([`crate::agent_loop`]) runs the kinematics and the control around it.

use crate::config::{ActivationParams, DriveConfig, SafeStop, SupervisionConfig};
use crate::inbox::Inbox;
use crate::io::{CanState, MAX_SAMPLES, MAX_TX_FRAMES, TickInput};
use crate::mode::ModeMachine;
use crate::tx::TxCounters;
use crate::watchdog::{Freshness, StreamMonitor};
use nalgebra::Vector3;
use protocol::{
    AgentState, AgentStatus, Command, FaultReason, Frame, Header, Heartbeat, Message, MessageId,
    Node, Phase, ScenarioParams, Telemetry,
};

/// Ranges a `ScenarioParams` frame must respect to be taken.
pub mod param_limits {
    /// Switch distance (0, 0.1] m.
    pub const SWITCH_MAX_M: f32 = 0.1;
    /// Blend width [0, 0.05] m.
    pub const BLEND_MAX_M: f32 = 0.05;
    /// Insertion force (0, 100] N.
    pub const FORCE_MAX_N: f32 = 100.0;
    /// Insertion depth (0, 0.1] m.
    pub const DEPTH_MAX_M: f32 = 0.1;
}

/// The task parameters the scenario may override (the agent's config gives the defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskParams {
    pub activation: ActivationParams,
    /// Programmed insertion force \[N\].
    pub insertion_force_n: f32,
    /// Depth at which the insertion is complete \[m\].
    pub insertion_depth_m: f32,
}

impl Default for TaskParams {
    /// The reference cell's task: the default activation, 10 N to 20 mm.
    fn default() -> Self {
        Self {
            activation: ActivationParams::default(),
            insertion_force_n: 10.0,
            insertion_depth_m: 0.02,
        }
    }
}

impl TaskParams {
    pub fn is_valid(&self) -> bool {
        use param_limits::*;
        self.activation.is_valid()
            && self.activation.switch_distance_m <= SWITCH_MAX_M
            && self.activation.blend_width_m >= 0.0
            && self.activation.blend_width_m <= BLEND_MAX_M
            && self.insertion_force_n > 0.0
            && self.insertion_force_n <= FORCE_MAX_N
            && self.insertion_depth_m > 0.0
            && self.insertion_depth_m <= DEPTH_MAX_M
    }

    /// These parameters with a scenario's values (validated by the caller).
    pub fn with_scenario(&self, p: &ScenarioParams) -> Self {
        Self {
            activation: ActivationParams {
                kind: p.activation,
                switch_distance_m: p.switch_distance_m,
                blend_width_m: p.blend_width_m,
            },
            insertion_force_n: p.insertion_force_n,
            insertion_depth_m: p.insertion_depth_m,
        }
    }
}

/// Command outcomes of this tick, for the agent to act on (latching a hold pose, initialising
/// a motion).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Events {
    /// The state at the start of the tick.
    pub prev: AgentState,
    /// A command was refused this tick.
    pub refused: bool,
}

/// The per-tick supervision both agents share. Its state is read through methods; it changes only
/// through the tick's steps ([`Supervision::begin`], the transitions, [`Supervision::duties`],
/// [`Supervision::finish`]).
#[derive(Debug, Clone)]
pub struct Supervision {
    node: Node,
    mode: ModeMachine,
    cfg: SupervisionConfig,
    drive: DriveConfig,
    /// Task parameters in effect (config defaults, then the scenario's).
    task: TaskParams,
    sensor: StreamMonitor,
    peer: StreamMonitor,
    tx: TxCounters,
    /// This node's periodic frames (`None`: the node has no such stream).
    status_id: Option<MessageId>,
    heartbeat_id: MessageId,
    telemetry_id: Option<MessageId>,
    /// Period and phase (the tick count mod the period that sends) of the status, heartbeat and
    /// telemetry streams, worked out once: see [`Supervision::finish`].
    periodic: [(u32, u32); 3],
    /// Frames rejected (undecodable, out of range, refused parameters or commands), saturating.
    rejected: u16,
    /// Tick stamped on outgoing frames: this tick (the tick of the encoder sample answered, when
    /// it came on time).
    tick: u32,
    /// Phase estimate (set by the agent loop).
    phase: Phase,
    /// A drive signals a fault (the board's fault inputs, this tick).
    drive_fault: bool,
    /// The CAN controller is bus-off (this tick).
    bus_off: bool,
    sat_run: u16,
    /// Ticks between this tick's fresh sensor reading and the previous one (0: none this tick).
    reading_gap: u32,
    ticks: u32,
    last_sensor_kind: Freshness,
}

impl Supervision {
    pub fn new(
        node: Node,
        cfg: SupervisionConfig,
        drive: DriveConfig,
        task: TaskParams,
        config_valid: bool,
    ) -> Self {
        let mut mode = ModeMachine::default();
        let status_id = node.status_id();
        let telemetry_id = node.telemetry_id();
        let is_agent = status_id.is_some() && telemetry_id.is_some();
        let ok = config_valid && is_agent && cfg.is_valid() && drive.is_valid() && task.is_valid();
        if !ok {
            mode.trip(FaultReason::BadParameter);
        }
        // Each periodic stream of each agent has its own phase in its period (in tenths of it),
        // so they do not pile up on one tick: with the cell's periods (telemetry 20, status and
        // heartbeat 50) the telemetry falls on ticks ≡ 0 / 10 (mod 20), status and heartbeats on
        // ≡ 5, 15, 25, 35 (mod 50) — never two of them on one tick, so the busiest tick carries
        // the six control-loop and cooperation frames plus one, not plus six.
        let tenths = match node {
            Node::Cpu => [3, 7, 5],
            _ => [1, 5, 0],
        };
        let every = [cfg.status_every, cfg.heartbeat_every, cfg.telemetry_every];
        let periodic = core::array::from_fn(|i| {
            let n = u32::from(every.get(i).copied().unwrap_or(0));
            let t = tenths.get(i).copied().unwrap_or(0);
            (n, if n > 0 { (n * t / 10) % n } else { 0 })
        });
        Self {
            node,
            mode,
            cfg,
            drive,
            task,
            sensor: StreamMonitor::default(),
            peer: StreamMonitor::default(),
            tx: TxCounters::default(),
            status_id,
            heartbeat_id: node.heartbeat_id(),
            telemetry_id,
            periodic,
            rejected: 0,
            tick: 0,
            phase: Phase::None,
            drive_fault: false,
            bus_off: false,
            sat_run: 0,
            reading_gap: 0,
            ticks: 0,
            last_sensor_kind: Freshness::Fresh,
        }
    }

    /// True if the configuration itself is bad (a fault no reset clears).
    pub fn config_fault(&self) -> bool {
        self.mode.state() == AgentState::Fault && self.mode.fault() == FaultReason::BadParameter
    }

    /// The mode (supervisory state).
    pub fn state(&self) -> AgentState {
        self.mode.state()
    }

    /// Why the agent is in fault (`None` when healthy).
    pub fn fault(&self) -> FaultReason {
        self.mode.fault()
    }

    /// True in the modes where the drives are energised under control.
    pub fn drives_active(&self) -> bool {
        self.mode.drives_active()
    }

    /// Enters fault (the first reason is kept until a reset).
    pub fn trip(&mut self, reason: FaultReason) {
        self.mode.trip(reason);
    }

    /// Gross → fine motion. False if not in gross motion.
    pub fn to_fine(&mut self) -> bool {
        self.mode.to_fine()
    }

    /// Fine motion → inserted. False if not in fine motion.
    pub fn to_inserted(&mut self) -> bool {
        self.mode.to_inserted()
    }

    /// Any motion mode → ready (a controlled stop not asked for by the supervisor).
    pub fn hold(&mut self) -> bool {
        self.mode.hold()
    }

    /// What the drives do in fault.
    pub fn safe_stop(&self) -> SafeStop {
        self.cfg.safe_stop
    }

    /// The watchdog limit in effect \[ticks\]: the config's, then the scenario's, given in ms
    /// and converted with the period.
    pub fn watchdog_ticks(&self) -> u32 {
        self.cfg.watchdog_ticks()
    }

    /// The watchdog limit in effect \[ms\].
    pub fn watchdog_ms(&self) -> u8 {
        self.cfg.watchdog_ms
    }

    /// Task parameters in effect (the config's defaults, then the scenario's).
    pub fn task(&self) -> &TaskParams {
        &self.task
    }

    /// Frames rejected so far (undecodable, refused parameters or commands), saturating.
    pub fn rejected(&self) -> u16 {
        self.rejected
    }

    /// Frames that could not be sent (did not encode or fit the tick's queue), saturating.
    pub fn tx_dropped(&self) -> u16 {
        self.tx.dropped
    }

    /// The tick stamped on outgoing frames: the tick of the encoder sample being answered.
    pub fn tick(&self) -> u32 {
        self.tick
    }

    /// The phase estimate reported in the status frame.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Sets the phase estimate reported from now on.
    pub fn set_phase(&mut self, phase: Phase) {
        self.phase = phase;
    }

    /// Stamps and queues one of this node's own frames: `build` gets the header (this tick, the
    /// ID's next alive count) and returns the message.
    pub fn send(
        &mut self,
        tx: &mut heapless::Vec<Frame, MAX_TX_FRAMES>,
        id: MessageId,
        build: impl FnOnce(Header) -> Message,
    ) {
        let h = self.tx.header(id, self.tick);
        let m = build(h);
        self.tx.push(tx, &m);
    }

    /// An encoder sample has been taken: the encoder registers hold a reading (before it, they
    /// hold the reset value, not a measurement).
    pub fn has_reading(&self) -> bool {
        self.sensor.last().is_some()
    }

    /// Ticks between this tick's fresh encoder sample and the previous one: 1 normally, more
    /// after lost or late samples, 0 if no fresh sample came this tick.
    pub fn reading_gap(&self) -> u32 {
        self.reading_gap
    }

    /// The plant's stream (the encoder samples) is alive and in sequence, and no drive signals
    /// a fault.
    pub fn plant_ok(&self, now_us: u64) -> bool {
        self.sensor
            .alive(now_us, self.cfg.period_us, self.watchdog_ticks())
            && self.sensor.bad_run < self.cfg.max_stale_ticks
            && !self.drive_fault
    }

    /// The peer's stream is alive and in sequence.
    pub fn peer_ok(&self, now_us: u64) -> bool {
        self.peer
            .alive(now_us, self.cfg.period_us, self.watchdog_ticks())
            && self.peer.bad_run < self.cfg.max_stale_ticks
    }

    /// Start of a tick: stream supervision, emergency stop, parameters, commands, watchdogs.
    /// `peer` is the header of the peer's cooperation frame received this tick, if any.
    pub fn begin(&mut self, input: &TickInput<'_>, inbox: &Inbox, peer: Option<Header>) -> Events {
        let now = input.now_us;
        let prev = self.mode.state();
        let mut ev = Events {
            prev,
            refused: false,
        };
        self.ticks = self.ticks.wrapping_add(1);
        self.rejected = self.rejected.saturating_add(inbox.rejected);

        let mut fresh_tick = None;
        let before = self.sensor.last().map(|h| h.tick);
        let take = input.samples.get(..MAX_SAMPLES).unwrap_or(input.samples);
        let beyond = input.samples.len() - take.len();
        self.rejected = self
            .rejected
            .saturating_add(beyond.min(usize::from(u16::MAX)) as u16);
        for s in take {
            let h = Header {
                tick: s.tick,
                alive: s.seq,
            };
            let k = self.sensor.observe(&h, now);
            self.last_sensor_kind = k;
            if k == Freshness::Fresh {
                fresh_tick = Some(s.tick);
            }
        }
        self.drive_fault = input.drive_fault;
        self.bus_off = input.can == CanState::BusOff;
        // This tick by the clock (the tick of this tick's encoder sample when it came on time):
        // one stamp per tick, in order, also when the sample is lost or late.
        let clock = crate::watchdog::ticks_of(now, self.cfg.period_us) as u32;
        self.tick = fresh_tick.map_or(clock, |t| t.max(clock));
        self.reading_gap = match (fresh_tick, before) {
            (Some(t), Some(b)) => t.saturating_sub(b).max(1),
            (Some(_), None) => 1,
            (None, _) => 0,
        };
        if let Some(h) = peer {
            self.peer.observe(&h, now);
        }

        if inbox.estop.is_some() {
            self.mode.trip(FaultReason::EmergencyStop);
        }

        if let Some(p) = inbox.params {
            let task = self.task.with_scenario(&p);
            let motion = matches!(
                self.mode.state(),
                AgentState::GrossMotion | AgentState::FineMotion
            );
            if motion {
                // Never change the task under way.
                self.rejected = self.rejected.saturating_add(1);
            } else if task.is_valid()
                && p.watchdog_ms > 0
                && u32::from(p.watchdog_ms) * 1000 >= self.cfg.period_us
            {
                self.task = task;
                self.cfg.watchdog_ms = p.watchdog_ms;
            } else {
                self.rejected = self.rejected.saturating_add(1);
                self.mode.trip(FaultReason::BadParameter);
            }
        }

        for c in inbox.commands.iter() {
            let ready = match c {
                Command::Arm => self.plant_ok(now),
                Command::Start => self.peer_ok(now) && self.plant_ok(now),
                Command::Reset => {
                    !self.config_fault() && self.plant_ok(now) && self.task.is_valid()
                }
                Command::Stop => true,
            };
            if self.mode.command(*c, ready).is_err() {
                ev.refused = true;
                self.rejected = self.rejected.saturating_add(1);
            }
        }

        self.supervise(now);
        ev
    }

    /// The watchdog checks for the current state (after the commands).
    fn supervise(&mut self, now: u64) {
        use AgentState as S;
        let state = self.mode.state();
        if matches!(state, S::Idle | S::Fault) {
            return;
        }
        // Deaf and mute: stop before the watchdogs notice the silence (and say why once the
        // controller has recovered).
        if self.bus_off {
            self.mode.trip(FaultReason::BusOff);
            return;
        }
        if self.drive_fault {
            self.mode.trip(FaultReason::DriveFault);
            return;
        }
        if !self
            .sensor
            .alive(now, self.cfg.period_us, self.watchdog_ticks())
        {
            self.mode.trip(FaultReason::PlantSilent);
            return;
        }
        if self.sensor.bad_run >= self.cfg.max_stale_ticks {
            self.mode.trip(match self.last_sensor_kind {
                Freshness::Stale => FaultReason::StaleFrame,
                _ => FaultReason::RepeatedFrame,
            });
            return;
        }
        if matches!(state, S::GrossMotion | S::FineMotion | S::Inserted) {
            if !self
                .peer
                .alive(now, self.cfg.period_us, self.watchdog_ticks())
            {
                self.mode.trip(FaultReason::PeerSilent);
            } else if self.peer.bad_run >= self.cfg.max_stale_ticks {
                self.mode.trip(FaultReason::StaleFrame);
            }
        }
    }

    /// Actuator forces → duties, clamped to the force limit. Returns the duties and, per
    /// actuator, the sign of a clamped command (0 if not clamped). Being clamped for
    /// `force_saturation_ms` (in consecutive ticks) trips `ForceLimit`; a non-finite force trips
    /// `NonFinite` and gives zero duty.
    pub fn duties(&mut self, forces: &Vector3<f32>) -> ([f32; 3], [i8; 3]) {
        let mut duty = [0.0f32; 3];
        let mut sat = [0i8; 3];
        if !forces.iter().all(|f| f.is_finite()) {
            self.mode.trip(FaultReason::NonFinite);
            return (duty, sat);
        }
        let lim = self.drive.force_limit_n;
        let mut any = false;
        for ((d, s), f) in duty.iter_mut().zip(sat.iter_mut()).zip(forces.iter()) {
            let c = crate::clampf(*f, -lim, lim);
            if c != *f {
                any = true;
                *s = if *f > 0.0 { 1 } else { -1 };
            }
            *d = (c / self.drive.peak_force_n).clamp(-1.0, 1.0);
        }
        if any {
            self.sat_run = self.sat_run.saturating_add(1);
            let limit = crate::config::ticks_in(
                u32::from(self.drive.force_saturation_ms) * 1000,
                self.cfg.period_us,
            );
            if u32::from(self.sat_run) >= limit {
                self.mode.trip(FaultReason::ForceLimit);
            }
        } else {
            self.sat_run = 0;
        }
        (duty, sat)
    }

    /// The status frame as it would be sent now.
    pub fn status(&self, header: Header) -> AgentStatus {
        AgentStatus {
            header,
            state: self.mode.state(),
            phase: self.phase,
            fault: self.mode.fault(),
            missed_frames: self
                .sensor
                .missed
                .saturating_add(self.peer.missed)
                .saturating_add(self.sensor.alive_gaps)
                .saturating_add(self.peer.alive_gaps),
            stale_frames: self.sensor.stale.saturating_add(self.peer.stale),
            rejected_frames: self.rejected.saturating_add(self.tx.dropped),
        }
    }

    /// End of a tick: queues status (every `status_every` ticks and on any state change),
    /// heartbeat and telemetry after the agent's own cooperation frame.
    pub fn finish(
        &mut self,
        tx: &mut heapless::Vec<Frame, MAX_TX_FRAMES>,
        error: &Vector3<f32>,
        effort: &Vector3<f32>,
        activation: f32,
    ) {
        let changed = self.mode.take_changed();
        // The streams' phases: see `Supervision::new`.
        let ticks = self.ticks;
        let due = |(n, phase): (u32, u32)| n > 0 && ticks % n == phase;
        let [status, heartbeat, telemetry] = self.periodic;
        if let Some(id) = self.status_id
            && (changed || due(status))
        {
            let h = self.tx.header(id, self.tick);
            let m = Message::Status(self.node, self.status(h));
            self.tx.push(tx, &m);
        }
        if due(heartbeat) {
            let h = self.tx.header(self.heartbeat_id, self.tick);
            let m = Message::Heartbeat(
                self.node,
                Heartbeat {
                    header: h,
                    state: self.mode.state(),
                },
            );
            self.tx.push(tx, &m);
        }
        if let Some(id) = self.telemetry_id
            && due(telemetry)
        {
            let finite = |v: &Vector3<f32>| -> [f32; 3] {
                let mut a = [0.0; 3];
                for (o, x) in a.iter_mut().zip(v.iter()) {
                    *o = if x.is_finite() { *x } else { 0.0 };
                }
                a
            };
            let act = if activation.is_finite() {
                activation.clamp(0.0, 1.0)
            } else {
                0.0
            };
            let h = self.tx.header(id, self.tick);
            let m = Message::Telemetry(
                self.node,
                Telemetry {
                    header: h,
                    error: finite(error),
                    effort: finite(effort),
                    activation: act,
                },
            );
            self.tx.push(tx, &m);
        }
    }
}
