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
