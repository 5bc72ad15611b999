//! The control loop: one [`run_tick`] per millisecond on an embassy `Ticker` (embassy-time's
//! hardware timer), the same board step as in the HIL.

use crate::pins::NucleoIo;
use agent_core::board::{BoardError, run_tick};
use agent_core::io::Agent;
use embassy_time::{Duration, Ticker};

/// An image's main: the clock tree, the board's peripherals, then `agent` for ever.
pub async fn serve<A: Agent>(agent: &mut A) -> ! {
    let p = embassy_stm32::init(crate::clocks::config());
    let Some(mut io) = crate::pins::board(p) else {
        // unreachable: `board` is called once; the drives are off
        loop {
            cortex_m::asm::wfi();
        }
    };
    run(&mut io, agent).await
}

/// Runs `agent` on the board for ever. A tick the board could not complete (an encoder or a
/// drive refused) has disabled the drives; the next tick tries again (the agent's supervision
/// decides what the machine does).
pub async fn run<A: Agent>(io: &mut NucleoIo, agent: &mut A) -> ! {
    let mut ticker = Ticker::every(Duration::from_micros(u64::from(crate::PERIOD_US)));
    loop {
        ticker.next().await;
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
    }
}

/// The panic handler of the images (without `panic-never`): drives' enable pins low through the
/// GPIO's set/reset register (no driver state needed), then stop.
#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    cortex_m::interrupt::disable();
    // PC6, PC7, PC8: the drives' enable outputs (pins.rs)
    embassy_stm32::pac::GPIOC.bsrr().write(|w| {
        w.set_br(6, true);
        w.set_br(7, true);
        w.set_br(8, true);
    });
    #[cfg(feature = "defmt")]
    defmt::error!("panic: drives disabled");
    loop {
        cortex_m::asm::wfi();
    }
}
