//! HIL ticks per second in process: the plant, both agents on their simulated boards and the
//! in-process bus, in lockstep. Throughput is reported in ticks (1 tick = 1 ms simulated), so
//! criterion's "elem/s" is the HIL rate and elem/s ÷ 1000 the real-time factor.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hal_sim::FaultInjection;
use pkm_cell::Scenario;
use pkm_cell::inprocess;
use pkm_cell::lockstep::RunOptions;

fn bench(c: &mut Criterion) {
    let sc = Scenario::reference();
    let mut g = c.benchmark_group("hil_in_process");
    g.sample_size(10);
    // Gross motion only (free space: few plant sub-steps per tick).
    let gross = 1500u32;
    g.throughput(Throughput::Elements(u64::from(gross)));
    g.bench_function("gross_motion_1500_ticks", |b| {
        b.iter(|| {
            let opts = RunOptions {
                max_ticks: Some(gross),
                ..RunOptions::default()
            };
            inprocess::run(&sc, &opts, FaultInjection::NONE, &mut |_| {}).map(|r| r.ticks_run)
        })
    });
    // The whole reference run: gross motion, approach and the contact phase to its verdict.
    let full = inprocess::run(
        &sc,
        &RunOptions::default(),
        FaultInjection::NONE,
        &mut |_| {},
    )
    .map(|r| r.ticks_run)
    .unwrap_or(1);
    g.throughput(Throughput::Elements(u64::from(full)));
    g.bench_function("reference_run_to_verdict", |b| {
        b.iter(|| {
            inprocess::run(
                &sc,
                &RunOptions::default(),
                FaultInjection::NONE,
                &mut |_| {},
            )
            .map(|r| r.ticks_run)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
