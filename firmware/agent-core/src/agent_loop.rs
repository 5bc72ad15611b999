//! The agent loop, written once for both machines: one [`Agent::tick`] per control period,
//!
//! parse → measure → trips → latches → plan → law → efforts → duties → hold in fault → frames,
//!
//! around a [`Machine`](crate::machine::Machine) that supplies its kinematics, task frame and
//! cooperation frames, and its [`Planner`]. The loop owns the supervision, the set-point tracker,
//! the control law with its integral and saturation memory, the velocity filter and the activation.
//!
//! Latching (holding the pose where the machine is, with the integral cleared): on entering a
//! mode by a command, a trip or the peer; when a planner completes the insertion; on any fault,
//! whichever step of the tick raised it. The pose held is this tick's measurement, or the last
//! one if this tick's failed; with no measurement ever, nothing is latched and a fault cannot
//! hold (it disables).

use crate::config::SafeStop;
use crate::filter::DiffFilter;
use crate::friction::FrictionComp;
use crate::inbox::Inbox;
use crate::io::{Agent, TickInput, TickOutput};
use crate::law::{Law, LawGains, LawInput, actuator_efforts};
use crate::machine::{
    Axes, ForceMap, KinematicsError, Outbox, PeerFrame, Plan, PlanContext, Planner,
};
use crate::supervision::Supervision;
use crate::trajectory::Tracker;
use crate::units::CountScale;
use nalgebra::Vector3;
use protocol::{AgentState, FaultReason, Phase};

/// One agent: a machine in the shared loop.
pub struct AgentLoop<M: Planner> {
    machine: M,
    supervision: Supervision,
    scale: Option<CountScale>,
    /// Control period \[s\].
    dt: f32,
    velocity_limit: f32,
    gains: LawGains,
    friction: FrictionComp,
    law: Law,
    tracker: Tracker,
    velocity: DiffFilter,
    /// Last good pose: the warm start, and what a latch holds when this tick's measurement failed.
    pose: Option<M::Pose>,
    /// The last tick's measurement succeeded (so `pose` is one period old).
    continuous: bool,
    /// A pose has been latched since the last latch without one.
    latched: bool,
    /// In fault: the axes the machine was controlled in before it, and where it backs off to.
    fault_axes: Axes,
    retreat: Option<(Vector3<f32>, crate::config::MotionLimits)>,
    /// Per actuator: the sign of last tick's clamped command (0: not clamped).
    saturated: [i8; 3],
    activation: f32,
    ticks_in_state: u32,
    ticks_in_motion: u32,
    /// The peer's latest cooperation frame.
    peer: Option<M::Peer>,
}

impl<M: Planner> AgentLoop<M> {
    /// A new agent in `Idle`; an invalid configuration starts it in `Fault(BadParameter)`,
    /// which no reset clears.
    pub fn new(config: M::Config) -> Self {
        let machine = M::new(config);
        let c = *machine.control();
        let e = c.encoder;
        let scale = CountScale::new(e.lead_um, e.counts_per_rev_log2, e.zero_m).ok();
        let valid = machine.config_valid() && scale.is_some();
        let supervision = Supervision::new(M::NODE, c.supervision, c.drive, c.task, valid);
        let dt = c.supervision.dt();
        Self {
            machine,
            supervision,
            scale,
            dt,
            velocity_limit: c.velocity_limit,
            gains: c.gains,
            friction: c.friction,
            law: Law::default(),
            tracker: Tracker::at(Vector3::zeros()),
            velocity: DiffFilter::new(c.velocity_cutoff_hz, dt),
            pose: None,
            continuous: false,
            latched: false,
            fault_axes: Axes::Rest,
            retreat: None,
            saturated: [0; 3],
            activation: 0.0,
            ticks_in_state: 0,
            ticks_in_motion: 0,
            peer: None,
        }
    }

    /// The machine (its configuration and planner state).
    pub fn machine(&self) -> &M {
        &self.machine
    }

