//! An in-process CAN FD bus with CAN semantics, for the lockstep HIL in one process.
//!
//! - Broadcast: a frame reaches every node except its sender (like SocketCAN without
//!   `CAN_RAW_RECV_OWN_MSGS`).
//! - Arbitration: frames pending at a delivery round are delivered in identifier order (lower ID
//!   first), ties in transmit order, as arbitration would serialise them.
//! - FD length rules: [`Frame`] only holds 11-bit IDs and valid FD lengths, so nothing else can be
//!   queued.
//! - Optional fault injection, deterministic from a seed: latency in delivery rounds, loss and
//!   bit-flip corruption (payload and identifier) per receiver, and silencing a node. There is no
//!   wall clock: the runner calls [`InProcessBus::deliver`] at the points of its tick where frames
//!   cross the bus.

use crate::error::TransportError;
use crate::port::BusPort;
use agent_core::board::{CanController, CanTransport};
use agent_core::io::CanState;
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
    /// Probability that a receiver gets the frame corrupted: 1 to `corrupt_max_bits` bits flipped
    /// (how many uniformly, at distinct positions drawn uniformly over the payload bits and, with
    /// `corrupt_id`, the 11 identifier bits). What a faulty controller, buffer or gateway does
    /// past the bus's own CRC: the receivers' E2E check must reject it.
    pub corruption: f64,
    /// Most bits one corruption flips (0 counts as 1). Up to 3, the E2E CRC detects every one.
    pub corrupt_max_bits: u8,
    /// Whether corruption may hit the identifier (the frame then arrives under another one).
    pub corrupt_id: bool,
    /// Extra delivery rounds a frame may wait, drawn uniformly from `0..=max_latency_rounds`.
    pub max_latency_rounds: u32,
}

