//! Every transition of the agent's mode machine, and every refusal.

use agent_core::mode::{ModeMachine, Refused};
use protocol::{AgentState as S, Command as C, FaultReason as F};

fn at(state: S) -> ModeMachine {
    let mut s = ModeMachine::default();
    match state {
        S::Idle => {}
        S::Ready => {
            s.command(C::Arm, true).unwrap();
        }
        S::GrossMotion => {
            s.command(C::Arm, true).unwrap();
            s.command(C::Start, true).unwrap();
        }
        S::FineMotion => {
            s.command(C::Arm, true).unwrap();
            s.command(C::Start, true).unwrap();
            assert!(s.to_fine());
        }
        S::Inserted => {
            s.command(C::Arm, true).unwrap();
            s.command(C::Start, true).unwrap();
            assert!(s.to_fine());
            assert!(s.to_inserted());
        }
        S::Fault => s.trip(F::PlantSilent),
    }
    assert_eq!(s.state(), state);
    s
}

const ALL: [S; 6] = [
    S::Idle,
    S::Ready,
    S::GrossMotion,
    S::FineMotion,
    S::Inserted,
    S::Fault,
];

#[test]
fn commands_from_every_state() {
    // (command, from) → expected state or refusal, with preconditions met.
    for from in ALL {
        for c in [C::Arm, C::Start, C::Stop, C::Reset] {
            let mut s = at(from);
            let r = s.command(c, true);
            let expected = match (c, from) {
                (C::Arm, S::Idle) => Ok(S::Ready),
                (C::Start, S::Ready) => Ok(S::GrossMotion),
                (C::Stop, S::Ready | S::GrossMotion | S::FineMotion | S::Inserted) => Ok(S::Ready),
                (C::Reset, S::Fault) => Ok(S::Idle),
                _ => Err(Refused::WrongState),
            };
            assert_eq!(r, expected, "{c:?} from {from:?}");
            if expected.is_err() {
                assert_eq!(s.state(), from, "a refused command changed the state");
            }
        }
    }
}

#[test]
fn preconditions_refuse_arm_start_and_reset() {
    let mut s = at(S::Idle);
    assert_eq!(s.command(C::Arm, false), Err(Refused::NotReady));
    assert_eq!(s.state(), S::Idle);
    let mut s = at(S::Ready);
    assert_eq!(s.command(C::Start, false), Err(Refused::NotReady));
    assert_eq!(s.state(), S::Ready);
    let mut s = at(S::Fault);
    assert_eq!(s.command(C::Reset, false), Err(Refused::NotReady));
    assert_eq!(s.state(), S::Fault);
    assert_eq!(s.fault(), F::PlantSilent);
    assert_eq!(s.command(C::Reset, true), Ok(S::Idle));
    assert_eq!(s.fault(), F::None);
}

#[test]
fn fault_from_every_state_keeps_the_first_reason() {
    for from in ALL {
        let mut s = at(from);
        s.trip(F::ForceLimit);
        assert_eq!(s.state(), S::Fault);
        s.trip(F::NonFinite);
        let first = if from == S::Fault {
            F::PlantSilent
        } else {
            F::ForceLimit
        };
        assert_eq!(s.fault(), first, "from {from:?}");
        assert!(!s.drives_active());
    }
}

#[test]
fn automatic_transitions_only_from_their_state() {
    for from in ALL {
        let mut s = at(from);
        assert_eq!(s.to_fine(), from == S::GrossMotion, "to_fine from {from:?}");
        let mut s = at(from);
        assert_eq!(
            s.to_inserted(),
            from == S::FineMotion,
            "to_inserted from {from:?}"
        );
        let mut s = at(from);
        let moving = matches!(from, S::GrossMotion | S::FineMotion | S::Inserted);
        assert_eq!(s.hold(), moving, "hold from {from:?}");
        if moving {
            assert_eq!(s.state(), S::Ready);
        }
    }
}

#[test]
fn change_flag_is_reported_once() {
    let mut s = ModeMachine::default();
    assert!(!s.take_changed());
    s.command(C::Arm, true).unwrap();
    assert!(s.take_changed());
    assert!(!s.take_changed());
    assert!(s.drives_active());
}
