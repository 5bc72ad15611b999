//! Both agents in this process, each on its simulated board, on the in-process bus. No wall
//! clock anywhere: a run is a pure function of the scenario and the seed.

use crate::error::CellError;
use crate::lockstep::{self, AgentSide, Event, RunOptions, RunResult};
use crate::scenario::Scenario;
use crate::scenario_bridge as bridge;
use crate::verdict::node_name;
use agent_core::io::Agent;
use firmware_cpu::{CpuAgent, CpuAgentConfig};
use firmware_rcc::{RccAgent, RccAgentConfig};
use hal_sim::{AgentHost, FaultInjection, InProcessBus, InProcessPort};
use protocol::Node;
use std::time::Duration;

/// The in-process cell: the bus and the two hosted agents (the firmware's, or any [`Agent`]s in
/// their place — e.g. wrappers that record what the agents see).
pub struct InProcessAgents<R = RccAgent, C = CpuAgent> {
    pub bus: InProcessBus,
    pub rcc: AgentHost<R, InProcessPort>,
    pub cpu: AgentHost<C, InProcessPort>,
    /// One tick \[µs\].
    period_us: u32,
}

impl InProcessAgents {
    /// Builds the bus (with `faults`), attaches the plant's port first, then the two agents.
    pub fn new(
        rcc: RccAgentConfig,
        cpu: CpuAgentConfig,
        period_us: u32,
        faults: FaultInjection,
    ) -> (Self, InProcessPort) {
        Self::with_agents(RccAgent::new(rcc), CpuAgent::new(cpu), period_us, faults)
    }
}

impl<R: Agent, C: Agent> InProcessAgents<R, C> {
    /// [`InProcessAgents::new`] with the given agents.
    pub fn with_agents(
        rcc: R,
        cpu: C,
        period_us: u32,
        faults: FaultInjection,
    ) -> (Self, InProcessPort) {
        let bus = InProcessBus::new(faults);
        let plant_port = bus.attach(node_name(Node::Plant));
        let rcc = AgentHost::new(Node::Rcc, rcc, bus.attach(node_name(Node::Rcc)), period_us);
        let cpu = AgentHost::new(Node::Cpu, cpu, bus.attach(node_name(Node::Cpu)), period_us);
        (
            Self {
                bus,
                rcc,
                cpu,
                period_us,
            },
            plant_port,
        )
    }
}

impl<R: Agent, C: Agent> AgentSide for InProcessAgents<R, C> {
    fn run_agents(&mut self, tick: u32) -> Result<(), CellError> {
        // Plant frames of tick k cross the bus, both agents tick, their frames cross the bus.
        self.bus.deliver();
        self.rcc.tick(tick)?;
        self.cpu.tick(tick)?;
        self.bus.deliver();
        Ok(())
    }

    fn silence(&mut self, node: Node) -> bool {
        self.bus.set_silenced(node_name(node), true)
    }

    fn bus_off(&mut self, node: Node, recovery_us: Option<u32>) -> bool {
        // two delivery rounds per tick (`run_agents`), the recovery rounded up to whole ticks
        let rounds = recovery_us.map(|us| 2 * us.div_ceil(self.period_us.max(1)));
        self.bus.set_bus_off(node_name(node), rounds)
    }

    fn exited(&mut self) -> Option<(Node, String)> {
        None
    }

    fn deadline(&self) -> Option<Duration> {
        None
    }
}

/// Runs a scenario in this process over the in-process bus (with `faults` on the bus).
pub fn run(
    sc: &Scenario,
    opts: &RunOptions,
    faults: FaultInjection,
    on_event: &mut dyn FnMut(Event),
) -> Result<RunResult, CellError> {
    let firmware = |rcc, cpu| (RccAgent::new(rcc), CpuAgent::new(cpu));
    run_with(sc, opts, faults, firmware, on_event).map(|(result, _)| result)
}

/// [`run`] with the agents `make` builds from the scenario's agent configurations (the
/// firmware's, or wrappers around it); returns the agents after the run with its result.
pub fn run_with<R: Agent, C: Agent>(
    sc: &Scenario,
    opts: &RunOptions,
    faults: FaultInjection,
    make: impl FnOnce(RccAgentConfig, CpuAgentConfig) -> (R, C),
    on_event: &mut dyn FnMut(Event),
) -> Result<(RunResult, InProcessAgents<R, C>), CellError> {
    let params = bridge::scenario_params(sc)?;
    let (rcc, cpu) = bridge::agent_configs(sc, &params);
    let (rcc, cpu) = make(rcc, cpu);
    let mut plant = bridge::plant(sc)?;
    let (mut agents, mut port) = InProcessAgents::with_agents(rcc, cpu, sc.run.period_us, faults);
    let result = lockstep::run(
        &mut plant,
        &mut port,
        &mut agents,
        params,
        bridge::max_ticks(sc)?,
        opts,
        on_event,
    )?;
    Ok((result, agents))
}