    /// The supervision (mode, watchdog counters, task parameters in effect).
    pub fn supervision(&self) -> &Supervision {
        &self.supervision
    }

    /// The set-point (the machine's coordinates).
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// The activation f of the last tick.
    pub fn activation(&self) -> f32 {
        self.activation
    }

    /// The last good measured pose.
    pub fn pose(&self) -> Option<M::Pose> {
        self.pose
    }

    /// Actuator positions → pose, kept as the last good pose, and the filtered rate. A refusal
    /// trips and restarts the velocity estimate (`None`).
    fn measure(&mut self, counts: &[i32; 3]) -> Option<Vector3<f32>> {
        let Some(scale) = self.scale else {
            return self.lost(FaultReason::BadParameter);
        };
        // No new reading this tick (lost or late): the registers hold the last one; the
        // pose and rate stay.
        let gap = self.supervision.reading_gap();
        if gap == 0 && self.continuous && self.pose.is_some() {
            return Some(self.velocity.vel);
        }
        let q = counts.map(|c| scale.position_m(c));
        match self.solve(&q) {
            Ok(p) => {
                let rate = match self.pose.as_ref() {
                    Some(prev) if self.continuous && self.dt > 0.0 => {
                        // over the time between the readings
                        let dt = self.dt * gap.max(1) as f32;
                        let raw = self.machine.raw_rate(&p, prev, dt);
                        self.velocity.update_rate(&raw)
                    }
                    _ => self.velocity.vel,
                };
                self.pose = Some(p);
                self.continuous = true;
                Some(rate)
            }
            Err(e) => self.lost(e.into()),
        }
    }

    /// The forward kinematics: warm-started at the last pose, from scratch when that does not
    /// converge (or there is none).
    fn solve(&self, q: &[f32; 3]) -> Result<M::Pose, M::KinError> {
        let m = &self.machine;
        match self.pose.as_ref() {
            Some(guess) => match m.forward_warm(q, guess) {
                Err(e) if e.is_not_converged() => m.forward(q),
                r => r,
            },
            None => m.forward(q),
        }
    }

    /// A failed measurement: trip, restart the velocity estimate.
    fn lost(&mut self, reason: FaultReason) -> Option<Vector3<f32>> {
        self.supervision.trip(reason);
        self.velocity.reset();
        self.continuous = false;
        None
    }

    /// Trips on a measured speed above the limit or a non-finite one (drives active only).
    fn check_rate(&mut self, rate: &Vector3<f32>) {
        if !self.supervision.drives_active() {
            return;
        }
        if crate::norm(rate) > self.velocity_limit {
            self.supervision.trip(FaultReason::VelocityLimit);
        }
        if !rate.iter().all(|x| x.is_finite()) {
            self.supervision.trip(FaultReason::NonFinite);
        }
    }

    /// A fault: holds the last good pose in the axes the machine was controlled in, keeping what
    /// the integral learned (the gravity-model error: clearing it drops the payload), and asks the
    /// machine where to back off to.
    fn latch_fault(&mut self, from: AgentState) {
        self.fault_axes = Axes::of(from);
        match self.pose.as_ref() {
            Some(p) => {
                self.tracker = Tracker::at(self.machine.latch(p));
                self.retreat = self.machine.retreat(p);
                self.latched = true;
            }
            None => {
                self.retreat = None;
                self.latched = false;
            }
        }
    }

    /// Latches for entering `state` from `from`.
    fn latch_for(&mut self, state: AgentState, from: AgentState) {
        if state == AgentState::Fault {
            self.latch_fault(from);
        } else {
            self.latch();
        }
    }

    /// Holds the last good pose, at rest, with the integral cleared.
    fn latch(&mut self) {
        match self.pose.as_ref() {
            Some(p) => {
                self.tracker = Tracker::at(self.machine.latch(p));
                self.latched = true;
            }
            None => self.latched = false,
        }
        self.law.reset();
    }

