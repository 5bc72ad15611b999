//! Host timings of the 3-RCC kinematics (the per-tick path: IK, J_t, warm DK; and the robust DK).
use criterion::{Criterion, criterion_group, criterion_main};
use firmware_rcc::kinematics::{self as k, RccGeometry};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let g = RccGeometry::REFERENCE;
    let p = Vector3::new(0.031f32, -0.047, 0.312);
    let d = k::inverse(&g, &p).unwrap().d;
    let guess = p + Vector3::new(0.0005, -0.0003, 0.0002);
    let f = Vector3::new(3.0f32, -2.0, 15.0);
    c.bench_function("rcc inverse", |b| b.iter(|| k::inverse(&g, black_box(&p))));
    c.bench_function("rcc jacobian", |b| {
        b.iter(|| k::jacobian(&g, black_box(&p)))
    });
    c.bench_function("rcc inverse_condition", |b| {
        let j = k::jacobian(&g, &p).unwrap();
        b.iter(|| k::inverse_condition(black_box(&j)))
    });
    c.bench_function("rcc check_workspace", |b| {
        b.iter(|| k::check_workspace(&g, black_box(&p)))
    });
    c.bench_function("rcc forward (bisection + Newton)", |b| {
        b.iter(|| k::forward(&g, black_box(&d)))
    });
    c.bench_function("rcc forward_warm (0.6 mm guess)", |b| {
        b.iter(|| k::forward_warm(&g, black_box(&d), black_box(&guess)))
    });
    c.bench_function("rcc actuator_forces", |b| {
        b.iter(|| k::actuator_forces(&g, black_box(&p), black_box(&f)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
