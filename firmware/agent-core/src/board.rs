//! What the firmware needs from a board. Peripherals that embedded-hal 1.0 covers (PWM duty,
//! GPIO) go through its traits; encoders and the CAN FD port, which it does not cover, through
//! the small traits here. hal-sim implements them for the HIL; an MCU board later.

use embedded_hal::digital::OutputPin;
use embedded_hal::pwm::SetDutyCycle;
use protocol::Frame;

/// An incremental/absolute position encoder on one actuator, read as signed counts from the
/// actuator's zero.
pub trait Encoder {
    type Error: core::fmt::Debug;
    fn count(&mut self) -> Result<i32, Self::Error>;
}

/// A CAN FD port carrying [`Frame`]s (11-bit identifiers).
pub trait CanTransport {
    type Error: core::fmt::Debug;
    /// Queues a frame for transmission. A full queue is an error, never a block.
    fn transmit(&mut self, frame: &Frame) -> Result<(), Self::Error>;
    /// Takes the next received frame, if any, without blocking.
    fn receive(&mut self) -> Result<Option<Frame>, Self::Error>;
}

/// One actuator's drive interface: a current-mode servo drive whose current command is a PWM duty
/// (magnitude), a direction pin (sign) and an enable pin.
pub struct Drive<P, D, E> {
    pub pwm: P,
    pub dir: D,
    pub enable: E,
}

/// Errors from a drive's peripherals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveError {
    Pwm,
    Pin,
}

impl<P: SetDutyCycle, D: OutputPin, E: OutputPin> Drive<P, D, E> {
    /// Applies a signed current command as a fraction of peak current. Non-finite values and
    /// anything outside [-1, 1] are clamped (non-finite → 0): the drive never sees garbage.
    pub fn apply(&mut self, command: f32, enable: bool) -> Result<(), DriveError> {
        let c = if command.is_finite() {
            command.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let c = if enable { c } else { 0.0 };
        let max = self.pwm.max_duty_cycle();
        // Round to the nearest duty step; |c| ≤ 1 so this cannot exceed max.
        let duty = libm::roundf(libm::fabsf(c) * f32::from(max)) as u16;
        if c < 0.0 {
            self.dir.set_low().map_err(|_| DriveError::Pin)?;
        } else {
            self.dir.set_high().map_err(|_| DriveError::Pin)?;
        }
        self.pwm
            .set_duty_cycle(duty.min(max))
            .map_err(|_| DriveError::Pwm)?;
        if enable {
            self.enable.set_high().map_err(|_| DriveError::Pin)
        } else {
            self.enable.set_low().map_err(|_| DriveError::Pin)
        }
    }
}

/// Largest number of received frames handed to the agent in one tick.
pub const RX_CAPACITY: usize = 16;

/// Most `receive` calls per tick: bounds the work even when the bus floods. Frames left in the
/// transport are picked up next tick.
pub const RX_DRAIN_LIMIT: usize = 2 * RX_CAPACITY;

/// The peripherals one agent's board provides: three actuator drives, three encoders, a CAN port.
pub struct BoardIo<P, D, E, Enc, Can> {
    pub drives: [Drive<P, D, E>; 3],
    pub encoders: [Enc; 3],
    pub can: Can,
}

/// What happened on the board during one tick (all counts are of this tick only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TickReport {
    /// Frames handed to the agent.
    pub rx_frames: u8,
    /// Frames received but dropped because the buffer was full (the lowest-priority ones, i.e.
    /// highest identifiers, are the ones dropped).
    pub rx_dropped: u8,
    /// Receive calls that returned an error (draining stops at the first one).
    pub rx_errors: u8,
    /// True if the drain limit was reached: more frames may be waiting.
    pub rx_limit_reached: bool,
    /// Frames transmitted.
    pub tx_frames: u8,
    /// Frames the transport refused (queue full or bus error); the others were still sent.
    pub tx_errors: u8,
}

