//! Both agents in this process, each on its simulated board, on the in-process bus. No wall
//! clock anywhere: a run is a pure function of the scenario and the seed.

use super::error::CellError;
use super::lockstep::AgentSide;
use agent_core::config::ActivationParams;
use firmware_cpu::{CpuAgent, CpuConfig};
use firmware_rcc::{RccAgent, RccConfig};
use hal_sim::{AgentHost, FaultInjection, InProcessBus, InProcessPort};
use protocol::{Node, ScenarioParams};
use std::time::Duration;

/// The agents' configurations for a scenario: the firmware defaults with the scenario's
/// supervision and activation settings (the same values also reach the agents over the bus in
/// `ScenarioParams`).
pub fn agent_configs(params: &ScenarioParams, period_us: u32) -> (RccConfig, CpuConfig) {
    let mut rcc = RccConfig::default();
    let mut cpu = CpuConfig::default();
    let activation = ActivationParams {
        kind: params.activation,
        switch_distance_m: params.switch_distance_m,
        blend_width_m: params.blend_width_m,
    };
    for task in [&mut rcc.task, &mut cpu.task] {
        task.activation = activation;
        task.insertion_force_n = params.insertion_force_n;
        task.insertion_depth_m = params.insertion_depth_m;
    }
    rcc.supervision.watchdog_ticks = params.watchdog_ticks;
    cpu.supervision.watchdog_ticks = params.watchdog_ticks;
    rcc.supervision.period_us = period_us;
    cpu.supervision.period_us = period_us;
    (rcc, cpu)
}

/// The bus's node names.
pub const PLANT_NODE: &str = "plant";
pub const RCC_NODE: &str = "rcc";
pub const CPU_NODE: &str = "cpu";

/// The in-process cell: the bus and the two hosted agents.
pub struct InProcessAgents {
    pub bus: InProcessBus,
    pub rcc: AgentHost<RccAgent, InProcessPort>,
    pub cpu: AgentHost<CpuAgent, InProcessPort>,
}

impl InProcessAgents {
    /// Builds the bus (with `faults`), attaches the plant's port first, then the two agents.
    pub fn new(
        rcc: RccConfig,
        cpu: CpuConfig,
        period_us: u32,
        faults: FaultInjection,
    ) -> (Self, InProcessPort) {
        let bus = InProcessBus::new(faults);
        let plant_port = bus.attach(PLANT_NODE);
        let rcc = AgentHost::new(
            Node::Rcc,
            RccAgent::new(rcc),
            bus.attach(RCC_NODE),
            period_us,
        );
        let cpu = AgentHost::new(
            Node::Cpu,
            CpuAgent::new(cpu),
            bus.attach(CPU_NODE),
            period_us,
        );
        (Self { bus, rcc, cpu }, plant_port)
    }
}

impl AgentSide for InProcessAgents {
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

    fn exited(&mut self) -> Option<(Node, String)> {
        None
    }

    fn deadline(&self) -> Option<Duration> {
        None
    }
}
