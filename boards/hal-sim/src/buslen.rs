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

/// DLC code of a valid CAN FD length.
fn fd_dlc(len: usize) -> u32 {
    match len {
        0..=8 => len as u32,
        9..=12 => 9,
        13..=16 => 10,
        17..=20 => 11,
        21..=24 => 12,
        25..=32 => 13,
        33..=48 => 14,
        _ => 15,
    }
}

/// Bits of one actual CAN FD frame (11-bit ID, bit-rate switch) with its exact dynamic stuff
/// bits: SOF through the data field are stuffed as transmitted (a complementary bit after five
/// equal ones); the CRC field's fixed stuff bits, ACK, EOF and IFS are as in `can/length.h`.
/// Returns (bits at the nominal rate, bits at the data rate).
pub fn fd_frame_bits_exact(id: u16, data: &[u8]) -> (u32, u32) {
    let mut bits: Vec<bool> = Vec::with_capacity(22 + 8 * data.len());
    bits.push(false); // SOF
    for i in (0..11).rev() {
        bits.push((id >> i) & 1 == 1);
    }
    bits.extend([false, false, true, false, true]); // RRS, IDE, FDF, res, BRS
    bits.push(false); // ESI
    let dlc = fd_dlc(data.len());
    for i in (0..4).rev() {
        bits.push((dlc >> i) & 1 == 1);
    }
    for b in data {
        for i in (0..8).rev() {
            bits.push((b >> i) & 1 == 1);
        }
    }
    let (mut run, mut last) = (0u32, None);
    let (mut stuff_arb, mut stuff_data) = (0u32, 0u32);
    for (i, &b) in bits.iter().enumerate() {
        if Some(b) == last {
            run += 1;
        } else {
            run = 1;
            last = Some(b);
        }
        if run == 5 {
            if i < CANFD_ARBITRATION_BITS as usize {
                stuff_arb += 1;
            } else {
                stuff_data += 1;
            }
            // The stuff bit is the complement and starts a new run.
            last = Some(!b);
            run = 1;
        }
    }
    let crc = if data.len() <= 16 {
        CANFD_CRC17_FIELD_BITS
    } else {
        CANFD_CRC21_FIELD_BITS
    };
    let nominal = CANFD_ARBITRATION_BITS + stuff_arb + CANFD_FOOTER_BITS + INTERMISSION_BITS;
    let data_phase = (bits.len() as u32 - CANFD_ARBITRATION_BITS) + stuff_data + crc;
    (nominal, data_phase)
}

/// Time one actual CAN FD frame occupies the bus, with its exact stuff bits \[ns\].
pub fn fd_frame_time_exact_ns(id: u16, data: &[u8], rates: BitRates) -> u64 {
    let (nominal, data_bits) = fd_frame_bits_exact(id, data);
    let ns =
        |bits: u32, bps: u32| (u64::from(bits) * 1_000_000_000).div_ceil(u64::from(bps.max(1)));
    ns(nominal, rates.nominal_bps) + ns(data_bits, rates.data_bps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_stuffing_lies_between_none_and_the_worst_case() {
        for &len in &protocol::frame::FD_LENGTHS {
            for pattern in [0x00u8, 0xFF, 0x55, 0x0F, 0x3C] {
                let data = vec![pattern; len];
                let (n, d) = fd_frame_bits_exact(0x123, &data);
                assert!(n + d >= fd_frame_bits(len, false), "{len} {pattern:#x}");
                assert!(n + d <= fd_frame_bits(len, true), "{len} {pattern:#x}");
            }
        }
    }

    #[test]
    fn exact_stuffing_counts_hand_worked_cases() {
        // ID 0x000: SOF + 11 zeros + RRS + IDE = 14 zeros, then FDF = 1: on the wire
        // 00000 1 00000 1 0000 1 — two stuff bits in the arbitration phase.
        let (n, _) = fd_frame_bits_exact(0x000, &[]);
        assert_eq!(
            n,
            CANFD_ARBITRATION_BITS + 2 + CANFD_FOOTER_BITS + INTERMISSION_BITS
        );
        // Alternating data never stuffs: 0x55 bytes add exactly 8 bits each.
        let (_, d0) = fd_frame_bits_exact(0x2AA, &[0x55; 8]);
        let (_, d1) = fd_frame_bits_exact(0x2AA, &[0x55; 12]);
        assert_eq!(d1 - d0, 32, "{d0} {d1}");
    }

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
