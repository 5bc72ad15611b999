//! The 3-RCC agent against an independent f64 toy plant (rigid platform with the actuators'
//! reflected masses, ideal force drives, quantising encoders) and a scripted wrist: the control
//! law's terms through the real kinematics, the closed-loop approach and insertion, and every
//! supervision and fault path. The HIL (tests/) runs the real plant; this is the agent's own
//! check that signs, frames and state logic are right.

#![allow(clippy::field_reassign_with_default)] // tests tweak one field of the default config

use agent_core::config::SafeStop;
use agent_core::{Agent, TickOutput};
use agent_harness::{ScriptedPeer, ToyPlant, assert_duties};
use firmware_rcc::{RccAgent, RccAgentConfig};
use nalgebra::{Matrix3, Vector3};
use protocol::{
    ActivationKind, AgentState, Command, EmergencyStop, FaultReason, Header, HolePose, Message,
    Node, ScenarioParams,
};

const E: f64 = 0.20;
const H: f64 = 0.38;
const L: f64 = 0.08;
const D0: f64 = 0.25;
const COUNT: f64 = 0.005 / 16384.0;
const PEAK: f64 = 2160.0;
/// Each actuator's reflected mass: rotor and ball screw, (2.09e-5 + 1.5e-5) kg·m² × (2π / 5 mm)².
const M_ACT: f64 = 56.7;
const M_P: f64 = 3.0;

fn thetas() -> [f64; 3] {
    let t0 = std::f64::consts::FRAC_PI_2;
    let k = 2.0 * std::f64::consts::PI / 3.0;
    [t0, t0 + k, t0 + 2.0 * k]
}

/// Limb lengths and unit vectors (mechanics.md §1, written out again in f64).
fn ik(p: &Vector3<f64>) -> ([f64; 3], Matrix3<f64>) {
    let mut d = [0.0; 3];
    let mut rows = [Vector3::zeros(); 3];
    for (i, th) in thetas().iter().enumerate() {
        let s = p.x * th.cos() + p.y * th.sin();
        d[i] = ((s - E).powi(2) + p.z * p.z).sqrt();
        rows[i] = Vector3::new((s - E) * th.cos(), (s - E) * th.sin(), p.z) / d[i];
    }
    (
        d,
        Matrix3::from_rows(&[
            rows[0].transpose(),
            rows[1].transpose(),
            rows[2].transpose(),
        ]),
    )
}

/// The toy plant: p in the base frame, gravity along +z_base.
struct Plant {
    p: Vector3<f64>,
    v: Vector3<f64>,
    /// A flat face at this height in W (tip z_W ≥ face enforced by a stiff spring): at 0 the
    /// hole's top face with no hole, below 0 a blocked bore.
    face: Option<f64>,
}

impl Plant {
    fn at(p: [f64; 3]) -> Self {
        Self {
            p: Vector3::from(p),
            v: Vector3::zeros(),
            face: None,
        }
    }
    fn tip_w(&self) -> Vector3<f64> {
        Vector3::new(self.p.x, -self.p.y, H - self.p.z - L)
    }
}

impl ToyPlant for Plant {
    fn counts(&self) -> [i32; 3] {
        let (d, _) = ik(&self.p);
        d.map(|d| ((d - D0) / COUNT).floor() as i32)
    }
    fn step(&mut self, out: &TickOutput) {
        if !out.enable {
            // Drives off: the holding brakes keep the platform where it is.
            self.v = Vector3::zeros();
            return;
        }
        let fa = if out.enable {
            Vector3::new(out.duty[0] as f64, out.duty[1] as f64, out.duty[2] as f64) * PEAK
        } else {
            Vector3::zeros()
        };
        for _ in 0..10 {
            let (_, j) = ik(&self.p);
            let m = j.transpose() * j * M_ACT + Matrix3::identity() * M_P;
            let mut f = j.transpose() * fa + Vector3::new(0.0, 0.0, M_P * 9.81);
            let tip_z = H - self.p.z - L;
            if let Some(face) = self.face
                && tip_z < face
            {
                // Face pushes the tip up (+z_W = −z_base).
                let vz_w = -self.v.z;
                f.z -= 1.0e6 * (face - tip_z) - 2.0e3 * vz_w.min(0.0);
            }
            let acc = m.try_inverse().unwrap() * f;
            self.v += acc * 1e-4;
            self.p += self.v * 1e-4;
        }
    }
}

