//! One tick's received frames, decoded and sorted by what the agent does with them. Bounded:
//! at most [`MAX_RX_PER_TICK`] frames are looked at; the rest are counted as rejected.

use protocol::{
    Command, EmergencyStop, HolePose, Message, MessageId, Node, PegState, ScenarioParams,
};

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
    /// Decodes `rx` for `node`. Frames `node` does not act on (the layout table's receivers:
    /// the other machine's control-loop frames, everyone's telemetry) are ignored without
    /// counting, and so are the plant's sensor frames (in the HIL the board reads them,
    /// [`crate::hil_sensor`]; a real board has none), which are not even decoded: the board
    /// already checked them, and their E2E CRC is a third of the tick's receive cost. Other
    /// undecodable frames are counted as rejected.
    pub fn parse(node: Node, rx: &[protocol::Frame]) -> Self {
        let mut inbox = Inbox::default();
        inbox.fill(node, rx);
        inbox
    }

    /// [`Inbox::parse`] into `self`, emptied first: the tick's inbox without the copies of a
    /// returned one (216 bytes, twice).
    pub fn fill(&mut self, node: Node, rx: &[protocol::Frame]) {
        *self = Inbox::default();
        let inbox = self;
        let take = rx.get(..MAX_RX_PER_TICK).unwrap_or(rx);
        let beyond = rx.len().saturating_sub(MAX_RX_PER_TICK);
        inbox.rejected = beyond.min(usize::from(u16::MAX)) as u16;
        let sensor = node.sensor_id().map(MessageId::raw);
        for f in take.iter().filter(|f| Some(f.id()) != sensor) {
            match Message::decode(f) {
                Ok(m) if MessageId::from_raw(f.id()).is_some_and(|id| id.accepts(node)) => {
                    inbox.take(&m)
                }
                Ok(_) => {}
                Err(_) => inbox.reject(),
            }
        }
    }

    /// Keeps a message this node acts on (copied from where it was decoded: moved out of the
    /// `Message`, its fields were copied byte by byte).
    fn take(&mut self, m: &Message) {
        match *m {
            // The board's: its encoder sample and drive-fault level (`hil_sensor`); another
            // node's is not accepted.
            Message::Sensor(..) => {}
            // The newest by tick (a delay can put an older frame behind a newer one).
            Message::HolePose(ref h) => {
                if self.hole.is_none_or(|o| h.header.tick >= o.header.tick) {
                    keep(&mut self.hole, h);
                }
            }
            Message::PegState(ref p) => {
                if self.peg.is_none_or(|o| p.header.tick >= o.header.tick) {
                    keep(&mut self.peg, p);
                }
            }
            Message::SupervisorCommand(c) => {
                if self.commands.push(c.command).is_err() {
                    self.reject();
                }
            }
            Message::ScenarioParams(ref p) => self.params = Some(*p),
            Message::EmergencyStop(ref e) => self.estop = Some(*e),
            // the peer's status and heartbeat are the cell supervisor's business: an agent
            // watches its peer by the cooperation frames
            Message::Actuator(..)
            | Message::Status(..)
            | Message::Heartbeat(..)
            | Message::Telemetry(..) => {}
        }
    }

    fn reject(&mut self) {
        self.rejected = self.rejected.saturating_add(1);
    }
}

/// `*slot = Some(*v)` as one aligned copy of the whole value. Inlined, the compiler stores the
/// fields it already holds in registers one by one and copies the rest, from an odd offset, with
/// a byte-wise `memcpy` (≈ 100 instructions a frame on the M4F).
#[inline(never)]
fn keep<T: Copy>(slot: &mut Option<T>, v: &T) {
    *slot = Some(*v);
}
