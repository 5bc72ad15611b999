//! The cell in closed loop over the in-process bus: the reference assembly, determinism, bus
//! load, and the fault cases (a silenced agent, frame loss, bad input).

use hal_sim::FaultInjection;
use hil_tests::{reference, run_in_process};
use pkm_cell::Scenario;
use pkm_cell::lockstep::{RunOptions, RunResult, SilenceTrigger};
use pkm_cell::processes::{self, ExternalAgents};
use pkm_cell::timeline::CellPhase;
use pkm_cell::{CellError, Verdict, scenario_bridge};
use protocol::{AgentState, FaultReason, Message, MessageId, Node};
use std::sync::OnceLock;

/// The reference run, shared by the tests that only read it.
fn reference_run() -> &'static RunResult {
    static RUN: OnceLock<RunResult> = OnceLock::new();
    RUN.get_or_init(|| run_in_process(&reference(), &RunOptions::default(), FaultInjection::NONE))
}

#[test]
fn reference_scenario_assembles_in_process() {
    let r = reference_run();
    eprintln!(
        "reference in process: {}, {} ticks, insertion {:?} s, peak force {:.1} N, bus {:.1} %, digest {:016x}",
        r.verdict,
        r.ticks_run,
        r.insertion_time_s(),
        r.peak_force_n,
        r.bus.mean * 100.0,
        r.digest
    );
    assert!(
        r.verdict.is_inserted(),
        "{} timeline {:?}",
        r.verdict,
        r.timeline.first_entries()
    );
    let end = r.final_sample().unwrap();
    let want = reference().control.insertion_depth_m;
    // The plant's truth, not the agents' word: the peg is in, to the programmed depth (the
    // agents stop within their 0.5 mm tolerance).
    assert!(end.depth_m > want - 1e-3, "depth {} m", end.depth_m);
    assert_eq!(r.missed, [0, 0], "no command may miss its tick in process");
    for p in [
        CellPhase::GrossMotion,
        CellPhase::Switch,
        CellPhase::Inserted,
    ] {
        assert!(
            r.timeline.first_tick(p).is_some(),
            "phase {p:?} never entered"
        );
    }
}

#[test]
fn same_scenario_same_seed_same_digest() {
    let a = reference_run();
    let b = run_in_process(&reference(), &RunOptions::default(), FaultInjection::NONE);
    assert_eq!(a.digest, b.digest);
    assert_eq!(a.ticks_run, b.ticks_run);
    assert_eq!(a.recorder.frames.len(), b.recorder.frames.len());
}

#[test]
fn bus_load_of_the_reference_run_is_at_most_half_the_bus() {
    let r = reference_run();
    assert!(r.bus.mean <= 0.5, "bus load {:.1} %", r.bus.mean * 100.0);
    // Independent check of the count: 4 control-loop frames per tick at least.
    assert!(r.bus.frames_per_tick >= 4.0);
    // Every tick fits its period, even the busiest.
    assert!(
        r.bus.peak_tick < 1.0,
        "busiest tick {:.1} %",
        r.bus.peak_tick * 100.0
    );
    // The periodic frames are staggered: past start-up (tick 0: parameters, commands and
    // every status), no tick carries more than the six control/cooperation frames plus one
    // periodic frame, plus a state-change status or two at phase transitions.
    let mut per_tick = std::collections::BTreeMap::<u32, usize>::new();
    for f in r.recorder.canonical_frames() {
        *per_tick.entry(f.tick).or_default() += 1;
    }
    let crowded: Vec<(u32, usize)> = per_tick
        .into_iter()
        .filter(|&(t, n)| t > 0 && n > 7)
        .collect();
    assert!(
        crowded.len() <= 5 && crowded.iter().all(|&(_, n)| n <= 9),
        "ticks with more than 7 frames: {crowded:?}"
    );
}

/// First tick at which `node`'s status frames report `Fault`, with the reason.
fn first_fault(r: &RunResult, node: Node) -> Option<(u32, FaultReason)> {
    r.recorder
        .canonical_frames()
        .iter()
        .filter_map(|f| match Message::decode(&f.frame) {
            Ok(Message::Status(n, s)) if n == node && s.state == AgentState::Fault => {
                Some((s.header.tick, s.fault))
            }
            _ => None,
        })
        .next()
}

