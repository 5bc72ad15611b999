//! The one transport trait the host side uses.

use crate::error::TransportError;
use agent_core::board::{CanController, CanTransport};
use protocol::Frame;
use std::time::Duration;

/// A CAN FD port as the plant and the host runners use it: the firmware's [`CanTransport`] and
/// [`CanController`] plus a bounded wait for the next frame. The wait is wall-clock only for real sockets; the in-process
/// bus never waits (time there belongs to the simulation).
pub trait BusPort: CanTransport<Error = TransportError> + CanController {
    /// Takes the next frame, waiting at most `timeout` for one to arrive.
    fn receive_timeout(&mut self, timeout: Duration) -> Result<Option<Frame>, TransportError>;
}
