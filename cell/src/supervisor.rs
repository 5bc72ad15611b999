//! The cell supervisor (run by the plant process): sends the scenario parameters, arms the agents
//! once both answer, starts the assembly once both are ready, and re-sends a command that was not
//! acted on (frames can be lost). Bounded: if the agents never get ready it gives up with the
//! agent that did not.

use crate::timeline::AgentView;
use agent_core::tx::TxCounters;
use protocol::{AgentState, Command, Message, MessageId, Node, ScenarioParams, SupervisorCommand};

/// Time between re-sends of a command that was not acted on \[µs\].
const RESEND_EVERY_US: u32 = 50_000;
/// Time allowed for arming and for starting before the supervisor gives up \[µs\].
const STEP_TIMEOUT_US: u32 = 1_000_000;

/// Where the sequence is, and since which tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sequence {
    Arming { since: u32 },
    Starting { since: u32 },
    Running { since: u32 },
}

/// The cell supervisor: the command sequence scenario parameters → arm → start.
#[derive(Debug, Clone)]
pub struct CellSupervisor {
    params: ScenarioParams,
    /// [`RESEND_EVERY_US`] and [`STEP_TIMEOUT_US`] in ticks of the run's period.
    resend_every: u32,
    step_timeout: u32,
    sequence: Sequence,
    tx: TxCounters,
    /// Set when the sequence gave up: the agent that did not get ready.
    pub stuck: Option<Node>,
}

fn ready_or_beyond(s: AgentState) -> bool {
    !matches!(s, AgentState::Idle | AgentState::Fault)
}

fn started(s: AgentState) -> bool {
    matches!(
        s,
        AgentState::GrossMotion | AgentState::FineMotion | AgentState::Inserted
    )
}

impl CellSupervisor {
    /// The supervisor of a run at `period_us`.
    pub fn new(params: ScenarioParams, period_us: u32) -> Self {
        let ticks = |us| agent_core::config::ticks_in(us, period_us);
        Self {
            params,
            resend_every: ticks(RESEND_EVERY_US),
            step_timeout: ticks(STEP_TIMEOUT_US),
            sequence: Sequence::Arming { since: 0 },
            tx: TxCounters::default(),
            stuck: None,
        }
    }

    /// Tick at which `Start` was first sent.
    pub fn start_tick(&self) -> Option<u32> {
        match self.sequence {
            Sequence::Running { since } | Sequence::Starting { since } => Some(since),
            Sequence::Arming { .. } => None,
        }
    }

    fn cmd(&mut self, tick: u32, command: Command) -> Message {
        Message::SupervisorCommand(SupervisorCommand {
            header: self.tx.header(MessageId::SupervisorCommand, tick),
            command,
        })
    }

    fn params_msg(&mut self, tick: u32) -> Message {
        let mut p = self.params;
        p.header = self.tx.header(MessageId::ScenarioParams, tick);
        Message::ScenarioParams(p)
    }

    /// The supervisor's messages for tick `tick`, given what it knows of the agents.
    pub fn messages(&mut self, tick: u32, rcc: &AgentView, cpu: &AgentView) -> Vec<Message> {
        let mut out = Vec::new();
        match self.sequence {
            Sequence::Arming { since } => {
                if ready_or_beyond(rcc.state) && ready_or_beyond(cpu.state) {
                    self.sequence = Sequence::Starting { since: tick };
                    out.push(self.cmd(tick, Command::Start));
                } else if tick == since || (tick - since).is_multiple_of(self.resend_every) {
                    out.push(self.params_msg(tick));
                    out.push(self.cmd(tick, Command::Arm));
                }
                if tick.saturating_sub(since) > self.step_timeout && self.stuck.is_none() {
                    self.stuck = Some(if ready_or_beyond(rcc.state) {
                        Node::Cpu
                    } else {
                        Node::Rcc
                    });
                }
            }
            Sequence::Starting { since } => {
                if started(rcc.state) && started(cpu.state) {
                    self.sequence = Sequence::Running { since };
                } else if (tick - since).is_multiple_of(self.resend_every) && tick != since {
                    out.push(self.cmd(tick, Command::Start));
                }
                if tick.saturating_sub(since) > self.step_timeout && self.stuck.is_none() {
                    self.stuck = Some(if started(rcc.state) {
                        Node::Cpu
                    } else {
                        Node::Rcc
                    });
                }
            }
            Sequence::Running { .. } => {}
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{ActivationKind, Header};

    fn params() -> ScenarioParams {
        ScenarioParams {
            header: Header::default(),
            switch_distance_m: 0.01,
            blend_width_m: 0.004,
            insertion_force_n: 20.0,
            insertion_depth_m: 0.02,
            activation: ActivationKind::Step,
            watchdog_ms: 20,
        }
    }

    fn v(state: AgentState) -> AgentView {
        AgentView {
            state,
            ..AgentView::default()
        }
    }

    fn kinds(m: &[Message]) -> Vec<&'static str> {
        m.iter()
            .map(|m| match m {
                Message::ScenarioParams(_) => "params",
                Message::SupervisorCommand(c) => match c.command {
                    Command::Arm => "arm",
                    Command::Start => "start",
                    Command::Stop => "stop",
                    Command::Reset => "reset",
                },
                _ => "other",
            })
            .collect()
    }

    #[test]
    fn sequence_is_params_and_arm_then_start_once_both_are_ready() {
        let mut s = CellSupervisor::new(params(), 1000);
        let idle = v(AgentState::Idle);
        assert_eq!(kinds(&s.messages(0, &idle, &idle)), ["params", "arm"]);
        assert!(s.messages(1, &idle, &idle).is_empty());
        let ready = v(AgentState::Ready);
        assert!(s.messages(2, &ready, &idle).is_empty());
        assert_eq!(kinds(&s.messages(3, &ready, &ready)), ["start"]);
        assert_eq!(s.start_tick(), Some(3));
        let gm = v(AgentState::GrossMotion);
        assert!(s.messages(4, &gm, &gm).is_empty());
        assert!(s.messages(60, &gm, &gm).is_empty());
    }

    #[test]
    fn unanswered_commands_are_resent_and_a_stuck_agent_is_named() {
        let mut s = CellSupervisor::new(params(), 1000);
        let idle = v(AgentState::Idle);
        let ready = v(AgentState::Ready);
        let mut arms = 0;
        for k in 0..=s.step_timeout + 1 {
            arms += kinds(&s.messages(k, &ready, &idle))
                .iter()
                .filter(|&&m| m == "arm")
                .count();
        }
        assert_eq!(arms as u32, s.step_timeout / s.resend_every + 1);
        assert_eq!(s.stuck, Some(Node::Cpu));
    }

    #[test]
    fn alive_counters_advance_per_message_id() {
        let mut s = CellSupervisor::new(params(), 1000);
        let idle = v(AgentState::Idle);
        let a = s.messages(0, &idle, &idle);
        let b = s.messages(s.resend_every, &idle, &idle);
        assert_eq!(a[1].header().alive + 1, b[1].header().alive);
        assert_eq!(b[1].header().tick, s.resend_every);
    }
}