impl FaultInjection {
    /// No faults (a corruption probability set on top of it flips 1–3 bits of identifier and
    /// payload).
    pub const NONE: FaultInjection = FaultInjection {
        seed: 0,
        loss: 0.0,
        corruption: 0.0,
        corrupt_max_bits: 3,
        corrupt_id: true,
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
    /// Deliveries with flipped bits (counted in `delivered` too).
    pub corrupted: u64,
    /// Of those, the ones whose identifier was hit.
    pub corrupted_id: u64,
    pub dropped_silenced: u64,
    /// Frames a bus-off node did not send.
    pub dropped_bus_off: u64,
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
    /// Bus-off: sends and receives nothing.
    bus_off: bool,
    /// Its port has not yet reported the bus-off (the controller's error frame).
    bus_off_unreported: bool,
    /// The delivery round at which a bus-off node has recovered (`None`: it does not).
    recovers_at: Option<u64>,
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
            bus_off: false,
            bus_off_unreported: false,
            recovers_at: None,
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

    /// Puts the named node's controller bus-off (too many errors): it neither sends nor
    /// receives, and its port's next receive reports [`TransportError::BusOff`] (the error frame
    /// a controller raises). With `recovery_rounds` it is error active again after that many
    /// delivery rounds (the 128 × 11 recessive bits of the recovery sequence), without it stays
    /// bus-off (a dead transceiver). False if no such node.
    pub fn set_bus_off(&self, name: &str, recovery_rounds: Option<u32>) -> bool {
        let mut c = self.core.borrow_mut();
        let round = c.round;
        let mut found = false;
        for n in c.nodes.iter_mut().filter(|n| n.name == name) {
            n.bus_off = true;
            n.bus_off_unreported = true;
            n.recovers_at = recovery_rounds.map(|r| round + u64::from(r));
            n.rx.clear();
            found = true;
        }
        found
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
        for n in c.nodes.iter_mut() {
            if n.bus_off && n.recovers_at.is_some_and(|r| round >= r) {
                n.bus_off = false;
                n.recovers_at = None;
            }
        }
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
                // Drawn for every delivery, so a run's random stream does not depend on whether
                // corruption is on.
                if c.rng.random_bool(c.faults.corruption.clamp(0.0, 1.0))
                    && let Some(g) = corrupt(&mut c.rng, &c.faults, &f)
                {
                    c.counters.corrupted += 1;
                    c.counters.corrupted_id += u64::from(g.id() != f.id());
                    f = g;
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
        if c.nodes.get(node).is_some_and(|n| n.bus_off) {
            c.counters.dropped_bus_off += 1;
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

    fn receive_at(&self, node: usize) -> Result<Option<Frame>, TransportError> {
        let mut c = self.core.borrow_mut();
        let Some(n) = c.nodes.get_mut(node) else {
            return Ok(None);
        };
        if n.bus_off_unreported {
            n.bus_off_unreported = false;
            return Err(TransportError::BusOff("in-process bus".to_owned()));
        }
        if n.bus_off {
            n.rx.clear();
            return Ok(None);
        }
        Ok(n.rx.pop_front())
    }
}

/// Bits of the identifier that corruption may hit.
const ID_BITS: usize = 11;

/// `frame` with 1..=`corrupt_max_bits` distinct bits flipped: positions `0..11` are the
/// identifier's (when `corrupt_id`), the rest the payload's. `None` when there is no bit to flip.
fn corrupt(rng: &mut ChaCha8Rng, faults: &FaultInjection, frame: &Frame) -> Option<Frame> {
    let id_bits = if faults.corrupt_id { ID_BITS } else { 0 };
    let len = frame.data().len();
    let total = id_bits + 8 * len;
    if total == 0 {
        return None;
    }
    let max = usize::from(faults.corrupt_max_bits.max(1)).min(total);
    let k = rng.random_range(1..=max);
    let mut picked: Vec<usize> = Vec::with_capacity(k);
    while picked.len() < k {
        let b = rng.random_range(0..total);
        if !picked.contains(&b) {
            picked.push(b);
        }
    }
    let mut id = frame.id();
    let mut bytes = [0u8; protocol::MAX_FD_PAYLOAD];
    bytes[..len].copy_from_slice(frame.data());
    for b in picked {
        if b < id_bits {
            id ^= 1 << b;
        } else {
            let b = b - id_bits;
            bytes[b / 8] ^= 1 << (b % 8);
        }
    }
    Frame::new(id, &bytes[..len]).ok()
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
        self.bus.receive_at(self.node)
    }
}

impl CanController for InProcessPort {
    fn state(&mut self) -> CanState {
        let c = self.bus.core.borrow();
        match c.nodes.get(self.node) {
            Some(n) if n.bus_off => CanState::BusOff,
            _ => CanState::ErrorActive,
        }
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
    fn a_bus_off_node_neither_sends_nor_receives_and_its_port_says_so_once() {
        let bus = InProcessBus::new(FaultInjection::NONE);
        let mut a = bus.attach("a");
        let mut b = bus.attach("b");
        let f = Frame::new(0x100, &[1, 2]).unwrap();
        assert!(bus.set_bus_off("a", None));
        assert!(!bus.set_bus_off("nobody", None));
        a.transmit(&f).unwrap();
        b.transmit(&f).unwrap();
        bus.deliver();
        assert_eq!(b.receive().unwrap(), None, "a sent nothing");
        assert!(matches!(a.receive(), Err(TransportError::BusOff(_))));
        assert_eq!(a.receive().unwrap(), None, "b's frame did not reach a");
        assert_eq!(bus.counters().dropped_bus_off, 1);
    }

    #[test]
    fn a_bus_off_node_recovers_after_its_recovery_rounds_and_its_controller_says_so() {
        let bus = InProcessBus::new(FaultInjection::NONE);
        let mut a = bus.attach("a");
        let mut b = bus.attach("b");
        let f = Frame::new(0x100, &[1]).unwrap();
        assert!(bus.set_bus_off("a", Some(2)));
        assert_eq!(a.state(), CanState::BusOff);
        a.transmit(&f).unwrap();
        bus.deliver();
        assert_eq!(b.receive().unwrap(), None, "still bus-off in round 1");
        assert_eq!(a.state(), CanState::BusOff);
        bus.deliver();
        assert_eq!(a.state(), CanState::ErrorActive, "recovered in round 2");
        a.transmit(&f).unwrap();
        b.transmit(&f).unwrap();
        bus.deliver();
        assert_eq!(b.receive().unwrap(), Some(f));
        assert!(
            matches!(a.receive(), Err(TransportError::BusOff(_))),
            "the error frame, once"
        );
        assert_eq!(a.receive().unwrap(), Some(f), "and hears the bus again");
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

    /// Bits that differ between two frames (identifier and payload).
    fn flipped_bits(a: &Frame, b: &Frame) -> (u32, u32) {
        let payload = a
            .data()
            .iter()
            .zip(b.data())
            .map(|(x, y)| (x ^ y).count_ones())
            .sum();
        ((a.id() ^ b.id()).count_ones(), payload)
    }

    #[test]
    fn corruption_flips_exactly_one_payload_bit() {
        let bus = InProcessBus::new(FaultInjection {
            seed: 3,
            corruption: 1.0,
            corrupt_max_bits: 1,
            corrupt_id: false,
            ..FaultInjection::NONE
        });
        let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
        let sent = Frame::new(0x200, &[0x5A; 32]).unwrap();
        for _ in 0..100 {
            a.transmit(&sent).unwrap();
            bus.deliver();
            let got = drain(&mut b);
            assert_eq!(got.len(), 1);
            assert_eq!(got[0].data().len(), 32, "FD length preserved");
            assert_eq!(flipped_bits(&got[0], &sent), (0, 1));
        }
    }

    /// 1 to 3 distinct bits over identifier and payload, every count and both places hit, the
    /// rate as configured, the same for the same seed.
    #[test]
    fn corruption_flips_one_to_three_bits_of_identifier_and_payload() {
        let run = || {
            let bus = InProcessBus::new(FaultInjection {
                seed: 5,
                corruption: 0.3,
                ..FaultInjection::NONE
            });
            let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
            let sent = Frame::new(0x101, &[0xA5; 8]).unwrap();
            let mut by_count = [0u32; 4];
            let (mut id_hit, mut payload_hit) = (0, 0);
            for _ in 0..10_000 {
                a.transmit(&sent).unwrap();
                bus.deliver();
                let got = drain(&mut b);
                assert_eq!(got.len(), 1, "corruption never loses a frame");
                let (i, p) = flipped_bits(&got[0], &sent);
                assert!(i + p <= 3);
                by_count[(i + p) as usize] += 1;
                id_hit += u32::from(i > 0);
                payload_hit += u32::from(p > 0);
                assert_eq!(got[0].data().len(), 8);
            }
            (bus.counters(), by_count, id_hit, payload_hit)
        };
        let (c, by_count, id_hit, payload_hit) = run();
        assert_eq!(
            (c, by_count, id_hit, payload_hit),
            run(),
            "same seed, same faults"
        );
        assert_eq!(u64::from(10_000 - by_count[0]), c.corrupted);
        assert_eq!(u64::from(id_hit), c.corrupted_id);
        // Binomial σ = sqrt(0.3·0.7/10000) ≈ 0.0046: ±5σ.
        let rate = c.corrupted as f64 / 10_000.0;
        assert!((rate - 0.3).abs() < 0.023, "corruption rate {rate}");
        // Each of 1, 2, 3 flips about a third of the time.
        for (k, n) in by_count.iter().enumerate().skip(1) {
            let share = f64::from(*n) / c.corrupted as f64;
            assert!((share - 1.0 / 3.0).abs() < 0.06, "{k} flips: {share}");
        }
        // 11 of the 75 positions are the identifier's.
        assert!(id_hit > 0 && payload_hit > id_hit);
    }

    /// The corruption draw is made for every delivery, whether corruption is on or not, and only
    /// an actual corruption draws more: a corruption rate too small to strike loses the same
    /// frames as none.
    #[test]
    fn corruption_leaves_the_loss_pattern_alone() {
        let lost = |corruption| {
            let bus = InProcessBus::new(FaultInjection {
                seed: 9,
                loss: 0.1,
                corruption,
                ..FaultInjection::NONE
            });
            let (mut a, mut b) = (bus.attach("a"), bus.attach("b"));
            (0..2_000u32)
                .map(|i| {
                    a.transmit(&f(0x100, i as u8)).unwrap();
                    bus.deliver();
                    drain(&mut b).is_empty()
                })
                .collect::<Vec<bool>>()
        };
        let without = lost(0.0);
        assert!(without.iter().any(|&l| l));
        assert_eq!(without, lost(1e-9));
    }

    /// Corrupted protocol frames are rejected by the receiver's decoder, never taken for a
    /// message, with 1–3 flips anywhere: the E2E check end to end over this bus.
    #[test]
    fn corrupted_protocol_frames_are_rejected_by_the_decoder() {
        use protocol::{DecodeError, Header, Message, Node, SensorReadings};
        let bus = InProcessBus::new(FaultInjection {
            seed: 21,
            corruption: 0.5,
            ..FaultInjection::NONE
        });
        let (mut plant, mut rcc) = (bus.attach("plant"), bus.attach("rcc"));
        let (mut ok, mut rejected) = (0, 0);
        for tick in 0..4_000u32 {
            let m = Message::Sensor(
                Node::Rcc,
                SensorReadings {
                    header: Header {
                        alive: tick as u8,
                        tick,
                    },
                    counts: [tick as i32, -(tick as i32), 7],
                    drive_fault: false,
                },
            );
            let sent = m.encode().unwrap();
            plant.transmit(&sent).unwrap();
            bus.deliver();
            for got in drain(&mut rcc) {
                match Message::decode(&got) {
                    Ok(d) => {
                        assert_eq!(got, sent, "only an unchanged frame decodes");
                        assert_eq!(d, m);
                        ok += 1;
                    }
                    Err(DecodeError::E2e { .. } | DecodeError::UnknownId(_)) => rejected += 1,
                    Err(e) => panic!("rejected, but not by the E2E check: {e}"),
                }
            }
        }
        let c = bus.counters();
        assert_eq!(rejected, c.corrupted);
        assert_eq!(ok + rejected, 4_000);
        assert!(c.corrupted > 1_500 && c.corrupted_id > 100, "{c:?}");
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
