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
    fn tick(&mut self, _input: &TickInput<'_>, out: &mut TickOutput) {
        out.clear();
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
    nucleo_g474::control::serve(&mut Idle).await
}
