//! A CAN bus between threads with asynchronous delivery, for testing the process runners (plant
//! and agents each on their own thread, as on SocketCAN) without a kernel CAN interface.
//!
//! It has the ordering a real multi-core host gives a vcan interface, made adversarial on purpose:
//! one sender's frames reach each receiver in send order, but different senders' frames reach a
//! receiver in no fixed order — each (sender → receiver) path may hold its frames back by a
//! configurable delay, so a frame sent later by one node can overtake an earlier one of another.
//! That is the race the lockstep has to be immune to (see [`crate::host`]); a run over this bus
//! must give the in-process trajectory.
//!
//! Broadcast as on SocketCAN without `CAN_RAW_RECV_OWN_MSGS`: every node but the sender. Waiting
//! is on the wall clock (it is a transport between threads, like a socket), never in the plant.

use crate::error::TransportError;
use crate::port::BusPort;
use agent_core::board::{CanController, CanTransport};
use agent_core::io::CanState;
use protocol::Frame;
use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// How long a frame from `from` to `to` is held back (node names as attached).
pub type DelayRule = dyn Fn(&str, &str, &Frame) -> Duration + Send + Sync;

struct Path {
    from: usize,
    /// frames in send order, each with the instant it may be received
    queue: VecDeque<(Instant, Frame)>,
}

struct Node {
    name: String,
    /// one path per other sender (per-sender order kept)
    paths: Vec<Path>,
}

struct Shared {
    nodes: Mutex<Vec<Node>>,
    arrived: Condvar,
    delay: Box<DelayRule>,
    /// one sender's frames reach a receiver in send order (else a held frame of a sender is
    /// overtaken by its later, unheld ones: a sender that moved between CPUs on vcan)
    sender_order: bool,
}

/// The bus; attach one [`ThreadPort`] per node (ports are `Send`).
#[derive(Clone)]
pub struct ThreadBus {
    shared: Arc<Shared>,
}

impl Default for ThreadBus {
    fn default() -> Self {
        Self::with_delay(|_, _, _| Duration::ZERO)
    }
}

impl ThreadBus {
    /// A bus whose (sender → receiver) paths hold frames back by `delay(from, to, frame)`.
    pub fn with_delay(
        delay: impl Fn(&str, &str, &Frame) -> Duration + Send + Sync + 'static,
    ) -> Self {
        Self::build(Box::new(delay), true)
    }

    /// As [`ThreadBus::with_delay`], but one sender's held frames are overtaken by its later
    /// unheld ones too (per-sender order is not kept).
    pub fn reordering(
        delay: impl Fn(&str, &str, &Frame) -> Duration + Send + Sync + 'static,
    ) -> Self {
        Self::build(Box::new(delay), false)
    }

    fn build(delay: Box<DelayRule>, sender_order: bool) -> Self {
        Self {
            shared: Arc::new(Shared {
                nodes: Mutex::new(Vec::new()),
                arrived: Condvar::new(),
                delay,
                sender_order,
            }),
        }
    }

    /// Adds a node.
    pub fn attach(&self, name: &str) -> ThreadPort {
        let mut nodes = lock(&self.shared);
        nodes.push(Node {
            name: name.to_owned(),
            paths: Vec::new(),
        });
        ThreadPort {
            shared: Arc::clone(&self.shared),
            index: nodes.len() - 1,
        }
    }
}

fn lock(shared: &Shared) -> MutexGuard<'_, Vec<Node>> {
    // a thread that panicked while holding the lock left the queues consistent (every update
    // is a single push or pop): keep going
    shared.nodes.lock().unwrap_or_else(|e| e.into_inner())
}

/// One node's port on a [`ThreadBus`].
pub struct ThreadPort {
    shared: Arc<Shared>,
    index: usize,
}

impl ThreadPort {
    /// The earliest-released frame due now in `me`'s queues, or the instant the next one is due.
    fn take(me: &mut Node, now: Instant) -> Result<Frame, Option<Instant>> {
        let mut best: Option<(usize, Instant)> = None;
        for (i, p) in me.paths.iter().enumerate() {
            if let Some(&(at, _)) = p.queue.front()
                && best.is_none_or(|(_, b)| at < b)
            {
                best = Some((i, at));
            }
        }
        match best {
            Some((i, at)) if at <= now => me.paths[i].queue.pop_front().map(|(_, f)| f).ok_or(None),
            Some((_, at)) => Err(Some(at)),
            None => Err(None),
        }
    }
}

impl CanTransport for ThreadPort {
    type Error = TransportError;

