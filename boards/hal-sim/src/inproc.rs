//! An in-process CAN FD bus with CAN semantics, for the lockstep HIL in one process.
//!
//! - Broadcast: a frame reaches every node except its sender (like SocketCAN without
//!   `CAN_RAW_RECV_OWN_MSGS`).
//! - Arbitration: frames pending at a delivery round are delivered in identifier order (lower ID
//!   first), ties in transmit order, as arbitration would serialise them.
//! - FD length rules: [`Frame`] only holds 11-bit IDs and valid FD lengths, so nothing else can be
//!   queued.
//! - Optional fault injection, deterministic from a seed: latency in delivery rounds, loss and
//!   single-bit corruption per receiver, and silencing a node. There is no wall clock: the runner
//!   calls [`InProcessBus::deliver`] at the points of its tick where frames cross the bus.

use crate::error::TransportError;
use crate::port::BusPort;
use agent_core::board::CanTransport;
use protocol::Frame;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;
use std::time::Duration;

/// Deterministic fault injection for tests. Probabilities are per frame and receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultInjection {
    pub seed: u64,
    /// Probability that a receiver misses a frame.
    pub loss: f64,
    /// Probability that a receiver gets the frame with one payload bit flipped (a CRC escape or a
    /// faulty node: the receivers' decoders must reject or tolerate it).
    pub corruption: f64,
    /// Extra delivery rounds a frame may wait, drawn uniformly from `0..=max_latency_rounds`.
    pub max_latency_rounds: u32,
}

impl FaultInjection {
    /// No faults.
    pub const NONE: FaultInjection = FaultInjection {
        seed: 0,
        loss: 0.0,
        corruption: 0.0,
        max_latency_rounds: 0,
    };

    fn is_none(&self) -> bool {
        self.loss <= 0.0 && self.corruption <= 0.0 && self.max_latency_rounds == 0
    }
}

/// What the bus did, for the run's report and the tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BusCounters {
    pub transmitted: u64,
    pub delivered: u64,
    pub lost: u64,
    pub corrupted: u64,
    pub dropped_silenced: u64,
}

struct Pending {
    due_round: u64,
    seq: u64,
    sender: usize,
    frame: Frame,
}

struct NodeState {
    name: String,
    rx: VecDeque<Frame>,
    silenced: bool,
}

struct Core {
    nodes: Vec<NodeState>,
    pending: Vec<Pending>,
    round: u64,
    seq: u64,
    faults: FaultInjection,
    rng: ChaCha8Rng,
    counters: BusCounters,
}

/// The bus. Cheap to clone (shared handle); single-threaded by design (lockstep in one thread).
#[derive(Clone)]
pub struct InProcessBus {
    core: Rc<RefCell<Core>>,
}

impl Default for InProcessBus {
    fn default() -> Self {
        Self::new(FaultInjection::NONE)
    }
}

impl InProcessBus {
    /// A bus with the given fault injection (use [`FaultInjection::NONE`] for a healthy bus).
    pub fn new(faults: FaultInjection) -> Self {
        Self {
            core: Rc::new(RefCell::new(Core {
                nodes: Vec::new(),
                pending: Vec::new(),
                round: 0,
                seq: 0,
                faults,
                rng: ChaCha8Rng::seed_from_u64(faults.seed),
                counters: BusCounters::default(),
            })),
        }
    }

    /// Attaches a node and returns its port.
    pub fn attach(&self, name: &str) -> InProcessPort {
        let mut c = self.core.borrow_mut();
        c.nodes.push(NodeState {
            name: name.to_owned(),
            rx: VecDeque::new(),
            silenced: false,
        });
        InProcessPort {
            bus: self.clone(),
            node: c.nodes.len() - 1,
        }
    }

    /// Changes the fault injection from now on (the random stream continues).
    pub fn set_faults(&self, faults: FaultInjection) {
        self.core.borrow_mut().faults = faults;
    }

    /// Silences (or revives) the named node: its transmissions are dropped, as if it died.
    /// Returns false if no node has that name.
    pub fn set_silenced(&self, name: &str, silenced: bool) -> bool {
        let mut c = self.core.borrow_mut();
        let mut found = false;
        for n in c.nodes.iter_mut().filter(|n| n.name == name) {
            n.silenced = silenced;
            found = true;
        }
        found
    }

