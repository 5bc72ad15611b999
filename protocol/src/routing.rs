//! Who sends and who takes each message, and which identifier each node's messages go under —
//! all read from the layout table ([`MessageId::layout`]). Boards (acceptance filters, bus
//! monitors), agents (the frames they stamp), the encoder ([`crate::Message::id`]) and the
//! decoder ask here instead of spelling the plan out again.

use crate::ids::{MessageId, Node};
use crate::layout::MessageKind;

/// Slots of [`BY_KIND`] per kind: no node, then one per [`Node`].
const NODE_SLOTS: usize = 1 + Node::ALL.len();

const fn node_slot(node: Option<Node>) -> usize {
    match node {
        None => 0,
        Some(n) => 1 + n as usize,
    }
}

/// The identifier of each (kind, node) the table has, built from the table at compile time. The
/// build fails if two rows name the same message, or a per-node row names no node.
const BY_KIND: [[Option<MessageId>; NODE_SLOTS]; MessageKind::ALL.len()] = {
    let mut table = [[None; NODE_SLOTS]; MessageKind::ALL.len()];
    let mut i = 0;
    while i < MessageId::ALL.len() {
        let id = MessageId::ALL[i];
        let l = id.layout();
        assert!(l.node.is_some() == l.kind.is_per_node());
        let slot = &mut table[l.kind as usize][node_slot(l.node)];
        assert!(slot.is_none(), "two identifiers for one message");
        *slot = Some(id);
        i += 1;
    }
    table
};

// Every node sends a heartbeat (what `Node::heartbeat_id` relies on).
const _: () = {
    let mut i = 0;
    while i < Node::ALL.len() {
        assert!(BY_KIND[MessageKind::Heartbeat as usize][node_slot(Some(Node::ALL[i]))].is_some());
        i += 1;
    }
};

impl MessageId {
    /// The identifier of the message of `kind` that names `node` (`None` for the kinds there is
    /// one of); `None` if the plan has no such message (e.g. a sensor frame for the plant).
    pub fn of(kind: MessageKind, node: Option<Node>) -> Option<MessageId> {
        BY_KIND
            .get(kind as usize)
            .and_then(|row| row.get(node_slot(node)))
            .copied()
            .flatten()
    }

    /// The node that sends this message (`None`: any node may, e.g. the emergency stop).
    pub const fn sender(self) -> Option<Node> {
        self.layout().sender
    }

    /// The nodes that act on this message.
    pub const fn receivers(self) -> &'static [Node] {
        self.layout().receivers
    }

    /// Whether `node` acts on this message: what its acceptance filter lets through.
    pub fn accepts(self, node: Node) -> bool {
        self.receivers().contains(&node)
    }

    /// The sender of the message with raw identifier `raw` (`None` for an identifier outside the
    /// plan or a message any node may send).
    pub fn sender_of_raw(raw: u16) -> Option<Node> {
        MessageId::from_raw(raw).and_then(MessageId::sender)
    }
}

impl Node {
    /// The two machines (the agents), in the order per-machine arrays keep them.
    pub const MACHINES: [Node; 2] = [Node::Rcc, Node::Cpu];

    /// This machine's place in [`Node::MACHINES`] (`None` for the plant).
    pub fn machine_index(self) -> Option<usize> {
        Self::MACHINES.iter().position(|&n| n == self)
    }

    /// The other machine (`None` for the plant).
    pub const fn peer(self) -> Option<Node> {
        match self {
            Node::Rcc => Some(Node::Cpu),
            Node::Cpu => Some(Node::Rcc),
            Node::Plant => None,
        }
    }

    /// The plant's sensor frame for this machine.
    pub fn sensor_id(self) -> Option<MessageId> {
        MessageId::of(MessageKind::Sensor, Some(self))
    }

    /// This machine's drive commands to the plant.
    pub fn actuator_id(self) -> Option<MessageId> {
        MessageId::of(MessageKind::Actuator, Some(self))
    }

    /// This machine's cooperation frame to its peer.
    pub fn cooperation_id(self) -> Option<MessageId> {
        MessageId::ALL.into_iter().find(|id| {
            let l = id.layout();
            l.kind.is_cooperation() && l.sender == Some(self)
        })
    }

    /// This machine's status frame.
    pub fn status_id(self) -> Option<MessageId> {
        MessageId::of(MessageKind::Status, Some(self))
    }

    /// This node's heartbeat.
    pub fn heartbeat_id(self) -> MessageId {
        // Every node has one (proved at compile time above): the fallback is never taken.
        MessageId::of(MessageKind::Heartbeat, Some(self)).unwrap_or(MessageId::HeartbeatPlant)
    }

    /// This machine's telemetry stream.
    pub fn telemetry_id(self) -> Option<MessageId> {
        MessageId::of(MessageKind::Telemetry, Some(self))
    }
}