#[test]
fn agent_silenced_mid_insertion_the_other_safe_stops_within_two_ticks_of_its_watchdog() {
    let sc = reference();
    // The watchdog in ticks of the run's period.
    let watchdog = sc.control.watchdog_ms * 1000 / sc.run.period_us;
    // Mid-insertion: the first contact of the reference run, plus 20 ticks.
    let base = reference_run();
    let contact = [
        CellPhase::ChamferCrossing,
        CellPhase::OnePoint,
        CellPhase::TwoPoint,
    ]
    .iter()
    .filter_map(|p| base.timeline.first_tick(*p))
    .min()
    .or_else(|| base.timeline.first_tick(CellPhase::Approach))
    .expect("the reference run reaches fine motion");
    let at = contact + 20;
    for (silenced, other) in [(Node::Rcc, Node::Cpu), (Node::Cpu, Node::Rcc)] {
        let opts = RunOptions {
            silence: Some((silenced, SilenceTrigger::AtTick(at))),
            ..RunOptions::default()
        };
        let r = run_in_process(&sc, &opts, FaultInjection::NONE);
        let s = r.silenced_at.expect("silenced");
        assert_eq!(s, at);
        assert_eq!(r.verdict, Verdict::AgentSilent { node: silenced });
        // The plant names the silent agent once its commands have been missing `watchdog` ticks.
        assert_eq!(r.silent, Some((silenced, s + watchdog - 1)));
        let (t, reason) = first_fault(&r, other).expect("the other agent faulted");
        assert_eq!(reason, FaultReason::PeerSilent);
        // Its last peer frame is from tick s - 1; silence beyond `watchdog` ticks is detected at
        // s - 1 + watchdog + 1 at the earliest; the safe stop follows within 2 ticks.
        let limit = s + watchdog;
        assert!(
            t >= limit - 1,
            "faulted at {t}, before the watchdog limit {limit}"
        );
        assert!(
            t <= limit + 2,
            "faulted at {t}, more than 2 ticks after the limit {limit}"
        );
        // Safe stop on a silent peer: it still controls itself, so it holds (the translator
        // after backing off) with its drives energised from then on — it drops nothing.
        let tail = &r.recorder.ticks[(t as usize + 2).min(r.recorder.ticks.len() - 1)..];
        for rec in tail {
            let enabled = match other {
                Node::Rcc => rec.cmd.rcc_enable,
                _ => rec.cmd.cpu_enable,
            };
            assert!(
                enabled,
                "{other:?} drives disabled at tick {} in a holding safe stop",
                rec.tick
            );
        }
    }
}

#[test]
fn five_percent_frame_loss_completes_or_stops_safely_and_never_diverges() {
    let sc = reference();
    let r = run_in_process(
        &sc,
        &RunOptions::default(),
        FaultInjection {
            seed: sc.run.seed ^ 0x5EED,
            loss: 0.05,
            ..FaultInjection::NONE
        },
    );
    assert!(
        r.missed[0] + r.missed[1] > 0,
        "loss must have hit some commands"
    );
    for t in &r.recorder.ticks {
        assert!(
            t.plant.is_finite(),
            "non-finite plant state at tick {}",
            t.tick
        );
        // A drive cannot exceed its peak thrust (≈ 2160 N); beyond it the cell would be blowing up.
        for f in t.plant.rcc_forces.iter().chain(&t.plant.cpu_forces) {
            assert!(f.abs() < 2500.0, "actuator force {f} N at tick {}", t.tick);
        }
    }
    match r.verdict {
        Verdict::Inserted { .. } => {}
        Verdict::Timeout => panic!(
            "neither completed nor stopped: {:?}",
            r.timeline.first_entries()
        ),
        _ => {
            // Stopped: both drives de-energised at the end.
            let last = r.recorder.ticks.last().unwrap();
            let faulted = [r.recorder.rcc.state, r.recorder.cpu.state].contains(&AgentState::Fault);
            assert!(faulted || r.silent.is_some(), "{:?}", r.verdict);
            assert!(
                !(last.cmd.rcc_enable && last.cmd.cpu_enable),
                "still driving after a stop"
            );
        }
    }
}

#[test]
fn bad_scenario_error_names_the_key() {
    let text = Scenario::reference().to_toml_string();
    let bad = text.replacen("[control]", "[control]\nswitch_distanse_m = 0.01", 1);
    let e = Scenario::from_toml_str(&bad).unwrap_err().to_string();
    assert!(e.contains("switch_distanse_m"), "{e}");
    // A value the bus cannot carry is named too.
    let mut sc = Scenario::reference();
    sc.control.watchdog_ms = 300;
    let e = scenario_bridge::scenario_params(&sc)
        .unwrap_err()
        .to_string();
    assert!(e.contains("control.watchdog_ms"), "{e}");
}

#[test]
fn missing_can_interface_is_a_clear_error() {
    let sc = Scenario::reference();
    let err = processes::run_plant(
        &sc,
        "nosuchvcan9",
        &mut ExternalAgents,
        &mut |_: &mut ExternalAgents, _| Ok(()),
        &RunOptions::default(),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(matches!(err, CellError::Transport(_)), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("nosuchvcan9"), "{msg}");
    assert!(
        msg.contains("sudo ip link add dev vcan0 type vcan"),
        "{msg}"
    );
}

#[test]
fn the_bus_log_carries_every_control_frame_of_every_tick() {
    let r = reference_run();
    let frames = r.recorder.canonical_frames();
    for id in [
        MessageId::SensorRcc,
        MessageId::SensorCpu,
        MessageId::ActuatorRcc,
        MessageId::ActuatorCpu,
    ] {
        let n = frames.iter().filter(|f| f.frame.id() == id.raw()).count();
        assert_eq!(n as u32, r.ticks_run, "{id:?}");
    }
}

/// Issue 11: a corrupted frame is dropped by the end-to-end check and counted, never taken and
/// never faulted on — the reference still inserts with 1e-3 and 1e-2 of its frames corrupted.
#[test]
fn corrupted_frames_are_dropped_and_the_reference_still_inserts() {
    let sc = reference();
    for corruption in [1.0e-3, 1.0e-2] {
        let r = run_in_process(
            &sc,
            &RunOptions::default(),
            FaultInjection {
                seed: sc.run.seed ^ 0xC0,
                corruption,
                ..FaultInjection::NONE
            },
        );
        assert!(
            r.verdict.is_inserted(),
            "{} at corruption {corruption}",
            r.verdict
        );
        assert!(
            r.recorder.undecodable > 0,
            "corruption {corruption} must have hit frames the plant received"
        );
    }
}
