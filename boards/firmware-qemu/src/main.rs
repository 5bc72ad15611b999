//! Replays recorded cell runs through the real agents on an emulated Cortex-M4F (QEMU
//! `mps2-an386`) and reports, over semihosting:
//!
//! - whether every tick's output (duties bit for bit, enable, every transmitted frame) equals
//!   the host's for the same input (`host-plant/examples/agent_trace.rs` recorded both);
//! - the stack depth: the deepest use below the stack pointer at the `Agent::tick` call, per
//!   agent, and the deepest use overall (start-up, agent construction, trace reading included),
//!   measured by painting the free stack.
//!
//! Exits 0 only if every tick of both traces replayed and matched. Built and run by
//! `scripts/firmware-qemu.sh`, which also checks the stack budget.
#![no_std]
#![no_main]

mod insns;
mod replay;
mod stack;
// The writer half of the format is the host generator's.
#[allow(dead_code)]
mod trace;

use core::hint::black_box;
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use firmware_cpu::CpuAgent;
use firmware_rcc::RccAgent;
use replay::{Replay, ReplayError};
use trace::TraceNode;

// The traces, in their own section (PSRAM, see memory.x).
#[unsafe(link_section = ".trace")]
static RCC_TRACE: [u8; include_bytes!(env!("FWQEMU_RCC_TRACE")).len()] =
    *include_bytes!(env!("FWQEMU_RCC_TRACE"));
#[unsafe(link_section = ".trace")]
static CPU_TRACE: [u8; include_bytes!(env!("FWQEMU_CPU_TRACE")).len()] =
    *include_bytes!(env!("FWQEMU_CPU_TRACE"));

#[entry]
fn main() -> ! {
    let ok = run();
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::bkpt();
    }
}

fn report(name: &str, r: &Result<Replay, ReplayError>) -> bool {
    match r {
        Ok(r) => {
            hprintln!(
                "{}: {} ticks replayed, {} with a different output",
                name,
                r.ticks,
                r.mismatched_ticks
            );
            if let Some(m) = r.first {
                hprintln!("{}: first difference: {}", name, m);
            }
            hprintln!(
                "{}: stack below the tick call: max {} bytes (first at tick {}), min {} bytes; \
                 {} bytes in use above the call",
                name,
                r.tick_stack_bytes,
                r.deepest_tick,
                r.tick_stack_min_bytes,
                r.call_depth_bytes
            );
            if r.insns_total > 0 {
                hprintln!(
                    "{}: instructions per tick: max {} (tick {}), mean {}",
                    name,
                    r.insns_max,
                    r.insns_max_tick,
                    r.insns_total / u64::from(r.ticks.max(1))
                );
            }
            r.mismatched_ticks == 0 && r.ticks > 0
        }
        Err(e) => {
            hprintln!("{}: replay FAILED: {:?}", name, e);
            false
        }
    }
}

fn run() -> bool {
    // cortex-m-rt's reset handler grants CP10/CP11 full access (CPACR bits 20..23) on eabihf.
    // SAFETY: a read of a core register.
    let cpacr = unsafe { (*cortex_m::peripheral::SCB::PTR).cpacr.read() };
    let fpu = (cpacr >> 20) & 0xF == 0xF;
    hprintln!(
        "firmware-qemu: CPACR {:#010x} (FPU {}), stack {:#010x}..{:#010x} ({} bytes)",
        cpacr,
        if fpu { "enabled" } else { "DISABLED" },
        stack::stack_limit(),
        stack::stack_top(),
        stack::stack_top() - stack::stack_limit()
    );
    hprintln!(
        "firmware-qemu: agent state: RccAgent {} bytes, CpuAgent {} bytes; traces {} + {} bytes",
        core::mem::size_of::<RccAgent>(),
        core::mem::size_of::<CpuAgent>(),
        RCC_TRACE.len(),
        CPU_TRACE.len()
    );
    let counter = cortex_m::Peripherals::take().and_then(|p| insns::Counter::start(p.SYST));
    match &counter {
        Some(c) => hprintln!(
            "firmware-qemu: SysTick: {} instructions per count (meaningful under -icount shift=0)",
            c.resolution()
        ),
        None => hprintln!("firmware-qemu: SysTick does not advance: no instruction counts"),
    }
    let mut mark = stack::Watermark::start();
    // Opaque inputs: the optimiser may not specialise the replay to the traces' contents.
    let rcc = replay::replay(
        black_box(&RCC_TRACE[..]),
        TraceNode::Rcc,
        |c| RccAgent::new(cell_config::agent_configs(c).0),
        &mut mark,
        counter.as_ref(),
    );
    let cpu = replay::replay(
        black_box(&CPU_TRACE[..]),
        TraceNode::Cpu,
        |c| CpuAgent::new(cell_config::agent_configs(c).1),
        &mut mark,
        counter.as_ref(),
    );
    let ok_rcc = report("rcc", &rcc);
    let ok_cpu = report("cpu", &cpu);
    let overall = mark.overall_bytes();
    hprintln!("firmware-qemu: stack high-water overall: {} bytes", overall);
    let depth = |r: &Result<Replay, ReplayError>| r.as_ref().map_or(0, |r| r.tick_stack_bytes);
    let ticks = |r: &Result<Replay, ReplayError>| r.as_ref().map_or(0, |r| r.ticks);
    let diffs = |r: &Result<Replay, ReplayError>| r.as_ref().map_or(0, |r| r.mismatched_ticks);
    let insns = |r: &Result<Replay, ReplayError>| r.as_ref().map_or(0, |r| r.insns_max);
    // One machine-readable line for the script.
    hprintln!(
        "RESULT rcc_ticks={} cpu_ticks={} rcc_diff={} cpu_diff={} rcc_tick_stack={} cpu_tick_stack={} stack_overall={} rcc_insns_max={} cpu_insns_max={} fpu={} exhausted={}",
        ticks(&rcc),
        ticks(&cpu),
        diffs(&rcc),
        diffs(&cpu),
        depth(&rcc),
        depth(&cpu),
        overall,
        insns(&rcc),
        insns(&cpu),
        u8::from(fpu),
        u8::from(mark.exhausted())
    );
    ok_rcc && ok_cpu && fpu && !mark.exhausted()
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
    hprintln!("firmware-qemu: PANIC: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}

#[exception]
unsafe fn HardFault(ef: &ExceptionFrame) -> ! {
    hprintln!("firmware-qemu: HARD FAULT at pc {:#010x}", ef.pc());
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}
