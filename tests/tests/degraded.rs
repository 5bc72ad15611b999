//! Start-up and degraded communications on the in-process bus: lost and late frames the loops
//! must absorb, without loosening any safety limit.

use hal_sim::FaultInjection;
use hil_tests::{reference, run_in_process};
use pkm_cell::lockstep::{RunOptions, SilenceTrigger};
use pkm_cell::{Scenario, Verdict};
use protocol::{AgentState, FaultReason, Message, Node};

fn run(sc: &Scenario, faults: FaultInjection) -> Verdict {
    run_in_process(sc, &RunOptions::default(), faults).verdict
}

fn with_seed(seed: u64) -> Scenario {
    let mut sc = reference();
    sc.run.seed = seed;
    sc
}

/// Issue 11: `--loss 0.2` faulted at t = 0 with `StrokeLimit` in 4 of 10 seeds (the first sensor
/// frame lost: the encoder registers' reset value measured as a pose below the stroke).
#[test]
fn twenty_percent_frame_loss_inserts_for_seeds_1_to_10() {
    for seed in 1..=10 {
        let sc = with_seed(seed);
        let v = run(
            &sc,
            FaultInjection {
                seed: sc.run.seed,
                loss: 0.2,
                ..FaultInjection::NONE
            },
        );
        assert!(v.is_inserted(), "seed {seed}: {v}");
    }
}

/// Issue 11: one round of latency made every run fault with `StrokeLimit` at t = 0 (the first
/// sensor frame late).
#[test]
fn a_late_first_sensor_frame_is_no_stroke_limit() {
    let sc = reference();
    let v = run(
        &sc,
        FaultInjection {
            seed: sc.run.seed,
            max_latency_rounds: 1,
            ..FaultInjection::NONE
        },
    );
    assert!(
        !matches!(
            v,
            Verdict::Fault {
                reason: FaultReason::StrokeLimit,
                ..
            }
        ),
        "{v}"
    );
    assert!(v.is_inserted(), "{v}");
}

/// Issue 11: latency of one round killed every run at t = 0; the reference inserts with 0–1 to
/// 0–5 rounds of latency on every frame (late sensor frames latched and measured over the time
/// between readings, the newest peer frame taken, late commands applied by the drives).
#[test]
fn latency_of_1_to_5_rounds_inserts() {
    let sc = reference();
    for rounds in 1..=5 {
        let v = run(
            &sc,
            FaultInjection {
                seed: sc.run.seed,
                max_latency_rounds: rounds,
                ..FaultInjection::NONE
            },
        );
        assert!(v.is_inserted(), "latency 0–{rounds} rounds: {v}");
    }
}

/// Past what the loops absorb (0–8 rounds: frames up to four ticks late and out of order) the
/// run ends in a safe stop with its reason, never in a claim the plant contradicts.
#[test]
fn latency_beyond_what_the_loops_absorb_is_a_safe_stop_with_the_reason() {
    let sc = reference();
    let v = run(
        &sc,
        FaultInjection {
            seed: sc.run.seed,
            max_latency_rounds: 8,
            ..FaultInjection::NONE
        },
    );
    match v {
        Verdict::Fault { reason, .. } => assert_ne!(reason, FaultReason::None, "{v}"),
        Verdict::Inserted { .. } | Verdict::AgentSilent { .. } => {}
        _ => panic!("{v}"),
    }
}

/// Issue 11: the watchdogs were tick counts, so at `period_us` = 100 or 200 they meant 2 or
/// 4 ms. Given in ms: at each period the plant names a silenced agent after 20 ms of missing
/// commands, and the peer safe-stops (`PeerSilent`) 20 ms after its last frame.
#[test]
fn the_watchdogs_are_20_ms_at_periods_100_200_and_1000_us() {
    for period_us in [100u32, 200, 1000] {
        let mut sc = reference();
        sc.run.period_us = period_us;
        sc.run.max_ticks = None;
        sc.run.duration_s = Some(1.0);
        let ticks_20ms = sc.control.watchdog_ms * 1000 / period_us;
        let at = 500_000 / period_us; // 0.5 s: gross motion
        let opts = RunOptions {
            silence: Some((Node::Rcc, SilenceTrigger::AtTick(at))),
            max_ticks: Some(1_000_000 / period_us),
            ..RunOptions::default()
        };
        let r = run_in_process(&sc, &opts, FaultInjection::NONE);
        assert_eq!(
            r.verdict,
            Verdict::AgentSilent { node: Node::Rcc },
            "period {period_us}"
        );
        assert_eq!(
            r.silent,
            Some((Node::Rcc, at + ticks_20ms - 1)),
            "period {period_us}"
        );
        let (t, reason) = r
            .recorder
            .canonical_frames()
            .iter()
            .find_map(|f| match Message::decode(&f.frame) {
                Ok(Message::Status(Node::Cpu, s)) if s.state == AgentState::Fault => {
                    Some((s.header.tick, s.fault))
                }
                _ => None,
            })
            .expect("the wrist safe-stopped");
        assert_eq!(reason, FaultReason::PeerSilent, "period {period_us}");
        // Its last peer frame is from tick at − 1: more than 20 ms later, at + ticks_20ms.
        assert!(
            (at + ticks_20ms..=at + ticks_20ms + 2).contains(&t),
            "period {period_us}: PeerSilent at {t}, silenced at {at}"
        );
    }
}
