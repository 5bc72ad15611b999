//! The 3-RCC translator's agent on a NUCLEO-G474RE: `cargo run --release --bin rcc` flashes it.
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(feature = "panic-never")]
use panic_never as _;

use cortex_m_rt::entry;
use firmware_rcc::{RccAgent, RccAgentConfig};

#[entry]
fn main() -> ! {
    #[cfg(feature = "defmt")]
    defmt::info!("3-RCC agent: 1 kHz, FDCAN1 1/5 Mbit/s");
    nucleo_g474::control::serve(&mut RccAgent::new(RccAgentConfig::default()))
}
