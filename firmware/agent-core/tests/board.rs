//! The board step with embedded-hal-mock drives: clock, encoders and their samples read, frames
//! drained (bounded, by priority), fault inputs and controller state read, agent ticked,
//! duties/direction/enable applied, frames sent, every error path.

use agent_core::board::{
    ActiveLow, BoardError, BoardIo, CanController, CanTransport, Drive, DriveError, Drives,
    Encoder, NoFaultPin, RX_CAPACITY, RX_DRAIN_LIMIT, SampleSource, Samples, TickClock,
    TickSampler, run_tick,
};
use agent_core::{Agent, CanState, SampleStamp, TickInput, TickOutput};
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
    state: CanState,
}
impl CanController for Can {
    fn state(&mut self) -> CanState {
        self.state
    }
}

/// A clock at a fixed time.
struct Clock(u64);
impl TickClock for Clock {
    fn now_us(&mut self) -> u64 {
        self.0
    }
}

/// Hands over the stamps it was given, once.
#[derive(Default)]
struct Stamps(Vec<SampleStamp>);
impl SampleSource for Stamps {
    fn take_samples(&mut self, _now_us: u64, out: &mut Samples) {
        for s in self.0.drain(..) {
            let _ = out.push(s);
        }
    }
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

/// What the agent was given.
type Seen = (u64, [i32; 3], Vec<Frame>, Vec<SampleStamp>, bool, CanState);

/// Records its input, answers with a fixed output.
struct Fake {
    out: TickOutput,
    seen: Option<Seen>,
}
impl Agent for Fake {
    fn tick(&mut self, i: &TickInput<'_>, out: &mut TickOutput) {
        self.seen = Some((
            i.now_us,
            i.counts,
            i.rx.to_vec(),
            i.samples.to_vec(),
            i.drive_fault,
            i.can,
        ));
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

type Io = BoardIo<[Drive<Pwm, Pin, Pin>; 3], [Enc; 3], Can, Clock, Stamps>;

fn io(drives: [(Pwm, Pin, Pin); 3], enc: [Result<i32, EncErr>; 3]) -> (Io, Vec<(Pwm, Pin, Pin)>) {
    let clones = drives.to_vec();
    let drives = drives.map(|(pwm, dir, enable)| Drive {
        pwm,
        dir,
        enable,
        fault: NoFaultPin,
    });
    (
        BoardIo {
            drives,
            encoders: enc.map(Enc),
            can: Can::default(),
            clock: Clock(0),
            sampler: Stamps::default(),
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
    io.can.state = CanState::ErrorPassive;
    io.clock = Clock(7000);
    let stamp = SampleStamp { tick: 7, seq: 3 };
    io.sampler.0.push(stamp);
    let mut agent = Fake {
        out: out([0.5, -0.25, 2.0], true, &[frame(0x300), frame(0x500)]),
        seen: None,
    };
    let r = run_tick(&mut io, &mut agent).unwrap();
    let (now, counts, rx, samples, drive_fault, can) = agent.seen.unwrap();
    assert_eq!((now, counts), (7000, [10, -20, 30]));
    assert_eq!(rx, vec![frame(0x100), frame(0x200)]);
    assert_eq!(samples, vec![stamp]);
    assert!(!drive_fault);
    assert_eq!(can, CanState::ErrorPassive);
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
    run_tick(&mut io, &mut agent).unwrap();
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
    let r = run_tick(&mut io, &mut agent).unwrap();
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
    let r = run_tick(&mut io, &mut agent).unwrap();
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
    let r = run_tick(&mut io, &mut agent).unwrap();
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
    let e = run_tick(&mut io, &mut agent).unwrap_err();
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
    let e = run_tick(&mut io, &mut agent).unwrap_err();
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

/// A drive whose PWM, direction and enable are each their own type, and an active-low fault pin.
struct Duty(u16);
impl embedded_hal::pwm::ErrorType for Duty {
    type Error = core::convert::Infallible;
}
impl embedded_hal::pwm::SetDutyCycle for Duty {
    fn max_duty_cycle(&self) -> u16 {
        100
    }
    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Self::Error> {
        self.0 = duty;
        Ok(())
    }
}

/// Issue 14: each drive's peripherals may be their own types (a tuple of three), and the fault
/// inputs are read every tick, an active-low one through `ActiveLow`.
#[test]
fn drives_of_different_types_and_their_fault_inputs() {
    let fault = Pin::new(&[PinT::get(State::Low)]);
    let mut drives = (
        Drive {
            pwm: Duty(0),
            dir: Pin::new(&[PinT::set(State::Low)]),
            enable: Pin::new(&[PinT::set(State::High)]),
            fault: ActiveLow(fault),
        },
        drive_with_mock(250, true),
        Drive {
            pwm: Duty(0),
            dir: Pin::new(&[PinT::set(State::High)]),
            enable: Pin::new(&[PinT::set(State::High)]),
            fault: NoFaultPin,
        },
    );
    assert!(drives.faulted(), "nFAULT low is a fault");
    drives.apply(&[-0.5, 0.25, 1.0], true).unwrap();
    assert_eq!((drives.0.pwm.0, drives.2.pwm.0), (50, 100));
    drives.0.dir.done();
    drives.0.enable.done();
    drives.0.fault.0.done();
    drives.1.pwm.done();
    drives.1.dir.done();
    drives.1.enable.done();
    drives.2.dir.done();
    drives.2.enable.done();
}

fn drive_with_mock(duty: u16, enable: bool) -> Drive<Pwm, Pin, Pin> {
    let (pwm, dir, en) = drive(duty, true, enable);
    Drive {
        pwm,
        dir,
        enable: en,
        fault: NoFaultPin,
    }
}

/// The drive-fault level the agent gets is the drives' fault inputs.
#[test]
fn a_drive_fault_input_reaches_the_agent() {
    let (io, mocks) = io(
        [
            drive(0, true, false),
            drive(0, true, false),
            drive(0, true, false),
        ],
        [Ok(0), Ok(0), Ok(0)],
    );
    let mut agent = Fake {
        out: out([0.0; 3], false, &[]),
        seen: None,
    };
    let mut io = BoardIo {
        drives: io.drives.map(|d| Drive {
            pwm: d.pwm,
            dir: d.dir,
            enable: d.enable,
            fault: Pin::new(&[PinT::get(State::High)]),
        }),
        encoders: io.encoders,
        can: io.can,
        clock: io.clock,
        sampler: io.sampler,
    };
    run_tick(&mut io, &mut agent).unwrap();
    assert!(agent.seen.unwrap().4);
    for d in io.drives.iter_mut() {
        d.fault.done();
    }
    done(mocks);
}

/// A board that samples at every tick stamps each with the tick of its clock.
#[test]
fn a_tick_sampler_stamps_each_tick_by_the_clock() {
    let mut s = TickSampler::new(1000);
    let mut out = Samples::new();
    s.take_samples(300_999, &mut out);
    s.take_samples(301_000, &mut out);
    assert_eq!(
        &out[..],
        &[
            SampleStamp {
                tick: 300,
                seq: 300u32 as u8
            },
            SampleStamp {
                tick: 301,
                seq: 301u32 as u8
            }
        ]
    );
}
