//! The 3-CPU agent (wrist, carries the hole part). Gross motion: orientation PID with gravity
//! compensation on a smooth, rate- and acceleration-limited rotation that aligns the hole axis
//! with the peg's nominal axis; it reports the hole mouth pose in W from its nominal kinematics
//! every tick (`HolePose`). Fine motion (when the translator reports it): the shared law blends
//! pitch and yaw into a compliant impedance, roll uncontrolled (damping only). The orientation
//! error is the axis-angle vector of R R_refᵀ, expressed in the platform frame (u, v: pitch and
//! yaw about axes normal to the hole axis; w: roll about it), never Euler-angle differences.

use crate::config::{CpuConfig, G};
use crate::kinematics::{self, KinError};
use agent_core::activation::activation;
use agent_core::config::SafeStop;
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
        KinError::NonFinite | KinError::NotARotation => FaultReason::NonFinite,
        KinError::StrokeLimit { .. } => FaultReason::StrokeLimit,
        KinError::Singular | KinError::NotConverged => FaultReason::Singularity,
        KinError::OutsideWorkspace | KinError::NoSolution => FaultReason::Unreachable,
    }
}

/// Rotation exp(\[φ\]×) (Rodrigues), for a rotation vector φ \[rad\].
pub fn exp_rotation(phi: &Vector3<f32>) -> Matrix3<f32> {
    let th = phi.norm();
    if th.is_nan() || th <= 1.0e-9 {
        return Matrix3::identity();
    }
    let k = phi / th;
    let kx = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    let (s, c) = agent_core::trig::sin_cos(th);
    Matrix3::identity() + kx * s + kx * kx * (1.0 - c)
}

/// The orientation whose w axis is `n` (unit) reached from home by the smallest rotation.
pub fn align_w_to(n: &Vector3<f32>) -> Matrix3<f32> {
    let z = Vector3::z();
    let c = z.dot(n).clamp(-1.0, 1.0);
    let ax = z.cross(n);
    let s = ax.norm();
    if s.is_nan() || s <= 1.0e-9 {
        return Matrix3::identity();
    }
    exp_rotation(&(ax * (libm::atan2f(s, c) / s)))
}

/// The 3-CPU agent: one [`Agent::tick`] per control period.
pub struct CpuAgent {
    config: CpuConfig,
    shell: Shell,
    scale: Option<CountScale>,
    /// Last good orientation, the Newton warm start.
    pose: Option<Matrix3<f32>>,
    omega: DiffFilter,
    /// Rotation-vector set-point relative to `start`: R_ref = exp(φ) R_start.
    tracker: Tracker,
    start: Matrix3<f32>,
    target: Matrix3<f32>,
    law: Law,
    /// Actuator positions of the last tick and their filtered velocity.
    q: Vector3<f32>,
    qvel: DiffFilter,
    peg: Option<PegState>,
    f: f32,
    motion_ticks: u32,
    saturated: [i8; 3],
    aligned: bool,
}

