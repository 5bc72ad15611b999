//! The board without an agent (one that keeps the drives off and sends nothing): what embassy
//! and this crate's board code alone link to. `cargo build --release --example board_only
//! --features panic-never` shows whether panic-never can link without any agent code.
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(feature = "panic-never")]
use panic_never as _;

use agent_core::io::{Agent, TickInput, TickOutput};
use embassy_executor::Spawner;
use protocol::{AgentState, FaultReason, Phase};

/// Drives off, nothing sent.
struct Idle;

impl Agent for Idle {
    fn tick(&mut self, _input: &TickInput<'_>) -> TickOutput {
        TickOutput::disabled()
    }
    fn state(&self) -> AgentState {
        AgentState::Idle
    }
    fn phase(&self) -> Phase {
        Phase::None
    }
    fn fault(&self) -> FaultReason {
        FaultReason::None
    }
}

#[embassy_executor::main]
async fn main(_spawner: Spawner) {
    let p = embassy_stm32::init(nucleo_g474::clocks::config());
    let Some(mut io) = nucleo_g474::pins::board(p) else {
        loop {
            cortex_m::asm::wfi();
        }
    };
    nucleo_g474::control::run(&mut io, &mut Idle).await
}
