//! The control loop: one [`run_tick`] per millisecond of the hardware clock (TIM5,
//! [`crate::clock`]), the same board step as in the HIL. Between ticks the loop serves the CAN
//! port ([`crate::fdcan::FdcanPort::poll`]); there are no interrupts.

use crate::pins::NucleoIo;
use agent_core::board::{BoardError, run_tick};
use agent_core::io::Agent;

/// An image's main: the clock tree, the board's peripherals, then `agent` for ever. Inlined, as
/// is [`run`], into the image's `main` with the agent's construction: LLVM then folds the
/// agent's default configuration into its set-up (out of line, the `rcc` image is ≈ 10.8 KB
/// larger).
#[inline(always)]
pub fn serve<A: Agent>(agent: &mut A) -> ! {
    crate::clocks::init();
    let Some(mut io) = crate::pins::board() else {
        // FDCAN1 did not start: the drives are off
        loop {
            cortex_m::asm::wfi();
        }
    };
    run(&mut io, agent)
}

/// The next tick's time after `now_us` \[µs\]: the next multiple of the period. When a tick
/// ends after the next one's time, that one is skipped, not caught up with: the agent sees the
/// gap in the sample stamps (`ClockSampler` numbers them by the clock), as a lost sensor frame in
/// the HIL.
fn next_tick(now_us: u64) -> u64 {
    let period = u64::from(crate::PERIOD_US);
    (now_us / period + 1) * period
}

/// Runs `agent` on the board for ever. A tick the board could not complete (an encoder or a
/// drive refused) has disabled the drives; the next tick tries again (the agent's supervision
/// decides what the machine does).
#[inline(always)]
pub fn run<A: Agent>(io: &mut NucleoIo, agent: &mut A) -> ! {
    let mut due = next_tick(io.clock.read());
    loop {
        while io.clock.read() < due {
            io.can.poll();
        }
        match run_tick(io, agent) {
            Ok(_report) =>
            {
                #[cfg(feature = "defmt")]
                if _report.rx_errors > 0 || _report.tx_errors > 0 {
                    defmt::warn!(
                        "bus: {} rx errors, {} tx errors",
                        _report.rx_errors,
                        _report.tx_errors
                    );
                }
            }
            Err(BoardError::Encoder { index, .. }) => {
                let _ = index;
                #[cfg(feature = "defmt")]
                defmt::error!("encoder {} unreadable: drives off", index);
            }
            Err(BoardError::Drive { index, .. }) => {
                let _ = index;
                #[cfg(feature = "defmt")]
                defmt::error!("drive {} refused its command: drives off", index);
            }
        }
        due = next_tick(io.clock.read());
    }
}

/// The panic handler of the images (without `panic-never`): drives' enable pins low through the
/// GPIO's set/reset register (no driver state needed), then stop.
#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    cortex_m::interrupt::disable();
    // PC6, PC7, PC8: the drives' enable outputs (pins.rs); BSRR bits 16 + n reset pin n
    stm32_metapac::GPIOC
        .bsrr()
        .write_value(stm32_metapac::gpio::regs::Bsrr(0b111 << (16 + 6)));
    #[cfg(feature = "defmt")]
    defmt::error!("panic: drives disabled");
    loop {
        cortex_m::asm::wfi();
    }
}
