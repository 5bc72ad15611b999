//! Shared helpers for the HIL tests.

use hal_sim::FaultInjection;
use pkm_cell::Scenario;
use pkm_cell::inprocess;
use pkm_cell::lockstep::{RunOptions, RunResult};

/// The CAN interface the vcan tests use (`HIL_CAN_IFACE`, default `vcan0`).
pub fn vcan_iface() -> String {
    std::env::var("HIL_CAN_IFACE").unwrap_or_else(|_| "vcan0".to_owned())
}

/// Whether the tests run in CI (env `CI` set and not "false"/"0").
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// Whether CI has deferred the vcan tests to its VM step (env `HIL_VCAN_IN_VM` set): `.ci/run`
/// sets it for the plain test command on the host, whose kernel has no SocketCAN, and then runs
/// the same tests with CI set in the VM, where they must pass.
pub fn deferred_to_vm() -> bool {
    std::env::var("HIL_VCAN_IN_VM").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// The vcan interface to test on, or `None` to skip. Skips (loudly) only when the interface
/// does not exist and CI is not set (or CI deferred them to its VM step); otherwise in CI a
/// missing interface fails the test.
pub fn vcan_or_skip(test: &str) -> Option<String> {
    let iface = vcan_iface();
    match hal_sim::SocketCanPort::open(&iface) {
        Ok(_) => Some(iface),
        Err(e) if hal_sim::is_unavailable(&e) && !in_ci() => {
            eprintln!(
                "SKIPPED {test}: no usable CAN interface `{iface}` ({e}). CI is not set, so this \
                 vcan test is skipped; scripts/vcan-hil.sh runs it in a VM."
            );
            None
        }
        Err(e) if hal_sim::is_unavailable(&e) && deferred_to_vm() => {
            eprintln!(
                "DEFERRED {test}: no CAN interface `{iface}` on this kernel ({e}); \
                 HIL_VCAN_IN_VM is set, so CI runs this test in the VM step (scripts/vcan-hil.sh), \
                 where a missing interface fails it."
            );
            None
        }
        Err(e) => panic!("{test}: CI is set but the vcan interface is not usable: {e}"),
    }
}

/// Tick budget of the HIL tests' runs (the hole-not-found search ends at ≈ 19 s): the scenario's, capped so a run over vcan in
/// a VM (≈ real time under TCG) stays bounded.
pub const TEST_MAX_TICKS: u32 = 20_000;

/// The reference scenario with the test tick budget.
pub fn reference() -> Scenario {
    Scenario::reference()
}

/// Runs the reference scenario in process.
pub fn run_in_process(sc: &Scenario, opts: &RunOptions, faults: FaultInjection) -> RunResult {
    let opts = RunOptions {
        max_ticks: Some(opts.max_ticks.unwrap_or(TEST_MAX_TICKS)),
        ..opts.clone()
    };
    inprocess::run(sc, &opts, faults, &mut |_| {}).expect("in-process run")
}
