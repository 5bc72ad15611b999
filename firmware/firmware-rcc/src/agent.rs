//! The 3-RCC agent (translator, carries the peg). Gross motion: Cartesian PID with gravity
//! compensation on a smooth set-point to the pre-mate point above the hole mouth the wrist
//! reports, then a descent along the hole axis. Fine motion (below the switch distance): the
//! shared law blends into impedance — stiff x, y with integral action, compliant z with a
//! programmed insertion force — until the depth is reached and the peg has settled; a peg that
//! stops on the hole's face ends in `Fault(HoleNotFound)` instead of pushing on.
//!
//! Frames. World W (z up, origin at the wrist centre P); base frame = W rotated 180° about x and
//! lifted by H: a base vector (x, y, z) is (x, −y, −z) in W, the platform centre p maps to
//! (p_x, −p_y, H − p_z), the peg tip is at p + (0, 0, L) in the base frame. Task frame: origin
//! at the hole mouth, z along the hole axis (out of the hole).

use crate::config::{G, RccConfig};
use crate::kinematics::{self, KinError};
use agent_core::activation::activation;
use agent_core::config::MotionLimits;
use agent_core::filter::DiffFilter;
use agent_core::inbox::Inbox;
use agent_core::law::{Law, LawInput, actuator_efforts};
use agent_core::shell::Shell;
use agent_core::trajectory::Tracker;
use agent_core::units::CountScale;
use agent_core::{Agent, TickInput, TickOutput};
use nalgebra::{Matrix3, Vector3};
use protocol::{AgentState, FaultReason, HolePose, Message, MessageId, Node, PegState, Phase};

/// Maps a kinematics refusal to the reason the status frame reports.
pub fn fault_of(e: KinError) -> FaultReason {
    match e {
        KinError::NonFinite => FaultReason::NonFinite,
        KinError::StrokeLimit { .. } | KinError::JointLimit { .. } => FaultReason::StrokeLimit,
        KinError::Singular | KinError::NotConverged => FaultReason::Singularity,
        KinError::OutsideWorkspace | KinError::NoSolution => FaultReason::Unreachable,
    }
}

/// Where in the approach/insertion the translator is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// To the point `approach_height` above the mouth.
    PreMate,
    /// Down the hole axis to the switch distance.
    Descend,
    /// Fine motion: inserting with the programmed force.
    Insert,
    /// Depth reached: holding still until settled.
    Stopping,
}

/// The task frame: origin at the hole mouth, columns of `r` = task axes in W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskFrame {
    pub mouth: Vector3<f32>,
    pub r: Matrix3<f32>,
}

impl TaskFrame {
    /// W itself (before any hole pose is known).
    pub fn world() -> Self {
        Self {
            mouth: Vector3::zeros(),
            r: Matrix3::identity(),
        }
    }

    /// A right-handed frame with z along `axis` (need not be unit). None if degenerate.
    pub fn from_axis(mouth: Vector3<f32>, axis: Vector3<f32>) -> Option<Self> {
        let z = axis.try_normalize(1.0e-6)?;
        let seed = if libm::fabsf(z.x) < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let x = (seed - z * seed.dot(&z)).try_normalize(1.0e-6)?;
        let y = z.cross(&x);
        Some(Self {
            mouth,
            r: Matrix3::from_columns(&[x, y, z]),
        })
    }

    pub fn axis(&self) -> Vector3<f32> {
        self.r.column(2).into_owned()
    }
}

/// The 3-RCC agent: one [`Agent::tick`] per control period.
pub struct RccAgent {
    config: RccConfig,
    shell: Shell,
    scale: Option<CountScale>,
    /// Last good platform position (base frame), the Newton warm start.
    pose: Option<Vector3<f32>>,
    vel: DiffFilter,
    tracker: Tracker,
    law: Law,
    /// Actuator positions of the last tick and their filtered velocity.
    q: Vector3<f32>,
    qvel: DiffFilter,
    hole: Option<HolePose>,
    frame: TaskFrame,
    stage: Stage,
    /// Set-point held in Ready / Inserted / Fault(hold), tip in W.
    hold: Vector3<f32>,
    f: f32,
    pushing: bool,
    best_distance: f32,
    stall: u16,
    /// Insertion force multiplier, raised (up to `end.jam_force_factor`) while stuck inside the
    /// bore.
    boost: f32,
    settle: u16,
    motion_ticks: u32,
    saturated: [i8; 3],
    last_error: Vector3<f32>,
    last_effort: Vector3<f32>,
    distance: f32,
}