/// The scripted wrist: its hole pose (axis along z_W), state and alignment.
struct Wrist {
    mouth: [f32; 3],
    state: AgentState,
    aligned: bool,
}

impl ScriptedPeer for Wrist {
    fn message(&self, header: Header) -> Message {
        Message::HolePose(HolePose {
            header,
            mouth: self.mouth,
            axis: [0.0, 0.0, 1.0],
            state: self.state,
            aligned: self.aligned,
        })
    }
}

/// The cell around the agent: plant, bus, scripted wrist; one `tick` per control period.
type Cell = agent_harness::Cell<RccAgent, Plant, Wrist>;

fn cell(mut config: RccAgentConfig, p: [f64; 3]) -> Cell {
    // The toy plant has no drive friction: no compensation either.
    config.control.friction.coulomb_n = 0.0;
    config.control.friction.viscous_n_s_per_m = 0.0;
    let wrist = Wrist {
        mouth: [0.0; 3],
        state: AgentState::GrossMotion,
        aligned: true,
    };
    Cell::new(Node::Rcc, RccAgent::new(config), Plant::at(p), wrist)
}

fn armed(config: RccAgentConfig, p: [f64; 3]) -> Cell {
    let mut c = cell(config, p);
    c.arm();
    c
}

/// Actuator forces for a base-frame platform force, from the f64 statics f_a = J_t⁻ᵀ F.
fn statics(p: &Vector3<f64>, f: &Vector3<f64>) -> Vector3<f64> {
    let (_, j) = ik(p);
    j.transpose().try_inverse().unwrap() * f
}

const HOME: [f64; 3] = [0.0, 0.0, 0.25];

#[test]
fn zero_error_gives_gravity_compensation_only() {
    let mut cfg = RccAgentConfig::default();
    cfg.moving_mass_kg = M_P as f32;
    let mut c = cell(cfg, HOME);
    c.run(3);
    c.command(Command::Arm);
    // The plant is held still (no integration) so the error stays exactly zero.
    let rx = [
        c.extra.pop().unwrap(),
        c.bus.sensor(c.k, c.plant.counts(), false),
    ];
    let out = c.tick_on(&rx);
    assert_eq!(c.agent.state(), AgentState::Ready);
    assert!(out.enable);
    // The platform is held up: a force of m g along −z_base (= +z_W).
    let fa = statics(&c.plant.p, &Vector3::new(0.0, 0.0, -M_P * 9.81));
    assert_duties(&out, fa.into(), PEAK, |_| 2e-6, "");
}

#[test]
fn a_held_lateral_error_gives_the_stiffness_through_the_jacobian() {
    // No integral action, so the steady force is K_P · e exactly.
    let mut cfg = RccAgentConfig::default();
    cfg.control.gains.pid.ki = [0.0; 3];
    cfg.moving_mass_kg = M_P as f32;
    let mut c = armed(cfg, HOME);
    let p0 = c.plant.p;
    // Displace the (kinematically driven) platform by 1 mm along x_W and hold it there long
    // enough for the velocity estimate to die out.
    let dx = 1.0e-3;
    c.peer.state = AgentState::Ready;
    let mut out = TickOutput::disabled();
    for k in 0..400 {
        let s = (k as f64 / 100.0).min(1.0);
        c.plant.p = p0 + Vector3::new(dx * s, 0.0, 0.0);
        c.plant.v = Vector3::zeros();
        let rx = [
            c.bus.sensor(c.k, c.plant.counts(), false),
            c.peer_frame(c.k),
        ];
        out = c.tick_on(&rx);
    }
    assert_eq!(c.agent.state(), AgentState::Ready);
    // Restoring force −K_P·dx along x_W (= x_base) plus gravity, through f64 statics. The
    // encoder quantisation moves the measured position by < 1 count (0.3 µm): 0.03 % of dx.
    let k = 5.0e4;
    let f = Vector3::new(-k * dx, 0.0, -M_P * 9.81);
    let fa = statics(&c.plant.p, &f);
    assert_duties(&out, fa.into(), PEAK, |w| 1e-3 * w.abs().max(1e-2), "");
}