    /// Counters so far.
    pub fn counters(&self) -> BusCounters {
        self.core.borrow().counters
    }

    /// One delivery round: every frame that is due crosses the bus, in identifier order.
    pub fn deliver(&self) {
        let mut guard = self.core.borrow_mut();
        let c = &mut *guard;
        c.round += 1;
        let round = c.round;
        let mut due: Vec<Pending> = Vec::new();
        let mut i = 0;
        while i < c.pending.len() {
            if c.pending[i].due_round <= round {
                due.push(c.pending.swap_remove(i));
            } else {
                i += 1;
            }
        }
        // Arbitration: lower ID first; equal IDs in the order they were queued.
        due.sort_by_key(|p| (p.frame.id(), p.seq));
        let clean = c.faults.is_none();
        for p in due {
            for (idx, node) in c.nodes.iter_mut().enumerate() {
                if idx == p.sender {
                    continue;
                }
                if clean {
                    node.rx.push_back(p.frame);
                    c.counters.delivered += 1;
                    continue;
                }
                if c.rng.random_bool(c.faults.loss.clamp(0.0, 1.0)) {
                    c.counters.lost += 1;
                    continue;
                }
                let mut f = p.frame;
                if c.rng.random_bool(c.faults.corruption.clamp(0.0, 1.0)) && !f.data().is_empty() {
                    let mut bytes = [0u8; protocol::MAX_FD_PAYLOAD];
                    let n = f.data().len();
                    bytes[..n].copy_from_slice(f.data());
                    let bit = c.rng.random_range(0..n * 8);
                    bytes[bit / 8] ^= 1 << (bit % 8);
                    if let Ok(g) = Frame::new(f.id(), &bytes[..n]) {
                        f = g;
                        c.counters.corrupted += 1;
                    }
                }
                node.rx.push_back(f);
                c.counters.delivered += 1;
            }
        }
    }

    fn transmit_from(&self, node: usize, frame: &Frame) {
        let mut guard = self.core.borrow_mut();
        let c = &mut *guard;
        if c.nodes.get(node).is_some_and(|n| n.silenced) {
            c.counters.dropped_silenced += 1;
            return;
        }
        let extra = if c.faults.max_latency_rounds > 0 {
            u64::from(c.rng.random_range(0..=c.faults.max_latency_rounds))
        } else {
            0
        };
        c.seq += 1;
        c.counters.transmitted += 1;
        let p = Pending {
            due_round: c.round + 1 + extra,
            seq: c.seq,
            sender: node,
            frame: *frame,
        };
        c.pending.push(p);
    }

    fn receive_at(&self, node: usize) -> Option<Frame> {
        self.core
            .borrow_mut()
            .nodes
            .get_mut(node)
            .and_then(|n| n.rx.pop_front())
    }
}

/// One node's port on an [`InProcessBus`].
pub struct InProcessPort {
    bus: InProcessBus,
    node: usize,
}

impl InProcessPort {
    /// The bus this port is attached to.
    pub fn bus(&self) -> &InProcessBus {
        &self.bus
    }
}

impl CanTransport for InProcessPort {
    type Error = TransportError;

    fn transmit(&mut self, frame: &Frame) -> Result<(), TransportError> {
        self.bus.transmit_from(self.node, frame);
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Frame>, TransportError> {
        Ok(self.bus.receive_at(self.node))
    }
}

impl BusPort for InProcessPort {
    /// Never waits: in-process time advances only when the runner delivers.
    fn receive_timeout(&mut self, _timeout: Duration) -> Result<Option<Frame>, TransportError> {
        self.receive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u16, b: u8) -> Frame {
        Frame::new(id, &[b; 8]).unwrap()
    }

    fn drain(p: &mut InProcessPort) -> Vec<Frame> {
        std::iter::from_fn(|| p.receive().unwrap()).collect()
    }

