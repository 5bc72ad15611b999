//! The 3-CPU agent against an independent f64 toy wrist (rigid platform rotating about P, the
//! actuators' reflected masses, ideal force drives, quantising encoders, holding brakes when the
//! drives are off) and a scripted translator: gravity compensation and stiffness through the
//! Jacobian, alignment, fine-motion compliance (pitch/yaw compliant, roll free), cooperation
//! transitions and the wrist's fault paths.
#![allow(clippy::field_reassign_with_default)] // tests tweak one field of the default config

use agent_core::{Agent, TickOutput};
use agent_harness::{ScriptedPeer, ToyPlant, assert_duties};
use firmware_cpu::{CpuAgent, CpuAgentConfig};
use nalgebra::{Matrix3, Rotation3, Vector3};
use protocol::{
    AgentState, Command, FaultReason, Header, HolePose, Message, Node, PegState, Phase,
};

const C: f64 = 0.15;
const D: f64 = 0.10;
const COUNT: f64 = 0.005 / 16384.0;
const PEAK: f64 = 2160.0;
const M_ACT: f64 = 33.0;
const M_PAY: f64 = 1.0;
const COM: [f64; 3] = [0.0, 0.0, -0.02];

/// Platform-frame attachment directions b₁ = −v, b₂ = −w, b₃ = −u (mechanics.md §2).
fn b() -> [Vector3<f64>; 3] {
    [-Vector3::y(), -Vector3::z(), -Vector3::x()]
}

fn slides(r: &Matrix3<f64>) -> [f64; 3] {
    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
    let b = b();
    [0, 1, 2].map(|i| C + D * e[i].dot(&(r * b[i])))
}

/// J_s rows d (R b_i × e_i)ᵀ: ȧ = J_s ω.
fn js(r: &Matrix3<f64>) -> Matrix3<f64> {
    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
    let b = b();
    let row = |i: usize| ((r * b[i]).cross(&e[i]) * D).transpose();
    Matrix3::from_rows(&[row(0), row(1), row(2)])
}

fn gravity_torque(r: &Matrix3<f64>) -> Vector3<f64> {
    (r * Vector3::from(COM)).cross(&Vector3::new(0.0, 0.0, -M_PAY * 9.81))
}

struct Wrist {
    r: Matrix3<f64>,
    w: Vector3<f64>,
}

impl Wrist {
    fn at(roll_pitch_yaw: [f64; 3]) -> Self {
        let [a, b, c] = roll_pitch_yaw;
        let r = Rotation3::from_axis_angle(&Vector3::x_axis(), a)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), c);
        Self {
            r: r.into_inner(),
            w: Vector3::zeros(),
        }
    }
    fn axis(&self) -> Vector3<f64> {
        self.r.column(2).into_owned()
    }
}

impl ToyPlant for Wrist {
    fn counts(&self) -> [i32; 3] {
        slides(&self.r).map(|a| ((a - C) / COUNT).floor() as i32)
    }
    fn step(&mut self, out: &TickOutput) {
        if !out.enable {
            self.w = Vector3::zeros();
            return;
        }
        let fa = Vector3::new(out.duty[0] as f64, out.duty[1] as f64, out.duty[2] as f64) * PEAK;
        for _ in 0..10 {
            let j = js(&self.r);
            let inertia = j.transpose() * j * M_ACT + Matrix3::identity() * 0.01;
            let tau = j.transpose() * fa + gravity_torque(&self.r);
            self.w += inertia.try_inverse().unwrap() * tau * 1e-4;
            self.r = Rotation3::new(self.w * 1e-4).into_inner() * self.r;
        }
    }
}

/// The scripted translator: its state and mutual distance.
struct Translator {
    state: AgentState,
    distance: f32,
}

impl ScriptedPeer for Translator {
    fn message(&self, header: Header) -> Message {
        Message::PegState(PegState {
            header,
            turn: [0.0; 3],
            distance_z: self.distance,
            state: self.state,
            phase: Phase::Approach,
        })
    }
}

type Cell = agent_harness::Cell<CpuAgent, Wrist, Translator>;

fn cell(mut cfg: CpuAgentConfig, rpy: [f64; 3]) -> Cell {
    // The toy plant has no drive friction: no compensation either.
    cfg.control.friction.coulomb_n = 0.0;
    cfg.control.friction.viscous_n_s_per_m = 0.0;
    let translator = Translator {
        state: AgentState::GrossMotion,
        distance: 0.05,
    };
    Cell::new(Node::Cpu, CpuAgent::new(cfg), Wrist::at(rpy), translator)
}

