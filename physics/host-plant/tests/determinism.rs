//! Determinism: the same parameters and the same command sequence give a bit-identical state
//! digest; a different command gives a different one.
use host_plant::{DriveCommands, Plant, PlantParams};

fn run(params: &PlantParams, bump: f64) -> (u64, u64) {
    let mut plant = Plant::new(params).unwrap();
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for k in 0..1500u32 {
        // a deterministic pseudo-random command stream (xorshift), pushing the peg down
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let r = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let down = 0.02 + 0.01 * r + if k == 700 { bump } else { 0.0 };
        let cmd = DriveCommands {
            rcc: [down, down + 0.002 * r, down - 0.002 * r],
            rcc_enable: true,
            cpu: [0.001 * r, -0.001 * r, 0.0],
            cpu_enable: true,
        };
        plant.step(&cmd);
    }
    (plant.digest(), plant.observe().tip_in_task[2].to_bits())
}

#[test]
fn same_inputs_same_digest() {
    for params in [PlantParams::reference(), {
        let mut s = PlantParams::reference();
        s.initial.rcc_platform_m = [0.0, 0.0, 0.298];
        s
    }] {
        let a = run(&params, 0.0);
        let b = run(&params, 0.0);
        assert_eq!(a, b);
        let c = run(&params, 1e-9);
        assert_ne!(a.0, c.0, "a 1e-9 duty change must change the digest");
    }
}

#[test]
fn clones_continue_identically() {
    let mut a = Plant::new(&PlantParams::reference()).unwrap();
    let cmd = DriveCommands {
        rcc: [0.03; 3],
        rcc_enable: true,
        cpu: [0.0; 3],
        cpu_enable: true,
    };
    for _ in 0..100 {
        a.step(&cmd);
    }
    let mut b = a.clone();
    for _ in 0..100 {
        a.step(&cmd);
        b.step(&cmd);
    }
    assert_eq!(a.digest(), b.digest());
    assert_eq!(a.time_us(), 200 * 1000);
    assert_eq!(a.tick(), 200);
}
