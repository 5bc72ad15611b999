//! The trace format: what is written reads back bit for bit, the header has its documented
//! length, and malformed input is an error — never a panic.
use agent_trace::{
    CellConfig, GainOverrides, Header, Record, TraceError, TraceNode, TraceReader, write_header,
    write_record,
};
use proptest::prelude::*;
use protocol::{ActivationKind, Frame};

/// A whole trace in memory.
fn encode(node: TraceNode, config: CellConfig, records: &[Record]) -> Vec<u8> {
    let mut buf = Vec::new();
    let mut sink = |b: &[u8]| buf.extend_from_slice(b);
    let header = Header {
        node,
        config,
        ticks: records.len() as u32,
    };
    write_header(&header, &mut sink);
    for r in records {
        write_record(r, &mut sink);
    }
    buf
}

fn config() -> CellConfig {
    CellConfig {
        period_us: 1000,
        watchdog_ms: 20,
        activation: ActivationKind::Smoothstep,
        switch_distance_m: 0.01,
        blend_width_m: 0.004,
        insertion_force_n: 10.0,
        insertion_depth_m: 0.02,
        hole_chamfer_depth_m: 5.0e-4,
        telemetry_every: 20,
        status_every: 50,
        heartbeat_every: 50,
        gains: GainOverrides {
            rcc_kp: Some(5.0e4),
            impedance_damping_ratio: Some(0.7),
            cpu_impedance: Some(-0.0),
            ..GainOverrides::default()
        },
    }
}

fn frame(id: u16, len: usize, seed: u8) -> Frame {
    let data: Vec<u8> = (0..len).map(|i| seed.wrapping_add(i as u8)).collect();
    Frame::new(id, &data).unwrap()
}

fn records() -> Vec<Record> {
    (0..3u32)
        .map(|k| Record {
            tick: k,
            now_us: u64::from(k) * 1000 + (1 << 40),
            counts: [i32::MIN, -1, i32::MAX - k as i32],
            rx: (0..k as usize * 7 + 1)
                .map(|i| frame(0x7FF - i as u16, [0, 8, 64][i % 3], i as u8))
                .collect(),
            // -0.0, a NaN payload and a subnormal: bit patterns, not values, round-trip.
            duty_bits: [(-0.0f32).to_bits(), 0x7FC0_1234, 1],
            enable: k % 2 == 1,
            tx: (0..k as usize * 4)
                .map(|i| frame(i as u16, [12, 48][i % 2], 0xF0))
                .collect(),
        })
        .collect()
}

fn header(n: usize) -> Header {
    Header {
        node: TraceNode::Cpu,
        config: config(),
        ticks: n as u32,
    }
}

fn bytes() -> Vec<u8> {
    let r = records();
    encode(TraceNode::Cpu, config(), &r)
}

/// Reads the whole trace; the first error, if any.
fn read_all(b: &[u8]) -> Result<(Header, Vec<Record>), TraceError> {
    let (h, mut r) = TraceReader::new(b)?;
    let mut v = Vec::new();
    while let Some(rec) = r.next_record()? {
        v.push(rec);
    }
    Ok((h, v))
}

/// Offset of the first record (header length): magic 8, version 2, node 1, period 4,
/// watchdog 1, activation 1, four f32 16, three u16 6, eight gains × 5 40, ticks 4.
const HEADER_LEN: usize = 8 + 2 + 1 + 4 + 1 + 1 + 20 + 6 + 40 + 4;

#[test]
fn what_is_written_reads_back_bit_for_bit() {
    let (h, v) = read_all(&bytes()).unwrap();
    assert_eq!(h, header(3));
    assert_eq!(v, records());
    assert_eq!(v[0].duty_bits[1], 0x7FC0_1234);
    assert_eq!(v[2].rx.len(), 15);
    assert_eq!(v[2].tx.len(), 8);
}

#[test]
fn the_header_has_its_documented_length() {
    let b = encode(TraceNode::Rcc, config(), &[]);
    assert_eq!(b.len(), HEADER_LEN);
    assert_eq!(&b[..8], b"PKMTRACE");
    let (h, v) = read_all(&b).unwrap();
    assert_eq!((h.node, h.ticks, v.len()), (TraceNode::Rcc, 0, 0));
}

#[test]
fn every_truncation_is_an_error() {
    let b = bytes();
    for n in 0..b.len() {
        assert!(
            matches!(read_all(&b[..n]), Err(TraceError::Truncated { .. })),
            "prefix of {n} bytes"
        );
    }
}

#[test]
fn bytes_after_the_last_record_are_an_error() {
    let mut b = bytes();
    let end = b.len();
    b.push(0);
    assert_eq!(read_all(&b), Err(TraceError::TrailingBytes { at: end }));
}

#[test]
fn wrong_magic_version_node_activation_and_flags_are_errors() {
    let b = bytes();
    let with = |at: usize, v: u8| {
        let mut c = b.clone();
        c[at] = v;
        read_all(&c)
    };
    assert_eq!(with(0, b'X'), Err(TraceError::BadMagic));
    assert_eq!(with(8, 3), Err(TraceError::BadVersion(3)));
    assert_eq!(with(10, 2), Err(TraceError::BadValue { at: 10 }));
    assert_eq!(with(16, 3), Err(TraceError::BadValue { at: 16 }));
    // first gain override's presence flag
    assert_eq!(with(43, 2), Err(TraceError::BadValue { at: 43 }));
}

/// Offsets inside the first record (tick 0: one rx frame of 0 bytes, no tx frame).
const RX_COUNT: usize = HEADER_LEN + 4 + 8 + 12;

#[test]
fn invalid_frames_and_too_many_frames_are_errors() {
    let b = bytes();
    let with = |at: usize, v: &[u8]| {
        let mut c = b.clone();
        c[at..at + v.len()].copy_from_slice(v);
        read_all(&c)
    };
    // the rx frame's id above 11 bits
    assert_eq!(
        with(RX_COUNT + 1, &0x800u16.to_le_bytes()),
        Err(TraceError::BadFrame { at: RX_COUNT + 1 })
    );
    // 17 rx frames of 0 bytes: more than a board hands over
    let mut c = b[..RX_COUNT].to_vec();
    c.push(17);
    for _ in 0..17 {
        c.extend_from_slice(&[0x10, 0, 0]);
    }
    assert_eq!(
        read_all(&c),
        Err(TraceError::TooManyFrames { at: RX_COUNT })
    );
    // a 9-byte frame is not a CAN FD length: turn the empty frame into 9 bytes of the
    // following fields
    assert_eq!(
        with(RX_COUNT + 3, &[9]),
        Err(TraceError::BadFrame { at: RX_COUNT + 1 })
    );
    // the enable flag (after the frame and the three duties)
    let enable = RX_COUNT + 1 + 3 + 12;
    assert_eq!(with(enable, &[7]), Err(TraceError::BadValue { at: enable }));
    // 9 tx frames of 0 bytes each fit the bytes but not the agent's 8
    let mut c = b[..enable + 1].to_vec();
    c.push(9);
    for _ in 0..9 {
        c.extend_from_slice(&[0x10, 0, 0]);
    }
    assert_eq!(
        read_all(&c),
        Err(TraceError::TooManyFrames { at: enable + 1 })
    );
}

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(b in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = read_all(&b);
    }

    #[test]
    fn any_mutation_of_a_valid_trace_never_panics(at in 0usize..2000, v in any::<u8>()) {
        let mut b = bytes();
        let at = at % b.len();
        b[at] = v;
        let _ = read_all(&b);
    }
}
