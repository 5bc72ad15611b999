//! The three encoders: TIM2, TIM3 and TIM4 in encoder mode 3 (x4, both edges of both channels),
//! each read as a 16-bit count and extended here to signed 32-bit counts from the position at
//! power-up (which must be the actuator's zero: there is no homing). The registers are those
//! embassy-stm32's `Qei` wrote: CC1/CC2 inputs on TI1/TI2, rising polarity, SMS = 3, ARR 0xFFFF.

use agent_core::board::Encoder;
use core::convert::Infallible;
use stm32_metapac::timer::TimGp16;
use stm32_metapac::timer::vals::{CcmrInputCcs, Sms};

/// TIM2 seen through the 16-bit general-purpose timer's registers.
fn tim2() -> TimGp16 {
    // SAFETY: TIM2 (0x4000_0000) is a general-purpose timer whose registers are those of TIM3/4
    // (TimGp16) at the same offsets, with 32-bit CNT/ARR; only the low 16 bits are used here.
    unsafe { TimGp16::from_ptr(stm32_metapac::TIM2.as_ptr()) }
}

/// Enables the three timers' clocks.
fn enable_clocks() {
    stm32_metapac::RCC.apb1enr1().modify(|w| {
        w.set_tim2en(true);
        w.set_tim3en(true);
        w.set_tim4en(true);
    });
    // read back: the clocks are on before the first register access
    let _ = stm32_metapac::RCC.apb1enr1().read();
}

/// One encoder timer, its count extended by the wrapping difference from the last read: exact
/// while it moves less than 32 767 counts between two reads (at 1 kHz, 32.7 M counts/s).
pub struct QeiEncoder {
    tim: TimGp16,
    last: u16,
    count: i32,
}

impl QeiEncoder {
    /// Puts `tim` in encoder mode and starts counting from its present value as 0.
    fn start(tim: TimGp16) -> Self {
        tim.ccmr_input(0).modify(|w| {
            w.set_ccs(0, CcmrInputCcs::TI4);
            w.set_ccs(1, CcmrInputCcs::TI4);
        });
        tim.ccer().modify(|w| {
            w.set_cce(0, true);
            w.set_cce(1, true);
            w.set_ccp(0, false);
            w.set_ccp(1, false);
        });
        tim.smcr().modify(|w| w.set_sms(Sms::ENCODER_MODE_3));
        tim.arr().write(|w| w.set_arr(0xFFFF));
        tim.cr1().modify(|w| w.set_cen(true));
        let last = Self::read(tim);
        Self {
            tim,
            last,
            count: 0,
        }
    }

    fn read(tim: TimGp16) -> u16 {
        tim.cnt().read().cnt()
    }
}

/// TIM2, TIM3, TIM4 started (their pins are set to their alternate functions by the caller).
pub fn init() -> (QeiEncoder, QeiEncoder, QeiEncoder) {
    enable_clocks();
    (
        QeiEncoder::start(tim2()),
        QeiEncoder::start(stm32_metapac::TIM3),
        QeiEncoder::start(stm32_metapac::TIM4),
    )
}

impl Encoder for QeiEncoder {
    type Error = Infallible;

    fn count(&mut self) -> Result<i32, Infallible> {
        let now = Self::read(self.tim);
        let step = now.wrapping_sub(self.last) as i16;
        self.last = now;
        self.count = self.count.wrapping_add(i32::from(step));
        Ok(self.count)
    }
}