#[test]
fn free_space_run_goes_through_every_state_and_stops_at_depth() {
    let cfg = RccAgentConfig::default();
    let depth = cfg.control.task.insertion_depth_m as f64;
    let mut c = armed(cfg, HOME);
    c.peer.mouth = [0.0005, -0.0003, 0.0];
    c.command(Command::Start);
    let t = c.run_until(20_000, |c| c.agent.state() == AgentState::Inserted);
    assert!(
        t.is_some(),
        "not inserted; states {:?}, fault {:?}",
        c.states,
        c.agent.fault()
    );
    assert_eq!(
        c.states,
        vec![
            AgentState::Idle,
            AgentState::Ready,
            AgentState::GrossMotion,
            AgentState::FineMotion,
            AgentState::Inserted
        ]
    );
    // Hold after the stop: still inserted, still at depth, laterally on the mouth.
    c.run(500);
    assert_eq!(c.agent.state(), AgentState::Inserted);
    let tip = c.plant.tip_w();
    assert!(
        -tip.z >= depth - 6e-4 && -tip.z <= depth + 2e-3,
        "depth {}",
        -tip.z
    );
    assert!(
        (tip.x - 0.0005).abs() < 5e-5 && (tip.y + 0.0003).abs() < 5e-5,
        "tip {tip:?}"
    );
    assert!(c.plant.v.norm() < 1e-3);
}

#[test]
fn smooth_activation_from_scenario_params_is_used() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    let p = ScenarioParams {
        header: Header {
            tick: c.k,
            alive: 0,
        },
        switch_distance_m: 0.012,
        blend_width_m: 0.004,
        insertion_force_n: 8.0,
        insertion_depth_m: 0.015,
        activation: ActivationKind::Smoothstep,
        watchdog_ms: 30,
    };
    c.extra.push(Message::ScenarioParams(p).encode().unwrap());
    c.tick();
    assert_eq!(
        c.agent.supervision().task().activation.switch_distance_m,
        0.012
    );
    assert_eq!(c.agent.supervision().watchdog_ms(), 30);
    c.command(Command::Start);
    // Enters fine motion at the switch distance with f still 0, blends to 1 a width lower.
    c.run_until(20_000, |c| c.agent.state() == AgentState::FineMotion)
        .unwrap();
    assert!(c.agent.machine().distance() <= 0.012 && c.agent.machine().distance() > 0.011);
    assert!(c.agent.activation() < 0.05);
    c.run_until(20_000, |c| c.agent.machine().distance() < 0.0079)
        .unwrap();
    assert!((c.agent.activation() - 1.0).abs() < 1e-6);
    c.run_until(20_000, |c| c.agent.state() == AgentState::Inserted)
        .unwrap();
    assert!(-c.plant.tip_w().z >= 0.015 - 6e-4);
}

#[test]
fn peg_on_the_face_ends_with_hole_not_found() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.plant.face = Some(0.0);
    c.command(Command::Start);
    let t = c.run_until(30_000, |c| c.agent.state() == AgentState::Fault);
    assert!(t.is_some(), "states {:?}", c.states);
    assert_eq!(c.agent.fault(), FaultReason::HoleNotFound);
    // It never pushed harder than the programmed force (+ the face's damping transient).
    assert!(c.plant.tip_w().z > -1e-4);
    // Safe stop (default: retract and hold): drives on, backed off the face by the retract.
    c.run(1000);
    assert!(c.last.enable);
    // Giving up, the search lifts the peg (up to its lift) before the stop retracts.
    let retract = f64::from(RccAgentConfig::default().end.retract_m);
    let lift = f64::from(RccAgentConfig::default().search.lift_m);
    let z = c.plant.tip_w().z;
    assert!(
        z > retract - 2e-4 && z < retract + lift + 2e-4,
        "tip at {z} m, retract {retract} m, lift {lift} m"
    );
}

