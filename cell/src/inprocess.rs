//! Both agents in this process, each on its simulated board, on the in-process bus. No wall
//! clock anywhere: a run is a pure function of the scenario and the seed.

use crate::error::CellError;
use crate::lockstep::{self, AgentSide, Event, RunOptions, RunResult};
use crate::scenario::Scenario;
use crate::scenario_bridge as bridge;
use agent_core::io::Agent;
use firmware_cpu::{CpuAgent, CpuAgentConfig};
use firmware_rcc::{RccAgent, RccAgentConfig};
use hal_sim::{AgentHost, FaultInjection, InProcessBus, InProcessPort};
use protocol::Node;
use std::time::Duration;

/// The bus's node names.
pub const PLANT_NODE: &str = "plant";
pub const RCC_NODE: &str = "rcc";
pub const CPU_NODE: &str = "cpu";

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
        let plant_port = bus.attach(PLANT_NODE);
        let rcc = AgentHost::new(Node::Rcc, rcc, bus.attach(RCC_NODE), period_us);
        let cpu = AgentHost::new(Node::Cpu, cpu, bus.attach(CPU_NODE), period_us);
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
        let name = match node {
            Node::Rcc => RCC_NODE,
            Node::Cpu => CPU_NODE,
            Node::Plant => PLANT_NODE,
        };
        self.bus.set_silenced(name, true)
    }

    fn bus_off(&mut self, node: Node, recovery_us: Option<u32>) -> bool {
        let name = match node {
            Node::Rcc => RCC_NODE,
            Node::Cpu => CPU_NODE,
            Node::Plant => PLANT_NODE,
        };
        // two delivery rounds per tick (`run_agents`), the recovery rounded up to whole ticks
        let rounds = recovery_us.map(|us| 2 * us.div_ceil(self.period_us.max(1)));
        self.bus.set_bus_off(name, rounds)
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
    let params = bridge::scenario_params(sc)?;
    let (rcc, cpu) = bridge::agent_configs(sc, &params);
    let mut plant = bridge::plant(sc)?;
    let (mut agents, mut port) = InProcessAgents::new(rcc, cpu, sc.run.period_us, faults);
    lockstep::run(
        &mut plant,
        &mut port,
        &mut agents,
        params,
        bridge::max_ticks(sc)?,
        opts,
        on_event,
    )
}
