//! Plant and agents as separate processes on a SocketCAN interface.
//!
//! `cell run --can IFACE` spawns `cell agent rcc` and `cell agent cpu` from the same executable
//! and plays the plant itself. Every wait has a timeout: the plant waits for the agents'
//! presence (bounded), for each tick's commands (deadline), and kills and reaps its children on
//! every exit path (a guard's `Drop`). An agent whose plant goes quiet free-runs on its own clock
//! (its watchdog puts it in safe stop) and exits after [`AGENT_EXIT_AFTER`], so nothing is left
//! behind even if the parent is killed.

use crate::error::CellError;
use crate::lockstep::{self, AgentSide, Event, RunOptions, RunResult};
use crate::scenario::Scenario;
use crate::scenario_bridge as bridge;
use crate::verdict::node_name;
use agent_core::io::Agent;
use hal_sim::host::ANNOUNCE_TICK;
use hal_sim::{AgentHost, BusPort, SocketCanPort};
use protocol::{Message, Node};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long the plant waits for both agents to announce themselves.
pub const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);
/// Per-tick deadline for the agents' commands over a real bus (generous: a VM under TCG takes
/// ~0.3 ms per round trip, and a debug build is slower still).
pub const TICK_DEADLINE: Duration = Duration::from_millis(500);
/// An agent waits this long for its sensor frame before it ticks on its own clock: longer than
/// the plant's deadline, so a plant that waited out a late peer still publishes first (with the
/// two equal, the waiting agent ran ahead of the plant and missed its next tick).
pub const AGENT_SENSOR_WAIT: Duration = Duration::from_millis(2 * 500);
/// How long an agent process waits for its peer's frames of the previous tick before it runs a
/// tick without them (a peer that stays away is then not waited for again).
pub const PEER_WAIT: Duration = Duration::from_millis(100);
/// An agent exits once the plant has been silent this long.
pub const AGENT_EXIT_AFTER: Duration = Duration::from_secs(2);

/// The two agent processes, killed and reaped when dropped.
pub struct RemoteAgents {
    children: Vec<(Node, Child)>,
    kill_at: Option<(Node, u32)>,
    deadline: Duration,
}

impl RemoteAgents {
    /// Spawns `exe agent rcc|cpu --can IFACE [--scenario PATH]`.
    pub fn spawn(exe: &Path, iface: &str, scenario: Option<&Path>) -> Result<Self, CellError> {
        Self::spawn_with(&|node| {
            let mut cmd = Command::new(exe);
            cmd.arg("agent")
                .arg(node_name(node))
                .arg("--can")
                .arg(iface);
            if let Some(s) = scenario {
                cmd.arg("--scenario").arg(s);
            }
            cmd
        })
    }

    /// Spawns one process per agent from `make(node)` (the tests re-enter their own binary).
    pub fn spawn_with(make: &dyn Fn(Node) -> Command) -> Result<Self, CellError> {
        let mut me = Self {
            children: Vec::new(),
            kill_at: None,
            deadline: TICK_DEADLINE,
        };
        for node in Node::MACHINES {
            let mut cmd = make(node);
            cmd.stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::inherit());
            let child = cmd.spawn().map_err(|e| {
                CellError::Process(format!("cannot start agent {}: {e}", node_name(node)))
            })?;
            // Pushed at once so the guard reaps it even if the second spawn fails.
            me.children.push((node, child));
        }
        Ok(me)
    }

    /// Kills `node`'s process at `tick` (fault injection: an agent that dies).
    pub fn kill_at(mut self, node: Node, tick: u32) -> Self {
        self.kill_at = Some((node, tick));
        self
    }

    fn kill(&mut self, node: Node) -> bool {
        let mut found = false;
        for (n, c) in self.children.iter_mut().filter(|(n, _)| *n == node) {
            let _ = c.kill();
            let _ = c.wait();
            found = *n == node;
        }
        found
    }

    /// Waits until both agents have announced themselves on `port`, or a child dies, or the
    /// startup timeout passes.
    pub fn wait_ready<B: BusPort>(&mut self, port: &mut B) -> Result<(), CellError> {
        wait_for_agents(port, STARTUP_TIMEOUT, &mut || self.exited())
    }
}

