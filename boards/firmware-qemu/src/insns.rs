//! Instructions per tick, from SysTick under QEMU's `-icount shift=0` (virtual time advances
//! exactly 1 ns per instruction, and SysTick counts that virtual time on the core clock). The
//! counts-to-instructions factor is calibrated on a loop of known length, so it does not rely on
//! the board's clock frequency. QEMU does not model the M4's pipeline, wait states or FPU
//! latencies: these are instruction counts, a proxy for cycles, not cycles.

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

const RELOAD: u32 = 0x00FF_FFFF;

/// A free-running SysTick and its calibration.
pub struct Counter {
    /// Instructions per SysTick count, ×1024.
    per_count_x1024: u64,
}

/// Runs `2 n` instructions (the loop's `subs` and `bne`).
#[inline(never)]
fn spin(n: u32) {
    // SAFETY: register-only loop.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {0}, {0}, #1",
            "bne 2b",
            inout(reg) n => _,
            options(nomem, nostack)
        );
    }
}

fn now() -> u32 {
    SYST::get_current()
}

/// Counts elapsed between two readings (SysTick counts down, 24 bits).
fn elapsed(before: u32, after: u32) -> u32 {
    before.wrapping_sub(after) & RELOAD
}

impl Counter {
    /// Starts SysTick (no interrupt) and calibrates it. `None` if SysTick does not advance
    /// (then no instruction counts are reported).
    pub fn start(mut syst: SYST) -> Option<Self> {
        syst.disable_interrupt();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        const N: u32 = 400_000;
        let b = now();
        spin(N);
        let c = u64::from(elapsed(b, now()));
        if c == 0 {
            return None;
        }
        Some(Self {
            per_count_x1024: 2 * u64::from(N) * 1024 / c,
        })
    }

    /// A reading to pass to [`Counter::instructions_since`].
    #[inline(always)]
    pub fn mark(&self) -> u32 {
        now()
    }

    /// Instructions since `mark` (to the counter's resolution).
    #[inline(always)]
    pub fn instructions_since(&self, mark: u32) -> u64 {
        u64::from(elapsed(mark, now())) * self.per_count_x1024 / 1024
    }

    /// Instructions per count (the resolution).
    pub fn resolution(&self) -> u64 {
        self.per_count_x1024 / 1024
    }
}
