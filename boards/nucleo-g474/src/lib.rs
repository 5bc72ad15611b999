//! The agents on a NUCLEO-G474RE (STM32G474RE, Cortex-M4F at 170 MHz) with embassy-stm32: the
//! board behind `agent_core::board`'s traits, so the agent code is the same as in the HIL and the
//! QEMU replay. One image per machine (`src/bin/rcc.rs`, `src/bin/cpu.rs`).
//!
//! - [`clocks`]: the clock tree (24 MHz HSE → PLL → 170 MHz SYSCLK, 85 MHz FDCAN kernel clock);
//! - [`fdcan`]: FDCAN1 at 1 Mbit/s nominal / 5 Mbit/s data, bit timing by hand, transceiver delay
//!   compensation through the PAC; the [`agent_core::board::CanTransport`] and
//!   [`agent_core::board::CanController`] adapter;
//! - [`encoder`]: TIM2/TIM3/TIM4 in encoder mode, extended to signed 32-bit counts;
//! - [`pins`]: the pin map, TIM1's three PWM channels, direction/enable outputs and the drives'
//!   fault inputs, assembled into the [`agent_core::board::BoardIo`];
//! - [`control`]: the 1 kHz control loop on an embassy `Ticker` (hardware timer TIM15 through
//!   embassy-time's driver).
#![no_std]

pub mod clocks;
pub mod control;
pub mod encoder;
pub mod fdcan;
pub mod pins;

/// Control period \[µs\]: the agents' default (1 kHz).
pub const PERIOD_US: u32 = 1000;
