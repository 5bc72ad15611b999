//! The agents on a NUCLEO-G474RE (STM32G474RE, Cortex-M4F at 170 MHz), on the part's PAC
//! (stm32-metapac, the register crate under embassy-stm32): the board behind `agent_core::board`'s
//! traits, so the agent code is the same as in the HIL and the QEMU replay. One image per
//! machine (`src/bin/rcc.rs`, `src/bin/cpu.rs`). No HAL: embassy-stm32's drivers, executor and
//! time driver keep panic paths (see the README), and both images link with panic-never.
//!
//! - [`clocks`]: the clock tree (24 MHz HSE → PLL → 170 MHz SYSCLK, 85 MHz FDCAN kernel clock);
//! - [`fdcan`]: FDCAN1 at 1 Mbit/s nominal / 5 Mbit/s data with transceiver delay compensation,
//!   a polled driver, the [`agent_core::board::CanTransport`] and
//!   [`agent_core::board::CanController`] adapter;
//! - [`pwm`]: TIM1's three 20 kHz PWM channels (embedded-hal `SetDutyCycle`);
//! - [`encoder`]: TIM2/TIM3/TIM4 in encoder mode, extended to signed 32-bit counts;
//! - [`gpio`]: the pins' set-up, embedded-hal `OutputPin`/`InputPin`;
//! - [`clock`]: TIM5 as the 1 MHz control clock;
//! - [`pins`]: the pin map, assembled into the [`agent_core::board::BoardIo`];
//! - [`control`]: the 1 kHz control loop on the clock, serving the CAN port between ticks.
#![no_std]

pub mod clock;
pub mod clocks;
pub mod control;
pub mod encoder;
pub mod fdcan;
pub mod gpio;
pub mod pins;
pub mod pwm;

/// Control period \[µs\]: the agents' default (1 kHz).
pub const PERIOD_US: u32 = 1000;