    fn transmit(&mut self, frame: &Frame) -> Result<(), TransportError> {
        let now = Instant::now();
        let mut nodes = lock(&self.shared);
        let from = nodes[self.index].name.clone();
        for (i, node) in nodes.iter_mut().enumerate() {
            if i == self.index {
                continue;
            }
            let hold = (self.shared.delay)(&from, &node.name, frame);
            let path = match node.paths.iter().position(|p| p.from == self.index) {
                Some(p) => &mut node.paths[p],
                None => {
                    node.paths.push(Path {
                        from: self.index,
                        queue: VecDeque::new(),
                    });
                    let last = node.paths.len() - 1;
                    &mut node.paths[last]
                }
            };
            if self.shared.sender_order {
                // never before this sender's previous frame: one sender's order is kept
                let at = path
                    .queue
                    .back()
                    .map_or(now + hold, |&(prev, _)| prev.max(now + hold));
                path.queue.push_back((at, *frame));
            } else {
                // kept sorted by release time (ties in send order)
                let at = now + hold;
                let pos = path.queue.partition_point(|&(a, _)| a <= at);
                path.queue.insert(pos, (at, *frame));
            }
        }
        drop(nodes);
        self.shared.arrived.notify_all();
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Frame>, TransportError> {
        let mut nodes = lock(&self.shared);
        Ok(Self::take(&mut nodes[self.index], Instant::now()).ok())
    }
}

/// The thread bus models no bus errors: always error active.
impl CanController for ThreadPort {
    fn state(&mut self) -> CanState {
        CanState::ErrorActive
    }
}

impl BusPort for ThreadPort {
    fn receive_timeout(&mut self, timeout: Duration) -> Result<Option<Frame>, TransportError> {
        let deadline = Instant::now() + timeout;
        // Look and sleep under one lock: a frame sent between looking and sleeping would
        // otherwise notify nobody, and the receiver would sleep to its deadline.
        let mut nodes = lock(&self.shared);
        loop {
            let now = Instant::now();
            let next = match Self::take(&mut nodes[self.index], now) {
                Ok(f) => return Ok(Some(f)),
                Err(next) => next,
            };
            if now >= deadline {
                return Ok(None);
            }
            // sleep until a frame is sent or the next held one is due
            let until = next.map_or(deadline, |n| n.min(deadline));
            nodes = self
                .shared
                .arrived
                .wait_timeout(nodes, until.saturating_duration_since(now))
                .unwrap_or_else(|e| e.into_inner())
                .0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u16, b: u8) -> Frame {
        Frame::new(id, &[b; 8]).unwrap()
    }

    #[test]
    fn broadcast_reaches_every_other_node_in_send_order() {
        let bus = ThreadBus::default();
        let mut a = bus.attach("a");
        let mut b = bus.attach("b");
        let mut c = bus.attach("c");
        a.transmit(&f(0x300, 1)).unwrap();
        a.transmit(&f(0x100, 2)).unwrap();
        assert_eq!(a.receive().unwrap(), None, "not to the sender");
        for p in [&mut b, &mut c] {
            assert_eq!(p.receive().unwrap(), Some(f(0x300, 1)));
            assert_eq!(p.receive().unwrap(), Some(f(0x100, 2)));
            assert_eq!(p.receive().unwrap(), None);
        }
    }

    #[test]
    fn a_held_path_is_overtaken_by_another_sender_but_keeps_its_own_order() {
        let hold = Duration::from_millis(30);
        let bus = ThreadBus::with_delay(
            move |from, _, _| {
                if from == "slow" { hold } else { Duration::ZERO }
            },
        );
        let mut slow = bus.attach("slow");
        let mut fast = bus.attach("fast");
        let mut rx = bus.attach("rx");
        let t0 = Instant::now();
        slow.transmit(&f(0x200, 1)).unwrap();
        slow.transmit(&f(0x201, 2)).unwrap();
        fast.transmit(&f(0x100, 3)).unwrap();
        let got: Vec<Frame> = (0..3)
            .map(|_| rx.receive_timeout(Duration::from_secs(5)).unwrap().unwrap())
            .collect();
        assert_eq!(got, vec![f(0x100, 3), f(0x200, 1), f(0x201, 2)]);
        assert!(t0.elapsed() >= hold, "the held frames waited their delay");
        assert_eq!(rx.receive_timeout(Duration::from_millis(1)).unwrap(), None);
    }

    #[test]
    fn a_receiver_on_another_thread_is_woken_by_a_send() {
        let bus = ThreadBus::default();
        let mut tx = bus.attach("tx");
        let mut rx = bus.attach("rx");
        let t = std::thread::spawn(move || rx.receive_timeout(Duration::from_secs(10)).unwrap());
        std::thread::sleep(Duration::from_millis(20));
        tx.transmit(&f(0x123, 9)).unwrap();
        assert_eq!(t.join().unwrap(), Some(f(0x123, 9)));
    }

    #[test]
    fn a_reordering_bus_lets_a_senders_later_frame_overtake_its_held_one() {
        let bus = ThreadBus::reordering(|_, _, f| {
            if f.id() == 0x300 {
                Duration::from_millis(20)
            } else {
                Duration::ZERO
            }
        });
        let mut tx = bus.attach("tx");
        let mut rx = bus.attach("rx");
        tx.transmit(&f(0x300, 1)).unwrap();
        tx.transmit(&f(0x110, 2)).unwrap();
        let got: Vec<Frame> = (0..2)
            .map(|_| rx.receive_timeout(Duration::from_secs(5)).unwrap().unwrap())
            .collect();
        assert_eq!(got, vec![f(0x110, 2), f(0x300, 1)]);
    }

    #[test]
    fn threadbus_lost_wakeup_a_frame_sent_while_the_receiver_looks_wakes_it() {
        // Ping-pong between two threads, each receive with a long timeout. Before the fix a
        // frame sent between the receiver's look and its sleep woke nobody, and that round trip
        // lasted the whole timeout; now no receive may run to it.
        const TIMEOUT: Duration = Duration::from_secs(10);
        const ROUNDS: u32 = 50_000;
        let bus = ThreadBus::default();
        let mut a = bus.attach("a");
        let mut b = bus.attach("b");
        let t0 = Instant::now();
        let echo = std::thread::spawn(move || {
            for _ in 0..ROUNDS {
                let f = b.receive_timeout(TIMEOUT).unwrap().expect("ping");
                b.transmit(&f).unwrap();
            }
        });
        for i in 0..ROUNDS {
            a.transmit(&f(0x123, i as u8)).unwrap();
            assert_eq!(a.receive_timeout(TIMEOUT).unwrap(), Some(f(0x123, i as u8)));
        }
        echo.join().unwrap();
        assert!(
            t0.elapsed() < TIMEOUT,
            "a receive waited out its timeout with a frame sent ({:?})",
            t0.elapsed()
        );
    }
}
