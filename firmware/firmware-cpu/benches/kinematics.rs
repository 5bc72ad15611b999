//! Host timings of the 3-CPU kinematics (the per-tick path: IK, J_s, warm DK; and the closed form).
use criterion::{Criterion, criterion_group, criterion_main};
use firmware_cpu::kinematics::{self as k, CpuGeometry};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let g = CpuGeometry::REFERENCE;
    let e = Vector3::new(0.12f32, -0.21, 0.17);
    let r = k::rotation_from_euler(&e);
    let a = k::inverse(&g, &r).unwrap();
    let guess = k::rotation_from_euler(&(e + Vector3::new(0.002, -0.001, 0.0015)));
    let tau = Vector3::new(0.3f32, -0.2, 0.5);
    c.bench_function("cpu inverse", |b| b.iter(|| k::inverse(&g, black_box(&r))));
    c.bench_function("cpu jacobian", |b| {
        b.iter(|| k::jacobian(&g, black_box(&r)))
    });
    c.bench_function("cpu check_workspace", |b| {
        b.iter(|| k::check_workspace(&g, black_box(&r)))
    });
    c.bench_function("cpu forward (closed form + Newton)", |b| {
        b.iter(|| k::forward(&g, black_box(&a)))
    });
    c.bench_function("cpu forward_warm (0.15 deg guess)", |b| {
        b.iter(|| k::forward_warm(&g, black_box(&a), black_box(&guess)))
    });
    c.bench_function("cpu orientation_error", |b| {
        b.iter(|| k::orientation_error(black_box(&r), black_box(&guess)))
    });
    c.bench_function("cpu actuator_forces", |b| {
        b.iter(|| k::actuator_forces(&g, black_box(&r), black_box(&tau)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
