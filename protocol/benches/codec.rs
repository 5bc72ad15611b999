//! Encode and decode cost per message kind (host; the MCU figure is what the panic-audit image
//! would run, not measured here). `cargo bench -p protocol`.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use protocol::{Frame, Message};
use std::hint::black_box;

fn codec(c: &mut Criterion) {
    let samples = common::samples();
    let frames: Vec<Frame> = samples.iter().map(|(_, m)| m.encode().unwrap()).collect();
    c.bench_function("encode all 16 ids", |b| {
        b.iter(|| {
            for (_, m) in &samples {
                black_box(black_box(m).encode().unwrap());
            }
        })
    });
    c.bench_function("decode all 16 ids", |b| {
        b.iter(|| {
            for f in &frames {
                black_box(Message::decode(black_box(f)).unwrap());
            }
        })
    });
    let bad = Frame::new(0x110, &[0xFF; 20]).unwrap();
    c.bench_function("decode reject (malformed actuator)", |b| {
        b.iter(|| black_box(Message::decode(black_box(&bad)).is_err()))
    });
}

criterion_group!(benches, codec);
criterion_main!(benches);
