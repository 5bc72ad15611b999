//! Whether all of one node's frames of a tick have arrived, whatever order the bus delivered
//! them in.
//!
//! An agent's board sends its `Actuator` frame last in each tick and writes into it how many
//! frames it sent before it (`ActuatorCommand::frames`). A receiver that counts the node's frames
//! per tick (by their header tick) then knows when it has the whole tick: the closing frame is
//! in and the count has reached the announced number. Over SocketCAN on a multi-core host even
//! one sender's frames can be reordered (a sender that moves between CPUs between two sends puts
//! them on different receive queues), so neither "the actuator frame is in" nor "a frame of the
//! next tick is in" is enough.

/// Ticks tracked at once (a receiver only asks about the last one or two).
const SLOTS: usize = 8;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Slot {
    tick: u32,
    used: bool,
    seen: u16,
    expected: Option<u8>,
}

/// Per-tick frame counts of one node.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TickTally {
    slots: [Slot; SLOTS],
}

impl TickTally {
    fn slot(&mut self, tick: u32) -> &mut Slot {
        let s = &mut self.slots[tick as usize % SLOTS];
        if !s.used || s.tick != tick {
            *s = Slot {
                tick,
                used: true,
                seen: 0,
                expected: None,
            };
        }
        s
    }

    /// A frame of `tick` other than the closing one arrived.
    pub fn frame(&mut self, tick: u32) {
        let s = self.slot(tick);
        s.seen = s.seen.saturating_add(1);
    }

    /// The closing frame of `tick` arrived, announcing `frames` before it.
    pub fn close(&mut self, tick: u32, frames: u8) {
        self.slot(tick).expected = Some(frames);
    }

    /// `Some(true)` once `tick` is closed and all its announced frames are in, `Some(false)` while
    /// closed but frames are missing, `None` while the closing frame has not arrived.
    pub fn complete(&self, tick: u32) -> Option<bool> {
        let s = &self.slots[tick as usize % SLOTS];
        if !s.used || s.tick != tick {
            return None;
        }
        s.expected.map(|n| s.seen >= u16::from(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_is_complete_once_closed_and_counted_in_any_order() {
        let mut t = TickTally::default();
        assert_eq!(t.complete(7), None);
        t.frame(7);
        t.close(7, 3); // the closing frame overtook two of the three
        assert_eq!(t.complete(7), Some(false));
        t.frame(7);
        assert_eq!(t.complete(7), Some(false));
        t.frame(7);
        assert_eq!(t.complete(7), Some(true));
        // a tick without frames of its own is complete with its closing frame
        t.close(8, 0);
        assert_eq!(t.complete(8), Some(true));
    }

    #[test]
    fn frames_of_other_ticks_do_not_count_and_old_ticks_are_forgotten() {
        let mut t = TickTally::default();
        t.close(10, 1);
        t.frame(11);
        assert_eq!(
            t.complete(10),
            Some(false),
            "a frame of tick 11 is not one of 10"
        );
        t.frame(10 + SLOTS as u32); // reuses tick 10's slot
        assert_eq!(t.complete(10), None, "tick 10 is no longer tracked");
        assert_eq!(t.complete(10 + SLOTS as u32), None, "not closed");
    }
}
