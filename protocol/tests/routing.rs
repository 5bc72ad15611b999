//! The routing functions agree with the layout table for every identifier: each node's own IDs
//! carry the right wire type and name that node as sender (the sensor frame: as its only
//! receiver), every per-node message of the plan is some node's, and the acceptance rule is the
//! table's receiver list.

use protocol::layout::Signal;
use protocol::{
    ActuatorCommand, AgentStatus, HolePose, MessageId, Node, PegState, SensorReadings, Telemetry,
    WireSize,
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
