//! HIL over a real SocketCAN interface (vcan0): the plant in this process, each agent in its own
//! process (this test binary, re-entered through `agent_process_entry`). Skipped (loudly) when
//! no vcan exists and CI is not set; with CI set they must run and fail if they cannot.
//! `scripts/vcan-hil.sh` runs them in a VM whose kernel has vcan.

use agent_core::board::CanTransport;
use hal_sim::{BusPort, FaultInjection, SocketCanPort};
use hil_tests::{TEST_MAX_TICKS, reference, run_in_process, vcan_or_skip};
use pkm_cell::Verdict;
use pkm_cell::lockstep::{RunOptions, RunResult};
use pkm_cell::processes::{self, RemoteAgents};
use pkm_cell::timeline::CellPhase;
use pkm_cell::verdict::node_name;
use protocol::{AgentState, FaultReason, Frame, Node};
use std::process::Command;
use std::sync::Mutex;
use std::time::Duration;

/// The tests share one bus: one at a time.
static BUS: Mutex<()> = Mutex::new(());

/// Set in an agent process: `rcc:IFACE` or `cpu:IFACE`.
const AGENT_ENV: &str = "HIL_AGENT_PROCESS";

/// Not a test: the body of an agent process when this binary is re-entered with `AGENT_ENV`.
#[test]
fn agent_process_entry() {
    let Ok(spec) = std::env::var(AGENT_ENV) else {
        return;
    };
    let (machine, iface) = spec.split_once(':').expect("machine:iface");
    let node = if machine == "cpu" {
        Node::Cpu
    } else {
        Node::Rcc
    };
    let code = match processes::agent_main(node, iface, &reference()) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("agent {machine}: {e}");
            1
        }
    };
    std::process::exit(code);
}

fn spawn_agents(iface: &str) -> RemoteAgents {
    let exe = std::env::current_exe().expect("own executable");
    RemoteAgents::spawn_with(&|node| {
        let mut c = Command::new(&exe);
        c.args([
            "--exact",
            "agent_process_entry",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(AGENT_ENV, format!("{}:{iface}", node_name(node)));
        c
    })
    .expect("spawn agent processes")
}

fn run_over_vcan(iface: &str, agents: &mut RemoteAgents, opts: &RunOptions) -> RunResult {
    processes::run_plant(
        &reference(),
        iface,
        agents,
        &mut |a: &mut RemoteAgents, port| a.wait_ready(port),
        opts,
        &mut |_| {},
    )
    .expect("run over vcan")
}

#[test]
fn socketcan_ports_exchange_fd_frames_in_order() {
    let Some(iface) = vcan_or_skip("socketcan_ports_exchange_fd_frames_in_order") else {
        return;
    };
    let _bus = BUS.lock().unwrap_or_else(|e| e.into_inner());
    let mut a = SocketCanPort::open(&iface).unwrap();
    let mut b = SocketCanPort::open(&iface).unwrap();
    let mut c = SocketCanPort::open(&iface).unwrap();
    let sent: Vec<Frame> = [0u16, 1, 8, 12, 32, 48, 64]
        .iter()
        .enumerate()
        .map(|(i, &len)| {
            let data: Vec<u8> = (0..len).map(|j| (i as u8) ^ (j as u8)).collect();
            Frame::new(0x100 + i as u16, &data).unwrap()
        })
        .collect();
    for f in &sent {
        a.transmit(f).unwrap();
    }
    for rx in [&mut b, &mut c] {
        let got: Vec<Frame> = (0..sent.len())
            .map(|_| {
                rx.receive_timeout(Duration::from_secs(2))
                    .unwrap()
                    .expect("frame")
            })
            .collect();
        assert_eq!(got, sent, "every other socket gets every frame, in order");
    }
    // The sender does not receive its own frames.
    assert!(
        a.receive_timeout(Duration::from_millis(50))
            .unwrap()
            .is_none()
    );
    assert_eq!(a.stats().tx_dropped, 0);
}

#[test]
fn reference_scenario_over_vcan_has_the_in_process_outcome_and_digest() {
    let Some(iface) =
        vcan_or_skip("reference_scenario_over_vcan_has_the_in_process_outcome_and_digest")
    else {
        return;
    };
    let _bus = BUS.lock().unwrap_or_else(|e| e.into_inner());
    let opts = RunOptions {
        max_ticks: Some(TEST_MAX_TICKS),
        ..RunOptions::default()
    };
    let local = run_in_process(&reference(), &opts, FaultInjection::NONE);
    let t0 = std::time::Instant::now();
    let mut agents = spawn_agents(&iface);
    let remote = run_over_vcan(&iface, &mut agents, &opts);
    drop(agents);
    let secs = t0.elapsed().as_secs_f64();
    eprintln!(
        "over {iface}: {} ticks in {secs:.1} s ({:.0} ticks/s), verdict {}, digest {:016x}",
        remote.ticks_run,
        f64::from(remote.ticks_run) / secs,
        remote.verdict,
        remote.digest
    );
    assert_eq!(
        remote.missed,
        [0, 0],
        "no command may miss its deadline on vcan"
    );
    assert_eq!(remote.verdict, local.verdict);
    assert_eq!(remote.ticks_run, local.ticks_run);
    assert_eq!(
        remote.digest, local.digest,
        "same trajectory and frames as in process"
    );
}

#[test]
fn an_agent_process_that_dies_is_named_and_the_other_goes_to_safe_stop() {
    let Some(iface) =
        vcan_or_skip("an_agent_process_that_dies_is_named_and_the_other_goes_to_safe_stop")
    else {
        return;
    };
    let _bus = BUS.lock().unwrap_or_else(|e| e.into_inner());
    // Kill the translator's process during gross motion, half a second after the start.
    let probe = run_in_process(
        &reference(),
        &RunOptions {
            max_ticks: Some(800),
            ..RunOptions::default()
        },
        FaultInjection::NONE,
    );
    let start = probe
        .timeline
        .first_tick(CellPhase::GrossMotion)
        .expect("started");
    let kill_at = start + 500;
    let mut agents = spawn_agents(&iface).kill_at(Node::Rcc, kill_at);
    let r = run_over_vcan(
        &iface,
        &mut agents,
        &RunOptions {
            max_ticks: Some(kill_at + 400),
            ..RunOptions::default()
        },
    );
    drop(agents);
    assert_eq!(r.verdict, Verdict::AgentSilent { node: Node::Rcc });
    let (node, _) = r.exited.clone().expect("the plant saw the process exit");
    assert_eq!(node, Node::Rcc);
    assert_eq!(r.silent.map(|s| s.0), Some(Node::Rcc));
    assert_eq!(r.recorder.cpu.state, AgentState::Fault);
    assert_eq!(r.recorder.cpu.fault, FaultReason::PeerSilent);
    // A silent peer is a fault the wrist still controls: it holds its pose with its drives
    // energised (`SafeStop::holds_on`), as in process (tests/tests/cell.rs). The wrist waits for
    // its sensor frame longer than the plant waits for the dead translator's command, so no tick
    // of it runs unmeasured (which would command its drives off for that tick).
    let last = r.recorder.ticks.last().unwrap();
    assert!(
        last.cmd.cpu_enable,
        "the wrist holds its pose in the safe stop (drives energised)"
    );
}
