//! Liveness and sequence supervision of one incoming stream (the encoder samples, the
//! peer's cooperation frames), from the stamp each carries: the tick it belongs to and its
//! wrapping alive counter.

use protocol::Header;

/// `now_us / period_us` (`period_us` 0 counts as 1), with the M4F's 32-bit divide while the time
/// fits 32 bits (the first 71 minutes): a 64-bit division is a library call there.
pub fn ticks_of(now_us: u64, period_us: u32) -> u64 {
    let p = period_us.max(1);
    match u32::try_from(now_us) {
        Ok(n) => u64::from(n / p),
        Err(_) => now_us / u64::from(p),
    }
}

/// How a received frame relates to the previous one of its stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// A newer tick than any seen before (the first frame is fresh).
    Fresh,
    /// The same tick again (a re-sent or duplicated frame).
    Repeated,
    /// An older tick than one already seen.
    Stale,
}

/// Supervises one stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamMonitor {
    last: Option<Header>,
    /// Time the last fresh frame arrived \[µs\].
    last_fresh_us: Option<u64>,
    /// Consecutive ticks with a repeated/stale frame and no fresh one (reset by a fresh frame).
    pub bad_run: u8,
    /// Time of the last tick counted in `bad_run` \[µs\] (a tick counts once).
    last_bad_us: Option<u64>,
    /// Frames missing between fresh ones (tick gaps), saturating.
    pub missed: u16,
    /// Repeated or stale frames, saturating.
    pub stale: u16,
    /// Fresh frames whose alive counter did not follow the previous one (frames of this ID lost
    /// within a tick, or a sender restart), saturating.
    pub alive_gaps: u16,
}

impl StreamMonitor {
    /// Classifies a received header at `now_us` and updates the counters.
    pub fn observe(&mut self, h: &Header, now_us: u64) -> Freshness {
        let fresh = match self.last {
            None => Freshness::Fresh,
            Some(l) if h.tick > l.tick => {
                let gap = h.tick - l.tick - 1;
                self.missed = self
                    .missed
                    .saturating_add(gap.min(u32::from(u16::MAX)) as u16);
                // One frame per tick: the alive counter advances by exactly the tick step.
                let expected = l.alive.wrapping_add((h.tick - l.tick) as u8);
                if h.alive != expected {
                    self.alive_gaps = self.alive_gaps.saturating_add(1);
                }
                Freshness::Fresh
            }
            Some(l) if h.tick == l.tick => Freshness::Repeated,
            Some(_) => Freshness::Stale,
        };
        match fresh {
            Freshness::Fresh => {
                self.last = Some(*h);
                self.last_fresh_us = Some(now_us);
                self.bad_run = 0;
            }
            Freshness::Repeated | Freshness::Stale => {
                self.stale = self.stale.saturating_add(1);
                // Per tick, and not in a tick that brought a fresh frame: an older frame that
                // a delay put behind a newer one is counted, not a sign of a stuck sender.
                let fresh_now = self.last_fresh_us == Some(now_us);
                if !fresh_now && self.last_bad_us != Some(now_us) {
                    self.bad_run = self.bad_run.saturating_add(1);
                    self.last_bad_us = Some(now_us);
                }
            }
        }
        fresh
    }

    /// Ticks since the last fresh frame (None if none yet), `period_us` > 0.
    pub fn silence_ticks(&self, now_us: u64, period_us: u32) -> Option<u64> {
        self.last_fresh_us
            .map(|t| now_us.saturating_sub(t) / u64::from(period_us.max(1)))
    }

    /// True if the stream has been fresh within `limit` ticks: `silence_ticks ≤ limit`, i.e.
    /// silence < (limit + 1)·period, which needs no 64-bit division (a library call on the M4F,
    /// several times a tick); the product saturates instead of overflowing.
    pub fn alive(&self, now_us: u64, period_us: u32, limit: u32) -> bool {
        let window = (u64::from(limit) + 1).saturating_mul(u64::from(period_us.max(1)));
        self.last_fresh_us
            .is_some_and(|t| now_us.saturating_sub(t) < window)
    }

    /// Restarts the silence clock at `now_us` (e.g. when a supervision window opens).
    pub fn restart_clock(&mut self, now_us: u64) {
        if self.last_fresh_us.is_some() {
            self.last_fresh_us = Some(now_us);
        }
    }

    /// The last fresh header.
    pub fn last(&self) -> Option<Header> {
        self.last
    }
}