#[test]
fn plant_silence_trips_within_the_watchdog_and_disables_at_once() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    c.run(50);
    c.plant_silent = true;
    let last_fresh = c.k - 1;
    let t = c
        .run_until(100, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::PlantSilent);
    // Silence beyond 20 ticks: the fault is at tick last_fresh + 21, drives off that tick.
    assert_eq!(c.k - 1, last_fresh + 21, "after {t} ticks");
    assert!(!c.last.enable);
}

#[test]
fn peer_silence_trips_in_motion_only() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.peer_silent = true;
    c.run(100);
    assert_eq!(
        c.agent.state(),
        AgentState::Ready,
        "peer silence is not a fault while ready"
    );
    c.peer_silent = false;
    c.run(2);
    c.command(Command::Start);
    c.run(10);
    c.peer_silent = true;
    c.run_until(100, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::PeerSilent);
}

#[test]
fn start_is_refused_without_the_peer() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.peer_silent = true;
    c.run(50);
    c.command(Command::Start);
    c.tick();
    assert_eq!(c.agent.state(), AgentState::Ready, "{:?}", c.agent.fault());
    assert!(c.agent.supervision().rejected() > 0);
}

#[test]
fn repeated_and_stale_sensor_frames_trip() {
    for (stale, reason) in [
        (false, FaultReason::RepeatedFrame),
        (true, FaultReason::StaleFrame),
    ] {
        let mut c = armed(RccAgentConfig::default(), HOME);
        c.plant_silent = true;
        let k0 = c.k - 1;
        for i in 0..3 {
            let tick = if stale { k0 - 1 - i } else { k0 };
            let f = c.bus.sensor(tick, c.plant.counts(), false);
            c.extra.push(f);
            c.tick();
        }
        assert_eq!(c.agent.state(), AgentState::Fault);
        assert_eq!(c.agent.fault(), reason);
        assert!(!c.last.enable);
    }
}

#[test]
fn arm_is_refused_without_sensor_frames() {
    let mut c = cell(RccAgentConfig::default(), HOME);
    c.plant_silent = true;
    c.run(3);
    c.command(Command::Arm);
    c.tick();
    assert_eq!(c.agent.state(), AgentState::Idle);
}

/// Issue 11: a lost or late first sensor frame left the encoder registers at their reset value
/// and the agent faulted on it (`StrokeLimit` at t = 0); it measures only once a reading came.
#[test]
fn lost_first_sensor_frames_are_no_stroke_limit() {
    // The platform so low its limbs are outside the stroke: any measurement of it faults.
    let mut c = cell(RccAgentConfig::default(), [0.0, 0.0, 0.14]);
    c.plant_silent = true;
    c.run(5);
    assert_eq!(c.agent.state(), AgentState::Idle);
    assert_eq!(c.agent.fault(), FaultReason::None);
    assert!(!c.last.enable);
    // The first reading is measured, and this one is outside the stroke.
    c.plant_silent = false;
    c.tick();
    assert_eq!(c.agent.fault(), FaultReason::StrokeLimit);
}

#[test]
fn emergency_stop_disables_on_the_same_tick() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    c.run(20);
    let f = Message::EmergencyStop(EmergencyStop {
        header: Header {
            tick: c.k,
            alive: 0,
        },
        source: Node::Plant,
        reason: FaultReason::EmergencyStop,
    });
    c.extra.push(f.encode().unwrap());
    c.tick();
    assert_eq!(
        (c.agent.state(), c.agent.fault()),
        (AgentState::Fault, FaultReason::EmergencyStop)
    );
    assert!(!c.last.enable);
}

#[test]
fn drive_fault_flag_trips() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.plant_silent = true;
    let f = c.bus.sensor(c.k, c.plant.counts(), true);
    c.extra.push(f);
    c.tick();
    assert_eq!(c.agent.fault(), FaultReason::DriveFault);
}

