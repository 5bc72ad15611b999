//! What the firmware needs from a board. Peripherals that embedded-hal 1.0 covers (PWM duty,
//! GPIO in and out) go through its traits; what it does not cover — encoders, the CAN FD port and
//! its controller state, the control clock and the encoder sampling — through the small traits
//! here. hal-sim implements them for the HIL (deriving the clock, the samples and the drive-fault
//! level from the plant's frames on the bus); an MCU board from its timers and pins
//! (`boards/nucleo-g474`). [`run_tick`] is the same code on both.
//!
//! Each of a machine's three drives and encoders may be its own type (on an MCU each sits on its
//! own timer channel and pins): [`Drives`] and [`Encoders`] are implemented for tuples of three
//! as well as for arrays.

use crate::io::{CanState, MAX_SAMPLES, SampleStamp};
use embedded_hal::digital::{ErrorType as PinErrorType, InputPin, OutputPin};
use embedded_hal::pwm::SetDutyCycle;
use protocol::Frame;

/// An incremental/absolute position encoder on one actuator, read as signed counts from the
/// actuator's zero.
pub trait Encoder {
    type Error: core::fmt::Debug;
    fn count(&mut self) -> Result<i32, Self::Error>;
}

/// A machine's three encoders.
pub trait Encoders {
    type Error: core::fmt::Debug;
    /// All three counts; on an error, the index of the encoder that failed (the others after it
    /// are not read).
    fn counts(&mut self) -> Result<[i32; 3], (u8, Self::Error)>;
}

impl<E: Encoder> Encoders for [E; 3] {
    type Error = E::Error;
    fn counts(&mut self) -> Result<[i32; 3], (u8, E::Error)> {
        let mut c = [0i32; 3];
        for (i, (e, v)) in self.iter_mut().zip(c.iter_mut()).enumerate() {
            *v = e.count().map_err(|err| (i as u8, err))?;
        }
        Ok(c)
    }
}

impl<A, B, C> Encoders for (A, B, C)
where
    A: Encoder,
    B: Encoder<Error = A::Error>,
    C: Encoder<Error = A::Error>,
{
    type Error = A::Error;
    fn counts(&mut self) -> Result<[i32; 3], (u8, A::Error)> {
        let a = self.0.count().map_err(|e| (0, e))?;
        let b = self.1.count().map_err(|e| (1, e))?;
        let c = self.2.count().map_err(|e| (2, e))?;
        Ok([a, b, c])
    }
}

/// A CAN FD port carrying [`Frame`]s (11-bit identifiers).
pub trait CanTransport {
    type Error: core::fmt::Debug;
    /// Queues a frame for transmission. A full queue is an error, never a block.
    fn transmit(&mut self, frame: &Frame) -> Result<(), Self::Error>;
    /// Takes the next received frame, if any, without blocking.
    fn receive(&mut self) -> Result<Option<Frame>, Self::Error>;
}

/// The CAN controller's fault-confinement state (the FDCAN's `PSR.EP`/`PSR.BO`, SocketCAN's
/// error frames, the in-process bus's model).
pub trait CanController {
    fn state(&mut self) -> CanState;
}

/// The board's control clock: monotonic time of the current tick \[µs\] (HIL: the simulation's
/// tick × period; an MCU: its hardware timer).
pub trait TickClock {
    fn now_us(&mut self) -> u64;
}

/// When the machine's encoders were sampled: the plant's liveness as the agent sees it. The
/// stamps of the samples taken since the previous tick, oldest first — one per tick normally,
/// none when a sample was lost, several when late ones came in together (HIL: the plant's
/// sensor frames; an MCU: one per control tick from its timer).
pub trait SampleSource {
    /// Appends this tick's stamps to `out` (at most its capacity; the rest are dropped).
    fn take_samples(&mut self, now_us: u64, out: &mut Samples);
}

/// One tick's sample stamps.
pub type Samples = heapless::Vec<SampleStamp, MAX_SAMPLES>;

