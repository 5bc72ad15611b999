//! Bits on the wire per frame, after the Linux kernel's `include/linux/can/length.h` field model,
//! and the time a frame occupies a CAN FD bus with bit-rate switching.
//!
//! Worst-case bit stuffing is counted (one stuff bit per four bits of the stuffed region after
//! the first), which is the conservative figure for bus load.

/// Nominal (arbitration) and data bit rates of the cell's bus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BitRates {
    pub nominal_bps: u32,
    pub data_bps: u32,
}

impl BitRates {
    /// The cell's bus: CAN FD, 1 Mbit/s nominal, 5 Mbit/s data.
    pub const CELL: BitRates = BitRates {
        nominal_bps: 1_000_000,
        data_bps: 5_000_000,
    };
}

/// SOF 1, ID 11, RTR 1, IDE 1, r0 1, DLC 4.
const CAN_HEADER_SFF_BITS: u32 = 19;
/// SOF 1, ID 11, RRS 1, IDE 1, FDF 1, res 1, BRS 1, ESI 1, DLC 4.
const CANFD_HEADER_SFF_BITS: u32 = 22;
/// CRC 15.
const CAN_CRC_FIELD_BITS: u32 = 15;
/// Stuff count 4, CRC 17, fixed stuff bits, CRC delimiter.
const CANFD_CRC17_FIELD_BITS: u32 = 28;
/// Stuff count 4, CRC 21, fixed stuff bits, CRC delimiter.
const CANFD_CRC21_FIELD_BITS: u32 = 33;
/// CRC delimiter 1, ACK slot 1, ACK delimiter 1, EOF 7.
const CAN_FOOTER_BITS: u32 = 10;
/// ACK slot 1, ACK delimiter 1, EOF 7 (the FD CRC field holds the delimiter).
const CANFD_FOOTER_BITS: u32 = 9;
/// Inter-frame space.
const INTERMISSION_BITS: u32 = 3;
/// Bits before the bit-rate switch: SOF, ID 11, RRS, IDE, FDF, res, BRS.
const CANFD_ARBITRATION_BITS: u32 = 17;

fn stuff_bits(region: u32) -> u32 {
    region.saturating_sub(1) / 4
}

/// Bits of a classic CAN frame with an 11-bit ID and `len` ≤ 8 data bytes.
pub fn classic_frame_bits(len: usize, stuffing: bool) -> u32 {
    let data = 8 * len.min(8) as u32;
    let stuffed = CAN_HEADER_SFF_BITS + data + CAN_CRC_FIELD_BITS;
    let s = if stuffing { stuff_bits(stuffed) } else { 0 };
    stuffed + s + CAN_FOOTER_BITS + INTERMISSION_BITS
}

/// Bits of a CAN FD frame with an 11-bit ID and `len` data bytes (a valid FD length).
pub fn fd_frame_bits(len: usize, stuffing: bool) -> u32 {
    let (_, _, total) = fd_split(len, stuffing);
    total
}

/// (bits at the nominal rate, bits at the data rate, total).
fn fd_split(len: usize, stuffing: bool) -> (u32, u32, u32) {
    let data = 8 * len.min(64) as u32;
    let crc = if len <= 16 {
        CANFD_CRC17_FIELD_BITS
    } else {
        CANFD_CRC21_FIELD_BITS
    };
    let stuffed = CANFD_HEADER_SFF_BITS + data;
    let s = if stuffing { stuff_bits(stuffed) } else { 0 };
    let total = stuffed + s + crc + CANFD_FOOTER_BITS + INTERMISSION_BITS;
    // Stuff bits inside the arbitration phase run at the nominal rate.
    let s_arb = if stuffing {
        stuff_bits(CANFD_ARBITRATION_BITS).min(s)
    } else {
        0
    };
    let nominal = CANFD_ARBITRATION_BITS + s_arb + CANFD_FOOTER_BITS + INTERMISSION_BITS;
    (nominal, total - nominal, total)
}

/// Time a CAN FD frame with bit-rate switching occupies the bus, in nanoseconds.
pub fn fd_frame_time_ns(len: usize, stuffing: bool, rates: BitRates) -> u64 {
    let (nominal, data, _) = fd_split(len, stuffing);
    let ns =
        |bits: u32, bps: u32| (u64::from(bits) * 1_000_000_000).div_ceil(u64::from(bps.max(1)));
    ns(nominal, rates.nominal_bps) + ns(data, rates.data_bps)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values from shared/spec/platform-notes.md (Linux can/length.h arithmetic).
    #[test]
    fn classic_8_byte_matches_kernel_figures() {
        assert_eq!(classic_frame_bits(8, false), 111);
        assert_eq!(classic_frame_bits(8, true), 135);
    }

    #[test]
    fn fd_64_byte_matches_kernel_figures() {
        assert_eq!(fd_frame_bits(64, false), 579);
        assert_eq!(fd_frame_bits(64, true), 712);
    }

    #[test]
    fn fd_frame_times_fall_in_the_measured_ranges() {
        let r = BitRates::CELL;
        for (len, lo, hi) in [
            (64, 138_000, 172_000),
            (32, 87_000, 107_000),
            (8, 48_000, 58_000),
        ] {
            let fast = fd_frame_time_ns(len, false, r);
            let slow = fd_frame_time_ns(len, true, r);
            assert!(
                lo <= fast && fast <= slow && slow <= hi,
                "{len}: {fast} {slow}"
            );
        }
    }

    #[test]
    fn longer_frames_never_take_fewer_bits() {
        let mut last = 0;
        for &len in &protocol::frame::FD_LENGTHS {
            let b = fd_frame_bits(len, true);
            assert!(b >= last);
            last = b;
        }
    }
}