/// Issue 11: a bus-off controller stopped the agent only through the plant watchdog
/// (`PlantSilent`, 20 ms later, drives off); with the controller state from the board it stops at
/// once with `BusOff` and holds (its encoders and drives are its own, not on the bus), and stays
/// in fault once the controller has recovered.
#[test]
fn bus_off_trips_bus_off_at_once_and_holds() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    c.run(20);
    assert_eq!(c.agent.state(), AgentState::GrossMotion);
    c.can = agent_core::CanState::BusOff;
    c.tick();
    assert_eq!(
        (c.agent.state(), c.agent.fault()),
        (AgentState::Fault, FaultReason::BusOff)
    );
    assert!(c.last.enable, "holds where it stopped");
    c.can = agent_core::CanState::ErrorActive;
    c.run(5);
    assert_eq!(c.agent.fault(), FaultReason::BusOff);
    assert!(c.last.enable);
}

/// Error passive still sends and receives: no stop.
#[test]
fn error_passive_is_no_fault() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    c.can = agent_core::CanState::ErrorPassive;
    c.run(20);
    assert_eq!(c.agent.state(), AgentState::GrossMotion);
}

#[test]
fn reset_clears_a_fault_once_its_cause_is_gone() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.plant_silent = true;
    c.run(30);
    assert_eq!(c.agent.fault(), FaultReason::PlantSilent);
    c.command(Command::Reset);
    c.tick();
    assert_eq!(
        c.agent.state(),
        AgentState::Fault,
        "reset refused while the plant is silent"
    );
    c.plant_silent = false;
    c.run(2);
    c.command(Command::Reset);
    c.tick();
    assert_eq!(
        (c.agent.state(), c.agent.fault()),
        (AgentState::Idle, FaultReason::None)
    );
}

#[test]
fn invalid_configuration_is_a_permanent_bad_parameter_fault() {
    let mut cfg = RccAgentConfig::default();
    cfg.control.gains.impedance.kp[2] = f32::NAN;
    let mut c = cell(cfg, HOME);
    c.run(3);
    assert_eq!(c.agent.fault(), FaultReason::BadParameter);
    c.command(Command::Reset);
    c.tick();
    assert_eq!(c.agent.state(), AgentState::Fault);
    assert!(!c.last.enable);
}

#[test]
fn invalid_scenario_params_are_refused_with_bad_parameter() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    let p = ScenarioParams {
        header: Header {
            tick: c.k,
            alive: 0,
        },
        switch_distance_m: 0.01,
        blend_width_m: 0.004,
        insertion_force_n: 500.0,
        insertion_depth_m: 0.02,
        activation: ActivationKind::Cosine,
        watchdog_ms: 20,
    };
    c.extra.push(Message::ScenarioParams(p).encode().unwrap());
    c.tick();
    assert_eq!(c.agent.fault(), FaultReason::BadParameter);
    assert_eq!(
        c.agent.supervision().task().insertion_force_n,
        10.0,
        "kept the old parameters"
    );
}

#[test]
fn stroke_limit_is_a_fault() {
    // Platform so low that the limbs exceed their 0.50 m stroke.
    let mut c = cell(RccAgentConfig::default(), [0.0, 0.0, 0.47]);
    c.run(2);
    assert_eq!(c.agent.fault(), FaultReason::StrokeLimit);
}

#[test]
fn velocity_limit_is_a_fault() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.plant.v = Vector3::new(0.0, 0.0, 0.4);
    c.run_until(20, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::VelocityLimit);
}

#[test]
fn sustained_force_saturation_is_a_fault() {
    let mut cfg = RccAgentConfig::default();
    // Below what holding the platform needs: clamped every tick.
    cfg.control.drive.force_limit_n = 5.0;
    cfg.control.drive.force_saturation_ms = 10;
    let mut c = armed(cfg, HOME);
    c.run_until(50, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::ForceLimit);
    assert!(c.last.duty.iter().all(|d| d.abs() <= (5.0 / 2160.0) + 1e-6));
}

#[test]
fn unreachable_hole_is_refused_before_moving() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.peer.mouth = [0.5, 0.0, 0.0];
    c.run(2);
    c.command(Command::Start);
    c.run(3);
    assert_eq!(c.agent.fault(), FaultReason::Unreachable);
    assert!((c.plant.p - Vector3::from(HOME)).norm() < 1e-4);
}

