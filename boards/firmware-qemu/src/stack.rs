//! Stack high-water mark by painting: fill the unused stack below the stack pointer with a
//! pattern, run, and find the lowest word that no longer holds it. Everything runs on the main
//! stack and no interrupt is enabled, so nothing else writes there.
//!
//! A word the code writes with exactly the pattern's value would be missed; the deepest frame
//! would have to store it in its lowest word, which the report would under-state by one word
//! per such coincidence at most at the very bottom.

use core::ptr::{addr_of, read_volatile, write_volatile};

/// The paint.
const PAINT: u32 = 0xA5C3_5A3C;

unsafe extern "C" {
    // cortex-m-rt's link.x: the stack grows down from `_stack_start` to `_stack_end` (the end of
    // the statics).
    static _stack_start: u32;
    static _stack_end: u32;
}

/// Top of the stack (the initial stack pointer).
pub fn stack_top() -> usize {
    addr_of!(_stack_start) as usize
}

/// Lowest address the stack may reach (the end of the statics).
pub fn stack_limit() -> usize {
    addr_of!(_stack_end) as usize
}

/// The stack pointer now.
#[inline(always)]
pub fn sp() -> usize {
    cortex_m::register::msp::read() as usize
}

/// Paints `[bottom, top)` (word-aligned). Inlined, so it writes no frame of its own.
///
/// # Safety
/// `[bottom, top)` must be unused stack below the current stack pointer.
#[inline(always)]
pub unsafe fn paint(bottom: usize, top: usize) {
    let mut p = bottom & !3;
    while p < top {
        // SAFETY: the caller guarantees the range is free stack; no interrupt writes there.
        unsafe { write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
}

/// Lowest word of `[bottom, top)` that no longer holds the paint.
pub fn lowest_used(bottom: usize, top: usize) -> Option<usize> {
    let mut p = bottom & !3;
    while p < top {
        // SAFETY: a read of the stack region, word-aligned.
        if unsafe { read_volatile(p as *const u32) } != PAINT {
            return Some(p);
        }
        p += 4;
    }
    None
}

/// Tracks the deepest stack use over several painted stretches.
pub struct Watermark {
    /// Painted region of the current stretch: `[limit, top)`.
    top: usize,
    /// Lowest overwritten address seen so far.
    lowest: usize,
}

impl Watermark {
    /// Paints everything below the caller's stack pointer.
    #[inline(always)]
    pub fn start() -> Self {
        let mut w = Self {
            top: stack_limit(),
            lowest: stack_top(),
        };
        w.repaint();
        w
    }

    /// Folds in the current stretch's deepest use, then paints below the stack pointer again
    /// (inlined, so the paint reaches up to the caller's own frame and no callee frame is in it).
    #[inline(always)]
    pub fn repaint(&mut self) {
        self.scan();
        let top = sp() & !3;
        // SAFETY: [`_stack_end`, SP) is the unused part of the stack.
        unsafe { paint(stack_limit(), top) };
        self.top = top;
    }

    /// Folds the current stretch into the overall mark.
    pub fn scan(&mut self) {
        self.note(lowest_used(stack_limit(), self.top));
    }

    /// Folds in a use seen by a caller that repaints part of the stretch itself.
    pub fn note(&mut self, lowest: Option<usize>) {
        if let Some(p) = lowest {
            self.lowest = self.lowest.min(p);
        }
    }

    /// Deepest use overall: bytes below the top of the stack.
    pub fn overall_bytes(&mut self) -> usize {
        self.scan();
        stack_top().saturating_sub(self.lowest)
    }

    /// True if the stack reached its limit (the paint was used up to the statics).
    pub fn exhausted(&self) -> bool {
        self.lowest <= stack_limit()
    }
}
