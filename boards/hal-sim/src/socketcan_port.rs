//! SocketCAN (Linux) transport: a CAN FD raw socket, nonblocking, with error frames enabled.
//!
//! - ENOBUFS / EAGAIN on transmit (the kernel's TX queue is full) are retried with a short,
//!   doubling backoff and counted; when the retries run out the frame is reported as
//!   [`TransportError::QueueFull`], never silently dropped.
//! - Error frames are enabled through the error mask, classified ([`bus_condition`]), counted, and
//!   surface as [`TransportError::BusOff`] (bus-off) or [`TransportError::Bus`] (error passive,
//!   warnings, protocol violations: the controller goes on).
//! - A missing interface or a kernel without SocketCAN gives a typed error whose message says how
//!   to create vcan0.

use crate::error::TransportError;
use crate::port::BusPort;
use agent_core::board::{CanController, CanTransport};
use agent_core::io::CanState;
use embedded_can::{Frame as _, Id, StandardId};
use protocol::Frame;
use socketcan::{
    CanAnyFrame, CanFdFrame, CanFdSocket, Frame as _, Socket, SocketOptions, id::FdFlags,
};
use std::io;
use std::time::Duration;

/// Linux errno values the transport handles specifically.
const ENOBUFS: i32 = 105;
const EAFNOSUPPORT: i32 = 97;
const ENODEV: i32 = 19;

/// Transmit retries on a full queue (backoff 20 µs doubling: ≈ 20 ms in total).
const TX_RETRIES: u32 = 10;

/// What the socket has seen, for the run's report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SocketCanStats {
    /// Transmit attempts that hit a full queue and were retried.
    pub tx_retries: u64,
    /// Frames given up after all retries.
    pub tx_dropped: u64,
    /// Error frames received.
    pub error_frames: u64,
    /// Of them: bus-off, and error passive.
    pub bus_off: u64,
    pub error_passive: u64,
    /// Frames received that the cell does not use (extended ID, remote).
    pub foreign_frames: u64,
}

/// A CAN FD raw socket bound to one interface.
pub struct SocketCanPort {
    socket: CanFdSocket,
    iface: String,
    stats: SocketCanStats,
    /// The controller's state as the last error frame that changed it said.
    state: CanState,
}

impl std::fmt::Debug for SocketCanPort {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SocketCanPort")
            .field("iface", &self.iface)
            .field("stats", &self.stats)
            .finish()
    }
}

impl SocketCanPort {
    /// Opens a nonblocking CAN FD socket on `iface` with all error classes enabled.
    pub fn open(iface: &str) -> Result<Self, TransportError> {
        if iface.is_empty() || !interface_exists(iface) {
            return Err(TransportError::NoInterface {
                iface: iface.to_owned(),
            });
        }
        // The interface exists, so any failure here means no AF_CAN (EAFNOSUPPORT) or not a CAN
        // device (ENODEV from bind).
        let socket = CanFdSocket::open(iface).map_err(|e| TransportError::NoSocketCan {
            iface: iface.to_owned(),
            source: e,
        })?;
        socket.set_nonblocking(true)?;
        socket.set_error_filter_accept_all()?;
        Ok(Self {
            socket,
            iface: iface.to_owned(),
            stats: SocketCanStats::default(),
            state: CanState::ErrorActive,
        })
    }

    /// The interface name.
    pub fn iface(&self) -> &str {
        &self.iface
    }

    /// Counters so far.
    pub fn stats(&self) -> SocketCanStats {
        self.stats
    }

    fn convert(&mut self, any: CanAnyFrame) -> Result<Option<Frame>, TransportError> {
        let (id, data) = match &any {
            CanAnyFrame::Fd(f) => (f.id(), f.data()),
            CanAnyFrame::Normal(f) => (f.id(), f.data()),
            CanAnyFrame::Remote(f) => {
                self.stats.foreign_frames += 1;
                return Err(TransportError::Foreign(f.raw_id()));
            }
            CanAnyFrame::Error(f) => {
                self.state = match bus_condition(&socketcan::CanError::from(*f)) {
                    BusCondition::BusOff => CanState::BusOff,
                    BusCondition::ErrorPassive => CanState::ErrorPassive,
                    BusCondition::Recovered => CanState::ErrorActive,
                    BusCondition::Degraded => self.state,
                };
                return Err(error_frame(&mut self.stats, *f));
            }
        };
        match id {
            Id::Standard(sid) => Frame::new(sid.as_raw(), data).map(Some).map_err(|_| {
                self.stats.foreign_frames += 1;
                TransportError::Foreign(u32::from(sid.as_raw()))
            }),
            Id::Extended(eid) => {
                self.stats.foreign_frames += 1;
                Err(TransportError::Foreign(eid.as_raw()))
            }
        }
    }
}

