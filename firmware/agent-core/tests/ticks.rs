//! Limits given in time become tick counts: whole periods, at least one, the same time at any
//! period.

use agent_core::config::{ticks_in, ticks_in_s};

#[test]
fn whole_periods_in_a_duration_at_least_one() {
    assert_eq!(ticks_in(20_000, 1000), 20);
    assert_eq!(ticks_in(20_000, 200), 100);
    assert_eq!(ticks_in(20_500, 1000), 20);
    assert_eq!(ticks_in(500, 1000), 1);
    assert_eq!(ticks_in(0, 1000), 1);
    assert_eq!(ticks_in(1000, 0), 1000);
}

#[test]
fn whole_periods_in_seconds_at_least_one() {
    // the f32 quotient truncated: within one tick of the exact count, never above it
    for (s, dt, exact) in [
        (3.0_f32, 1e-3_f32, 3000_u32),
        (0.5, 2e-4, 2500),
        (30.0, 1e-3, 30_000),
        (0.05, 1e-3, 50),
    ] {
        let n = ticks_in_s(s, dt);
        assert!(n <= exact && n + 1 >= exact, "{s} s at {dt} s: {n}");
    }
    assert_eq!(ticks_in_s(2.5e-3, 1e-3), 2);
    assert_eq!(ticks_in_s(1e-4, 1e-3), 1);
}

#[test]
fn degenerate_times_and_periods() {
    assert_eq!(ticks_in_s(f32::INFINITY, 1e-3), u32::MAX);
    assert_eq!(ticks_in_s(f32::MAX, 1e-3), u32::MAX);
    assert_eq!(ticks_in_s(f32::NAN, 1e-3), 1);
    assert_eq!(ticks_in_s(-1.0, 1e-3), 1);
    assert_eq!(ticks_in_s(0.0, 1e-3), 1);
    assert_eq!(ticks_in_s(1.0, 0.0), 1);
    assert_eq!(ticks_in_s(1.0, f32::NAN), 1);
}
