//! The HIL board's encoder sampling: in the HIL the plant's sensor frames on the bus stand in for
//! the encoder hardware, so the HIL board (hal-sim, and the QEMU replay of a HIL run) derives the
//! sample stamps and the drive-fault level from them here. A real board has neither frame nor
//! latch: its timer and fault pins give the same values ([`crate::board`]).

use crate::board::Samples;
use crate::io::SampleStamp;
use protocol::{Frame, Message, Node};

/// One node's view of the plant's sensor frames, tick by tick.
#[derive(Debug, Clone)]
pub struct SensorLatch {
    node: Node,
    samples: Samples,
    /// Tick of the newest sensor frame taken.
    newest: Option<u32>,
    drive_fault: bool,
    /// Sensor frames beyond the samples' capacity in a tick, saturating.
    pub dropped: u16,
}

impl SensorLatch {
    /// The latch of `node`'s sensor frames.
    pub fn new(node: Node) -> Self {
        Self {
            node,
            samples: Samples::new(),
            newest: None,
            drive_fault: false,
            dropped: 0,
        }
    }

    /// Takes one tick's received frames: [`Self::begin_tick`], then [`Self::offer`] for each.
    pub fn take(&mut self, rx: &[Frame]) {
        self.begin_tick();
        for f in rx {
            self.offer(f);
        }
    }

    /// Starts a tick: the previous tick's stamps are gone.
    pub fn begin_tick(&mut self) {
        self.samples.clear();
    }

    /// Looks at one frame handed to the agent: a sensor frame of `node` adds its stamp (in
    /// arrival order) and, if newer than any before, sets the drive-fault level from its flag (an
    /// older frame a delay put behind a newer one does not roll the level back).
    pub fn offer(&mut self, f: &Frame) {
        if self.node.sensor_id().is_none_or(|m| m.raw() != f.id()) {
            return;
        }
        let Ok(Message::Sensor(n, s)) = Message::decode(f) else {
            return;
        };
        if n != self.node {
            return;
        }
        let stamp = SampleStamp {
            tick: s.header.tick,
            seq: s.header.alive,
        };
        if self.samples.push(stamp).is_err() {
            self.dropped = self.dropped.saturating_add(1);
            return;
        }
        if self.newest.is_none_or(|t| stamp.tick > t) {
            self.newest = Some(stamp.tick);
            self.drive_fault = s.drive_fault;
        }
    }

    /// This tick's sample stamps.
    pub fn samples(&self) -> &[SampleStamp] {
        &self.samples
    }

    /// The drive-fault level: the newest sensor frame's flag (false before any).
    pub fn drive_fault(&self) -> bool {
        self.drive_fault
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{Header, SensorReadings};

    fn sensor(node: Node, tick: u32, alive: u8, drive_fault: bool) -> Frame {
        Message::Sensor(
            node,
            SensorReadings {
                header: Header { tick, alive },
                counts: [0; 3],
                drive_fault,
            },
        )
        .encode()
        .unwrap()
    }

    #[test]
    fn stamps_are_the_nodes_sensor_frames_and_the_fault_level_the_newest() {
        let mut l = SensorLatch::new(Node::Rcc);
        l.take(&[
            sensor(Node::Cpu, 9, 9, true),
            sensor(Node::Rcc, 5, 1, true),
            sensor(Node::Rcc, 4, 0, false),
        ]);
        assert_eq!(
            l.samples(),
            &[
                SampleStamp { tick: 5, seq: 1 },
                SampleStamp { tick: 4, seq: 0 }
            ]
        );
        assert!(l.drive_fault(), "the older frame does not roll it back");
        l.take(&[]);
        assert!(l.samples().is_empty());
        assert!(l.drive_fault(), "kept while no frame comes");
        l.take(&[sensor(Node::Rcc, 6, 2, false)]);
        assert!(!l.drive_fault());
    }

    #[test]
    fn frames_beyond_the_capacity_are_counted() {
        let mut l = SensorLatch::new(Node::Cpu);
        let rx: [Frame; 6] = core::array::from_fn(|t| sensor(Node::Cpu, t as u32, t as u8, false));
        l.take(&rx);
        assert_eq!(l.samples().len(), crate::io::MAX_SAMPLES);
        assert_eq!(l.dropped, 2);
    }
}