/// Arms and starts the wrist (ready after three sensor frames, started two ticks later).
fn start(c: &mut Cell) {
    c.run(3);
    c.command(Command::Arm);
    c.run(2);
    c.command(Command::Start);
}

/// The last hole pose the wrist sent.
fn last_hole(c: &Cell) -> Option<HolePose> {
    match c.coop {
        Some(Message::HolePose(h)) => Some(h),
        _ => None,
    }
}

fn statics(r: &Matrix3<f64>, tau: &Vector3<f64>) -> Vector3<f64> {
    js(r).transpose().try_inverse().unwrap() * tau
}

const TILT: [f64; 3] = [0.08, -0.05, 0.03];

#[test]
fn zero_error_gives_gravity_compensation_only() {
    let mut c = cell(CpuAgentConfig::default(), TILT);
    c.run(3);
    c.command(Command::Arm);
    let out = c.tick_held();
    assert_eq!(c.agent.state(), AgentState::Ready);
    let fa = statics(&c.plant.r, &(-gravity_torque(&c.plant.r)));
    assert_duties(&out, fa.into(), PEAK, |_| 1e-6, "");
    assert!(fa.norm() > 0.1, "the case must have a gravity torque");
}

#[test]
fn a_held_orientation_error_gives_the_stiffness_through_the_jacobian() {
    let mut cfg = CpuAgentConfig::default();
    cfg.control.gains.pid.ki = [0.0; 3];
    let mut c = cell(cfg, TILT);
    c.run(3);
    c.command(Command::Arm);
    c.tick_held();
    let r0 = c.plant.r;
    // Rotate by 0.01 rad about a fixed-frame axis, slowly, then hold still.
    let phi = Vector3::new(0.006, -0.008, 0.0);
    let mut out = TickOutput::disabled();
    for k in 0..400 {
        let s = (k as f64 / 100.0).min(1.0);
        c.plant.r = Rotation3::new(phi * s).into_inner() * r0;
        out = c.tick_held();
    }
    // Gross gains are isotropic (500 N·m/rad): τ = −K φ, plus gravity compensation.
    let tau = -phi * 500.0 - gravity_torque(&c.plant.r);
    let fa = statics(&c.plant.r, &tau);
    assert_duties(&out, fa.into(), PEAK, |w| 2e-3 * w.abs().max(1e-3), "");
}

#[test]
fn aligns_the_hole_axis_and_reports_the_mouth() {
    let mut c = cell(CpuAgentConfig::default(), TILT);
    start(&mut c);
    let t = c.run_until(5000, |c| last_hole(c).is_some_and(|h| h.aligned));
    assert!(
        t.is_some(),
        "never aligned; state {:?} fault {:?}",
        c.agent.state(),
        c.agent.fault()
    );
    let axis = c.plant.axis();
    assert!((axis - Vector3::z()).norm() < 1.2e-3, "true axis {axis:?}");
    let h = last_hole(&c).unwrap();
    assert!((Vector3::new(h.axis[0], h.axis[1], h.axis[2]).cast::<f64>() - axis).norm() < 1e-4);
    assert_eq!(h.mouth, [0.0; 3]);
    assert_eq!(h.state, AgentState::GrossMotion);
    // ~0.1 rad at ≤ 0.2 rad/s and 1 rad/s²: well under a second.
    assert!(t.unwrap() < 1500, "{t:?}");
}

