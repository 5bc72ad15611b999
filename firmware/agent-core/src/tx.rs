//! Building outgoing frames: each message ID carries its own wrapping alive counter (see
//! `protocol::Header`), so receivers can tell lost, repeated and stale frames apart.

use crate::io::MAX_TX_FRAMES;
use protocol::{Frame, Header, Message, MessageId};

/// Alive counters of the IDs an agent sends, and the tally of frames it could not send.
#[derive(Debug, Clone, Default)]
pub struct TxCounters {
    alive: [u8; MessageId::ALL.len()],
    /// Frames that failed to encode (a non-finite field) or did not fit the tick's queue.
    pub dropped: u16,
}

impl TxCounters {
    /// Next header for `id` at `tick` (increments that ID's alive counter).
    pub fn header(&mut self, id: MessageId, tick: u32) -> Header {
        let slot = MessageId::ALL.iter().position(|m| *m == id);
        let alive = match slot.and_then(|i| self.alive.get_mut(i)) {
            Some(a) => {
                let v = *a;
                *a = a.wrapping_add(1);
                v
            }
            None => 0,
        };
        Header { tick, alive }
    }

    /// Encodes `msg` (whose header was taken from [`Self::header`]) and queues it; a message that
    /// does not encode or fit is counted, never sent half-formed. It is encoded in its queue slot:
    /// a returned frame would be copied twice on the way there.
    pub fn push(&mut self, tx: &mut heapless::Vec<Frame, MAX_TX_FRAMES>, msg: &Message) {
        if tx.push(Frame::default()).is_err() {
            self.dropped = self.dropped.saturating_add(1);
            return;
        }
        let encoded = tx.last_mut().is_some_and(|f| msg.encode_into(f).is_ok());
        if !encoded {
            tx.pop();
            self.dropped = self.dropped.saturating_add(1);
        }
    }
}