    /// Entry actions of a mode entered (from `from`) by a command, a trip or the peer.
    fn enter(&mut self, state: AgentState, from: AgentState) {
        self.latch_for(state, from);
        self.activation = 0.0;
        self.ticks_in_state = 0;
        self.ticks_in_motion = 0;
        self.machine.enter(state);
    }

    /// The planner of the current mode (`measured`: this tick's pose is `self.pose`).
    fn plan(&mut self, measured: bool, rate: &Vector3<f32>) -> Plan {
        let state = self.supervision.state();
        let pose = match (state, self.pose.as_ref().filter(|_| measured)) {
            (AgentState::GrossMotion | AgentState::FineMotion, Some(p)) => p,
            (AgentState::Inserted, _) => {
                return Plan {
                    freeze_integral: true,
                    ..Plan::default()
                };
            }
            _ => {
                self.activation = 0.0;
                return Plan::default();
            }
        };
        self.ticks_in_state = self.ticks_in_state.saturating_add(1);
        self.ticks_in_motion = self.ticks_in_motion.saturating_add(1);
        let mut ctx = PlanContext {
            pose,
            rate,
            peer: self.peer.as_ref(),
            dt: self.dt,
            supervision: &mut self.supervision,
            tracker: &mut self.tracker,
            activation: &mut self.activation,
            ticks_in_state: &mut self.ticks_in_state,
            ticks_in_motion: self.ticks_in_motion,
        };
        if state == AgentState::GrossMotion {
            self.machine.gross(&mut ctx)
        } else {
            self.machine.fine(&mut ctx)
        }
    }

    /// Law, efforts (with the friction feed-forward) and duties for this tick into `out`, or the
    /// drives off (`measured`: this tick's pose is `self.pose`). Returns the task error and
    /// efforts for the telemetry.
    // Not inlined: its locals (force map, law input) then stay out of the tick's frame while the
    // forward kinematics, the deepest call chain, runs (≈ 400 B less tick stack on the M4F).
    #[inline(never)]
    fn drive(
        &mut self,
        out: &mut TickOutput,
        measured: bool,
        rate: &Vector3<f32>,
        mut plan: Plan,
    ) -> (Vector3<f32>, Vector3<f32>) {
        let none = (Vector3::zeros(), Vector3::zeros());
        let state = self.supervision.state();
        let stop = self.supervision.safe_stop();
        let hold_in_fault = state == AgentState::Fault
            && stop.holds_on(self.supervision.fault())
            && !self.supervision.config_fault()
            && self.latched;
        let active = self.supervision.drives_active() || hold_in_fault;
        let Some(pose) = self.pose.as_ref().filter(|_| measured && active) else {
            return none;
        };
        let mut axes = Axes::of(state);
        if state == AgentState::Fault {
            self.activation = 0.0;
            plan.freeze_integral = true;
            axes = self.fault_axes;
            if let (SafeStop::RetractAndHold, Some((goal, lim))) = (stop, self.retreat) {
                self.tracker.step(&goal, &lim, self.dt);
            }
        }
        // The law's wrench through Jᵀ, plus gravity.
        let (e, e_dot) = self.machine.task_error(pose, rate, &self.tracker, axes);
        let input = LawInput {
            e,
            e_dot,
            f: self.activation,
            feedforward: plan.feedforward,
            freeze_integral: plan.freeze_integral,
            saturated: self.saturated,
            cruising: plan.cruising,
        };
        let wrench = self.law.wrench(&self.gains, &input, self.dt);
        let map = match self.machine.force_map(pose, axes) {
            Ok(map) => map,
            Err(reason) => {
                self.supervision.trip(reason);
                return none;
            }
        };
        let fa = actuator_efforts(&map.gravity, &map.wrench_to_forces, &wrench);
        if !(fa.iter().all(|x| x.is_finite()) && e.iter().all(|x| x.is_finite())) {
            self.supervision.trip(FaultReason::NonFinite);
            return none;
        }
        let effort = self.output(out, &fa, &map, hold_in_fault);
        (e, effort)
    }

