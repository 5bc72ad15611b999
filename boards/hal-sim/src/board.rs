//! A simulated agent board: three PWM channels (embedded-hal 1.0 `SetDutyCycle`), direction and
//! enable pins (`OutputPin`), three encoders (the project's `Encoder` trait) and a clock.
//!
//! The peripherals are handles onto one shared register file, as on a real MCU: the firmware
//! drives them through the traits, and the board turns the register state into the `Actuator`
//! frame for the plant (duty with the sign from the direction pin, enable = all three enable pins
//! high), and writes the plant's `Sensor` frames into the encoder registers.

use agent_core::board::{Drive, Encoder};
use core::convert::Infallible;
use embedded_hal::digital::{ErrorType as PinErrorType, OutputPin};
use embedded_hal::pwm::{ErrorType as PwmErrorType, SetDutyCycle};
use protocol::{ActuatorCommand, Header, SensorReadings};
use std::cell::RefCell;
use std::rc::Rc;

/// PWM resolution: a 170 MHz timer at 20 kHz (STM32G474 class) counts to 8500.
pub const PWM_MAX_DUTY: u16 = 8500;

/// The board's register file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Registers {
    pub duty: [u16; 3],
    pub dir: [bool; 3],
    pub enable: [bool; 3],
    pub counts: [i32; 3],
    pub drive_fault: bool,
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

/// The simulated drive type the firmware sees.
pub type SimDrive = Drive<SimPwm, SimPin, SimPin>;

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
        })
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
        *self.regs.borrow()
    }

    /// The board's clock \[µs\] (set by the plant's sensor frames: the plant owns time).
    pub fn now_us(&self) -> u64 {
        self.regs.borrow().time_us
    }

    /// Latches the plant's sensor frame into the encoder registers and the clock.
    pub fn apply_sensor(&self, s: &SensorReadings, period_us: u32) {
        let mut r = self.regs.borrow_mut();
        r.counts = s.counts;
        r.drive_fault = s.drive_fault;
        r.time_us = u64::from(s.header.tick) * u64::from(period_us);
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
    fn sensor_frames_feed_the_encoders_and_the_clock() {
        let board = SimBoard::new();
        let mut enc = board.encoders();
        let s = SensorReadings {
            header: Header { tick: 42, alive: 0 },
            counts: [1, -2, i32::MAX],
            drive_fault: true,
        };
        board.apply_sensor(&s, 1000);
        assert_eq!(enc[0].count().unwrap(), 1);
        assert_eq!(enc[1].count().unwrap(), -2);
        assert_eq!(enc[2].count().unwrap(), i32::MAX);
        assert_eq!(board.now_us(), 42_000);
        assert!(board.registers().drive_fault);
    }
}
