//! The end-to-end check (`protocol::e2e`): the CRC is CRC-16/CCITT-FALSE, computed as AUTOSAR
//! Profile 5 computes it, over the documented bytes and data ID; what the check rejects.

mod common;

use common::{reference_crc, reference_e2e_crc};
use protocol::e2e::{self, E2eError};

#[test]
fn crc_is_crc16_ccitt_false() {
    // The catalogue's check value ("123456789"), through the profile's CRC with the data ID
    // bytes taken off again: CRC("123456789" ‖ id) vs the oracle over the same bytes.
    assert_eq!(reference_crc(b"123456789"), 0x29B1);
    let data: Vec<u8> = (0u8..=200).map(|i| i.wrapping_mul(37)).collect();
    for n in 0..data.len() {
        for id in [0x000u16, 0x100, 0x501, 0x7FF] {
            let mut with_id = data[..n].to_vec();
            with_id.extend_from_slice(&e2e::data_id(id).to_le_bytes());
            assert_eq!(
                e2e::crc(id, &data[..n]),
                reference_crc(&with_id),
                "{n} {id:#X}"
            );
        }
    }
}

/// The profile's own examples (PRS_E2EProtocol, E2E Profile 5 protocol examples: data ID
/// 0x1234, counter 0, data all zero).
#[test]
fn profile_5_examples() {
    // 8-byte frame, E2E header at offset 0: the CRC covers bytes 2..8 → 1C CA.
    assert_eq!(e2e::p05_crc(0x1234, &[0; 6]).to_le_bytes(), [0x1C, 0xCA]);
    // 16-byte frame, E2E header at offset 8: the CRC covers bytes 0..8 and 10..16 → 28 91.
    assert_eq!(e2e::p05_crc(0x1234, &[0; 14]).to_le_bytes(), [0x28, 0x91]);
}

#[test]
fn data_id_is_the_identifier_under_the_domain_prefix() {
    assert_eq!(e2e::data_id(0x000), 0x0800);
    assert_eq!(e2e::data_id(0x101), 0x0901);
    assert_eq!(e2e::data_id(0x7FF), 0x0FFF);
    // A k-bit identifier difference is a k-bit data-ID difference (what the HD-4 argument needs).
    for a in 0..0x800u16 {
        for bit in 0..11 {
            let b = a ^ (1 << bit);
            assert_eq!((e2e::data_id(a) ^ e2e::data_id(b)).count_ones(), 1);
        }
    }
}

#[test]
fn protect_then_check_and_what_check_rejects() {
    let mut p = [0u8, 0, 7, 1, 2, 3, 4, 5];
    e2e::protect(0x110, &mut p).unwrap();
    assert_eq!(
        u16::from_le_bytes([p[0], p[1]]),
        reference_e2e_crc(0x110, &p)
    );
    assert_eq!(e2e::check(0x110, &p), Ok(()));
    // the same bytes under a sibling identifier
    assert!(matches!(
        e2e::check(0x111, &p),
        Err(E2eError::Mismatch { .. })
    ));
    // a flipped counter bit
    let mut q = p;
    q[2] ^= 1;
    assert_eq!(
        e2e::check(0x110, &q),
        Err(E2eError::Mismatch {
            received: u16::from_le_bytes([p[0], p[1]]),
            computed: reference_e2e_crc(0x110, &q),
        })
    );
    // too short to hold a CRC
    assert_eq!(e2e::check(0x110, &[0x12]), Err(E2eError::TooShort));
    assert_eq!(e2e::check(0x110, &[]), Err(E2eError::TooShort));
    assert_eq!(e2e::protect(0x110, &mut [0u8; 1]), Err(E2eError::TooShort));
    // a bare CRC protects the data ID alone
    let mut r = [0u8; 2];
    e2e::protect(0x200, &mut r).unwrap();
    assert_eq!(e2e::check(0x200, &r), Ok(()));
    assert!(e2e::check(0x201, &r).is_err());
}

#[test]
fn errors_display() {
    assert!(E2eError::TooShort.to_string().contains('2'));
    let s = E2eError::Mismatch {
        received: 0x1234,
        computed: 0xABCD,
    }
    .to_string();
    assert!(s.contains("0x1234") && s.contains("0xABCD"), "{s}");
    let _: Box<dyn std::error::Error> = Box::new(E2eError::TooShort);
}
