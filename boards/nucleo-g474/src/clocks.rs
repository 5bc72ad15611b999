//! The clock tree. The NUCLEO-G474RE has a 24 MHz crystal (X3) on the HSE pins:
//!
//! ```text
//! HSE 24 MHz ─ /M=6 ─ 4 MHz ─ ×N=85 ─ VCO 340 MHz ─┬─ /R=2 ─ SYSCLK 170 MHz (AHB, APB1, APB2 /1)
//!                                                   └─ /Q=4 ─ PLLQ 85 MHz ── FDCAN kernel clock
//! ```
//!
//! 170 MHz is the part's maximum (range-1 boost mode); TIM1 then counts to 8500 at 20 kHz PWM
//! (hal-sim's `PWM_MAX_DUTY`). The FDCAN runs from PLLQ, not the HSE: 24 MHz gives 4.8 time quanta
//! per 5 Mbit/s data bit, 85 MHz gives 17 ([`crate::fdcan`]).

use embassy_stm32::rcc::{
    self, Hse, HseMode, Pll, PllMul, PllPreDiv, PllQDiv, PllRDiv, PllSource, Sysclk,
};
use embassy_stm32::time::Hertz;

/// The crystal \[Hz\].
pub const HSE_HZ: u32 = 24_000_000;
/// SYSCLK = HCLK = PCLK1 = PCLK2 \[Hz\].
pub const SYSCLK_HZ: u32 = HSE_HZ / 6 * 85 / 2;
/// The FDCAN kernel clock (PLLQ) \[Hz\].
pub const FDCAN_HZ: u32 = HSE_HZ / 6 * 85 / 4;

const _: () = assert!(SYSCLK_HZ == 170_000_000 && FDCAN_HZ == 85_000_000);

/// embassy's configuration for this tree.
pub fn config() -> embassy_stm32::Config {
    let mut c = embassy_stm32::Config::default();
    c.rcc.hse = Some(Hse {
        freq: Hertz(HSE_HZ),
        mode: HseMode::Oscillator,
    });
    c.rcc.pll = Some(Pll {
        source: PllSource::HSE,
        prediv: PllPreDiv::DIV6,
        mul: PllMul::MUL85,
        divp: None,
        divq: Some(PllQDiv::DIV4),
        divr: Some(PllRDiv::DIV2),
    });
    c.rcc.sys = Sysclk::PLL1_R;
    c.rcc.boost = true;
    c.rcc.mux.fdcansel = rcc::mux::Fdcansel::PLL1_Q;
    c
}
