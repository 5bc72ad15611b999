//! The board step with embedded-hal-mock drives: encoders read, frames drained (bounded, by
//! priority), agent ticked, duties/direction/enable applied, frames sent, every error path.

use agent_core::board::{
    BoardError, BoardIo, CanTransport, Drive, DriveError, Encoder, RX_CAPACITY, RX_DRAIN_LIMIT,
    run_tick,
};
use agent_core::{Agent, TickInput, TickOutput};
use embedded_hal_mock::eh1::MockError;
use embedded_hal_mock::eh1::digital::{Mock as Pin, State, Transaction as PinT};
use embedded_hal_mock::eh1::pwm::{Mock as Pwm, Transaction as PwmT};
use protocol::{AgentState, FaultReason, Frame, Phase};
use std::collections::VecDeque;
use std::io::ErrorKind;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct EncErr;

struct Enc(Result<i32, EncErr>);
impl Encoder for Enc {
    type Error = EncErr;
    fn count(&mut self) -> Result<i32, EncErr> {
        self.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CanErr;

#[derive(Default)]
struct Can {
    rx: VecDeque<Result<Frame, CanErr>>,
    tx: Vec<Frame>,
    refuse_tx_after: Option<usize>,
    receive_calls: usize,
}
impl CanTransport for Can {
    type Error = CanErr;
    fn transmit(&mut self, f: &Frame) -> Result<(), CanErr> {
        if self.refuse_tx_after.is_some_and(|n| self.tx.len() >= n) {
            return Err(CanErr);
        }
        self.tx.push(*f);
        Ok(())
    }
    fn receive(&mut self) -> Result<Option<Frame>, CanErr> {
        self.receive_calls += 1;
        match self.rx.pop_front() {
            Some(Ok(f)) => Ok(Some(f)),
            Some(Err(e)) => Err(e),
            None => Ok(None),
        }
    }
}

/// Records its input, answers with a fixed output.
struct Fake {
    out: TickOutput,
    seen: Option<(u64, [i32; 3], Vec<Frame>)>,
}
impl Agent for Fake {
    fn tick(&mut self, i: &TickInput<'_>, out: &mut TickOutput) {
        self.seen = Some((i.now_us, i.counts, i.rx.to_vec()));
        out.clone_from(&self.out);
    }
    fn state(&self) -> AgentState {
        AgentState::Idle
    }
    fn phase(&self) -> Phase {
        Phase::None
    }
    fn fault(&self) -> FaultReason {
        FaultReason::None
    }
}

fn frame(id: u16) -> Frame {
    Frame::new(id, &[id as u8]).unwrap()
}

/// One drive's expected transactions for `apply(cmd, enable)` with max duty 1000.
fn drive(duty: u16, dir_high: bool, enable: bool) -> (Pwm, Pin, Pin) {
    let pwm = Pwm::new(&[PwmT::max_duty_cycle(1000), PwmT::set_duty_cycle(duty)]);
    let dir = Pin::new(&[PinT::set(if dir_high { State::High } else { State::Low })]);
    let en = Pin::new(&[PinT::set(if enable { State::High } else { State::Low })]);
    (pwm, dir, en)
}

type Io = BoardIo<Pwm, Pin, Pin, Enc, Can>;

fn io(drives: [(Pwm, Pin, Pin); 3], enc: [Result<i32, EncErr>; 3]) -> (Io, Vec<(Pwm, Pin, Pin)>) {
    let clones = drives.to_vec();
    let [a, b, c] = drives.map(|(pwm, dir, enable)| Drive { pwm, dir, enable });
    let [e0, e1, e2] = enc.map(Enc);
    (
        BoardIo {
            drives: [a, b, c],
            encoders: [e0, e1, e2],
            can: Can::default(),
        },
        clones,
    )
}

fn done(mocks: Vec<(Pwm, Pin, Pin)>) {
    for (mut p, mut d, mut e) in mocks {
        p.done();
        d.done();
        e.done();
    }
}

fn out(duty: [f32; 3], enable: bool, tx: &[Frame]) -> TickOutput {
    let mut o = TickOutput::disabled();
    o.duty = duty;
    o.enable = enable;
    for f in tx {
        o.tx.push(*f).unwrap();
    }
    o
}

#[test]
fn one_tick_reads_drains_ticks_drives_and_sends() {
    // duty 0.5 → 500 of 1000, dir high; −0.25 → 250, dir low; 2.0 clamps to 1000.
    let (mut io, mocks) = io(
        [
            drive(500, true, true),
            drive(250, false, true),
            drive(1000, true, true),
        ],
        [Ok(10), Ok(-20), Ok(30)],
    );
    io.can.rx.extend([Ok(frame(0x100)), Ok(frame(0x200))]);
    let mut agent = Fake {
        out: out([0.5, -0.25, 2.0], true, &[frame(0x300), frame(0x500)]),
        seen: None,
    };
    let r = run_tick(&mut io, &mut agent, 7000).unwrap();
    let (now, counts, rx) = agent.seen.unwrap();
    assert_eq!((now, counts), (7000, [10, -20, 30]));
    assert_eq!(rx, vec![frame(0x100), frame(0x200)]);
    assert_eq!(io.can.tx, vec![frame(0x300), frame(0x500)]);
    assert_eq!(
        (
            r.rx_frames,
            r.rx_dropped,
            r.rx_errors,
            r.tx_frames,
            r.tx_errors
        ),
        (2, 0, 0, 2, 0)
    );
    assert!(!r.rx_limit_reached);
    done(mocks);
}

#[test]
fn disabled_output_drives_zero_with_enable_low() {
    let (mut io, mocks) = io(
        [
            drive(0, true, false),
            drive(0, true, false),
            drive(0, true, false),
        ],
        [Ok(0), Ok(0), Ok(0)],
    );
    // Even a non-zero duty is not applied while disabled; NaN is never applied.
    let mut agent = Fake {
        out: out([0.7, f32::NAN, -0.3], false, &[]),
        seen: None,
    };
    run_tick(&mut io, &mut agent, 0).unwrap();
    done(mocks);
}

#[test]
fn overflow_keeps_the_highest_priority_frames_and_counts_the_rest() {
    let (mut io, mocks) = io(
        [
            drive(0, true, false),
            drive(0, true, false),
            drive(0, true, false),
        ],
        [Ok(0), Ok(0), Ok(0)],
    );
    // RX_CAPACITY telemetry frames (low priority), then an emergency stop (id 0) and a sensor.
    for _ in 0..RX_CAPACITY {
        io.can.rx.push_back(Ok(frame(0x500)));
    }
    io.can.rx.push_back(Ok(frame(0x000)));
    io.can.rx.push_back(Ok(frame(0x100)));
    let mut agent = Fake {
        out: out([0.0; 3], false, &[]),
        seen: None,
    };
    let r = run_tick(&mut io, &mut agent, 0).unwrap();
    assert_eq!(r.rx_frames as usize, RX_CAPACITY);
    assert_eq!(r.rx_dropped, 2);
    let rx = agent.seen.unwrap().2;
    assert!(rx.contains(&frame(0x000)) && rx.contains(&frame(0x100)));
    assert_eq!(
        rx.iter().filter(|f| f.id() == 0x500).count(),
        RX_CAPACITY - 2
    );
    done(mocks);
}

#[test]
fn draining_is_bounded_per_tick() {
    let (mut io, mocks) = io(
        [
            drive(0, true, false),
            drive(0, true, false),
            drive(0, true, false),
        ],
        [Ok(0), Ok(0), Ok(0)],
    );
    for _ in 0..(3 * RX_DRAIN_LIMIT) {
        io.can.rx.push_back(Ok(frame(0x400)));
    }
    let mut agent = Fake {
        out: out([0.0; 3], false, &[]),
        seen: None,
    };
    let r = run_tick(&mut io, &mut agent, 0).unwrap();
    assert!(r.rx_limit_reached);
    assert_eq!(io.can.receive_calls, RX_DRAIN_LIMIT);
    assert_eq!(r.rx_dropped as usize, RX_DRAIN_LIMIT - RX_CAPACITY);
    done(mocks);
}

#[test]
fn receive_and_transmit_errors_are_counted() {
    let (mut io, mocks) = io(
        [
            drive(0, true, false),
            drive(0, true, false),
            drive(0, true, false),
        ],
        [Ok(0), Ok(0), Ok(0)],
    );
    io.can
        .rx
        .extend([Ok(frame(0x100)), Err(CanErr), Ok(frame(0x101))]);
    io.can.refuse_tx_after = Some(1);
    let mut agent = Fake {
        out: out([0.0; 3], false, &[frame(0x300), frame(0x400), frame(0x500)]),
        seen: None,
    };
    let r = run_tick(&mut io, &mut agent, 0).unwrap();
    assert_eq!((r.rx_frames, r.rx_errors), (1, 1));
    assert_eq!((r.tx_frames, r.tx_errors), (1, 2));
    done(mocks);
}

#[test]
fn encoder_error_disables_the_drives_and_skips_the_agent() {
    let (mut io, mocks) = io(
        [
            drive(0, true, false),
            drive(0, true, false),
            drive(0, true, false),
        ],
        [Ok(0), Err(EncErr), Ok(0)],
    );
    let mut agent = Fake {
        out: out([0.5; 3], true, &[]),
        seen: None,
    };
    let e = run_tick(&mut io, &mut agent, 0).unwrap_err();
    assert_eq!(
        e,
        BoardError::Encoder {
            index: 1,
            error: EncErr
        }
    );
    assert!(agent.seen.is_none());
    done(mocks);
}

#[test]
fn drive_error_disables_all_drives() {
    // Drive 1's PWM refuses: drive 0 was applied, then all three are disabled (best effort).
    let err = MockError::Io(ErrorKind::Other);
    let d0 = (
        Pwm::new(&[
            PwmT::max_duty_cycle(1000),
            PwmT::set_duty_cycle(500),
            PwmT::max_duty_cycle(1000),
            PwmT::set_duty_cycle(0),
        ]),
        Pin::new(&[PinT::set(State::High), PinT::set(State::High)]),
        Pin::new(&[PinT::set(State::High), PinT::set(State::Low)]),
    );
    let d1 = (
        Pwm::new(&[
            PwmT::max_duty_cycle(1000),
            PwmT::set_duty_cycle(500).with_error(err.clone()),
            PwmT::max_duty_cycle(1000),
            PwmT::set_duty_cycle(0),
        ]),
        Pin::new(&[PinT::set(State::High), PinT::set(State::High)]),
        Pin::new(&[PinT::set(State::Low)]),
    );
    let d2 = (
        Pwm::new(&[PwmT::max_duty_cycle(1000), PwmT::set_duty_cycle(0)]),
        Pin::new(&[PinT::set(State::High)]),
        Pin::new(&[PinT::set(State::Low)]),
    );
    let (mut io, mocks) = io([d0, d1, d2], [Ok(0), Ok(0), Ok(0)]);
    let mut agent = Fake {
        out: out([0.5; 3], true, &[frame(0x300)]),
        seen: None,
    };
    let e = run_tick(&mut io, &mut agent, 0).unwrap_err();
    assert_eq!(
        e,
        BoardError::Drive {
            index: 1,
            error: DriveError::Pwm
        }
    );
    assert!(io.can.tx.is_empty());
    done(mocks);
}
