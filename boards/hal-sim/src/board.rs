//! A simulated agent board: three PWM channels (embedded-hal 1.0 `SetDutyCycle`), direction and
//! enable pins (`OutputPin`), drive-fault inputs (`InputPin`), three encoders (the project's
//! `Encoder` trait), the control clock (`TickClock`) and the encoder sampling (`SampleSource`).
//!
//! The peripherals are handles onto one shared register file, as on a real MCU: the firmware
//! drives them through the traits, and the board turns the register state into the `Actuator`
//! frame for the plant (duty with the sign from the direction pin, enable = all three enable pins
//! high). The host writes what the plant's `Sensor` frames bring into the registers: the counts,
//! the sample stamps and the drive-fault level ([`agent_core::hil_sensor`]), and the clock.

use agent_core::board::{Drive, Encoder, SampleSource, Samples, TickClock};
use agent_core::io::SampleStamp;
use core::convert::Infallible;
use embedded_hal::digital::{ErrorType as PinErrorType, InputPin, OutputPin};
use embedded_hal::pwm::{ErrorType as PwmErrorType, SetDutyCycle};
use protocol::{ActuatorCommand, Header};
use std::cell::RefCell;
use std::rc::Rc;

/// PWM resolution: a 170 MHz timer at 20 kHz (STM32G474 class) counts to 8500.
pub const PWM_MAX_DUTY: u16 = 8500;

/// The board's register file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Registers {
    pub duty: [u16; 3],
    pub dir: [bool; 3],
    pub enable: [bool; 3],
    pub counts: [i32; 3],
    /// The drives' fault level (one line for the three: the plant's sensor frame has one flag).
    pub drive_fault: bool,
    /// Stamps of the samples of the current tick.
    pub samples: Samples,
    /// Simulated time of the current tick \[µs\].
    pub time_us: u64,
}

type Shared = Rc<RefCell<Registers>>;

/// One PWM channel.
pub struct SimPwm {
    regs: Shared,
    ch: usize,
}

impl PwmErrorType for SimPwm {
    type Error = Infallible;
}

impl SetDutyCycle for SimPwm {
    fn max_duty_cycle(&self) -> u16 {
        PWM_MAX_DUTY
    }

    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        if let Some(d) = self.regs.borrow_mut().duty.get_mut(self.ch) {
            *d = duty.min(PWM_MAX_DUTY);
        }
        Ok(())
    }
}

/// Which pin of a drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PinKind {
    Dir,
    Enable,
}

/// A direction or enable output pin.
pub struct SimPin {
    regs: Shared,
    ch: usize,
    kind: PinKind,
}

impl SimPin {
    fn set(&mut self, level: bool) {
        let mut r = self.regs.borrow_mut();
        let slot = match self.kind {
            PinKind::Dir => r.dir.get_mut(self.ch),
            PinKind::Enable => r.enable.get_mut(self.ch),
        };
        if let Some(s) = slot {
            *s = level;
        }
    }
}

impl PinErrorType for SimPin {
    type Error = Infallible;
}

impl OutputPin for SimPin {
    fn set_low(&mut self) -> Result<(), Infallible> {
        self.set(false);
        Ok(())
    }

    fn set_high(&mut self) -> Result<(), Infallible> {
        self.set(true);
        Ok(())
    }
}

/// One actuator's encoder.
pub struct SimEncoder {
    regs: Shared,
    ch: usize,
}

impl Encoder for SimEncoder {
    type Error = Infallible;

    fn count(&mut self) -> Result<i32, Infallible> {
        Ok(self.regs.borrow().counts.get(self.ch).copied().unwrap_or(0))
    }
}

/// A drive's fault output (all three read the board's one drive-fault line).
pub struct SimFaultPin {
    regs: Shared,
}

impl PinErrorType for SimFaultPin {
    type Error = Infallible;
}

impl InputPin for SimFaultPin {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(self.regs.borrow().drive_fault)
    }

    fn is_low(&mut self) -> Result<bool, Infallible> {
        Ok(!self.regs.borrow().drive_fault)
    }
}

/// The board's control clock (set by the host each tick: the simulation owns time).
pub struct SimClock {
    regs: Shared,
}

impl TickClock for SimClock {
    fn now_us(&mut self) -> u64 {
        self.regs.borrow().time_us
    }
}

/// The board's encoder sampling: the stamps the host latched for this tick (taken once).
pub struct SimSampler {
    regs: Shared,
}

impl SampleSource for SimSampler {
    fn take_samples(&mut self, _now_us: u64, out: &mut Samples) {
        for s in self.regs.borrow_mut().samples.drain(..) {
            let _ = out.push(s);
        }
    }
}

/// The simulated drive type the firmware sees.
pub type SimDrive = Drive<SimPwm, SimPin, SimPin, SimFaultPin>;

/// A simulated agent board.
#[derive(Clone, Default)]
pub struct SimBoard {
    regs: Shared,
}

