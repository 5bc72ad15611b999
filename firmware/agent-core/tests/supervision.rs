//! The shared per-tick supervision: force → duty with the force limit, parameters, stamping,
//! status counters.

use agent_core::config::{ActivationParams, DriveConfig, SupervisionConfig};
use agent_core::hil_sensor::SensorLatch;
use agent_core::inbox::Inbox;
use agent_core::supervision::{Supervision, TaskParams};
use agent_core::{CanState, TickInput, TickOutput};
use nalgebra::Vector3;
use protocol::{
    ActivationKind, AgentState, Command, FaultReason, Frame, Header, Message, Node, ScenarioParams,
    SensorReadings, SupervisorCommand,
};

fn task() -> TaskParams {
    TaskParams {
        activation: ActivationParams::default(),
        insertion_force_n: 10.0,
        insertion_depth_m: 0.02,
    }
}

fn supervision() -> Supervision {
    let drive = DriveConfig {
        peak_force_n: 2000.0,
        force_limit_n: 1000.0,
        force_saturation_ms: 3,
    };
    Supervision::new(Node::Rcc, SupervisionConfig::default(), drive, task(), true)
}

fn sensor(tick: u32) -> Frame {
    Message::Sensor(
        Node::Rcc,
        SensorReadings {
            header: Header {
                tick,
                alive: tick as u8,
            },
            counts: [0; 3],
            drive_fault: false,
        },
    )
    .encode()
    .unwrap()
}

fn cmd(c: Command) -> Frame {
    Message::SupervisorCommand(SupervisorCommand {
        header: Header::default(),
        command: c,
    })
    .encode()
    .unwrap()
}

/// The input a HIL board makes of `rx` (its sensor frames are the samples).
fn input<'a>(latch: &'a mut SensorLatch, now_us: u64, rx: &'a [Frame]) -> TickInput<'a> {
    latch.take(rx);
    TickInput {
        now_us,
        counts: [0; 3],
        samples: latch.samples(),
        drive_fault: latch.drive_fault(),
        can: CanState::ErrorActive,
        rx,
    }
}

fn begin(s: &mut Supervision, k: u32, rx: &[Frame]) {
    let mut latch = SensorLatch::new(Node::Rcc);
    let input = input(&mut latch, u64::from(k) * 1000, rx);
    let inbox = Inbox::parse(Node::Rcc, rx);
    s.begin(&input, &inbox, Some(Header { tick: k, alive: 0 }));
}

#[test]
fn duties_scale_clamp_and_trip_on_sustained_saturation() {
    let mut s = supervision();
    let (d, sat) = s.duties(&Vector3::new(500.0, -200.0, 0.0));
    assert_eq!(d, [0.25, -0.1, 0.0]);
    assert_eq!(sat, [0; 3]);
    for n in 1..=3 {
        let (d, sat) = s.duties(&Vector3::new(5000.0, -5000.0, 10.0));
        assert_eq!(d, [0.5, -0.5, 0.005]);
        assert_eq!(sat, [1, -1, 0]);
        let tripped = s.state() == AgentState::Fault;
        assert_eq!(tripped, n == 3, "tick {n}");
    }
    assert_eq!(s.fault(), FaultReason::ForceLimit);
}

#[test]
fn saturation_counter_restarts_when_a_tick_is_unclamped() {
    let mut s = supervision();
    for _ in 0..10 {
        s.duties(&Vector3::new(5000.0, 0.0, 0.0));
        s.duties(&Vector3::new(5000.0, 0.0, 0.0));
        s.duties(&Vector3::new(5.0, 0.0, 0.0));
    }
    assert_ne!(s.state(), AgentState::Fault);
}

#[test]
fn non_finite_force_gives_zero_duty_and_a_fault() {
    let mut s = supervision();
    let (d, _) = s.duties(&Vector3::new(1.0, f32::NAN, 1.0));
    assert_eq!(d, [0.0; 3]);
    assert_eq!(s.fault(), FaultReason::NonFinite);
}

#[test]
fn invalid_drive_config_is_bad_parameter() {
    let drive = DriveConfig {
        peak_force_n: 100.0,
        force_limit_n: 200.0,
        force_saturation_ms: 1,
    };
    let s = Supervision::new(Node::Rcc, SupervisionConfig::default(), drive, task(), true);
    assert_eq!(s.fault(), FaultReason::BadParameter);
    assert!(s.config_fault());
}

#[test]
fn parameters_are_refused_under_way() {
    let mut s = supervision();
    begin(&mut s, 0, &[sensor(0)]);
    begin(&mut s, 1, &[sensor(1), cmd(Command::Arm)]);
    begin(&mut s, 2, &[sensor(2), cmd(Command::Start)]);
    assert_eq!(s.state(), AgentState::GrossMotion);
    let p = ScenarioParams {
        header: Header::default(),
        switch_distance_m: 0.02,
        blend_width_m: 0.0,
        insertion_force_n: 5.0,
        insertion_depth_m: 0.01,
        activation: ActivationKind::Step,
        watchdog_ms: 20,
    };
    let rejected = s.rejected();
    begin(
        &mut s,
        3,
        &[sensor(3), Message::ScenarioParams(p).encode().unwrap()],
    );
    assert_eq!(s.rejected(), rejected + 1);
    assert_eq!(*s.task(), task());
    assert_eq!(s.state(), AgentState::GrossMotion);
}