/// What an error frame says of the controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BusCondition {
    /// Bus-off: it no longer takes part in the bus until it recovers.
    BusOff,
    /// Error passive: an error counter reached 128; it still sends and receives.
    ErrorPassive,
    /// Back to error active, or restarted.
    Recovered,
    /// Anything else (a warning level, a protocol violation, lost arbitration, no ACK): the bus
    /// still works.
    Degraded,
}

/// The controller's condition from a decoded error frame, the most severe of its causes.
pub fn bus_condition(err: &socketcan::CanError) -> BusCondition {
    use socketcan::errors::{ControllerProblems as P, ErrorCause as C};
    let passive = P::TX_PASSIVE | P::RX_PASSIVE;
    let mut cond = BusCondition::Degraded;
    for c in err.causes() {
        match c {
            C::BusOff => return BusCondition::BusOff,
            C::Controller(p) if p.intersects(passive) => cond = BusCondition::ErrorPassive,
            C::Controller(p) if p.contains(P::ACTIVE) && cond == BusCondition::Degraded => {
                cond = BusCondition::Recovered;
            }
            C::Restarted if cond == BusCondition::Degraded => cond = BusCondition::Recovered,
            _ => {}
        }
    }
    cond
}

/// A received error frame: counted and classified into the error it is.
fn error_frame(stats: &mut SocketCanStats, f: socketcan::CanErrorFrame) -> TransportError {
    stats.error_frames += 1;
    let err = socketcan::CanError::from(f);
    match bus_condition(&err) {
        BusCondition::BusOff => {
            stats.bus_off += 1;
            TransportError::BusOff(err.to_string())
        }
        BusCondition::ErrorPassive => {
            stats.error_passive += 1;
            TransportError::Bus(err.to_string())
        }
        BusCondition::Recovered | BusCondition::Degraded => TransportError::Bus(err.to_string()),
    }
}

/// Whether a network interface of that name exists (any kind). Reads sysfs rather than calling
/// `if_nametoindex`, so no unsafe FFI is needed here.
fn interface_exists(iface: &str) -> bool {
    !iface.contains('/') && std::path::Path::new("/sys/class/net").join(iface).exists()
}

impl CanTransport for SocketCanPort {
    type Error = TransportError;

    fn transmit(&mut self, frame: &Frame) -> Result<(), TransportError> {
        let id =
            StandardId::new(frame.id()).ok_or(TransportError::Foreign(u32::from(frame.id())))?;
        // Bit-rate switching on: the data phase runs at the data bit rate.
        let fd = CanFdFrame::with_flags(id, frame.data(), FdFlags::BRS)
            .ok_or(TransportError::Foreign(u32::from(frame.id())))?;
        let mut backoff = Duration::from_micros(20);
        for attempt in 0..=TX_RETRIES {
            match self.socket.write_frame(&fd) {
                Ok(()) => return Ok(()),
                Err(e) if is_queue_full(&e) && attempt < TX_RETRIES => {
                    self.stats.tx_retries += 1;
                    std::thread::sleep(backoff);
                    backoff *= 2;
                }
                Err(e) if is_queue_full(&e) => break,
                Err(e) => return Err(TransportError::Io(e)),
            }
        }
        self.stats.tx_dropped += 1;
        Err(TransportError::QueueFull {
            retries: TX_RETRIES,
        })
    }

    fn receive(&mut self) -> Result<Option<Frame>, TransportError> {
        match self.socket.read_frame() {
            Ok(any) => self.convert(any),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => Ok(None),
            Err(e) => Err(TransportError::Io(e)),
        }
    }
}

impl CanController for SocketCanPort {
    fn state(&mut self) -> CanState {
        self.state
    }
}

impl BusPort for SocketCanPort {
    fn receive_timeout(&mut self, timeout: Duration) -> Result<Option<Frame>, TransportError> {
        match self.socket.read_frame_timeout(timeout) {
            Ok(any) => self.convert(any),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(TransportError::Io(e)),
        }
    }
}

fn is_queue_full(e: &io::Error) -> bool {
    e.raw_os_error() == Some(ENOBUFS) || e.kind() == io::ErrorKind::WouldBlock
}

