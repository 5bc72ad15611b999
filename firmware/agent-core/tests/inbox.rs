//! What each agent's inbox keeps of one tick's frames: what it receives by the protocol's table
//! (its own sensor frame, the peer's cooperation frame, the supervisor's frames), nothing of the
//! other machine's control loop or its own cooperation frame, and undecodable frames counted.

use agent_core::inbox::Inbox;
use protocol::{
    AgentState, Frame, Header, HolePose, Message, Node, PegState, Phase, SensorReadings,
    SupervisorCommand,
};

fn header(tick: u32) -> Header {
    Header { tick, alive: 0 }
}

fn sensor(node: Node, c0: i32) -> Frame {
    Message::Sensor(
        node,
        SensorReadings {
            header: header(4),
            counts: [c0, 0, 0],
            drive_fault: false,
        },
    )
    .encode()
    .unwrap()
}

fn hole(tick: u32) -> Frame {
    Message::HolePose(HolePose {
        header: header(tick),
        mouth: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        state: AgentState::GrossMotion,
        aligned: false,
    })
    .encode()
    .unwrap()
}

fn peg(tick: u32) -> Frame {
    Message::PegState(PegState {
        header: header(tick),
        turn: [0.0; 3],
        distance_z: 0.01,
        state: AgentState::GrossMotion,
        phase: Phase::Approach,
    })
    .encode()
    .unwrap()
}

fn tick_frames() -> Vec<Frame> {
    vec![
        sensor(Node::Rcc, 11),
        sensor(Node::Cpu, 22),
        hole(3),
        peg(3),
        Message::SupervisorCommand(SupervisorCommand {
            header: header(4),
            command: protocol::Command::Arm,
        })
        .encode()
        .unwrap(),
    ]
}

#[test]
fn the_translator_keeps_the_hole_pose_and_the_command_and_leaves_the_sensor_frames_to_the_board() {
    let inbox = Inbox::parse(Node::Rcc, &tick_frames());
    assert_eq!(inbox.hole.map(|h| h.header.tick), Some(3));
    assert!(inbox.peg.is_none());
    assert_eq!(inbox.commands.as_slice(), &[protocol::Command::Arm]);
    assert_eq!(inbox.rejected, 0);
}

#[test]
fn the_wrist_keeps_the_peg_state_and_the_command_and_leaves_the_sensor_frames_to_the_board() {
    let inbox = Inbox::parse(Node::Cpu, &tick_frames());
    assert_eq!(inbox.peg.map(|p| p.header.tick), Some(3));
    assert!(inbox.hole.is_none());
    assert_eq!(inbox.commands.as_slice(), &[protocol::Command::Arm]);
    assert_eq!(inbox.rejected, 0);
}

#[test]
fn the_newest_cooperation_frame_wins_and_undecodable_frames_are_counted() {
    let garbage = Frame::new(0x200, &[0xAA; 32]).unwrap();
    let unknown = Frame::new(0x7FF, &[0; 8]).unwrap();
    let inbox = Inbox::parse(Node::Rcc, &[hole(7), hole(5), garbage, unknown]);
    assert_eq!(inbox.hole.map(|h| h.header.tick), Some(7));
    assert_eq!(inbox.rejected, 2);
}

#[test]
fn the_nodes_own_sensor_frames_are_left_to_the_board_undecoded() {
    // The board's latch (`hil_sensor`) decodes and checks them; the inbox does not spend a
    // second E2E check on them. A corrupt one is therefore not the inbox's to count, while a
    // corrupt frame under any other identifier still is.
    let mut corrupt_own = sensor(Node::Rcc, 11);
    let mut corrupt_other = hole(3);
    for f in [&mut corrupt_own, &mut corrupt_other] {
        let mut bytes = f.data().to_vec();
        bytes[5] ^= 0x10;
        *f = Frame::new(f.id(), &bytes).unwrap();
    }
    let inbox = Inbox::parse(Node::Rcc, &[corrupt_own, corrupt_other]);
    assert!(inbox.hole.is_none());
    assert_eq!(inbox.rejected, 1, "only the hole pose is counted");
    let inbox = Inbox::parse(Node::Cpu, &[sensor(Node::Rcc, 1)]);
    assert_eq!(inbox.rejected, 0, "another node's sensor frame is ignored");
}
