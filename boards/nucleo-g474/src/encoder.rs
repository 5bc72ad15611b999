//! The three encoders: TIM2, TIM3 and TIM4 in encoder mode (x4, both edges of both channels),
//! each read as embassy's 16-bit `Qei` count and extended here to signed 32-bit counts from the
//! position at power-up (which must be the actuator's zero: there is no homing).

use agent_core::board::Encoder;
use core::convert::Infallible;
use embassy_stm32::timer::GeneralInstance4Channel;
use embassy_stm32::timer::qei::Qei;

/// One encoder timer, its count extended by the wrapping difference from the last read: exact
/// while it moves less than 32 767 counts between two reads (at 1 kHz, 32.7 M counts/s).
pub struct QeiEncoder<T: GeneralInstance4Channel + 'static> {
    qei: Qei<'static, T>,
    last: u16,
    count: i32,
}

impl<T: GeneralInstance4Channel> QeiEncoder<T> {
    /// Starts counting from the timer's present value as 0.
    pub fn new(qei: Qei<'static, T>) -> Self {
        let last = qei.count();
        Self {
            qei,
            last,
            count: 0,
        }
    }
}

impl<T: GeneralInstance4Channel> Encoder for QeiEncoder<T> {
    type Error = Infallible;

    fn count(&mut self) -> Result<i32, Infallible> {
        let now = self.qei.count();
        let step = now.wrapping_sub(self.last) as i16;
        self.last = now;
        self.count = self.count.wrapping_add(i32::from(step));
        Ok(self.count)
    }
}
