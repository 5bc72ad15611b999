//! Real-time factor of the full plant (both machines, six drives, contact) during insertion:
//! the reference peg inside the bore, riding on the wall under a 40 N push at ≈ 2 mm/s, stepped
//! in whole 1 ms control ticks (the contact sub-step count the plant derives: 18 per tick).
//! Also the free-flight step for comparison. Prints the real-time factor = simulated time /
//! wall time (goal ≥ 50×).
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use host_plant::{DriveCommands, Plant, PlantParams};
use std::hint::black_box;

#[path = "../tests/support/mod.rs"]
mod support;

const TICKS: u32 = 100;

/// The reference cell (hole not tilted, so the test controller can insert), run until the peg
/// is 2 mm into the bore; returns the plant and the command that keeps it sliding in.
fn in_the_bore() -> (Plant, DriveCommands) {
    let mut params = PlantParams::reference();
    params.placement.cpu_base_tilt_deg = [0.0; 3];
    let mut plant = Plant::new(&params).expect("reference plant");
    let ctl = support::TestController {
        push_n: 40.0,
        approach_speed: 0.02,
        fine_gap: 0.003,
        d_push: 2.0e4,
        v_fine: 0.003,
        ..support::TestController::default()
    };
    let mut cmd = ctl.command(&plant);
    for _ in 0..20_000 {
        cmd = ctl.command(&plant);
        plant.step(&cmd);
        if plant.observe().insertion_depth_m > 0.002 {
            break;
        }
    }
    assert!(
        plant.observe().contacts > 0,
        "the bench must run in contact"
    );
    (plant, cmd)
}

fn real_time_factor(plant: &Plant, cmd: &DriveCommands) -> (f64, u32) {
    let mut p = plant.clone();
    let n = 2000;
    let t0 = std::time::Instant::now();
    let mut contact_ticks = 0;
    for _ in 0..n {
        p.step(black_box(cmd));
        if p.observe().contacts > 0 {
            contact_ticks += 1;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    (f64::from(n) * 1e-3 / wall, contact_ticks)
}

fn bench(c: &mut Criterion) {
    let (plant, cmd) = in_the_bore();
    // one untimed run warms caches and the clock; then the median of five 2 s simulated runs
    let _ = real_time_factor(&plant, &cmd);
    let mut runs: Vec<(f64, u32)> = (0..5).map(|_| real_time_factor(&plant, &cmd)).collect();
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (rtf, ct) = runs[2];
    println!(
        "insertion: {} sub-steps per contact tick, real-time factor {rtf:.0}× (median of 5 runs, \
         {:.0}–{:.0}×; {ct}/2000 ticks in contact; goal ≥ 50×)",
        plant.substeps_per_tick().1,
        runs[0].0,
        runs[4].0
    );
    c.bench_function("plant_insertion_100_ticks", |b| {
        b.iter_batched(
            || plant.clone(),
            |mut p| {
                for _ in 0..TICKS {
                    p.step(black_box(&cmd));
                }
                p
            },
            BatchSize::SmallInput,
        )
    });
    let free = Plant::new(&PlantParams::reference()).expect("reference plant");
    let hold = DriveCommands {
        rcc: [0.01; 3],
        rcc_enable: true,
        cpu: [0.0; 3],
        cpu_enable: true,
    };
    c.bench_function("plant_free_flight_100_ticks", |b| {
        b.iter_batched(
            || free.clone(),
            |mut p| {
                for _ in 0..TICKS {
                    p.step(black_box(&hold));
                }
                p
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
