//! The plant's drive command watchdog, one per machine, as a real drive has: after its commands
//! missed for the watchdog's time in a row it de-energises the drives and stays latched — a late
//! or resumed command does not re-energise them — until the cell supervisor re-arms it
//! explicitly (when it arms the agents).

/// One machine's drive watchdog.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriveWatchdog {
    /// Misses in a row that trip it \[ticks\].
    limit: u32,
    run_of_misses: u32,
    tripped: bool,
}

impl DriveWatchdog {
    /// A watchdog that trips after `limit_ticks` misses in a row (at least 1).
    pub fn new(limit_ticks: u32) -> Self {
        Self {
            limit: limit_ticks.max(1),
            run_of_misses: 0,
            tripped: false,
        }
    }

    /// A timely command arrived. Whether the drives may take its enable (not while latched).
    pub fn command(&mut self) -> bool {
        self.run_of_misses = 0;
        !self.tripped
    }

    /// The command of this tick missed. True on the tick it trips.
    pub fn miss(&mut self) -> bool {
        self.run_of_misses = self.run_of_misses.saturating_add(1);
        if !self.tripped && self.run_of_misses >= self.limit {
            self.tripped = true;
            return true;
        }
        false
    }

    /// Misses in a row so far.
    pub fn run_of_misses(&self) -> u32 {
        self.run_of_misses
    }

    /// Latched: the drives stay de-energised.
    pub fn tripped(&self) -> bool {
        self.tripped
    }

    /// The cell supervisor's explicit re-arm.
    pub fn rearm(&mut self) {
        self.tripped = false;
        self.run_of_misses = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 11: after "agent silent" the next timely command re-energised the drives.
    #[test]
    fn the_drive_watchdog_latches_until_the_supervisor_rearms_it() {
        let mut w = DriveWatchdog::new(3);
        assert!(w.command());
        assert!(!w.miss() && !w.miss());
        assert!(w.command(), "two misses do not trip");
        assert!(!w.miss() && !w.miss());
        assert!(w.miss(), "the third in a row trips");
        assert!(w.tripped());
        for _ in 0..10 {
            assert!(!w.command(), "a resumed command does not re-energise");
        }
        assert!(!w.miss(), "trips once");
        w.rearm();
        assert!(!w.tripped());
        assert!(w.command());
    }
}
