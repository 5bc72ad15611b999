//! TIM1's three PWM channels (PA8/PA9/PA10): 20 kHz edge-aligned, the duty in 8500 steps, as
//! embedded-hal 1.0 [`SetDutyCycle`] per channel. The same registers embassy-stm32's `SimplePwm`
//! wrote: prescaler 0, ARR 8499, PWM mode 1 with preload, main output enable (TIM1 is an
//! advanced timer).

use core::convert::Infallible;
use embedded_hal::pwm::{ErrorType, SetDutyCycle};
use stm32_metapac::TIM1;
use stm32_metapac::common::{RW, Reg};
use stm32_metapac::timer::regs::Ccr1ch;
use stm32_metapac::timer::vals::Ocm;

/// PWM frequency of the drives' current command \[kHz\].
pub const PWM_KHZ: u32 = 20;
/// Timer counts per period: TIM1's clock (APB2 /1: SYSCLK) over the PWM frequency.
pub const PERIOD_COUNTS: u32 = crate::clocks::SYSCLK_HZ / (PWM_KHZ * 1000);

const _: () = {
    assert!(PERIOD_COUNTS == 8500);
    assert!(crate::clocks::SYSCLK_HZ.is_multiple_of(PWM_KHZ * 1000));
    // prescaler 0: the period fits the 16-bit ARR
    assert!(PERIOD_COUNTS <= 1 << 16);
};

/// Starts TIM1 with the three channels at duty 0 (the pins are set to AF6 by the caller).
pub fn init() {
    stm32_metapac::RCC.apb2enr().modify(|w| w.set_tim1en(true));
    // read back: the clock is on before the first register access
    let _ = stm32_metapac::RCC.apb2enr().read();
    let t = TIM1;
    t.psc().write_value(0);
    t.arr().write(|w| w.set_arr((PERIOD_COUNTS - 1) as u16));
    t.ccmr_output(0).modify(|w| {
        w.set_ocm(0, Ocm::PWM_MODE1);
        w.set_ocpe(0, true);
        w.set_ocm(1, Ocm::PWM_MODE1);
        w.set_ocpe(1, true);
    });
    t.ccmr_output(1).modify(|w| {
        w.set_ocm(0, Ocm::PWM_MODE1);
        w.set_ocpe(0, true);
    });
    for ccr in [t.ccr(0), t.ccr(1), t.ccr(2)] {
        ccr.write(|w| w.set_ccr(0));
    }
    t.cr1().modify(|w| w.set_arpe(true));
    // load the prescaler, ARR and compare values
    t.egr().write(|w| w.set_ug(true));
    t.ccer().modify(|w| {
        w.set_cce(0, true);
        w.set_cce(1, true);
        w.set_cce(2, true);
    });
    t.bdtr().modify(|w| w.set_moe(true));
    t.cr1().modify(|w| w.set_cen(true));
}

/// One TIM1 channel's compare register.
pub struct PwmChannel {
    ccr: Reg<Ccr1ch, RW>,
}

impl PwmChannel {
    /// Channels 1, 2, 3 (index 0–2).
    pub fn ch1() -> Self {
        Self { ccr: TIM1.ccr(0) }
    }
    pub fn ch2() -> Self {
        Self { ccr: TIM1.ccr(1) }
    }
    pub fn ch3() -> Self {
        Self { ccr: TIM1.ccr(2) }
    }
}

impl ErrorType for PwmChannel {
    type Error = Infallible;
}

impl SetDutyCycle for PwmChannel {
    /// 8500: CCR = 8500 > ARR keeps the output high for the whole period (100 %).
    fn max_duty_cycle(&self) -> u16 {
        PERIOD_COUNTS as u16
    }

    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        let duty = duty.min(PERIOD_COUNTS as u16);
        self.ccr.write(|w| w.set_ccr(duty));
        Ok(())
    }
}