#[test]
fn gross_motion_times_out_if_the_wrist_never_aligns() {
    let mut cfg = RccAgentConfig::default();
    cfg.gross_timeout_s = 3.0;
    let mut c = armed(cfg, HOME);
    c.peer.aligned = false;
    c.command(Command::Start);
    c.run_until(4000, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::Timeout);
    // It waited at the pre-mate point above the mouth.
    let premate = f64::from(RccAgentConfig::default().approach_height_m);
    assert!(
        (c.plant.tip_w().z - premate).abs() < 1e-3,
        "{}",
        c.plant.tip_w().z
    );
}

#[test]
fn peer_fault_and_stop_command_hold_the_pose() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    c.run(300);
    c.peer.state = AgentState::Fault;
    c.run(2);
    assert_eq!(c.agent.state(), AgentState::Ready);
    let here = c.plant.tip_w();
    c.run(500);
    assert!(
        (c.plant.tip_w() - here).norm() < 2e-3,
        "drifted {:?}",
        c.plant.tip_w() - here
    );
    assert!(c.last.enable);

    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    c.run(300);
    c.command(Command::Stop);
    c.tick();
    assert_eq!(c.agent.state(), AgentState::Ready);
}

#[test]
fn hold_safe_stop_keeps_the_drives_holding() {
    let mut cfg = RccAgentConfig::default();
    cfg.control.supervision.safe_stop = SafeStop::Hold;
    let mut c = armed(cfg, HOME);
    c.command(Command::Start);
    c.run(200);
    c.peer_silent = true;
    c.run_until(100, |c| c.agent.state() == AgentState::Fault)
        .unwrap();
    assert_eq!(c.agent.fault(), FaultReason::PeerSilent);
    assert!(c.last.enable);
    let here = c.plant.tip_w();
    c.run(1000);
    assert!((c.plant.tip_w() - here).norm() < 2e-3);
    assert!(c.last.enable);
}

/// Hold safe stop: the pose held is where the fault happened, also when the output step itself
/// raised it (here: sustained force saturation while the platform is pushed away).
#[test]
fn a_force_limit_fault_in_hold_safe_stop_holds_where_it_tripped() {
    let mut cfg = RccAgentConfig::default();
    cfg.control.supervision.safe_stop = SafeStop::Hold;
    cfg.control.drive.force_limit_n = 200.0;
    cfg.control.drive.force_saturation_ms = 20;
    let mut c = armed(cfg, HOME);
    let home = c.plant.tip_w();
    // Push the platform along x at 20 mm/s (held kinematically) until the agent's restoring
    // force saturates for long enough.
    let t = (0..2000).find(|_| {
        c.plant.p.x += 2.0e-5;
        c.plant.v = Vector3::zeros();
        c.tick_held();
        c.agent.state() == AgentState::Fault
    });
    assert!(t.is_some(), "no fault; {:?}", c.agent.fault());
    assert_eq!(c.agent.fault(), FaultReason::ForceLimit);
    let at_fault = c.plant.tip_w();
    assert!(
        (at_fault - home).norm() > 2e-3,
        "pushed {:?}",
        at_fault - home
    );
    // Released: it holds where it tripped, not where it was before.
    c.run(1000);
    assert!(c.last.enable);
    assert!(
        (c.plant.tip_w() - at_fault).norm() < 5e-4,
        "moved {:?}",
        c.plant.tip_w() - at_fault
    );
}

/// Hold safe stop after a failed measurement: the pose held is the last one measured, not the
/// set-point held before the motion started.
#[test]
fn a_failed_measurement_in_hold_safe_stop_holds_the_last_measured_pose() {
    let mut cfg = RccAgentConfig::default();
    cfg.control.supervision.safe_stop = SafeStop::Hold;
    let mut c = armed(cfg, HOME);
    let home = c.plant.tip_w();
    c.command(Command::Start);
    c.run(600);
    assert_eq!(c.agent.state(), AgentState::GrossMotion);
    let before = c.plant.tip_w();
    assert!((before - home).norm() > 5e-3, "moved {:?}", before - home);
    // One tick with the limbs beyond their stroke, then back.
    let p = c.plant.p;
    c.plant.p = Vector3::new(0.0, 0.0, 0.47);
    c.tick_held();
    assert_eq!(c.agent.fault(), FaultReason::StrokeLimit);
    c.plant.p = p;
    c.plant.v = Vector3::zeros();
    c.run(1000);
    assert!(c.last.enable);
    assert!(
        (c.plant.tip_w() - before).norm() < 1e-3,
        "moved {:?}",
        c.plant.tip_w() - before
    );
}

