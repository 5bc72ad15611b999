//! The RCC agent (skeleton: supervision of commands, status frames; drives disabled).

use crate::config::RccConfig;
use agent_core::tx::TxCounters;
use agent_core::{Agent, TickInput, TickOutput};
use protocol::{
    AgentState, AgentStatus, Command, FaultReason, Heartbeat, Message, MessageId, Node, Phase,
};

/// The RCC agent: one [`Agent::tick`] per control period.
pub struct RccAgent {
    config: RccConfig,
    state: AgentState,
    phase: Phase,
    fault: FaultReason,
    tx: TxCounters,
}

impl RccAgent {
    /// A new agent in `Idle`; an invalid configuration starts it in `Fault(BadParameter)`.
    pub fn new(config: RccConfig) -> Self {
        Self {
            config,
            state: AgentState::Idle,
            phase: Phase::None,
            fault: FaultReason::None,
            tx: TxCounters::default(),
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &RccConfig {
        &self.config
    }
}

impl Agent for RccAgent {
    fn tick(&mut self, input: &TickInput<'_>) -> TickOutput {
        for f in input.rx {
            match Message::decode(f) {
                Ok(Message::SupervisorCommand(c)) => match c.command {
                    Command::Arm if self.state == AgentState::Idle => {
                        self.state = AgentState::Ready
                    }
                    Command::Start if self.state == AgentState::Ready => {
                        self.state = AgentState::GrossMotion
                    }
                    Command::Stop if self.state != AgentState::Fault => {
                        self.state = AgentState::Ready
                    }
                    Command::Reset => {
                        self.state = AgentState::Idle;
                        self.fault = FaultReason::None;
                    }
                    _ => {}
                },
                Ok(Message::EmergencyStop(_)) => {
                    self.state = AgentState::Fault;
                    self.fault = FaultReason::EmergencyStop;
                }
                _ => {}
            }
        }
        let tick = (input.now_us / u64::from(self.config.supervision.period_us.max(1))) as u32;
        let mut out = TickOutput::disabled();
        let h = self.tx.header(MessageId::StatusRcc, tick);
        let status = Message::Status(
            Node::Rcc,
            AgentStatus {
                header: h,
                state: self.state,
                phase: self.phase,
                fault: self.fault,
                missed_frames: 0,
                stale_frames: 0,
                rejected_frames: 0,
            },
        );
        self.tx.push(&mut out.tx, &status);
        let h = self.tx.header(MessageId::HeartbeatRcc, tick);
        let hb = Message::Heartbeat(
            Node::Rcc,
            Heartbeat {
                header: h,
                state: self.state,
            },
        );
        self.tx.push(&mut out.tx, &hb);
        out
    }
    fn state(&self) -> AgentState {
        self.state
    }
    fn phase(&self) -> Phase {
        self.phase
    }
    fn fault(&self) -> FaultReason {
        self.fault
    }
}
