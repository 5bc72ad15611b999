//! Start-up and degraded communications on the in-process bus: lost and late frames the loops
//! must absorb, without loosening any safety limit.

use hal_sim::FaultInjection;
use hil_tests::{reference, run_in_process};
use pkm_cell::lockstep::RunOptions;
use pkm_cell::{Scenario, Verdict};
use protocol::FaultReason;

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
