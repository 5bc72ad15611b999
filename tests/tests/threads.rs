//! The process runners (the plant's lockstep loop and the agents' `serve` loop, as `cell run
//! --can` runs them) on three threads over an asynchronous bus (`hal_sim::ThreadBus`) whose
//! agent-to-agent paths hold every frame back, so the plant's sensor frame of tick k always
//! overtakes the peer's frames of tick k−1 — the reordering a multi-core host's vcan can produce
//! now and then, made systematic. Runs in the plain test command: no CAN interface needed.

use hal_sim::{AgentHost, FaultInjection, ThreadBus, ThreadPort};
use hil_tests::{reference, run_in_process};
use pkm_cell::lockstep::{self, RunOptions, RunResult};
use pkm_cell::processes::{self, ExternalAgents, STARTUP_TIMEOUT, serve_on};
use pkm_cell::scenario_bridge as bridge;
use protocol::{MessageId, Node};
use std::thread;
use std::time::Duration;

/// A bus that holds every frame between the two agents back by `hold` (one sender's order kept).
fn peer_paths_held(hold: Duration) -> ThreadBus {
    ThreadBus::with_delay(move |from, to, _| {
        if from != "plant" && to != "plant" {
            hold
        } else {
            Duration::ZERO
        }
    })
}

/// Runs the reference scenario for `ticks` ticks on `bus` (nodes "plant", "rcc", "cpu") with the
/// agents on their own threads; the agents wait for their peer's frames of the previous tick
/// for up to `peer_wait` (`None`: not at all).
fn run_on_threads(ticks: u32, bus: ThreadBus, peer_wait: Option<Duration>) -> RunResult {
    let sc = reference();
    let params = bridge::scenario_params(&sc).expect("params");
    let (rcc_cfg, cpu_cfg) = bridge::agent_configs(&sc, &params);
    let period = sc.run.period_us;
    let mut plant_port = bus.attach("plant");
    // The boards are not Send (their registers are shared with the drives): build each host
    // on its own thread.
    let agent = |node: Node, port: ThreadPort| {
        thread::spawn(move || match node {
            Node::Cpu => serve_on(
                AgentHost::new(node, firmware_cpu::CpuAgent::new(cpu_cfg), port, period),
                "threadbus",
                peer_wait,
            ),
            _ => serve_on(
                AgentHost::new(node, firmware_rcc::RccAgent::new(rcc_cfg), port, period),
                "threadbus",
                peer_wait,
            ),
        })
    };
    let rcc = agent(Node::Rcc, bus.attach("rcc"));
    let cpu = agent(Node::Cpu, bus.attach("cpu"));
    processes::wait_for_agents(&mut plant_port, STARTUP_TIMEOUT, &mut || None)
        .expect("both agents announce themselves");
    let mut plant = bridge::plant(&sc).expect("plant");
    let opts = RunOptions {
        max_ticks: Some(ticks),
        ..RunOptions::default()
    };
    let result = lockstep::run(
        &mut plant,
        &mut plant_port,
        &mut ExternalAgents,
        params,
        ticks,
        &opts,
        &mut |_| {},
    )
    .expect("threaded run");
    eprintln!(
        "threaded: {} ticks, verdict {}, ending {:?}, missed {:?}, late {:?}, silent {:?}, exited {:?}",
        result.ticks_run,
        result.verdict,
        result.ending,
        result.missed,
        result.late,
        result.silent,
        result.exited
    );
    // The agents exit once the plant has been quiet for a while.
    for t in [rcc, cpu] {
        t.join().expect("agent thread").expect("agent ends cleanly");
    }
    result
}

fn in_process(ticks: u32) -> RunResult {
    let opts = RunOptions {
        max_ticks: Some(ticks),
        ..RunOptions::default()
    };
    run_in_process(&reference(), &opts, FaultInjection::NONE)
}

/// Through gross motion, the switch, the approach and the first contacts (chamfer 4.09 s,
/// two-point 5.3 s).
const TICKS: u32 = 6000;

#[test]
fn with_peer_frames_overtaken_the_threaded_run_has_the_in_process_digest() {
    let local = in_process(TICKS);
    // A peer wait far above the cell's PEER_WAIT: a loaded CI machine must not turn a slow
    // thread into a timed-out wait (the mechanism is under test here, not the constant).
    let threaded = run_on_threads(
        TICKS,
        peer_paths_held(Duration::from_micros(300)),
        Some(Duration::from_secs(5)),
    );
    eprintln!(
        "threaded: {} ticks, digest {:016x} (in process {:016x})",
        threaded.ticks_run, threaded.digest, local.digest
    );
    assert_eq!(threaded.ticks_run, local.ticks_run);
    assert_eq!(threaded.missed, [0, 0], "no command missed its deadline");
    assert_eq!(
        threaded.digest, local.digest,
        "same frames, same trajectory as in process"
    );
}

#[test]
fn without_the_peer_wait_overtaken_frames_change_the_run() {
    // What the wait is for: the same bus, agents that do not wait. Each cooperation frame is
    // handed over ticks late (2 ms hold ≫ a plant round trip), so the trajectory differs — or
    // an agent's peer watchdog trips on the stale frames and the run stops early.
    let ticks = 3000;
    let local = in_process(ticks);
    let threaded = run_on_threads(ticks, peer_paths_held(Duration::from_millis(2)), None);
    eprintln!(
        "without the wait: {} ticks, verdict {} (in process: {} ticks, {})",
        threaded.ticks_run, threaded.verdict, local.ticks_run, local.verdict
    );
    assert_ne!(
        threaded.digest, local.digest,
        "late peer frames must show in the trajectory (else the test above proves nothing)"
    );
}

#[test]
fn with_each_agents_tick_closed_before_its_frames_arrive_the_run_is_unchanged() {
    // Worse than the above: every agent frame except the closing Actuator frame is held back on
    // every path, so both the plant and the peer see an agent's tick closed before its status,
    // cooperation and telemetry frames arrive (one sender's frames swapping, as on vcan when a
    // sender moves between CPUs). The closing frame's count makes both wait for them.
    let ticks = 4000;
    let local = in_process(ticks);
    let actuators = [MessageId::ActuatorRcc.raw(), MessageId::ActuatorCpu.raw()];
    let bus = ThreadBus::reordering(move |from, _, f| {
        if from != "plant" && !actuators.contains(&f.id()) {
            Duration::from_micros(300)
        } else {
            Duration::ZERO
        }
    });
    let threaded = run_on_threads(ticks, bus, Some(Duration::from_secs(5)));
    assert_eq!(threaded.ticks_run, local.ticks_run);
    assert_eq!(threaded.missed, [0, 0]);
    assert_eq!(threaded.digest, local.digest);
}