/// The sample source of a board that samples its encoders itself at every control tick: one
/// stamp per tick, numbered by the clock (`now_us / period_us`), its sequence byte the tick's
/// low byte (so a missed tick shows as a gap, as a lost frame would).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickSampler {
    period_us: u32,
}

impl TickSampler {
    /// A sampler for a control period of `period_us` (0 counts as 1).
    pub fn new(period_us: u32) -> Self {
        Self {
            period_us: period_us.max(1),
        }
    }
}

impl SampleSource for TickSampler {
    fn take_samples(&mut self, now_us: u64, out: &mut Samples) {
        let tick = (now_us / u64::from(self.period_us)) as u32;
        let _ = out.push(SampleStamp {
            tick,
            seq: tick as u8,
        });
    }
}

/// One actuator's drive interface: a current-mode servo drive whose current command is a PWM duty
/// (magnitude), a direction pin (sign) and an enable pin, and its fault output (high = fault;
/// wrap an active-low one in [`ActiveLow`], use [`NoFaultPin`] for a drive without one).
pub struct Drive<P, D, E, F = NoFaultPin> {
    pub pwm: P,
    pub dir: D,
    pub enable: E,
    pub fault: F,
}

/// Errors from a drive's peripherals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveError {
    Pwm,
    Pin,
}

/// The fault input of a drive that has none: never signals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoFaultPin;

impl PinErrorType for NoFaultPin {
    type Error = core::convert::Infallible;
}

impl InputPin for NoFaultPin {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        Ok(false)
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        Ok(true)
    }
}

/// An input whose active level is low (an open-drain `nFAULT`): reads high when the pin is low.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ActiveLow<P>(pub P);

impl<P: InputPin> PinErrorType for ActiveLow<P> {
    type Error = P::Error;
}

impl<P: InputPin> InputPin for ActiveLow<P> {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        self.0.is_low()
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        self.0.is_high()
    }
}

/// One drive as [`run_tick`] uses it.
pub trait DriveChannel {
    /// Applies a signed current command as a fraction of peak current (see [`Drive::apply`]).
    fn apply(&mut self, command: f32, enable: bool) -> Result<(), DriveError>;
    /// Whether the drive signals a fault; a fault input that cannot be read counts as one.
    fn faulted(&mut self) -> bool;
}

