//! Encoding into a frame in place gives the frame `encode` returns, whatever the slot held.
use protocol::{AgentState, Frame, Header, Heartbeat, Message, Node, Telemetry};

fn messages() -> [Message; 2] {
    let header = Header {
        alive: 7,
        tick: 1234,
    };
    [
        Message::Heartbeat(
            Node::Rcc,
            Heartbeat {
                header,
                state: AgentState::FineMotion,
            },
        ),
        Message::Telemetry(
            Node::Cpu,
            Telemetry {
                header,
                error: [1.0e-3, -2.0e-3, 0.5],
                effort: [-3.0, 4.0, 0.25],
                activation: 1.0, // on the 1/255 grid, so it decodes back exactly
            },
        ),
    ]
}

#[test]
fn encode_into_a_used_slot_is_encode() {
    for m in messages() {
        // A slot that held a longer frame of another identifier.
        let mut slot = Frame::new(0x501, &[0xA5; 64]).unwrap();
        m.encode_into(&mut slot).unwrap();
        assert_eq!(slot, m.encode().unwrap(), "{m:?}");
        assert_eq!(Message::decode(&slot).unwrap(), m);
    }
}

#[test]
fn encode_into_refuses_what_encode_refuses() {
    let mut bad = messages()[1];
    if let Message::Telemetry(_, t) = &mut bad {
        t.error[0] = f32::NAN;
    }
    let mut slot = Frame::default();
    assert_eq!(bad.encode_into(&mut slot), bad.encode().map(|_| ()));
    assert!(bad.encode_into(&mut slot).is_err());
}