    #[test]
    fn broadcast_reaches_every_other_node_but_not_the_sender() {
        let bus = InProcessBus::default();
        let (mut a, mut b, mut c) = (bus.attach("a"), bus.attach("b"), bus.attach("c"));
        a.transmit(&f(0x100, 1)).unwrap();
        bus.deliver();
        assert!(drain(&mut a).is_empty());
        assert_eq!(drain(&mut b), vec![f(0x100, 1)]);
        assert_eq!(drain(&mut c), vec![f(0x100, 1)]);
    }

    #[test]
    fn nothing_crosses_before_a_delivery_round() {
        let bus = InProcessBus::default();
        let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
        a.transmit(&f(0x100, 1)).unwrap();
        assert!(drain(&mut b).is_empty());
        bus.deliver();
        assert_eq!(drain(&mut b).len(), 1);
    }

    #[test]
    fn pending_frames_are_delivered_in_identifier_order_ties_in_queue_order() {
        let bus = InProcessBus::default();
        let (mut a, mut b, mut c) = (bus.attach("a"), bus.attach("b"), bus.attach("c"));
        a.transmit(&f(0x300, 1)).unwrap();
        b.transmit(&f(0x110, 2)).unwrap();
        a.transmit(&f(0x110, 3)).unwrap();
        b.transmit(&f(0x000, 4)).unwrap();
        bus.deliver();
        let got: Vec<(u16, u8)> = drain(&mut c)
            .iter()
            .map(|x| (x.id(), x.data()[0]))
            .collect();
        assert_eq!(got, vec![(0x000, 4), (0x110, 2), (0x110, 3), (0x300, 1)]);
    }

    #[test]
    fn silenced_node_transmits_nothing() {
        let bus = InProcessBus::default();
        let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
        assert!(bus.set_silenced("a", true));
        assert!(!bus.set_silenced("nobody", true));
        a.transmit(&f(0x100, 1)).unwrap();
        bus.deliver();
        assert!(drain(&mut b).is_empty());
        assert_eq!(bus.counters().dropped_silenced, 1);
    }

    #[test]
    fn loss_rate_is_close_to_the_configured_probability_and_reproducible() {
        let run = || {
            let bus = InProcessBus::new(FaultInjection {
                seed: 7,
                loss: 0.05,
                ..FaultInjection::NONE
            });
            let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
            for i in 0..20_000u32 {
                a.transmit(&f(0x100, i as u8)).unwrap();
                bus.deliver();
                let _ = drain(&mut b);
            }
            bus.counters()
        };
        let c1 = run();
        assert_eq!(c1, run(), "same seed, same faults");
        let rate = c1.lost as f64 / 20_000.0;
        // Binomial σ = sqrt(0.05·0.95/20000) ≈ 0.0015: ±5σ.
        assert!((rate - 0.05).abs() < 0.0077, "loss rate {rate}");
        assert_eq!(c1.lost + c1.delivered, 20_000);
    }

    #[test]
    fn corruption_flips_exactly_one_payload_bit() {
        let bus = InProcessBus::new(FaultInjection {
            seed: 3,
            corruption: 1.0,
            ..FaultInjection::NONE
        });
        let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
        let sent = Frame::new(0x200, &[0x5A; 32]).unwrap();
        for _ in 0..100 {
            a.transmit(&sent).unwrap();
            bus.deliver();
            let got = drain(&mut b);
            assert_eq!(got.len(), 1);
            assert_eq!(got[0].id(), sent.id());
            assert_eq!(got[0].data().len(), 32, "FD length preserved");
            let flipped: u32 = got[0]
                .data()
                .iter()
                .zip(sent.data())
                .map(|(x, y)| (x ^ y).count_ones())
                .sum();
            assert_eq!(flipped, 1);
        }
    }

    #[test]
    fn latency_delays_but_never_loses_frames() {
        let bus = InProcessBus::new(FaultInjection {
            seed: 11,
            max_latency_rounds: 3,
            ..FaultInjection::NONE
        });
        let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
        let mut got = 0;
        let mut late = 0;
        for i in 0..200u32 {
            a.transmit(&f(0x100, i as u8)).unwrap();
            bus.deliver();
            let n = drain(&mut b).len();
            if n == 0 {
                late += 1;
            }
            got += n;
        }
        for _ in 0..4 {
            bus.deliver();
            got += drain(&mut b).len();
        }
        assert_eq!(got, 200);
        assert!(late > 0, "some frames waited");
    }
}
