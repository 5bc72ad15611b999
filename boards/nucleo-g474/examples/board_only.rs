//! The board without an agent (one that keeps the drives off and sends nothing): what this
//! crate's board code alone links to (`cargo build --release --example board_only`), the board's
//! share of the images' size and, with `--features panic-never`, its panic audit apart from the
//! agents'.
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(feature = "panic-never")]
use panic_never as _;

use agent_core::io::{Agent, TickInput, TickOutput};
use cortex_m_rt::entry;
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

#[entry]
fn main() -> ! {
    nucleo_g474::control::serve(&mut Idle)
}