/// Whether the error means "no such interface / no SocketCAN here" (the vcan tests skip on it
/// outside CI).
pub fn is_unavailable(e: &TransportError) -> bool {
    match e {
        TransportError::NoInterface { .. } => true,
        TransportError::NoSocketCan { source, .. } => {
            matches!(source.raw_os_error(), Some(EAFNOSUPPORT) | Some(ENODEV))
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_interface_is_a_typed_error_that_says_how_to_create_vcan0() {
        let e = SocketCanPort::open("nosuchcan7").unwrap_err();
        assert!(matches!(e, TransportError::NoInterface { ref iface } if iface == "nosuchcan7"));
        let msg = e.to_string();
        assert!(msg.contains("nosuchcan7"), "{msg}");
        assert!(
            msg.contains("sudo ip link add dev vcan0 type vcan"),
            "{msg}"
        );
        assert!(msg.contains("sudo modprobe vcan"), "{msg}");
        assert!(is_unavailable(&e));
    }

    /// An error frame as the kernel sends it: error class bits in the ID word, details in the
    /// data (linux/can/error.h).
    fn kernel_error_frame(class: u32, data: &[u8]) -> socketcan::CanErrorFrame {
        socketcan::CanErrorFrame::new_error(class, data).unwrap()
    }

    const CAN_ERR_CRTL: u32 = 0x0004;
    const CAN_ERR_PROT: u32 = 0x0008;
    const CAN_ERR_BUSOFF: u32 = 0x0040;
    const CAN_ERR_RESTARTED: u32 = 0x0100;
    const CAN_ERR_CRTL_RX_WARNING: u8 = 0x04;
    const CAN_ERR_CRTL_TX_PASSIVE: u8 = 0x20;
    const CAN_ERR_CRTL_ACTIVE: u8 = 0x40;

    /// Issue 11: error frames over SocketCAN (no SocketCAN in this kernel: parsed at the unit
    /// level) — bus-off is its own typed error, error passive and the rest are counted bus errors.
    #[test]
    fn error_frames_are_classified_bus_off_error_passive_or_degraded() {
        let cases = [
            (
                kernel_error_frame(CAN_ERR_BUSOFF, &[]),
                BusCondition::BusOff,
            ),
            (
                kernel_error_frame(CAN_ERR_CRTL | CAN_ERR_BUSOFF, &[0, CAN_ERR_CRTL_TX_PASSIVE]),
                BusCondition::BusOff,
            ),
            (
                kernel_error_frame(CAN_ERR_CRTL, &[0, CAN_ERR_CRTL_TX_PASSIVE]),
                BusCondition::ErrorPassive,
            ),
            (
                kernel_error_frame(CAN_ERR_CRTL, &[0, CAN_ERR_CRTL_RX_WARNING]),
                BusCondition::Degraded,
            ),
            (
                kernel_error_frame(CAN_ERR_CRTL, &[0, CAN_ERR_CRTL_ACTIVE]),
                BusCondition::Recovered,
            ),
            (
                kernel_error_frame(CAN_ERR_RESTARTED, &[]),
                BusCondition::Recovered,
            ),
            (
                kernel_error_frame(CAN_ERR_PROT, &[0, 0, 0x02, 0x03]),
                BusCondition::Degraded,
            ),
        ];
        let mut stats = SocketCanStats::default();
        for (f, want) in cases {
            let err = socketcan::CanError::from(f);
            assert_eq!(bus_condition(&err), want, "{err}");
            let e = error_frame(&mut stats, f);
            match want {
                BusCondition::BusOff => assert!(matches!(e, TransportError::BusOff(_)), "{e}"),
                _ => assert!(matches!(e, TransportError::Bus(_)), "{e}"),
            }
        }
        assert_eq!(stats.error_frames, 7);
        assert_eq!(stats.bus_off, 2);
        assert_eq!(stats.error_passive, 1);
    }

    #[test]
    fn empty_or_path_like_names_are_rejected_as_missing() {
        for name in ["", "../lo", "a/b"] {
            assert!(matches!(
                SocketCanPort::open(name),
                Err(TransportError::NoInterface { .. })
            ));
        }
    }

    #[test]
    fn a_non_can_interface_is_a_typed_error_not_a_panic() {
        // `lo` exists everywhere; a CAN socket cannot be bound to it (or AF_CAN is missing).
        match SocketCanPort::open("lo") {
            Err(TransportError::NoSocketCan { iface, .. }) => assert_eq!(iface, "lo"),
            Err(other) => panic!("unexpected error {other}"),
            Ok(_) => panic!("a CAN socket opened on lo"),
        }
    }
}