/// Hold safe stop with no pose ever measured: nothing to hold, so the fault disables.
#[test]
fn a_fault_before_any_measurement_disables_even_with_hold_safe_stop() {
    let mut cfg = RccAgentConfig::default();
    cfg.control.supervision.safe_stop = SafeStop::Hold;
    // The limbs beyond their stroke from the first tick.
    let mut c = cell(cfg, [0.0, 0.0, 0.47]);
    c.run(3);
    assert_eq!(c.agent.fault(), FaultReason::StrokeLimit);
    c.plant.p = Vector3::from(HOME);
    c.run(10);
    assert_eq!(c.agent.state(), AgentState::Fault);
    assert!(!c.last.enable && c.last.duty == [0.0; 3]);
}

#[test]
fn frames_sent_every_tick_are_well_formed() {
    let mut c = armed(RccAgentConfig::default(), HOME);
    c.command(Command::Start);
    let mut peg = 0;
    let mut status = 0;
    for _ in 0..100 {
        let out = c.tick().clone();
        for f in out.tx.iter() {
            match Message::decode(f).unwrap() {
                Message::PegState(p) => {
                    peg += 1;
                    assert_eq!(p.header.tick, c.k - 1);
                    assert!(p.distance_z > 0.0);
                }
                Message::Status(Node::Rcc, s) => {
                    status += 1;
                    assert_eq!(s.fault, FaultReason::None);
                }
                Message::Heartbeat(Node::Rcc, _) | Message::Telemetry(Node::Rcc, _) => {}
                m => panic!("unexpected {m:?}"),
            }
        }
    }
    assert_eq!(peg, 100);
    assert!((10..=12).contains(&status), "{status}");
}

#[test]
fn a_gravity_model_error_learned_in_gross_motion_is_kept_in_fine_motion() {
    // The agent believes 2 kg; the plant carries 3 kg: ≈ 9.8 N of model error, which the z
    // integrator learns in gross motion. At the (step) switch K_I drops to 0 but the learned
    // force stays, so the compliant z axis (1000 N/m) does not sag by ~10 mm.
    let mut cfg = RccAgentConfig::default();
    cfg.moving_mass_kg = 2.0;
    let mut c = armed(cfg, HOME);
    c.command(Command::Start);
    c.run_until(20_000, |c| c.agent.state() == AgentState::FineMotion)
        .unwrap();
    let sp = c.agent.tracker().pos;
    let tip = c.plant.tip_w();
    // Tracking error along z at the switch, then 50 ms later: both well under the 9.8 mm a lost
    // bias would cause.
    assert!((tip.z - sp.z as f64).abs() < 1e-3, "{} vs {}", tip.z, sp.z);
    c.run(50);
    let sp = c.agent.tracker().pos;
    assert!((c.plant.tip_w().z - sp.z as f64).abs() < 2e-3);
    c.run_until(20_000, |c| c.agent.state() == AgentState::Inserted)
        .unwrap();
}

/// A stop 5 mm inside the bore (the mouth at 0, no chamfer in this plant): the peg enters without
/// touching anything; returned as it meets the stop, with the stop's height.
fn at_a_stop_in_the_bore(cfg: RccAgentConfig) -> (Cell, f64) {
    let mut c = armed(cfg, HOME);
    let face = -0.005;
    c.plant.face = Some(face);
    c.command(Command::Start);
    c.run_until(30_000, |c| c.plant.tip_w().z < face + 1e-4)
        .unwrap();
    (c, face)
}

