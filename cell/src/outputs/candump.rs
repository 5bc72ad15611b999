//! The bus log in `candump -l` format, with timestamps from simulated time, so can-utils
//! (`canplayer`, `log2asc`) and cantools/python-can read it.
//!
//! A CAN FD line is `(sssssssssss.uuuuuu) IFACE III##F<data hex>`: `##` marks FD, F is the FD
//! flags nibble (1 = bit-rate switch). Frames of one tick are laid out back to back from the
//! tick's start in canonical order (identifier order, as arbitration would serialise frames that
//! are all pending), each taking its worst-case bus time.

use crate::recorder::LoggedFrame;
use hal_sim::buslen::{BitRates, fd_frame_time_ns};
use std::fmt::Write as _;

/// FD flags nibble: bit-rate switch.
const CANFD_BRS: u8 = 0x01;

/// One candump line.
pub fn line(time_ns: u64, iface: &str, frame: &protocol::Frame) -> String {
    let mut s = String::with_capacity(32 + 2 * frame.data().len());
    let _ = write!(
        s,
        "({:010}.{:06}) {} {:03X}##{:X}",
        time_ns / 1_000_000_000,
        (time_ns / 1000) % 1_000_000,
        iface,
        frame.id(),
        CANFD_BRS
    );
    for b in frame.data() {
        let _ = write!(s, "{b:02X}");
    }
    s
}

/// The whole log, frames already in canonical order.
pub fn log(frames: &[LoggedFrame], period_us: u32, iface: &str) -> String {
    let mut out = String::new();
    let mut tick = None;
    let mut t_ns = 0u64;
    for f in frames {
        if tick != Some(f.tick) {
            tick = Some(f.tick);
            t_ns = u64::from(f.tick) * u64::from(period_us) * 1000;
        }
        out.push_str(&line(t_ns, iface, &f.frame));
        out.push('\n');
        t_ns += fd_frame_time_ns(f.frame.data().len(), true, BitRates::CELL);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::Frame;

    #[test]
    fn fd_lines_follow_candump_l_syntax() {
        let f = Frame::new(0x123, &[0x1A, 0xBB, 0x00, 0xFF, 0, 0, 0, 0, 1, 2, 3, 4]).unwrap();
        assert_eq!(
            line(1_000_123_999, "can0", &f),
            "(0000000001.000123) can0 123##11ABB00FF0000000001020304"
        );
    }

    #[test]
    fn frames_of_a_tick_are_laid_out_back_to_back_from_the_tick_start() {
        let f = Frame::new(0x100, &[0; 16]).unwrap();
        let frames = [
            LoggedFrame {
                tick: 2,
                seq: 0,
                frame: f,
            },
            LoggedFrame {
                tick: 2,
                seq: 1,
                frame: f,
            },
            LoggedFrame {
                tick: 3,
                seq: 2,
                frame: f,
            },
        ];
        let text = log(&frames, 1000, "vcan0");
        let stamps: Vec<&str> = text.lines().map(|l| &l[1..18]).collect();
        let dt = fd_frame_time_ns(16, true, BitRates::CELL) / 1000;
        assert_eq!(stamps[0], "0000000000.002000");
        assert_eq!(stamps[1], format!("0000000000.{:06}", 2000 + dt));
        assert_eq!(stamps[2], "0000000000.003000");
    }
}
