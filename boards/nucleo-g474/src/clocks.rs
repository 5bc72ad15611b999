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
//!
//! Written on the PAC in the order of RM0440's range-1 boost-mode sequence (as quoted in
//! embassy-stm32 0.6.0's `rcc/g4.rs`, which does the same with run-time asserts on the ranges;
//! here the ranges are checked at compile time).

use stm32_metapac::flash::vals::Latency;
use stm32_metapac::rcc::vals::{Fdcansel, Hpre, Pllm, Plln, Pllq, Pllr, Pllsrc, Sw};
use stm32_metapac::{DBGMCU, FLASH, PWR, RCC};

/// The crystal \[Hz\].
pub const HSE_HZ: u32 = 24_000_000;
/// PLL input divider M, multiplier N, system divider R, FDCAN divider Q.
const PLL_M: u32 = 6;
const PLL_N: u32 = 85;
const PLL_R: u32 = 2;
const PLL_Q: u32 = 4;
/// SYSCLK = HCLK = PCLK1 = PCLK2 \[Hz\] (and the timers' clocks: APB prescalers 1).
pub const SYSCLK_HZ: u32 = HSE_HZ / PLL_M * PLL_N / PLL_R;
/// The FDCAN kernel clock (PLLQ) \[Hz\].
pub const FDCAN_HZ: u32 = HSE_HZ / PLL_M * PLL_N / PLL_Q;

const _: () = {
    assert!(SYSCLK_HZ == 170_000_000 && FDCAN_HZ == 85_000_000);
    // RM0440's PLL ranges: input 2.66–16 MHz, VCO 96–344 MHz
    assert!(HSE_HZ / PLL_M >= 2_660_000 && HSE_HZ / PLL_M <= 16_000_000);
    assert!(HSE_HZ / PLL_M * PLL_N >= 96_000_000 && HSE_HZ / PLL_M * PLL_N <= 344_000_000);
    // the register encodings below are for these values
    assert!(PLL_M == 6 && PLL_N == 85 && PLL_R == 2 && PLL_Q == 4);
};

/// Sets up the clock tree, the flash wait states and the power settings the board needs. Runs
/// once, first thing after reset (on the HSI 16 MHz reset clock).
pub fn init() {
    // the debugger keeps its connection while the core sleeps (the stop paths wait in WFI), as
    // embassy's start-up set it
    DBGMCU.cr().modify(|w| {
        w.set_dbg_sleep(true);
        w.set_dbg_stop(true);
        w.set_dbg_standby(true);
    });
    RCC.apb1enr1().modify(|w| w.set_pwren(true));
    RCC.apb2enr().modify(|w| w.set_syscfgen(true));
    // read back: the clocks are on before the first register access
    let _ = RCC.apb2enr().read();
    // UCPD1's dead-battery pull-downs on PB4/PB6 off (PB6 is encoder 3's A input), as
    // embassy's init does by default.
    PWR.cr3().modify(|w| w.set_ucpd1_dbdis(true));

    RCC.cr().modify(|w| {
        w.set_hsebyp(false); // a crystal, not an external clock
        w.set_hseon(true);
    });
    while !RCC.cr().read().hserdy() {}

    RCC.cr().modify(|w| w.set_pllon(false));
    while RCC.cr().read().pllrdy() {}
    RCC.pllcfgr().write(|w| {
        w.set_pllsrc(Pllsrc::HSE);
        w.set_pllm(Pllm::DIV6);
        w.set_plln(Plln::MUL85);
        w.set_pllr(Pllr::DIV2);
        w.set_pllren(true);
        w.set_pllq(Pllq::DIV4);
        w.set_pllqen(true);
    });
    RCC.cr().modify(|w| w.set_pllon(true));
    while !RCC.cr().read().pllrdy() {}

    // Boost (RM0440): AHB /2 before the switch, R1MODE = 0, wait states for 170 MHz
    // (4 in boost mode), switch, ≥ 1 µs, then AHB /1.
    RCC.cfgr().modify(|w| w.set_hpre(Hpre::DIV2));
    PWR.cr5().modify(|w| w.set_r1mode(false));
    FLASH.acr().modify(|w| w.set_latency(Latency::WS4));
    while FLASH.acr().read().latency() != Latency::WS4 {}
    RCC.cfgr().modify(|w| w.set_sw(Sw::PLL1_R));
    while RCC.cfgr().read().sws() != Sw::PLL1_R {}
    // 1 µs at 85 MHz HCLK is 85 cycles
    cortex_m::asm::delay(256);
    RCC.cfgr().modify(|w| w.set_hpre(Hpre::DIV1));

    RCC.ccipr().modify(|w| w.set_fdcansel(Fdcansel::PLL1_Q));
}
