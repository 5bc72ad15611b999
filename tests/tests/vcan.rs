//! HIL over a real SocketCAN interface (vcan0). Skipped (loudly) when no vcan exists and CI is
//! not set; with CI set they must run and fail if they cannot. `scripts/vcan-hil.sh` runs them in
//! a VM whose kernel has vcan.

use agent_core::board::CanTransport;
use hal_sim::{BusPort, SocketCanPort};
use hil_tests::vcan_or_skip;
use protocol::Frame;
use std::time::Duration;

#[test]
fn socketcan_ports_exchange_fd_frames_in_order() {
    let Some(iface) = vcan_or_skip("socketcan_ports_exchange_fd_frames_in_order") else {
        return;
    };
    let mut a = SocketCanPort::open(&iface).unwrap();
    let mut b = SocketCanPort::open(&iface).unwrap();
    let mut c = SocketCanPort::open(&iface).unwrap();
    let sent: Vec<Frame> = [0u16, 1, 8, 12, 32, 48, 64]
        .iter()
        .enumerate()
        .map(|(i, &len)| {
            let data: Vec<u8> = (0..len).map(|j| (i as u8) ^ (j as u8)).collect();
            Frame::new(0x100 + i as u16, &data).unwrap()
        })
        .collect();
    for f in &sent {
        a.transmit(f).unwrap();
    }
    for rx in [&mut b, &mut c] {
        let got: Vec<Frame> = (0..sent.len())
            .map(|_| {
                rx.receive_timeout(Duration::from_secs(2))
                    .unwrap()
                    .expect("frame")
            })
            .collect();
        assert_eq!(got, sent, "every other socket gets every frame, in order");
    }
    // The sender does not receive its own frames.
    assert!(
        a.receive_timeout(Duration::from_millis(50))
            .unwrap()
            .is_none()
    );
    assert_eq!(a.stats().tx_dropped, 0);
}
