//! Stream supervision from the header's tick and alive counter.

use agent_core::watchdog::{Freshness, StreamMonitor};
use protocol::Header;

fn h(tick: u32, alive: u8) -> Header {
    Header { tick, alive }
}

#[test]
fn fresh_repeated_stale_and_gaps() {
    let mut m = StreamMonitor::default();
    assert_eq!(m.observe(&h(10, 0), 10_000), Freshness::Fresh);
    assert_eq!(m.observe(&h(11, 1), 11_000), Freshness::Fresh);
    assert_eq!(m.observe(&h(11, 1), 12_000), Freshness::Repeated);
    assert_eq!(m.bad_run, 1);
    assert_eq!(m.observe(&h(9, 200), 13_000), Freshness::Stale);
    assert_eq!(m.bad_run, 2);
    assert_eq!(m.stale, 2);
    // Ticks 12..14 lost: 3 missed frames.
    assert_eq!(m.observe(&h(15, 5), 14_000), Freshness::Fresh);
    assert_eq!(m.missed, 3);
    assert_eq!(m.bad_run, 0);
    assert_eq!(m.last(), Some(h(15, 5)));
    assert_eq!(
        m.alive_gaps, 0,
        "alive advanced with the ticks (1 → 5 over 11 → 15)"
    );
    // Next tick, but the alive counter jumped: a frame of this ID was lost within a tick.
    assert_eq!(m.observe(&h(16, 9), 15_000), Freshness::Fresh);
    assert_eq!(m.alive_gaps, 1);
    // Wrapping is in sequence.
    let mut w = StreamMonitor::default();
    w.observe(&h(1, 255), 0);
    w.observe(&h(2, 0), 1000);
    assert_eq!(w.alive_gaps, 0);
}

#[test]
fn silence_is_measured_from_the_last_fresh_frame() {
    let mut m = StreamMonitor::default();
    assert_eq!(m.silence_ticks(5_000, 1000), None);
    assert!(!m.alive(5_000, 1000, 20));
    m.observe(&h(1, 0), 1_000);
    // A repeated frame does not refresh the clock.
    m.observe(&h(1, 0), 15_000);
    assert_eq!(m.silence_ticks(21_000, 1000), Some(20));
    assert!(m.alive(21_000, 1000, 20));
    assert!(!m.alive(22_000, 1000, 20));
    m.restart_clock(22_000);
    assert!(m.alive(22_000, 1000, 20));
}

/// Issue 11: with latency, an older frame delivered behind a newer one in the same tick counted
/// towards `StaleFrame` as if the sender were stuck; bad frames count per tick without a fresh one.
#[test]
fn a_delayed_older_frame_in_a_tick_with_a_fresh_one_is_not_a_bad_tick() {
    let mut m = StreamMonitor::default();
    for k in 1..=10u32 {
        let now = u64::from(k) * 1000;
        // tick k brings k + 1 and, delayed behind it, k
        assert_eq!(m.observe(&h(2 * k + 1, 0), now), Freshness::Fresh);
        assert_eq!(m.observe(&h(2 * k, 0), now), Freshness::Stale);
        assert_eq!(m.bad_run, 0);
    }
    // Several bad frames in one tick without a fresh one are one bad tick; three such ticks, 3.
    for k in 11..=13u64 {
        m.observe(&h(5, 0), k * 1000);
        m.observe(&h(6, 0), k * 1000);
    }
    assert_eq!(m.bad_run, 3);
    assert_eq!(m.observe(&h(100, 0), 14_000), Freshness::Fresh);
    assert_eq!(m.bad_run, 0);
}

proptest::proptest! {
    /// `alive` (no division) agrees with its definition through `silence_ticks`.
    #[test]
    fn alive_is_silence_within_limit(
        last in 0u64..1u64 << 40,
        gap in 0u64..1u64 << 34,
        period in 0u32..=u32::MAX,
        limit in 0u32..=u32::MAX,
    ) {
        let mut m = StreamMonitor::default();
        m.observe(&h(1, 0), last);
        let now = last + gap;
        let want = m.silence_ticks(now, period).is_some_and(|s| s <= u64::from(limit));
        proptest::prop_assert_eq!(m.alive(now, period, limit), want);
    }
}
