//! The agent's mode machine (the `AgentState` it reports), the same for both agents:
//!
//! ```text
//!  Idle --Arm--> Ready --Start--> GrossMotion --switch distance--> FineMotion --done--> Inserted
//!   ^              ^                   |                               |                   |
//!   |              +-------Stop--------+-------------------------------+-------------------+
//!   +--Reset (cause gone)-- Fault <-- any fault, from any state (first reason kept)
//! ```
//!
//! The transitions out of gross/fine motion are decided by the agents' planners (distance,
//! completion); this type only enforces which transitions exist and keeps the reason code. (The
//! cell's supervisor, which sends the commands, is on the plant's side of the bus.)

use protocol::{AgentState, Command, FaultReason};

/// Why a command was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// The command does not apply in the current state.
    WrongState,
    /// A precondition is not met (e.g. Arm with a silent plant, Reset with the cause present).
    NotReady,
}

/// State, reason and a change flag for the status frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ModeMachine {
    state: AgentState,
    fault: FaultReason,
    changed: bool,
}

impl ModeMachine {
    pub fn state(&self) -> AgentState {
        self.state
    }

    pub fn fault(&self) -> FaultReason {
        self.fault
    }

    /// True (once) after any state change since the last call.
    pub fn take_changed(&mut self) -> bool {
        core::mem::take(&mut self.changed)
    }

    fn set(&mut self, s: AgentState) {
        if self.state != s {
            self.state = s;
            self.changed = true;
        }
    }

    /// Applies a supervisor command. `ready` says whether the command's preconditions hold
    /// (Arm: fresh sensors; Start: sensors and peer alive; Reset: the cause is gone).
    pub fn command(&mut self, c: Command, ready: bool) -> Result<AgentState, Refused> {
        use AgentState as S;
        match (c, self.state) {
            (Command::Arm, S::Idle) if ready => self.set(S::Ready),
            (Command::Arm, S::Idle) => return Err(Refused::NotReady),
            (Command::Start, S::Ready) if ready => self.set(S::GrossMotion),
            (Command::Start, S::Ready) => return Err(Refused::NotReady),
            (Command::Stop, S::GrossMotion | S::FineMotion | S::Inserted | S::Ready) => {
                self.set(S::Ready)
            }
            (Command::Reset, S::Fault) if ready => {
                self.fault = FaultReason::None;
                self.set(S::Idle);
            }
            (Command::Reset, S::Fault) => return Err(Refused::NotReady),
            _ => return Err(Refused::WrongState),
        }
        Ok(self.state)
    }

    /// Enters fault / safe stop. The first reason is kept until a reset.
    pub fn trip(&mut self, reason: FaultReason) {
        if self.state != AgentState::Fault {
            self.fault = reason;
            self.set(AgentState::Fault);
        }
    }

    /// Gross motion → fine motion (the switch distance was reached).
    pub fn to_fine(&mut self) -> bool {
        self.advance(AgentState::GrossMotion, AgentState::FineMotion)
    }

    /// Fine motion → inserted (end of insertion detected, controlled stop done).
    pub fn to_inserted(&mut self) -> bool {
        self.advance(AgentState::FineMotion, AgentState::Inserted)
    }

    /// Any motion state → ready (a controlled stop not asked for by the supervisor, e.g. the
    /// peer faulted).
    pub fn hold(&mut self) -> bool {
        match self.state {
            AgentState::GrossMotion | AgentState::FineMotion | AgentState::Inserted => {
                self.set(AgentState::Ready);
                true
            }
            _ => false,
        }
    }

    fn advance(&mut self, from: AgentState, to: AgentState) -> bool {
        if self.state == from {
            self.set(to);
            true
        } else {
            false
        }
    }

    /// True in the states where the drives are energised under control.
    pub fn drives_active(&self) -> bool {
        !matches!(self.state, AgentState::Idle | AgentState::Fault)
    }
}