impl CpuAgent {
    /// A new agent in `Idle`; an invalid configuration starts it in `Fault(BadParameter)`,
    /// which no reset clears.
    pub fn new(config: CpuConfig) -> Self {
        let e = &config.encoder;
        let scale = CountScale::new(e.lead_um, e.counts_per_rev_log2, e.a_zero_m).ok();
        let valid = config.is_valid() && scale.is_some();
        let shell = Shell::new(
            Node::Cpu,
            config.supervision,
            config.drive,
            config.task,
            valid,
        );
        let n = -Vector3::new(config.peg_axis[0], config.peg_axis[1], config.peg_axis[2]);
        let target = n
            .try_normalize(1.0e-6)
            .map(|n| align_w_to(&n))
            .unwrap_or_else(Matrix3::identity);
        let qvel = DiffFilter::new(config.velocity_cutoff_hz, config.supervision.dt());
        Self {
            omega: DiffFilter::new(config.velocity_cutoff_hz, config.supervision.dt()),
            config,
            shell,
            scale,
            pose: None,
            tracker: Tracker::at(Vector3::zeros()),
            start: Matrix3::identity(),
            target,
            law: Law::default(),
            q: Vector3::zeros(),
            qvel,
            peg: None,
            f: 0.0,
            motion_ticks: 0,
            saturated: [0; 3],
            aligned: false,
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &CpuConfig {
        &self.config
    }

    /// The supervision state.
    pub fn shell(&self) -> &Shell {
        &self.shell
    }

    /// Last good orientation.
    pub fn orientation(&self) -> Option<Matrix3<f32>> {
        self.pose
    }

    /// The aligned orientation the wrist steers to.
    pub fn target(&self) -> Matrix3<f32> {
        self.target
    }

    /// The orientation set-point.
    pub fn setpoint(&self) -> Matrix3<f32> {
        exp_rotation(&self.tracker.pos) * self.start
    }

    /// Activation f of the last tick.
    pub fn activation(&self) -> f32 {
        self.f
    }

    /// Whether the last HolePose reported the hole aligned.
    pub fn aligned(&self) -> bool {
        self.aligned
    }

    fn measure(&mut self, counts: &[i32; 3]) -> Result<Matrix3<f32>, FaultReason> {
        let scale = self.scale.ok_or(FaultReason::BadParameter)?;
        let a = [
            scale.position_m(counts[0]),
            scale.position_m(counts[1]),
            scale.position_m(counts[2]),
        ];
        self.q = Vector3::new(a[0], a[1], a[2]);
        let g = &self.config.geometry;
        let r = match self.pose {
            Some(guess) => match kinematics::forward_warm(g, &a, &guess) {
                Ok(r) => Ok(r),
                Err(KinError::NotConverged) => kinematics::forward(g, &a),
                Err(e) => Err(e),
            },
            None => kinematics::forward(g, &a),
        }
        .map_err(fault_of)?;
        Ok(r)
    }

    /// Holds `r`: the set-point becomes `r`, at rest.
    fn latch_hold(&mut self, r: &Matrix3<f32>) {
        self.start = *r;
        self.tracker = Tracker::at(Vector3::zeros());
        self.law.reset();
    }

    fn effort(
        &mut self,
        r: &Matrix3<f32>,
        w: &Vector3<f32>,
        freeze: bool,
    ) -> Result<(Vector3<f32>, Vector3<f32>), FaultReason> {
        let c = &self.config;
        let r_ref = exp_rotation(&self.tracker.pos) * self.start;
        let rt = r.transpose();
        let e = rt * kinematics::orientation_error(r, &r_ref);
        let e_dot = rt * (w - self.tracker.vel);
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
        // g(q): cancel the payload's gravity torque about P, τ_g = −(R c) × m g.
        let com = r * Vector3::new(c.payload_com_m[0], c.payload_com_m[1], c.payload_com_m[2]);
        let tau_g = -com.cross(&Vector3::new(0.0, 0.0, -c.payload_mass_kg * G));
        let gravity = kinematics::actuator_forces(&c.geometry, r, &tau_g).map_err(fault_of)?;
        let js_inv_t = kinematics::jacobian(&c.geometry, r)
            .transpose()
            .try_inverse()
            .ok_or(FaultReason::Singularity)?;
        // Paper's Jᵀ: platform-frame torque → actuator forces = J_s⁻ᵀ R.
        let fa = actuator_efforts(&gravity, &(js_inv_t * r), &wrench);
        if fa.iter().all(|x| x.is_finite()) && e.iter().all(|x| x.is_finite()) {
            Ok((fa, e))
        } else {
            Err(FaultReason::NonFinite)
        }
    }

    fn hole_frame(&mut self, r: &Matrix3<f32>, w: &Vector3<f32>) -> Message {
        let axis = r.column(2).into_owned();
        let mouth = axis * self.config.hole_mouth_offset_m;
        let err = kinematics::orientation_error(r, &self.target).norm();
        let moving = matches!(
            self.shell.sup.state(),
            AgentState::GrossMotion | AgentState::FineMotion | AgentState::Inserted
        );
        self.aligned = moving
            && err <= self.config.align_tolerance_rad
            && w.norm() <= self.config.align_speed_rad_s;
        let h = self.shell.tx.header(MessageId::HolePose, self.shell.tick);
        Message::HolePose(HolePose {
            header: h,
            mouth: [mouth.x, mouth.y, mouth.z],
            axis: [axis.x, axis.y, axis.z],
            state: self.shell.sup.state(),
            aligned: self.aligned,
        })
    }
}

impl Agent for CpuAgent {
    fn tick(&mut self, input: &TickInput<'_>) -> TickOutput {
        let inbox = Inbox::parse(Node::Cpu, input.rx);
        if let Some(p) = inbox.peg {
            self.peg = Some(p);
        }
        let ev = self.shell.begin(input, &inbox, inbox.peg.map(|p| p.header));
        let dt = self.config.supervision.dt();

        let measured = self.measure(&input.counts);
        let (r, w) = match measured {
            Ok(r) => {
                self.qvel.update(&self.q, dt);
                let raw = match self.pose {
                    Some(prev) if dt > 0.0 => kinematics::orientation_error(&r, &prev) / dt,
                    _ => Vector3::zeros(),
                };
                self.pose = Some(r);
                (Some(r), self.omega.update_rate(&raw))
            }
            Err(reason) => {
                self.shell.sup.trip(reason);
                self.omega.reset();
                self.qvel.reset();
                (None, Vector3::zeros())
            }
        };
        let active = self.shell.sup.drives_active();
        if active && w.norm() > self.config.velocity_limit_rad_s {
            self.shell.sup.trip(FaultReason::VelocityLimit);
        }
        if active && !w.iter().all(|x| x.is_finite()) {
            self.shell.sup.trip(FaultReason::NonFinite);
        }
        if self.peg.is_some_and(|p| p.state == AgentState::Fault) {
            self.shell.sup.hold();
        }
        let here = r.or(self.pose).unwrap_or_else(Matrix3::identity);

        let state = self.shell.sup.state();
        if state != ev.prev {
            self.latch_hold(&here);
            self.motion_ticks = 0;
            if state != AgentState::FineMotion && state != AgentState::Inserted {
                self.f = 0.0;
            }
        }

        let mut freeze = false;
        match self.shell.sup.state() {
            AgentState::GrossMotion | AgentState::FineMotion => {
                self.motion_ticks = self.motion_ticks.saturating_add(1);
                let goal = kinematics::orientation_error(&self.target, &self.start);
                self.tracker.step(&goal, &self.config.gross_limits, dt);
                let peer_fine = self.peg.is_some_and(|p| {
                    matches!(p.state, AgentState::FineMotion | AgentState::Inserted)
                });
                if peer_fine {
                    self.shell.sup.to_fine();
                }
                if self.shell.sup.state() == AgentState::FineMotion {
                    let d = self.peg.map(|p| p.distance_z).unwrap_or(0.0);
                    self.f = self.f.max(activation(&self.shell.task.activation, d));
                    freeze = true;
                    if self.peg.is_some_and(|p| p.state == AgentState::Inserted) {
                        self.shell.sup.to_inserted();
                        self.latch_hold(&here);
                    }
                }
                if self.motion_ticks > self.config.timeout_ticks {
                    self.shell.sup.trip(FaultReason::Timeout);
                }
            }
            AgentState::Inserted => {
                freeze = true;
            }
            _ => {
                self.f = 0.0;
            }
        }
        if self.shell.sup.state() == AgentState::Fault && state != AgentState::Fault {
            self.latch_hold(&here);
        }
        self.shell.phase = match self.shell.sup.state() {
            AgentState::GrossMotion => Phase::Approach,
            AgentState::FineMotion => self.peg.map(|p| p.phase).unwrap_or(Phase::Switch),
            AgentState::Inserted => Phase::Seated,
            _ => Phase::None,
        };

        let mut out = TickOutput::disabled();
        let st = self.shell.sup.state();
        let hold_in_fault = st == AgentState::Fault
            && self.config.supervision.safe_stop == SafeStop::Hold
            && !self.shell.config_fault();
        let mut effort = Vector3::zeros();
        let mut error = Vector3::zeros();
        if let (true, Some(r)) = (self.shell.sup.drives_active() || hold_in_fault, r) {
            if st == AgentState::Fault {
                self.f = 0.0;
                freeze = true;
            }
            match self.effort(&r, &w, freeze) {
                Ok((fa, e)) => {
                    // Drive friction compensation (and dither in fine motion, if configured).
                    let fc = &self.config.friction;
                    let dither = fc.dither_n > 0.0
                        && (!fc.dither_fine_only
                            || self.shell.sup.state() == AgentState::FineMotion);
                    // Friction feedforward on the set-point's slide velocities ȧ = J_s ω_ref.
                    let q_ref = kinematics::jacobian(&self.config.geometry, &r) * self.tracker.vel;
                    let fa = fa + fc.forces(&q_ref, self.shell.tick, dither);
                    let (duty, sat) = self.shell.duties(&fa);
                    self.saturated = sat;
                    effort = fa;
                    error = e;
                    if self.shell.sup.state() != AgentState::Fault || hold_in_fault {
                        out.duty = duty;
                        out.enable = true;
                    }
                }
                Err(reason) => self.shell.sup.trip(reason),
            }
        }
        if !out.enable {
            out.duty = [0.0; 3];
        }
        if let Some(r) = r {
            let m = self.hole_frame(&r, &w);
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