#[test]
fn outgoing_tick_follows_the_plant_and_counters_reach_the_status() {
    let mut s = supervision();
    begin(&mut s, 0, &[sensor(7)]);
    assert_eq!(s.tick(), 7);
    // No sensor frame: the clock's own estimate.
    begin(&mut s, 9, &[]);
    assert_eq!(s.tick(), 9);
    // A gap (8..10 lost), then a repeat, then garbage.
    begin(&mut s, 11, &[sensor(11)]);
    begin(&mut s, 12, &[sensor(11), Frame::new(0x7FF, &[1]).unwrap()]);
    let st = s.status(Header::default());
    // Sensor 7 → 11: 3 missed; the peer's headers (tick = k: 0, 9, 11, 12): 8 + 1 missed,
    // and its alive counter (always 0 here) out of sequence on each of its 3 fresh frames.
    assert_eq!(st.missed_frames, 3 + 9 + 3);
    assert_eq!(st.stale_frames, 1);
    assert_eq!(st.rejected_frames, 1);
    let mut tx: heapless::Vec<Frame, 8> = TickOutput::disabled().tx;
    s.finish(
        &mut tx,
        &Vector3::new(f32::NAN, 0.0, 0.0),
        &Vector3::zeros(),
        2.0,
    );
    // Telemetry never carries a NaN or an activation outside [0, 1]; it always encodes.
    assert!(tx.iter().all(|f| Message::decode(f).is_ok()));
    assert_eq!(s.tx_dropped(), 0);
}

/// Runs a supervision at `period_us`: armed and started on fresh sensor frames, then the plant
/// silent from tick `silent_from`. Returns the tick it faulted (`PlantSilent`), if it did in
/// `ticks`.
fn plant_silence_at_period(period_us: u32, silent_from: u32, ticks: u32) -> Option<u32> {
    let cfg = SupervisionConfig {
        period_us,
        ..SupervisionConfig::default()
    };
    let mut s = Supervision::new(Node::Rcc, cfg, DriveConfig::default(), task(), true);
    let mut latch = SensorLatch::new(Node::Rcc);
    for k in 0..ticks {
        let mut rx = Vec::new();
        if k < silent_from {
            rx.push(sensor(k));
        }
        match k {
            1 => rx.push(cmd(Command::Arm)),
            2 => rx.push(cmd(Command::Start)),
            _ => {}
        }
        let input = input(&mut latch, u64::from(k) * u64::from(period_us), &rx);
        let inbox = Inbox::parse(Node::Rcc, &rx);
        s.begin(&input, &inbox, Some(Header { tick: k, alive: 0 }));
        if s.state() == AgentState::Fault {
            assert_eq!(s.fault(), FaultReason::PlantSilent, "period {period_us}");
            return Some(k);
        }
    }
    None
}

/// Issue 11: the watchdog was a tick count, so at `period_us` = 100 or 200 it tripped after
/// 2 or 4 ms of silence instead of 20 ms; it is given in ms and converted with the period.
#[test]
fn the_watchdog_is_20_ms_at_any_period() {
    for period_us in [100u32, 200, 1000] {
        let ticks_20ms = 20_000 / period_us;
        let cfg = SupervisionConfig {
            period_us,
            ..SupervisionConfig::default()
        };
        assert_eq!(cfg.watchdog_ticks(), ticks_20ms);
        let silent_from = 10;
        let at = plant_silence_at_period(period_us, silent_from, silent_from + 2 * ticks_20ms);
        // The last fresh frame is tick silent_from − 1; silence beyond 20 ms trips.
        assert_eq!(at, Some(silent_from + ticks_20ms), "period {period_us}");
    }
}

/// The force-saturation limit is a time too: 3 ms is 30 ticks at 100 µs.
#[test]
fn force_saturation_is_a_time_at_any_period() {
    for (period_us, ticks) in [(100u32, 30u32), (1000, 3)] {
        let cfg = SupervisionConfig {
            period_us,
            ..SupervisionConfig::default()
        };
        let drive = DriveConfig {
            peak_force_n: 2000.0,
            force_limit_n: 1000.0,
            force_saturation_ms: 3,
        };
        let mut s = Supervision::new(Node::Rcc, cfg, drive, task(), true);
        for n in 1..=ticks {
            s.duties(&Vector3::new(5000.0, 0.0, 0.0));
            assert_eq!(
                s.state() == AgentState::Fault,
                n == ticks,
                "{period_us}: {n}"
            );
        }
    }
}

#[test]
fn a_watchdog_shorter_than_a_period_is_bad_parameter() {
    let cfg = SupervisionConfig {
        period_us: 5000,
        watchdog_ms: 4,
        ..SupervisionConfig::default()
    };
    assert!(!cfg.is_valid());
}
