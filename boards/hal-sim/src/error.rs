//! Typed transport errors. The messages tell the user what to do.

use std::io;

/// How to create the virtual CAN interface the HIL uses (Linux).
pub const CREATE_VCAN_HINT: &str = "create it with: sudo modprobe vcan; sudo ip link add dev vcan0 type vcan; sudo ip link set up vcan0";

/// Why a transport could not carry a frame.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// The named network interface does not exist.
    #[error("CAN interface `{iface}` does not exist; {hint}", hint = CREATE_VCAN_HINT)]
    NoInterface { iface: String },
    /// The kernel has no SocketCAN (AF_CAN), or the interface is not a CAN interface.
    #[error(
        "cannot open a CAN FD socket on `{iface}` ({source}): this kernel has no SocketCAN or `{iface}` is not a CAN interface; load the modules and {hint}",
        hint = CREATE_VCAN_HINT
    )]
    NoSocketCan { iface: String, source: io::Error },
    /// The kernel's transmit queue stayed full (ENOBUFS) through every retry.
    #[error("CAN transmit queue full (ENOBUFS) after {retries} retries")]
    QueueFull { retries: u32 },
    /// The controller reported a bus error (an error frame) it goes on working through.
    #[error("CAN bus error: {0}")]
    Bus(String),
    /// The controller reported bus-off: too many errors, it neither sends nor receives until it
    /// recovers (the node is silent on the bus: the others' watchdogs stop it safely).
    #[error("CAN controller bus-off (too many bus errors): {0}")]
    BusOff(String),
    /// A frame that no node of the cell sends (extended ID, remote frame).
    #[error("foreign frame on the bus (raw id word {0:#010X})")]
    Foreign(u32),
    /// Any other socket error.
    #[error("CAN socket I/O error: {0}")]
    Io(#[from] io::Error),
}