/// Board faults that stop a tick. On any of them the drives have been disabled (best effort).
/// Receive and transmit errors do not stop a tick: they are counted in the [`TickReport`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoardError<EncE> {
    /// Encoder `index` could not be read; the agent was not ticked.
    Encoder { index: u8, error: EncE },
    /// Drive `index` refused its command.
    Drive { index: u8, error: DriveError },
}

/// Keeps a received frame in a bounded buffer; when full, the lowest-priority frame (highest CAN
/// identifier, as bus arbitration would rank it) is the one dropped. Returns true if a frame was
/// dropped.
fn keep_frame(buf: &mut heapless::Vec<Frame, RX_CAPACITY>, frame: Frame) -> bool {
    match buf.push(frame) {
        Ok(()) => false,
        Err(frame) => {
            let worst = buf
                .iter()
                .enumerate()
                .max_by_key(|(_, f)| f.id())
                .map(|(i, f)| (i, f.id()));
            if let Some((i, id)) = worst
                && frame.id() < id
                && let Some(slot) = buf.get_mut(i)
            {
                *slot = frame;
            }
            true
        }
    }
}

fn disable_all<P: SetDutyCycle, D: OutputPin, E: OutputPin>(drives: &mut [Drive<P, D, E>; 3]) {
    for d in drives.iter_mut() {
        // Best effort: a failing drive must not keep the others from being disabled.
        let _ = d.apply(0.0, false);
    }
}

/// One board tick: read the encoders, drain the received frames (bounded), tick the agent, apply
/// its drive commands and transmit its frames.
pub fn run_tick<P, D, E, Enc, Can, A>(
    io: &mut BoardIo<P, D, E, Enc, Can>,
    agent: &mut A,
    now_us: u64,
) -> Result<TickReport, BoardError<Enc::Error>>
where
    P: SetDutyCycle,
    D: OutputPin,
    E: OutputPin,
    Enc: Encoder,
    Can: CanTransport,
    A: crate::io::Agent,
{
    let mut report = TickReport::default();
    let mut counts = [0i32; 3];
    for (i, (enc, c)) in io.encoders.iter_mut().zip(counts.iter_mut()).enumerate() {
        match enc.count() {
            Ok(v) => *c = v,
            Err(error) => {
                disable_all(&mut io.drives);
                return Err(BoardError::Encoder {
                    index: i as u8,
                    error,
                });
            }
        }
    }

    let mut rx: heapless::Vec<Frame, RX_CAPACITY> = heapless::Vec::new();
    let mut calls = 0;
    loop {
        if calls >= RX_DRAIN_LIMIT {
            report.rx_limit_reached = true;
            break;
        }
        calls += 1;
        match io.can.receive() {
            Ok(Some(f)) => {
                if keep_frame(&mut rx, f) {
                    report.rx_dropped = report.rx_dropped.saturating_add(1);
                }
            }
            Ok(None) => break,
            Err(_) => {
                report.rx_errors = report.rx_errors.saturating_add(1);
                break;
            }
        }
    }
    report.rx_frames = rx.len() as u8;

    let mut out = crate::io::TickOutput::disabled();
    agent.tick(
        &crate::io::TickInput {
            now_us,
            counts,
            rx: &rx,
        },
        &mut out,
    );

    for (i, (drive, duty)) in io.drives.iter_mut().zip(out.duty.iter()).enumerate() {
        if let Err(error) = drive.apply(*duty, out.enable) {
            disable_all(&mut io.drives);
            return Err(BoardError::Drive {
                index: i as u8,
                error,
            });
        }
    }

    for f in out.tx.iter() {
        match io.can.transmit(f) {
            Ok(()) => report.tx_frames = report.tx_frames.saturating_add(1),
            Err(_) => report.tx_errors = report.tx_errors.saturating_add(1),
        }
    }
    Ok(report)
}
