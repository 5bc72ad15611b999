//! One tick's received frames, decoded and sorted by what the agent does with them. Bounded:
//! at most [`MAX_RX_PER_TICK`] frames are looked at; the rest are counted as rejected.

use protocol::{Command, EmergencyStop, HolePose, Message, Node, PegState, ScenarioParams};

/// Most frames processed per tick.
pub const MAX_RX_PER_TICK: usize = 32;
/// Most supervisor commands kept per tick (in arrival order).
pub const MAX_COMMANDS: usize = 4;

/// What one tick received.
#[derive(Debug, Clone, Default)]
pub struct Inbox {
    pub hole: Option<HolePose>,
    pub peg: Option<PegState>,
    pub commands: heapless::Vec<Command, MAX_COMMANDS>,
    pub params: Option<ScenarioParams>,
    pub estop: Option<EmergencyStop>,
    /// Frames that did not decode, were not for us, or did not fit.
    pub rejected: u16,
}

impl Inbox {
    /// Decodes `rx` for `node`. Frames of the control loop (sensor and actuator frames: in the
    /// HIL the board reads the plant's, [`crate::hil_sensor`]), everyone's status and telemetry
    /// are ignored without counting; undecodable frames are counted as rejected.
    pub fn parse(node: Node, rx: &[protocol::Frame]) -> Self {
        let mut inbox = Inbox::default();
        let take = rx.get(..MAX_RX_PER_TICK).unwrap_or(rx);
        let beyond = rx.len().saturating_sub(MAX_RX_PER_TICK);
        inbox.rejected = beyond.min(usize::from(u16::MAX)) as u16;
        for f in take {
            match Message::decode(f) {
                // The newest by tick (a delay can put an older frame behind a newer one).
                Ok(Message::HolePose(h)) if node == Node::Rcc => {
                    if inbox.hole.is_none_or(|o| h.header.tick >= o.header.tick) {
                        inbox.hole = Some(h);
                    }
                }
                Ok(Message::PegState(p)) if node == Node::Cpu => {
                    if inbox.peg.is_none_or(|o| p.header.tick >= o.header.tick) {
                        inbox.peg = Some(p);
                    }
                }
                Ok(Message::SupervisorCommand(c)) => {
                    if inbox.commands.push(c.command).is_err() {
                        inbox.rejected = inbox.rejected.saturating_add(1);
                    }
                }
                Ok(Message::ScenarioParams(p)) => inbox.params = Some(p),
                Ok(Message::EmergencyStop(e)) => inbox.estop = Some(e),
                Ok(_) => {}
                Err(_) => inbox.rejected = inbox.rejected.saturating_add(1),
            }
        }
        inbox
    }
}