impl Drop for RemoteAgents {
    fn drop(&mut self) {
        for (_, c) in self.children.iter_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl AgentSide for RemoteAgents {
    fn run_agents(&mut self, tick: u32) -> Result<(), CellError> {
        if let Some((node, at)) = self.kill_at
            && tick == at
        {
            self.kill(node);
        }
        Ok(())
    }

    fn silence(&mut self, node: Node) -> bool {
        self.kill(node)
    }

    fn exited(&mut self) -> Option<(Node, String)> {
        for (node, c) in self.children.iter_mut() {
            if let Ok(Some(status)) = c.try_wait() {
                return Some((*node, status.to_string()));
            }
        }
        None
    }

    fn deadline(&self) -> Option<Duration> {
        Some(self.deadline)
    }
}

/// Agents started elsewhere (`cell plant`): nothing to spawn or reap.
pub struct ExternalAgents;

impl AgentSide for ExternalAgents {
    fn run_agents(&mut self, _tick: u32) -> Result<(), CellError> {
        Ok(())
    }
    fn silence(&mut self, _node: Node) -> bool {
        false
    }
    fn exited(&mut self) -> Option<(Node, String)> {
        None
    }
    fn deadline(&self) -> Option<Duration> {
        Some(TICK_DEADLINE)
    }
}

/// Waits for both agents' presence announcements, then drains the port.
pub fn wait_for_agents<B: BusPort>(
    port: &mut B,
    timeout: Duration,
    exited: &mut dyn FnMut() -> Option<(Node, String)>,
) -> Result<(), CellError> {
    let t0 = Instant::now();
    let mut seen = [false; 2];
    while seen != [true, true] {
        if let Some((node, how)) = exited() {
            return Err(CellError::Process(format!(
                "agent {} exited before the run started ({how})",
                node_name(node)
            )));
        }
        let left = timeout.saturating_sub(t0.elapsed());
        if left.is_zero() {
            let missing: Vec<&str> = Node::MACHINES
                .iter()
                .zip(seen)
                .filter(|(_, s)| !s)
                .map(|(n, _)| node_name(*n))
                .collect();
            return Err(CellError::Process(format!(
                "no presence from agent(s) {} within {:?}",
                missing.join(", "),
                timeout
            )));
        }
        match port.receive_timeout(left.min(Duration::from_millis(50))) {
            Ok(Some(f)) => {
                if let Ok(Message::Heartbeat(node, h)) = Message::decode(&f)
                    && h.header.tick == ANNOUNCE_TICK
                    && let Some(seen) = node.machine_index().and_then(|i| seen.get_mut(i))
                {
                    *seen = true;
                }
            }
            Ok(None) => {}
            Err(e) => return Err(e.into()),
        }
    }
    while let Ok(Some(_)) = port.receive() {}
    Ok(())
}

/// The agent process: hosts one agent on its simulated board on a SocketCAN interface, in
/// lockstep with the plant's sensor frames.
pub fn serve<A: Agent>(host: AgentHost<A, SocketCanPort>) -> Result<(), CellError> {
    let iface = host_iface(&host);
    serve_on(host, &iface, Some(PEER_WAIT))
}

fn host_iface<A: Agent>(host: &AgentHost<A, SocketCanPort>) -> String {
    host.port_ref().iface().to_owned()
}

/// [`serve`] on any bus (`bus` names it in errors). `peer_wait`: how long to wait for the
/// peer's frames of the previous tick before each tick (`None`: not at all — only to show in a
/// test what the wait is for).
pub fn serve_on<A: Agent, C: BusPort>(
    mut host: AgentHost<A, C>,
    bus: &str,
    peer_wait: Option<Duration>,
) -> Result<(), CellError> {
    let t0 = Instant::now();
    // Announce until the plant's first sensor frame arrives.
    let mut k = loop {
        host.announce()?;
        if let Some(t) = host.wait_sensor(0, Duration::from_millis(20)) {
            break t;
        }
        if t0.elapsed() > STARTUP_TIMEOUT {
            return Err(CellError::Process(format!(
                "agent {}: no plant on {} within {:?}",
                node_name(host.node()),
                bus,
                STARTUP_TIMEOUT
            )));
        }
    };
    let mut quiet_since: Option<Instant> = None;
    loop {
        let wait = if quiet_since.is_some() {
            Duration::from_millis(1)
        } else {
            AGENT_SENSOR_WAIT
        };
        match host.wait_sensor(k, wait) {
            Some(t) if t >= k => {
                k = t;
                quiet_since = None;
            }
            _ => {
                let since = *quiet_since.get_or_insert_with(Instant::now);
                if since.elapsed() > AGENT_EXIT_AFTER {
                    return Ok(());
                }
            }
        }
        // the peer's frames of k − 1 may still be on their way (another sender): wait for them
        // so the agent sees the same frames as in process
        if let Some(w) = peer_wait {
            host.wait_peer(k, w);
        }
        host.tick(k)?;
        k = k.wrapping_add(1);
    }
}

/// The agent process's main: opens `iface`, builds the agent for `sc` and serves it until the
/// plant goes quiet.
pub fn agent_main(node: Node, iface: &str, sc: &Scenario) -> Result<(), CellError> {
    let params = bridge::scenario_params(sc)?;
    let (rcc, cpu) = bridge::agent_configs(sc, &params);
    let port = SocketCanPort::open(iface)?;
    let period = sc.run.period_us;
    match node {
        Node::Cpu => serve(AgentHost::new(
            Node::Cpu,
            firmware_cpu::CpuAgent::new(cpu),
            port,
            period,
        )),
        _ => serve(AgentHost::new(
            Node::Rcc,
            firmware_rcc::RccAgent::new(rcc),
            port,
            period,
        )),
    }
}

/// Runs the plant (and supervisor) of a scenario on `iface` against agents on the same bus:
/// spawned by `agents` (which reaps them when dropped) after waiting for their presence.
pub fn run_plant<A: AgentSide>(
    sc: &Scenario,
    iface: &str,
    agents: &mut A,
    wait_ready: &mut dyn FnMut(&mut A, &mut SocketCanPort) -> Result<(), CellError>,
    opts: &RunOptions,
    on_event: &mut dyn FnMut(Event),
) -> Result<RunResult, CellError> {
    let params = bridge::scenario_params(sc)?;
    let mut plant = bridge::plant(sc)?;
    let mut port = SocketCanPort::open(iface)?;
    wait_ready(agents, &mut port)?;
    lockstep::run(
        &mut plant,
        &mut port,
        agents,
        params,
        bridge::max_ticks(sc)?,
        opts,
        on_event,
    )
}

/// The executable to spawn for the agent processes (this one).
pub fn current_exe() -> Result<PathBuf, CellError> {
    std::env::current_exe()
        .map_err(|e| CellError::Process(format!("cannot find own executable: {e}")))
}
