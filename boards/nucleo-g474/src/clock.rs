//! The control clock and the 1 kHz tick: TIM5 (32-bit) free-running at 1 MHz, extended to 64-bit
//! microseconds since start-up. The control loop waits for each millisecond on it (polling, so
//! the CAN port is served while it waits: [`crate::control`]).

use agent_core::board::{SampleSource, Samples, TickClock};
use agent_core::io::SampleStamp;
use stm32_metapac::TIM5;

/// TIM5's prescaler for 1 µs counts (its clock is APB1 /1: SYSCLK).
const PRESCALER: u32 = crate::clocks::SYSCLK_HZ / 1_000_000;

const _: () = {
    assert!(PRESCALER == 170 && crate::clocks::SYSCLK_HZ.is_multiple_of(1_000_000));
};

/// Microseconds since [`MicrosClock::start`], from TIM5's counter: the wrapping difference of
/// the 32-bit count since the last read (exact while reads are less than 71 minutes apart; the
/// control loop reads it all the time).
pub struct MicrosClock {
    last: u32,
    now_us: u64,
}

impl MicrosClock {
    /// Starts TIM5 counting microseconds from 0.
    pub fn start() -> Self {
        stm32_metapac::RCC.apb1enr1().modify(|w| w.set_tim5en(true));
        // read back: the clock is on before the first register access
        let _ = stm32_metapac::RCC.apb1enr1().read();
        TIM5.psc().write_value((PRESCALER - 1) as u16);
        TIM5.arr().write_value(u32::MAX);
        // load the prescaler (it takes effect at an update event), then count from 0
        TIM5.egr().write(|w| w.set_ug(true));
        TIM5.cnt().write_value(0);
        TIM5.cr1().modify(|w| w.set_cen(true));
        Self { last: 0, now_us: 0 }
    }

    /// Reads the counter: microseconds since start.
    pub fn read(&mut self) -> u64 {
        let cnt = TIM5.cnt().read();
        self.now_us = self
            .now_us
            .wrapping_add(u64::from(cnt.wrapping_sub(self.last)));
        self.last = cnt;
        self.now_us
    }
}

impl TickClock for MicrosClock {
    fn now_us(&mut self) -> u64 {
        self.read()
    }
}

/// The encoders' sample stamps: one per control tick, numbered by the clock (`now_us` / the
/// period), the sequence byte the tick's low byte — agent-core's `TickSampler` with the period a
/// constant. (`TickSampler` divides by a period it stores, which the compiler cannot prove
/// non-zero: a division-by-zero panic path in the image.)
#[derive(Debug, Clone, Copy, Default)]
pub struct ClockSampler;

/// The control period as the divisor of the stamps.
const PERIOD_US: u64 = crate::PERIOD_US as u64;
const _: () = assert!(PERIOD_US > 0);

impl SampleSource for ClockSampler {
    fn take_samples(&mut self, now_us: u64, out: &mut Samples) {
        let tick = (now_us / PERIOD_US) as u32;
        let _ = out.push(SampleStamp {
            tick,
            seq: tick as u8,
        });
    }
}