#[test]
fn stuck_inside_the_bore_is_a_jam_at_the_programmed_force_never_more() {
    let cfg = RccAgentConfig::default();
    let (mut c, face) = at_a_stop_in_the_bore(cfg);
    // Contact force from the face spring's deflection (1e6 N/m), every tick until the fault.
    let mut force = Vec::new();
    while c.agent.state() != AgentState::Fault && force.len() < 20_000 {
        c.tick();
        force.push((face - c.plant.tip_w().z).max(0.0) * 1.0e6);
    }
    assert_eq!(
        c.agent.fault(),
        FaultReason::Jammed,
        "inside the bore: a jam"
    );
    let n = force.len();
    let jam_ticks = (cfg.bore.jam_s / 1e-3) as usize;
    assert!(
        n >= jam_ticks,
        "declared after {n} ticks, not before {jam_ticks}"
    );
    let programmed = f64::from(c.agent.supervision().task().insertion_force_n);
    // In the stall the push is taken off for `relief_s` every `relief_after_s + relief_s` and
    // ramps back over `relief_s`: each push phase reaches relief_after/relief of the programmed
    // force. The strongest push of the last second (20-tick means) — not the last ticks, which
    // fall in a relief (they read the z bias alone, which the integral no longer learns at rest
    // or from the lag of the accelerations: the accelerations are fed forward).
    let b = cfg.bore;
    let reach = f64::from((b.relief_after_s / b.relief_s).min(1.0));
    let held = force[n - 1000..]
        .windows(20)
        .map(|w| w.iter().sum::<f64>() / 20.0)
        .fold(0.0, f64::max);
    // The push is open loop (no force sensor: the set-point held push/K_z beyond the tip), so
    // the true force carries the agent's model errors: the programmed force, not a doubled one.
    assert!(
        held > 0.8 * reach * programmed && held < 2.0 * programmed,
        "pushed {held} N at {programmed} N programmed ({reach} of it in a relieved stall)"
    );
    // After the impact (the speed it met the stop at decides that) has rung down in 0.25 s,
    // never above the bound: the rebound is damped, it does not bounce back onto the stop.
    let settled = &force[300..];
    let peak = settled.iter().cloned().fold(0.0, f64::max);
    assert!(
        peak < 2.0 * programmed,
        "peak {peak} N after the impact, {programmed} N programmed"
    );
}

/// Issue 12, mechanism 4: a long stall let go at once threw the peg up to 3.5 mm past the
/// programmed depth (the push held the set-point beyond the tip). Here a stop 5 mm inside the
/// bore holds the peg in a stall, then vanishes while the push is near its strongest: the peg
/// must end within 0.5 mm of the programmed depth and never pass it by more, measured on the
/// plant.
#[test]
fn a_jam_released_at_full_push_stops_within_half_a_millimetre_of_the_programmed_depth() {
    let cfg = RccAgentConfig::default();
    let depth = f64::from(cfg.control.task.insertion_depth_m);
    let (mut c, face) = at_a_stop_in_the_bore(cfg);
    let force = |c: &Cell| (face - c.plant.tip_w().z).max(0.0) * 1.0e6;
    // Stall for 0.6 s (well short of the jam verdict; the push is relieved and comes back every
    // 0.25 s), then let go at a tick where it pushes at ≥ 70 % of the stall's strongest push
    // after the impact rang down (0.3 s).
    c.run(300);
    let mut strongest = 0.0f64;
    for _ in 0..300 {
        c.tick();
        strongest = strongest.max(force(&c));
    }
    c.run_until(1_000, |c| force(c) >= 0.7 * strongest)
        .expect("the push came back");
    let released = force(&c);
    assert_ne!(c.agent.state(), AgentState::Fault, "{:?}", c.agent.fault());
    c.plant.face = None;
    let mut deepest = 0.0f64;
    let inserted = c.run_until(20_000, |c| c.agent.state() == AgentState::Inserted);
    for _ in 0..500 {
        deepest = deepest.max(-c.plant.tip_w().z);
        c.tick();
    }
    assert!(
        inserted.is_some(),
        "not inserted after the release: {:?} {:?}",
        c.agent.state(),
        c.agent.fault()
    );
    let end = -c.plant.tip_w().z;
    assert!(
        (end - depth).abs() <= 5e-4 && deepest <= depth + 5e-4,
        "released at {released:.1} N: ended {:.3} mm, deepest {:.3} mm, programmed {:.3} mm",
        end * 1e3,
        deepest * 1e3,
        depth * 1e3
    );
}