impl RccAgent {
    /// A new agent in `Idle`; an invalid configuration starts it in `Fault(BadParameter)`,
    /// which no reset clears.
    pub fn new(config: RccConfig) -> Self {
        let e = &config.encoder;
        let scale = CountScale::new(e.lead_um, e.counts_per_rev_log2, e.d_zero_m).ok();
        let valid = config.is_valid() && scale.is_some();
        let shell = Shell::new(
            Node::Rcc,
            config.supervision,
            config.drive,
            config.task,
            valid,
        );
        let qvel = DiffFilter::new(config.velocity_cutoff_hz, config.supervision.dt());
        Self {
            vel: DiffFilter::new(config.velocity_cutoff_hz, config.supervision.dt()),
            config,
            shell,
            scale,
            pose: None,
            tracker: Tracker::at(Vector3::zeros()),
            law: Law::default(),
            q: Vector3::zeros(),
            qvel,
            hole: None,
            frame: TaskFrame::world(),
            stage: Stage::PreMate,
            hold: Vector3::zeros(),
            f: 0.0,
            pushing: false,
            best_distance: 0.0,
            stall: 0,
            boost: 1.0,
            settle: 0,
            motion_ticks: 0,
            saturated: [0; 3],
            last_error: Vector3::zeros(),
            last_effort: Vector3::zeros(),
            distance: 0.0,
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &RccConfig {
        &self.config
    }

    /// The supervision state (watchdog counters, task parameters in effect).
    pub fn shell(&self) -> &Shell {
        &self.shell
    }

    /// Last good platform position (base frame) \[m\].
    pub fn platform(&self) -> Option<Vector3<f32>> {
        self.pose
    }

    /// Current set-point of the tip (W) \[m\].
    pub fn setpoint(&self) -> Vector3<f32> {
        self.tracker.pos
    }

    /// Activation f of the last tick.
    pub fn activation(&self) -> f32 {
        self.f
    }

    /// Stage of the approach / insertion.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Mutual z distance of the last tick \[m\].
    pub fn distance(&self) -> f32 {
        self.distance
    }

    /// Peg tip in W for a platform position (base frame).
    pub fn tip_of(&self, p: &Vector3<f32>) -> Vector3<f32> {
        Vector3::new(
            p.x,
            -p.y,
            self.config.base_height_m - p.z - self.config.peg_length_m,
        )
    }

    /// Platform position (base frame) that puts the tip at `tip` (W).
    pub fn platform_of(&self, tip: &Vector3<f32>) -> Vector3<f32> {
        Vector3::new(
            tip.x,
            -tip.y,
            self.config.base_height_m - self.config.peg_length_m - tip.z,
        )
    }

    /// Counts → limb lengths → platform position (warm Newton, closed form to recover).
    fn measure(&mut self, counts: &[i32; 3]) -> Result<Vector3<f32>, FaultReason> {
        let scale = self.scale.ok_or(FaultReason::BadParameter)?;
        let d = [
            scale.position_m(counts[0]),
            scale.position_m(counts[1]),
            scale.position_m(counts[2]),
        ];
        self.q = Vector3::new(d[0], d[1], d[2]);
        let g = &self.config.geometry;
        let p = match self.pose {
            Some(guess) => match kinematics::forward_warm(g, &d, &guess) {
                Ok(p) => Ok(p),
                Err(KinError::NotConverged) => kinematics::forward(g, &d),
                Err(e) => Err(e),
            },
            None => kinematics::forward(g, &d),
        }
        .map_err(fault_of)?;
        self.pose = Some(p);
        Ok(p)
    }

    fn latch_hold(&mut self, tip: &Vector3<f32>) {
        self.hold = *tip;
        self.tracker = Tracker::at(*tip);
        self.law.reset();
    }

    /// The hole pose in use: the latest one, latched once fine motion starts.
    fn update_frame(&mut self) {
        if self.shell.sup.state() == AgentState::FineMotion
            || self.shell.sup.state() == AgentState::Inserted
        {
            return;
        }
        if let Some(h) = self.hole {
            let m = Vector3::new(h.mouth[0], h.mouth[1], h.mouth[2]);
            let a = Vector3::new(h.axis[0], h.axis[1], h.axis[2]);
            if let Some(fr) = TaskFrame::from_axis(m, a) {
                self.frame = fr;
            }
        }
    }

    /// Gross motion: pre-mate point, then down the axis; switches to fine motion.
    fn gross(&mut self, tip: &Vector3<f32>, v: &Vector3<f32>) -> MotionLimits {
        let c = &self.config;
        let axis = self.frame.axis();
        let sw = self.shell.task.activation.switch_distance_m;
        let h = c.approach_height_m.max(sw + 0.005);
        let aligned = self.hole.is_some_and(|h| h.aligned);
        let premate = self.frame.mouth + axis * h;
        // Both ends of the path must be inside the safe set before the platform moves there.
        let bottom = self.frame.mouth - axis * self.shell.task.insertion_depth_m;
        for goal in [premate, bottom] {
            if let Err(e) = kinematics::check_workspace(&c.geometry, &self.platform_of(&goal)) {
                self.shell.sup.trip(match fault_of(e) {
                    FaultReason::NonFinite => FaultReason::NonFinite,
                    _ => FaultReason::Unreachable,
                });
                return c.gross_limits;
            }
        }
        match self.stage {
            Stage::PreMate => {
                let arrived = self
                    .tracker
                    .step(&premate, &c.gross_limits, c.supervision.dt());
                let near = (tip - premate).norm() <= c.premate_tolerance_m;
                if arrived && near && v.norm() <= c.premate_speed_m_s && aligned {
                    self.stage = Stage::Descend;
                }
                c.gross_limits
            }
            _ => {
                let depth = self.shell.task.insertion_depth_m;
                let goal = self.frame.mouth - axis * depth;
                self.tracker
                    .step(&goal, &c.approach_limits, c.supervision.dt());
                if self.distance <= sw && self.shell.sup.to_fine() {
                    self.stage = Stage::Insert;
                    self.best_distance = self.distance;
                    self.stall = 0;
                    self.boost = 1.0;
                    self.motion_ticks = 0;
                }
                c.approach_limits
            }
        }
    }

    /// Fine motion: insertion with the force clamp, end detection, stall detection.
    fn fine(&mut self, tip: &Vector3<f32>, v: &Vector3<f32>) {
        let c = self.config;
        let axis = self.frame.axis();
        let dt = c.supervision.dt();
        let (kp, _, _) = c.gains.at(self.f);
        let kz = kp[2];
        let force = self.shell.task.insertion_force_n * self.boost;
        let depth = self.shell.task.insertion_depth_m;
        let push_offset = if kz > 0.0 { force / kz } else { 0.0 };
        match self.stage {
            Stage::Stopping => {
                self.tracker.step(&self.hold, &c.insertion_limits, dt);
                if libm::fabsf(v.dot(&axis)) <= c.end.settle_speed_m_s {
                    self.settle = self.settle.saturating_add(1);
                } else {
                    self.settle = 0;
                }
                if self.settle >= c.end.settle_ticks && self.shell.sup.to_inserted() {
                    self.latch_hold(tip);
                }
                self.pushing = false;
            }
            _ => {
                self.stage = Stage::Insert;
                let goal = self.frame.mouth - axis * (depth + push_offset);
                let near_mouth =
                    self.distance < c.contact_zone_m && self.distance > -c.end.entry_depth_m;
                let lim = if near_mouth {
                    &c.contact_limits
                } else {
                    &c.insertion_limits
                };
                self.tracker.step(&goal, lim, dt);
                // Programmed force: the reference never leads the tip by more than F/K_z.
                let s = (self.tracker.pos - tip).dot(&axis);
                self.pushing = false;
                // While the force is being raised against a jam the reference is held exactly
                // F/K_z below the tip (force control), not left to catch up at insertion speed.
                if kz > 0.0 && (s < -push_offset || self.boost > 1.0) {
                    self.tracker.pos += axis * (-push_offset - s);
                    let va = self.tracker.vel.dot(&axis);
                    self.tracker.vel -= axis * va;
                    self.pushing = true;
                }
                if -self.distance >= depth - c.end.depth_tolerance_m {
                    // Depth reached: controlled stop where the tip is.
                    self.stage = Stage::Stopping;
                    self.hold = *tip;
                    self.tracker = Tracker::at(*tip);
                    self.settle = 0;
                    self.pushing = false;
                    return;
                }
                if self.distance < self.best_distance - c.end.progress_min_m {
                    self.best_distance = self.distance;
                    self.stall = 0;
                } else if self.pushing {
                    self.stall = self.stall.saturating_add(1);
                }
                let on_face = self.distance > -c.end.entry_depth_m;
                if on_face {
                    // On the face a harder push only loads the face: hole not found.
                    if self.stall >= c.end.stall_ticks {
                        self.shell.sup.trip(FaultReason::HoleNotFound);
                    }
                } else {
                    // Stuck inside the bore (two-point contact against drive friction in the
                    // wrist): raise the force linearly to `jam_force_factor`× over one stall
                    // period (the contact moments grow with it and realign the hole), then give
                    // up after a second period at full force: a jam.
                    let ramp = f32::from(self.stall) / f32::from(c.end.stall_ticks.max(1));
                    let target = 1.0 + (c.end.jam_force_factor - 1.0) * ramp.min(1.0);
                    self.boost = self.boost.max(target);
                    if u32::from(self.stall) >= 2 * u32::from(c.end.stall_ticks) {
                        self.shell.sup.trip(FaultReason::Timeout);
                    }
                }
            }
        }
    }

    /// Actuator forces for a tip set-point in the task frame `fr`, plus the task error.
    fn effort(
        &mut self,
        p: &Vector3<f32>,
        tip: &Vector3<f32>,
        v: &Vector3<f32>,
        fr: &TaskFrame,
        freeze: bool,
    ) -> Result<(Vector3<f32>, Vector3<f32>), FaultReason> {
        let c = &self.config;
        let rt = fr.r.transpose();
        let e = rt * (tip - self.tracker.pos);
        let e_dot = rt * (v - self.tracker.vel);
        let wrench = self.law.wrench(
            &c.gains,
            &LawInput {
                e,
                e_dot,
                f: self.f,
                feedforward: Vector3::zeros(),
                freeze_integral: freeze,
                saturated: self.saturated,
            },
            c.supervision.dt(),
        );
        let jt = kinematics::jacobian(&c.geometry, p).map_err(fault_of)?;
        let jt_inv_t = jt
            .transpose()
            .try_inverse()
            .ok_or(FaultReason::Singularity)?;
        // Paper's Jᵀ: task wrench → actuator forces = J_t⁻ᵀ · (W → base) · (task → W).
        let flip_m = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        let j_task_t = jt_inv_t * flip_m * fr.r;
        // g(q): hold the moving mass up (a force along +z_W = −z_base).
        let gravity = jt_inv_t * Vector3::new(0.0, 0.0, -c.moving_mass_kg * G);
        let fa = actuator_efforts(&gravity, &j_task_t, &wrench);
        if fa.iter().all(|x| x.is_finite()) && e.iter().all(|x| x.is_finite()) {
            Ok((fa, e))
        } else {
            Err(FaultReason::NonFinite)
        }
    }

    fn estimate_phase(&self) -> Phase {
        match self.shell.sup.state() {
            AgentState::GrossMotion => Phase::Approach,
            AgentState::FineMotion => {
                if self.f < 1.0 {
                    Phase::Switch
                } else if -self.distance >= self.config.end.entry_depth_m {
                    // Inside the bore: contacts there are not observable without a force
                    // sensor; the plant's ContactState has the truth.
                    Phase::LineContact
                } else if self.pushing {
                    Phase::ChamferCrossing
                } else {
                    Phase::Approach
                }
            }
            AgentState::Inserted => Phase::Seated,
            _ => Phase::None,
        }
    }

    fn coop_frame(&mut self, tip: &Vector3<f32>) -> Message {
        let h = self.shell.tx.header(MessageId::PegState, self.shell.tick);
        let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
        Message::PegState(PegState {
            header: h,
            tip: [finite(tip.x), finite(tip.y), finite(tip.z)],
            distance_z: finite(self.distance),
            state: self.shell.sup.state(),
            phase: self.shell.phase,
        })
    }
}

impl Agent for RccAgent {
    fn tick(&mut self, input: &TickInput<'_>) -> TickOutput {
        let inbox = Inbox::parse(Node::Rcc, input.rx);
        if let Some(h) = inbox.hole {
            self.hole = Some(h);
        }
        let ev = self
            .shell
            .begin(input, &inbox, inbox.hole.map(|h| h.header));
        let dt = self.config.supervision.dt();

        // Measure.
        let measured = self.measure(&input.counts);
        let (p, tip, v) = match measured {
            Ok(p) => {
                self.qvel.update(&self.q, dt);
                let tip = self.tip_of(&p);
                let v = self.vel.update(&tip, dt);
                (Some(p), tip, v)
            }
            Err(r) => {
                self.shell.sup.trip(r);
                self.vel.reset();
                self.qvel.reset();
                (None, self.hold, Vector3::zeros())
            }
        };
        self.update_frame();
        let axis = self.frame.axis();
        self.distance = (tip - self.frame.mouth).dot(&axis);

        let active = self.shell.sup.drives_active();
        if active && v.norm() > self.config.velocity_limit_m_s {
            self.shell.sup.trip(FaultReason::VelocityLimit);
        }
        if active && !v.iter().all(|x| x.is_finite()) {
            self.shell.sup.trip(FaultReason::NonFinite);
        }
        // The peer stopped: hold where we are.
        if self.hole.is_some_and(|h| h.state == AgentState::Fault) {
            self.shell.sup.hold();
        }

        // Entry actions.
        let state = self.shell.sup.state();
        if state != ev.prev {
            match state {
                AgentState::GrossMotion => {
                    self.latch_hold(&tip);
                    self.stage = Stage::PreMate;
                    self.motion_ticks = 0;
                    self.f = 0.0;
                }
                AgentState::Ready | AgentState::Fault | AgentState::Idle => {
                    self.latch_hold(&tip);
                    self.f = 0.0;
                }
                _ => {}
            }
        }

        // Control by state.
        let mut frame = self.frame;
        let mut freeze = false;
        match self.shell.sup.state() {
            AgentState::GrossMotion => {
                self.motion_ticks = self.motion_ticks.saturating_add(1);
                self.gross(&tip, &v);
                self.f = 0.0;
                if self.motion_ticks > self.config.gross_timeout_ticks {
                    self.shell.sup.trip(FaultReason::Timeout);
                }
            }
            AgentState::FineMotion => {
                self.motion_ticks = self.motion_ticks.saturating_add(1);
                self.f = self
                    .f
                    .max(activation(&self.shell.task.activation, self.distance));
                self.fine(&tip, &v);
                // Inside the hole the wall decides the lateral position.
                freeze = self.distance < 0.0;
                if self.motion_ticks > self.config.fine_timeout_ticks {
                    self.shell.sup.trip(FaultReason::Timeout);
                }
            }
            AgentState::Inserted => {
                self.tracker = Tracker::at(self.hold);
                freeze = true;
            }
            _ => {
                self.tracker = Tracker::at(self.hold);
                frame = TaskFrame::world();
                self.f = 0.0;
            }
        }
        // A fault raised by the control step itself: hold (if configured) where it happened.
        if self.shell.sup.state() == AgentState::Fault && state != AgentState::Fault {
            self.latch_hold(&tip);
        }
        self.shell.phase = self.estimate_phase();

        // Output.
        let mut out = TickOutput::disabled();
        let state = self.shell.sup.state();
        let hold_in_fault = state == AgentState::Fault
            && self.config.supervision.safe_stop == agent_core::config::SafeStop::Hold
            && !self.shell.config_fault();
        let drive = self.shell.sup.drives_active() || hold_in_fault;
        let mut effort = Vector3::zeros();
        let mut error = Vector3::zeros();
        if let (true, Some(p)) = (drive, p) {
            if state == AgentState::Fault {
                self.tracker = Tracker::at(self.hold);
                frame = TaskFrame::world();
                self.f = 0.0;
                freeze = true;
            }
            match self.effort(&p, &tip, &v, &frame, freeze) {
                Ok((fa, e)) => {
                    // Drive friction compensation (and dither in fine motion, if configured).
                    let fc = &self.config.friction;
                    let dither = fc.dither_n > 0.0
                        && (!fc.dither_fine_only
                            || self.shell.sup.state() == AgentState::FineMotion);
                    // Friction feedforward on the set-point's actuator velocities (smooth, noise
                    // free, and non-zero when the drives must break away from rest).
                    let q_ref = kinematics::jacobian(&self.config.geometry, &p)
                        .map(|j| {
                            j * Vector3::new(
                                self.tracker.vel.x,
                                -self.tracker.vel.y,
                                -self.tracker.vel.z,
                            )
                        })
                        .unwrap_or_else(|_| Vector3::zeros());
                    let fa = fa + fc.forces(&q_ref, self.shell.tick, dither);
                    let (duty, sat) = self.shell.duties(&fa);
                    self.saturated = sat;
                    effort = fa;
                    error = e;
                    // A fault raised while computing (force limit, non-finite) disables.
                    let st = self.shell.sup.state();
                    if st != AgentState::Fault || hold_in_fault {
                        out.duty = duty;
                        out.enable = true;
                    }
                }
                Err(r) => self.shell.sup.trip(r),
            }
        }
        if !out.enable {
            out.duty = [0.0; 3];
        }
        self.last_error = error;
        self.last_effort = effort;

        if p.is_some() {
            let m = self.coop_frame(&tip);
            self.shell.tx.push(&mut out.tx, &m);
        }
        self.shell.finish(&mut out.tx, &error, &effort, self.f);
        out
    }

    fn state(&self) -> AgentState {
        self.shell.sup.state()
    }
    fn phase(&self) -> Phase {
        self.shell.phase
    }
    fn fault(&self) -> FaultReason {
        self.shell.sup.fault()
    }
}