impl SimBoard {
    pub fn new() -> Self {
        Self::default()
    }

    /// The three drives (PWM + direction + enable per actuator).
    pub fn drives(&self) -> [SimDrive; 3] {
        core::array::from_fn(|ch| Drive {
            pwm: SimPwm {
                regs: self.regs.clone(),
                ch,
            },
            dir: SimPin {
                regs: self.regs.clone(),
                ch,
                kind: PinKind::Dir,
            },
            enable: SimPin {
                regs: self.regs.clone(),
                ch,
                kind: PinKind::Enable,
            },
            fault: SimFaultPin {
                regs: self.regs.clone(),
            },
        })
    }

    /// The control clock.
    pub fn clock(&self) -> SimClock {
        SimClock {
            regs: self.regs.clone(),
        }
    }

    /// The encoder sampling.
    pub fn sampler(&self) -> SimSampler {
        SimSampler {
            regs: self.regs.clone(),
        }
    }

    /// The three encoders.
    pub fn encoders(&self) -> [SimEncoder; 3] {
        core::array::from_fn(|ch| SimEncoder {
            regs: self.regs.clone(),
            ch,
        })
    }

    /// A copy of the register file.
    pub fn registers(&self) -> Registers {
        self.regs.borrow().clone()
    }

    /// The board's clock \[µs\].
    pub fn now_us(&self) -> u64 {
        self.regs.borrow().time_us
    }

    /// Sets the clock for the tick about to run \[µs\].
    pub fn set_time(&self, time_us: u64) {
        self.regs.borrow_mut().time_us = time_us;
    }

    /// Latches a plant's reading into the encoder registers.
    pub fn latch_counts(&self, counts: [i32; 3]) {
        self.regs.borrow_mut().counts = counts;
    }

    /// The stamps of this tick's samples and the drive-fault level (from the plant's sensor
    /// frames: [`agent_core::hil_sensor::SensorLatch`]).
    pub fn set_samples(&self, samples: &[SampleStamp], drive_fault: bool) {
        let mut r = self.regs.borrow_mut();
        r.samples.clear();
        for s in samples {
            let _ = r.samples.push(*s);
        }
        r.drive_fault = drive_fault;
    }

    /// The actuator command the drive registers currently encode; `frames`: the frames sent
    /// before it in this tick (the frame closes the tick).
    pub fn actuator_command(&self, header: Header, frames: u8) -> ActuatorCommand {
        let r = self.regs.borrow();
        let duty = core::array::from_fn(|i| {
            let mag = f32::from(r.duty[i]) / f32::from(PWM_MAX_DUTY);
            if r.dir[i] { mag } else { -mag }
        });
        ActuatorCommand {
            header,
            duty,
            enable: r.enable.iter().all(|&e| e),
            frames,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drive_commands_become_the_actuator_frame() {
        let board = SimBoard::new();
        let mut drives = board.drives();
        drives[0].apply(0.5, true).unwrap();
        drives[1].apply(-0.25, true).unwrap();
        drives[2].apply(1.0, true).unwrap();
        let c = board.actuator_command(Header::default(), 0);
        assert!(c.enable);
        // Duty resolution is 1/8500.
        let want = [0.5, -0.25, 1.0];
        for (got, want) in c.duty.iter().zip(want) {
            assert!((got - want).abs() <= 0.5 / 8500.0 + 1e-7, "{got} vs {want}");
        }
    }

    #[test]
    fn any_disabled_drive_disables_the_command() {
        let board = SimBoard::new();
        let mut drives = board.drives();
        drives[0].apply(0.5, true).unwrap();
        drives[1].apply(0.5, false).unwrap();
        drives[2].apply(0.5, true).unwrap();
        let c = board.actuator_command(Header::default(), 0);
        assert!(!c.enable);
        assert_eq!(c.duty[1], 0.0, "a disabled drive gets zero duty");
    }

    #[test]
    fn the_registers_feed_the_encoders_clock_samples_and_fault_pins() {
        use agent_core::board::{DriveChannel, Encoder};
        let board = SimBoard::new();
        let mut enc = board.encoders();
        let mut drives = board.drives();
        let (mut clock, mut sampler) = (board.clock(), board.sampler());
        board.latch_counts([1, -2, i32::MAX]);
        board.set_time(42_000);
        let stamp = SampleStamp { tick: 42, seq: 7 };
        board.set_samples(&[stamp], true);
        assert_eq!(enc[0].count().unwrap(), 1);
        assert_eq!(enc[1].count().unwrap(), -2);
        assert_eq!(enc[2].count().unwrap(), i32::MAX);
        assert_eq!(clock.now_us(), 42_000);
        assert!(drives.iter_mut().all(|d| d.faulted()));
        let mut got = Samples::new();
        sampler.take_samples(42_000, &mut got);
        assert_eq!(&got[..], &[stamp]);
        let mut again = Samples::new();
        sampler.take_samples(42_000, &mut again);
        assert!(again.is_empty(), "a sample is taken once");
    }
}