#[test]
fn fine_motion_is_as_stiff_as_gross_motion_about_all_three_axes() {
    // The wrist aligns by turning at the translator's request, not by yielding: a compliant
    // wrist would lag by its drive friction (≈ 0.25 N·m over 30 N·m/rad ≈ 0.5°).
    let mut cfg = CpuAgentConfig::default();
    cfg.control.gains.pid.ki = [0.0; 3];
    cfg.control.gains.impedance.ki = [0.0; 3];
    let k_pid = f64::from(cfg.control.gains.pid.kp[0]);
    let mut c = cell(cfg, [0.0; 3]);
    start(&mut c);
    c.run_until(3000, |c| last_hole(c).is_some_and(|h| h.aligned))
        .unwrap();
    c.peer.state = AgentState::FineMotion;
    c.peer.distance = -0.002;
    c.run(3);
    assert_eq!(c.agent.state(), AgentState::FineMotion);
    assert_eq!(c.agent.activation(), 1.0);
    let r0 = c.agent.machine().setpoint(c.agent.tracker()).cast::<f64>();
    for (phi, k) in [
        (Vector3::new(0.001, 0.0, 0.0), k_pid),
        (Vector3::new(0.0, 0.0, 0.001), k_pid),
    ] {
        let mut out = TickOutput::disabled();
        for n in 0..400 {
            let s = (n as f64 / 100.0).min(1.0);
            c.plant.r = Rotation3::new(phi * s).into_inner() * r0;
            out = c.tick_held();
        }
        let tau = -phi * k - gravity_torque(&c.plant.r);
        let fa = statics(&c.plant.r, &tau);
        assert_duties(
            &out,
            fa.into(),
            PEAK,
            |w| 1e-2 * w.abs().max(1e-3),
            &format!("k={k}"),
        );
    }
}

#[test]
fn follows_the_translator_to_inserted_and_holds_on_its_fault() {
    let mut c = cell(CpuAgentConfig::default(), TILT);
    start(&mut c);
    c.run_until(3000, |c| last_hole(c).is_some_and(|h| h.aligned))
        .unwrap();
    c.peer.state = AgentState::FineMotion;
    c.peer.distance = 0.0;
    c.run(2);
    assert_eq!(c.agent.state(), AgentState::FineMotion);
    c.peer.state = AgentState::Inserted;
    c.run(2);
    assert_eq!(c.agent.state(), AgentState::Inserted);
    assert_eq!(c.agent.phase(), Phase::Seated);
    c.peer.state = AgentState::Fault;
    c.run(2);
    assert_eq!(c.agent.state(), AgentState::Ready);
    assert!(c.last.enable);
}

#[test]
fn motion_longer_than_the_timeout_is_a_timeout_fault() {
    let mut cfg = CpuAgentConfig::default();
    cfg.timeout_s = 0.2;
    let mut c = cell(cfg, TILT);
    start(&mut c);
    // the translator stays in gross motion: the wrist aligns and waits
    c.run(150);
    assert_ne!(c.agent.state(), AgentState::Fault);
    let ticks = c
        .run_until(200, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::Timeout);
    // 0.2 s at 1 ms: the fault within a tick or two of the 200th tick in motion
    assert!((48..=53).contains(&ticks), "{ticks}");
}

#[test]
fn peer_silence_in_motion_trips() {
    let mut c = cell(CpuAgentConfig::default(), TILT);
    start(&mut c);
    c.run(50);
    c.peer_silent = true;
    c.run_until(100, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::PeerSilent);
    // A silent peer leaves this machine in control of itself: it holds (RetractAndHold; the
    // wrist has nothing to retract), drives energised, so the part is not dropped.
    assert!(c.last.enable);
}

#[test]
fn orientation_outside_the_workspace_is_a_fault() {
    // 35° about z: slides inside their stroke, orientation outside the 30° ball.
    let mut c = cell(CpuAgentConfig::default(), [0.0, 0.0, 35f64.to_radians()]);
    c.run(2);
    assert_eq!(c.agent.state(), AgentState::Fault);
    assert_eq!(c.agent.fault(), FaultReason::Unreachable);
    // 40° about x: slide 2 beyond its 0.21 m stroke.
    let mut c = cell(CpuAgentConfig::default(), [40f64.to_radians(), 0.0, 0.0]);
    c.run(2);
    assert_eq!(c.agent.fault(), FaultReason::StrokeLimit);
}

#[test]
fn velocity_limit_is_a_fault() {
    let mut c = cell(CpuAgentConfig::default(), TILT);
    c.run(3);
    c.command(Command::Arm);
    c.run(2);
    c.plant.w = Vector3::new(0.0, 1.5, 0.0);
    c.run_until(20, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::VelocityLimit);
}

#[test]
fn invalid_configuration_is_a_bad_parameter_fault() {
    let mut cfg = CpuAgentConfig::default();
    cfg.peg_axis = [0.0; 3];
    let c = cell(cfg, TILT);
    assert_eq!(c.agent.fault(), FaultReason::BadParameter);
}
