//! Replays one agent's trace through its real `Agent::tick` and compares every output with the
//! host's, bit for bit; measures the stack the ticks use below the caller.

use crate::insns::Counter;
use crate::stack::{self, Watermark};
use crate::trace::{CellConfig, TraceError, TraceNode, TraceReader};
use agent_core::hil_sensor::SensorLatch;
use agent_core::io::{Agent, CanState, TickInput, TickOutput};
use protocol::Frame;

/// The first difference between the host's output and this target's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mismatch {
    Duty {
        tick: u32,
        axis: usize,
        host: u32,
        target: u32,
    },
    Enable {
        tick: u32,
        host: bool,
        target: bool,
    },
    TxCount {
        tick: u32,
        host: usize,
        target: usize,
    },
    TxFrame {
        tick: u32,
        index: usize,
        host: Frame,
        target: Frame,
    },
}

impl core::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Mismatch::Duty {
                tick,
                axis,
                host,
                target,
            } => write!(
                f,
                "tick {tick}: duty[{axis}] host {host:#010x} ({:e}) target {target:#010x} ({:e})",
                f32::from_bits(host),
                f32::from_bits(target)
            ),
            Mismatch::Enable { tick, host, target } => {
                write!(f, "tick {tick}: enable host {host} target {target}")
            }
            Mismatch::TxCount { tick, host, target } => {
                write!(f, "tick {tick}: tx frames host {host} target {target}")
            }
            Mismatch::TxFrame {
                tick,
                index,
                host,
                target,
            } => write!(
                f,
                "tick {tick}: tx[{index}] host {host:?} target {target:?}"
            ),
        }
    }
}

/// What a replay found.
#[derive(Debug, Clone, Copy)]
pub struct Replay {
    pub ticks: u32,
    /// Ticks whose output differed in any field.
    pub mismatched_ticks: u32,
    pub first: Option<Mismatch>,
    /// Deepest stack below the stack pointer at the `tick` call over all ticks \[bytes\].
    pub tick_stack_bytes: usize,
    /// The first tick that used it.
    pub deepest_tick: u32,
    /// The shallowest tick's use \[bytes\].
    pub tick_stack_min_bytes: usize,
    /// Stack in use at the `tick` call (this harness's frames above it) \[bytes\].
    pub call_depth_bytes: usize,
    /// Instructions of the longest tick and of all ticks (0 without a counter).
    pub insns_max: u64,
    pub insns_max_tick: u32,
    pub insns_total: u64,
}

/// Stack below the `tick` call that is painted before, and checked after, every tick: the
/// 16 KiB reservation of the real part's link (firmware-image/memory.x). A tick reaching its
/// bottom is an error (it may have gone deeper).
pub const TICK_WINDOW: usize = 16 * 1024;

/// Runs one tick in its own frame, so the stack below the caller's pointer is the tick's.
#[inline(never)]
fn call_tick<A: Agent>(agent: &mut A, input: &TickInput<'_>, out: &mut TickOutput) {
    agent.tick(input, out)
}

fn compare(tick: u32, host: &crate::trace::Record, out: &TickOutput) -> Option<Mismatch> {
    for (axis, (h, t)) in host.duty_bits.iter().zip(out.duty).enumerate() {
        if *h != t.to_bits() {
            return Some(Mismatch::Duty {
                tick,
                axis,
                host: *h,
                target: t.to_bits(),
            });
        }
    }
    if host.enable != out.enable {
        return Some(Mismatch::Enable {
            tick,
            host: host.enable,
            target: out.enable,
        });
    }
    if host.tx.len() != out.tx.len() {
        return Some(Mismatch::TxCount {
            tick,
            host: host.tx.len(),
            target: out.tx.len(),
        });
    }
    for (index, (h, t)) in host.tx.iter().zip(out.tx.iter()).enumerate() {
        if h != t {
            return Some(Mismatch::TxFrame {
                tick,
                index,
                host: *h,
                target: *t,
            });
        }
    }
    None
}