impl<P: SetDutyCycle, D: OutputPin, E: OutputPin, F: InputPin> Drive<P, D, E, F> {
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

impl<P: SetDutyCycle, D: OutputPin, E: OutputPin, F: InputPin> DriveChannel for Drive<P, D, E, F> {
    fn apply(&mut self, command: f32, enable: bool) -> Result<(), DriveError> {
        Drive::apply(self, command, enable)
    }
    fn faulted(&mut self) -> bool {
        self.fault.is_high().unwrap_or(true)
    }
}

/// A machine's three drives.
pub trait Drives {
    /// Applies the three commands in order; stops at the first drive that refuses (its index).
    fn apply(&mut self, duty: &[f32; 3], enable: bool) -> Result<(), (u8, DriveError)>;
    /// Duty 0 and enable low on all three, best effort: a failing drive does not keep the
    /// others from being disabled.
    fn disable(&mut self);
    /// Any of the three signals a fault.
    fn faulted(&mut self) -> bool;
}

impl<T: DriveChannel> Drives for [T; 3] {
    fn apply(&mut self, duty: &[f32; 3], enable: bool) -> Result<(), (u8, DriveError)> {
        for (i, (d, c)) in self.iter_mut().zip(duty.iter()).enumerate() {
            d.apply(*c, enable).map_err(|e| (i as u8, e))?;
        }
        Ok(())
    }
    fn disable(&mut self) {
        for d in self.iter_mut() {
            let _ = d.apply(0.0, false);
        }
    }
    fn faulted(&mut self) -> bool {
        // every input read, also after one that signals (a read may clear a latch)
        self.iter_mut().fold(false, |any, d| d.faulted() | any)
    }
}

impl<A: DriveChannel, B: DriveChannel, C: DriveChannel> Drives for (A, B, C) {
    fn apply(&mut self, duty: &[f32; 3], enable: bool) -> Result<(), (u8, DriveError)> {
        let [a, b, c] = *duty;
        self.0.apply(a, enable).map_err(|e| (0, e))?;
        self.1.apply(b, enable).map_err(|e| (1, e))?;
        self.2.apply(c, enable).map_err(|e| (2, e))
    }
    fn disable(&mut self) {
        let _ = self.0.apply(0.0, false);
        let _ = self.1.apply(0.0, false);
        let _ = self.2.apply(0.0, false);
    }
    fn faulted(&mut self) -> bool {
        let a = self.0.faulted();
        let b = self.1.faulted();
        let c = self.2.faulted();
        a | b | c
    }
}

/// Largest number of received frames handed to the agent in one tick.
pub const RX_CAPACITY: usize = 16;

/// Most `receive` calls per tick: bounds the work even when the bus floods. Frames left in the
/// transport are picked up next tick.
pub const RX_DRAIN_LIMIT: usize = 2 * RX_CAPACITY;

/// The peripherals one agent's board provides: three actuator drives, three encoders, a CAN port
/// with its controller state, the control clock and the encoder sampling.
pub struct BoardIo<Dr, En, Can, Clk, Smp> {
    pub drives: Dr,
    pub encoders: En,
    pub can: Can,
    pub clock: Clk,
    pub sampler: Smp,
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

/// Drains the received frames (bounded) into `rx`.
fn drain<Can: CanTransport>(
    can: &mut Can,
    rx: &mut heapless::Vec<Frame, RX_CAPACITY>,
    report: &mut TickReport,
) {
    for _ in 0..RX_DRAIN_LIMIT {
        match can.receive() {
            Ok(Some(f)) => {
                if keep_frame(rx, f) {
                    report.rx_dropped = report.rx_dropped.saturating_add(1);
                }
            }
            Ok(None) => return,
            Err(_) => {
                report.rx_errors = report.rx_errors.saturating_add(1);
                return;
            }
        }
    }
    report.rx_limit_reached = true;
}

/// One board tick: read the clock and the encoders; drain the received frames (bounded); read
/// the encoders' sample stamps, the drives' fault inputs and the CAN controller's state; tick
/// the agent; apply its drive commands and transmit its frames.
pub fn run_tick<Dr, En, Can, Clk, Smp, A>(
    io: &mut BoardIo<Dr, En, Can, Clk, Smp>,
    agent: &mut A,
) -> Result<TickReport, BoardError<En::Error>>
where
    Dr: Drives,
    En: Encoders,
    Can: CanTransport + CanController,
    Clk: TickClock,
    Smp: SampleSource,
    A: crate::io::Agent,
{
    let mut report = TickReport::default();
    let now_us = io.clock.now_us();
    let counts = match io.encoders.counts() {
        Ok(c) => c,
        Err((index, error)) => {
            io.drives.disable();
            return Err(BoardError::Encoder { index, error });
        }
    };
    let mut rx: heapless::Vec<Frame, RX_CAPACITY> = heapless::Vec::new();
    drain(&mut io.can, &mut rx, &mut report);
    report.rx_frames = rx.len() as u8;
    // After the drain: the HIL board's samples come with the frames it hands over.
    let mut samples = Samples::new();
    io.sampler.take_samples(now_us, &mut samples);
    let drive_fault = io.drives.faulted();
    let can = io.can.state();

    let mut out = crate::io::TickOutput::disabled();
    agent.tick(
        &crate::io::TickInput {
            now_us,
            counts,
            samples: &samples,
            drive_fault,
            can,
            rx: &rx,
        },
        &mut out,
    );

    if let Err((index, error)) = io.drives.apply(&out.duty, out.enable) {
        io.drives.disable();
        return Err(BoardError::Drive { index, error });
    }

    for f in out.tx.iter() {
        match io.can.transmit(f) {
            Ok(()) => report.tx_frames = report.tx_frames.saturating_add(1),
            Err(_) => report.tx_errors = report.tx_errors.saturating_add(1),
        }
    }
    Ok(report)
}
