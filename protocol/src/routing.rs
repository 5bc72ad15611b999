//! Who sends and who takes each message, read from the layout table ([`MessageId::layout`]), and
//! each node's own identifiers. Boards (acceptance filters, bus monitors) and agents (the frames
//! they stamp) ask here instead of spelling the plan out again.

use crate::ids::{MessageId, Node};

impl MessageId {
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
    /// The other machine (`None` for the plant).
    pub const fn peer(self) -> Option<Node> {
        match self {
            Node::Rcc => Some(Node::Cpu),
            Node::Cpu => Some(Node::Rcc),
            Node::Plant => None,
        }
    }

    /// The plant's sensor frame for this machine.
    pub const fn sensor_id(self) -> Option<MessageId> {
        match self {
            Node::Rcc => Some(MessageId::SensorRcc),
            Node::Cpu => Some(MessageId::SensorCpu),
            Node::Plant => None,
        }
    }

    /// This machine's drive commands to the plant.
    pub const fn actuator_id(self) -> Option<MessageId> {
        match self {
            Node::Rcc => Some(MessageId::ActuatorRcc),
            Node::Cpu => Some(MessageId::ActuatorCpu),
            Node::Plant => None,
        }
    }

    /// This machine's cooperation frame to its peer.
    pub const fn cooperation_id(self) -> Option<MessageId> {
        match self {
            Node::Rcc => Some(MessageId::PegState),
            Node::Cpu => Some(MessageId::HolePose),
            Node::Plant => None,
        }
    }

    /// This machine's status frame.
    pub const fn status_id(self) -> Option<MessageId> {
        match self {
            Node::Rcc => Some(MessageId::StatusRcc),
            Node::Cpu => Some(MessageId::StatusCpu),
            Node::Plant => None,
        }
    }

    /// This node's heartbeat.
    pub const fn heartbeat_id(self) -> MessageId {
        match self {
            Node::Plant => MessageId::HeartbeatPlant,
            Node::Rcc => MessageId::HeartbeatRcc,
            Node::Cpu => MessageId::HeartbeatCpu,
        }
    }

    /// This machine's telemetry stream.
    pub const fn telemetry_id(self) -> Option<MessageId> {
        match self {
            Node::Rcc => Some(MessageId::TelemetryRcc),
            Node::Cpu => Some(MessageId::TelemetryCpu),
            Node::Plant => None,
        }
    }
}