/// Why a replay could not run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplayError {
    Trace(TraceError),
    /// The trace is of the other agent.
    WrongNode,
    /// A record's tick field is not its index.
    TickOutOfOrder {
        index: u32,
        tick: u32,
    },
    /// A tick used the whole painted window below its call (or the window does not fit).
    StackWindowExceeded {
        tick: u32,
    },
}

impl From<TraceError> for ReplayError {
    fn from(e: TraceError) -> Self {
        ReplayError::Trace(e)
    }
}

/// Replays `trace` (of `node`) through the agent `make` builds from the trace's configuration.
/// `inline(never)`: the stack pointer at the `tick` call is this function's, fixed for all ticks.
#[inline(never)]
pub fn replay<A: Agent>(
    trace: &[u8],
    node: TraceNode,
    make: impl FnOnce(&CellConfig) -> A,
    mark: &mut Watermark,
    counter: Option<&Counter>,
) -> Result<Replay, ReplayError> {
    let (header, mut reader) = TraceReader::new(trace)?;
    if header.node != node {
        return Err(ReplayError::WrongNode);
    }
    let mut agent = make(&header.config);
    let mut out = TickOutput::disabled();
    // The trace is of a HIL run: its board read the samples and the drive-fault line from the
    // plant's sensor frames (kept in the trace), on a bus without bus-off.
    let mut sensors = SensorLatch::new(match node {
        TraceNode::Rcc => protocol::Node::Rcc,
        TraceNode::Cpu => protocol::Node::Cpu,
    });
    let mut r = Replay {
        ticks: 0,
        mismatched_ticks: 0,
        first: None,
        tick_stack_bytes: 0,
        deepest_tick: 0,
        tick_stack_min_bytes: usize::MAX,
        call_depth_bytes: 0,
        insns_max: 0,
        insns_max_tick: 0,
        insns_total: 0,
    };
    // Everything deeper than the per-tick window is caught by the stretch's paint.
    mark.repaint();
    let top = stack::sp() & !3;
    let bottom = top.saturating_sub(TICK_WINDOW);
    if bottom <= stack::stack_limit() {
        return Err(ReplayError::StackWindowExceeded { tick: 0 });
    }
    while let Some(rec) = reader.next_record()? {
        if rec.tick != r.ticks {
            return Err(ReplayError::TickOutOfOrder {
                index: r.ticks,
                tick: rec.tick,
            });
        }
        sensors.take(&rec.rx);
        let input = TickInput {
            now_us: rec.now_us,
            counts: rec.counts,
            samples: sensors.samples(),
            drive_fault: sensors.drive_fault(),
            can: CanState::ErrorActive,
            rx: &rec.rx,
        };
        // What ran since the last tick (reading the record, comparing) used the window too.
        mark.note(stack::lowest_used(bottom, top));
        // SAFETY: [bottom, top) is below this frame's stack pointer (top), above the statics.
        unsafe { stack::paint(bottom, top) };
        let sp_at_call = stack::sp();
        r.call_depth_bytes = stack::stack_top().saturating_sub(sp_at_call);
        let t0 = counter.map(Counter::mark);
        call_tick(&mut agent, &input, &mut out);
        if let (Some(c), Some(t0)) = (counter, t0) {
            let n = c.instructions_since(t0);
            r.insns_total += n;
            if n > r.insns_max {
                r.insns_max = n;
                r.insns_max_tick = rec.tick;
            }
        }
        let low = stack::lowest_used(bottom, top);
        mark.note(low);
        if let Some(low) = low {
            if low <= bottom {
                return Err(ReplayError::StackWindowExceeded { tick: rec.tick });
            }
            let depth = sp_at_call.saturating_sub(low);
            r.tick_stack_min_bytes = r.tick_stack_min_bytes.min(depth);
            if depth > r.tick_stack_bytes {
                r.tick_stack_bytes = depth;
                r.deepest_tick = rec.tick;
            }
        }
        if let Some(m) = compare(rec.tick, &rec, &out) {
            r.mismatched_ticks += 1;
            r.first.get_or_insert(m);
        }
        r.ticks += 1;
    }
    mark.note(stack::lowest_used(bottom, top));
    r.tick_stack_min_bytes = r.tick_stack_min_bytes.min(r.tick_stack_bytes);
    Ok(r)
}