    /// Actuator forces plus the friction feed-forward → duties into `out`; returns the forces.
    fn output(
        &mut self,
        out: &mut TickOutput,
        fa: &Vector3<f32>,
        map: &ForceMap,
        hold_in_fault: bool,
    ) -> Vector3<f32> {
        // Drive friction compensation (and dither in fine motion, if configured), fed forward
        // on the set-point's actuator velocities: smooth, noise free, and non-zero when the
        // drives must break away from rest.
        let fc = &self.friction;
        let dither = fc.dither_n > 0.0
            && (!fc.dither_fine_only || self.supervision.state() == AgentState::FineMotion);
        let q_ref = self.machine.setpoint_actuator_velocity(map, &self.tracker);
        let fa = fa + fc.forces(&q_ref, self.supervision.tick(), dither);
        let (duty, sat) = self.supervision.duties(&fa);
        self.saturated = sat;
        // A fault raised while computing (force limit, non-finite) disables.
        if self.supervision.state() != AgentState::Fault || hold_in_fault {
            out.duty = duty;
            out.enable = true;
        }
        fa
    }
}

impl<M: Planner> Agent for AgentLoop<M> {
    fn tick(&mut self, input: &TickInput<'_>, out: &mut TickOutput) {
        // Parse.
        let mut inbox = Inbox::default();
        inbox.fill(M::NODE, input.rx);
        let arrived = M::Peer::take(&inbox);
        if let Some(a) = arrived
            && self
                .peer
                .as_ref()
                .is_none_or(|p| a.header().tick > p.header().tick)
        {
            self.peer = Some(*a);
        }
        let prev = self
            .supervision
            .begin(input, &inbox, arrived.map(|p| p.header()))
            .prev;

        // Measure (once there is a reading: a lost or late first sample is no fault).
        let rate = if self.supervision.has_reading() {
            self.measure(&input.counts)
        } else {
            None
        };
        let measured = rate.is_some();
        let rate = rate.unwrap_or_else(Vector3::zeros);
        let state = self.supervision.state();
        self.machine
            .observe(self.pose.as_ref(), state, self.peer.as_ref());

        // Trips; the peer stopped: hold where we are.
        self.check_rate(&rate);
        if self.peer.is_some_and(|p| p.state() == AgentState::Fault) {
            self.supervision.hold();
        }

        // Latch on entering a mode.
        let entered = self.supervision.state();
        if entered != prev {
            self.enter(entered, prev);
        }

        // Plan; latch what the planner entered (inserted, or a fault it raised).
        let plan = self.plan(measured, &rate);
        let planned = self.supervision.state();
        if planned != entered && planned != AgentState::FineMotion {
            self.latch_for(planned, entered);
        }
        let phase = self
            .machine
            .phase(planned, self.activation, self.peer.as_ref());
        self.supervision.set_phase(phase);

        // Law, efforts, duties; hold in fault.
        out.clear();
        let (error, effort) = self.drive(out, measured, &rate, plan);
        if !out.enable {
            out.duty = [0.0; 3];
        }
        // A fault raised by the output step itself: hold from the next tick where it happened.
        if planned != AgentState::Fault && self.supervision.state() == AgentState::Fault {
            self.latch_fault(planned);
        }

        // Frames.
        if let Some(p) = self.pose.as_ref().filter(|_| measured) {
            let (state, phase) = (self.supervision.state(), self.supervision.phase());
            let mut outbox = Outbox {
                supervision: &mut self.supervision,
                tx: &mut out.tx,
            };
            self.machine
                .cooperation(&mut outbox, p, &rate, state, phase);
        }
        self.supervision
            .finish(&mut out.tx, &error, &effort, self.activation);
    }

    fn state(&self) -> AgentState {
        self.supervision.state()
    }

    fn phase(&self) -> Phase {
        self.supervision.phase()
    }

    fn fault(&self) -> FaultReason {
        self.supervision.fault()
    }
}
