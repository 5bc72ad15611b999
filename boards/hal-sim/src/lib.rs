//! Simulated boards for the agents (PWM, direction and enable pins, encoders, clock, CAN port) and
//! the bus transports: an in-process bus with CAN semantics, SocketCAN, and a bus between threads
//! with asynchronous delivery (for testing the process runners without a CAN interface).
//!
//! Every transport implements the firmware's own [`agent_core::board::CanTransport`] (what an agent
//! sees) and [`BusPort`] (what the plant and the host runners need on top: a bounded wait), so the
//! same agent code runs unchanged on either bus, and on the MCU's FDCAN later.
#![forbid(unsafe_code)]

pub mod board;
pub mod buslen;
pub mod error;
pub mod host;
pub mod inproc;
pub mod port;
pub mod socketcan_port;
pub mod tally;
pub mod threadbus;

pub use board::{SimBoard, SimEncoder, SimPin, SimPwm};
pub use error::TransportError;
pub use host::{AgentHost, HostError};
pub use inproc::{FaultInjection, InProcessBus, InProcessPort};
pub use port::BusPort;
pub use socketcan_port::{SocketCanPort, SocketCanStats, is_unavailable};
pub use tally::TickTally;
pub use threadbus::{ThreadBus, ThreadPort};
