//! The routing functions agree with the layout table for every identifier: each node's own IDs
//! carry the right wire type and name that node as sender (the sensor frame: as its only
//! receiver), every per-node message of the plan is some node's, the acceptance rule is the
//! table's receiver list, and every row round-trips: a message of the row's kind and node is
//! sent under the row's identifier and decodes back to itself.

mod common;

use protocol::layout::{MessageKind, Signal};
use protocol::{
    ActuatorCommand, AgentStatus, EncodeError, HolePose, Message, MessageId, Node, PegState,
    SensorReadings, Telemetry, WireSize,
};

/// A per-node lookup, the wire type its IDs carry, and whether the node is the sender (else the
/// only receiver).
struct Lookup {
    name: &'static str,
    of: fn(Node) -> Option<MessageId>,
    signals: &'static [Signal],
    node_sends: bool,
}

fn lookups() -> [Lookup; 6] {
    [
        Lookup {
            name: "sensor",
            of: Node::sensor_id,
            signals: SensorReadings::SIGNALS,
            node_sends: false,
        },
        Lookup {
            name: "actuator",
            of: Node::actuator_id,
            signals: ActuatorCommand::SIGNALS,
            node_sends: true,
        },
        Lookup {
            name: "status",
            of: Node::status_id,
            signals: AgentStatus::SIGNALS,
            node_sends: true,
        },
        Lookup {
            name: "heartbeat",
            of: |n| Some(n.heartbeat_id()),
            signals: protocol::Heartbeat::SIGNALS,
            node_sends: true,
        },
        Lookup {
            name: "telemetry",
            of: Node::telemetry_id,
            signals: Telemetry::SIGNALS,
            node_sends: true,
        },
        Lookup {
            name: "cooperation",
            of: Node::cooperation_id,
            signals: &[],
            node_sends: true,
        },
    ]
}

fn owner(id: MessageId, node_sends: bool) -> Option<Node> {
    if node_sends {
        id.layout().sender
    } else {
        match id.layout().receivers {
            [only] => Some(*only),
            _ => None,
        }
    }
}

#[test]
fn each_nodes_ids_name_it_in_the_table_with_the_right_wire_type() {
    for l in lookups() {
        for node in Node::ALL {
            let Some(id) = (l.of)(*node) else { continue };
            assert_eq!(
                owner(id, l.node_sends),
                Some(*node),
                "{} of {node:?}",
                l.name
            );
            if l.name == "cooperation" {
                let s = id.layout().signals;
                assert!(s == HolePose::SIGNALS || s == PegState::SIGNALS, "{id:?}");
            } else {
                assert_eq!(id.layout().signals, l.signals, "{} of {node:?}", l.name);
            }
        }
    }
}

#[test]
fn every_per_node_message_of_the_table_is_found_by_its_lookup() {
    for id in MessageId::ALL {
        let s = id.layout().signals;
        let found = lookups().into_iter().find(|l| {
            if l.name == "cooperation" {
                s == HolePose::SIGNALS || s == PegState::SIGNALS
            } else {
                s == l.signals
            }
        });
        let Some(l) = found else { continue };
        let node = owner(id, l.node_sends).unwrap_or_else(|| panic!("{id:?} has no owner"));
        assert_eq!((l.of)(node), Some(id), "{} of {node:?}", l.name);
    }
}

#[test]
fn sender_and_acceptance_are_the_tables() {
    for id in MessageId::ALL {
        assert_eq!(id.sender(), id.layout().sender, "{id:?}");
        assert_eq!(MessageId::sender_of_raw(id.raw()), id.layout().sender);
        for node in Node::ALL {
            assert_eq!(
                id.accepts(*node),
                id.layout().receivers.contains(node),
                "{id:?} at {node:?}"
            );
        }
    }
    assert_eq!(MessageId::sender_of_raw(0x7FF), None);
    // What the agents' acceptance filters rely on.
    for agent in [Node::Rcc, Node::Cpu] {
        assert!(!MessageId::ActuatorRcc.accepts(agent));
        assert!(!MessageId::ActuatorCpu.accepts(agent));
        assert!(MessageId::EmergencyStop.accepts(agent));
        let other = agent.peer().unwrap();
        assert!(agent.sensor_id().unwrap().accepts(agent));
        assert!(!other.sensor_id().unwrap().accepts(agent));
        assert!(other.cooperation_id().unwrap().accepts(agent));
    }
}

#[test]
fn peers_are_the_two_machines() {
    assert_eq!(Node::Rcc.peer(), Some(Node::Cpu));
    assert_eq!(Node::Cpu.peer(), Some(Node::Rcc));
    assert_eq!(Node::Plant.peer(), None);
    assert_eq!(Node::Plant.status_id(), None);
    assert_eq!(Node::Plant.heartbeat_id(), MessageId::HeartbeatPlant);
}

/// The samples (hand-written, one per identifier, `common::samples`) against the table: each
/// row's kind and node are its sample's variant and node, the sample is sent under the row's
/// identifier and decodes back to itself, and the table's lookup finds the row.
#[test]
fn every_row_of_the_table_round_trips() {
    let samples = common::samples();
    assert_eq!(samples.len(), MessageId::ALL.len());
    for ((name, m), id) in samples.iter().zip(MessageId::ALL) {
        let l = id.layout();
        assert_eq!(l.name, *name);
        assert_eq!((m.kind(), m.node()), (l.kind, l.node), "{id:?}");
        assert_eq!(MessageId::of(l.kind, l.node), Some(id));
        assert_eq!(m.id(), Ok(id));
        let f = m.encode().unwrap();
        assert_eq!(f.id(), id.raw());
        assert_eq!(Message::decode(&f).unwrap(), *m, "{id:?}");
    }
}

#[test]
fn the_table_has_no_message_for_a_node_that_does_not_send_it() {
    for kind in [
        MessageKind::Sensor,
        MessageKind::Actuator,
        MessageKind::Status,
        MessageKind::Telemetry,
    ] {
        assert_eq!(MessageId::of(kind, Some(Node::Plant)), None, "{kind:?}");
        assert_eq!(MessageId::of(kind, None), None, "{kind:?}");
    }
    assert_eq!(MessageId::of(MessageKind::HolePose, Some(Node::Cpu)), None);
    let s = common::samples()[3].1;
    let Message::Sensor(_, readings) = s else {
        panic!("sample 3 is a sensor frame: {s:?}")
    };
    assert_eq!(
        Message::Sensor(Node::Plant, readings).id(),
        Err(EncodeError::InvalidNode)
    );
}

#[test]
fn machines_are_indexed_in_order() {
    assert_eq!(Node::MACHINES, [Node::Rcc, Node::Cpu]);
    assert_eq!(Node::Rcc.machine_index(), Some(0));
    assert_eq!(Node::Cpu.machine_index(), Some(1));
    assert_eq!(Node::Plant.machine_index(), None);
}
