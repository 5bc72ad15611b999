//! Both agents' tick with black-boxed inputs: counts, time and a received-frame slice the
//! optimiser knows nothing about, so every decode/supervision/control path stays in the image.

use agent_core::{Agent, CanState, SampleStamp, TickInput, TickOutput};
use core::hint::black_box;
use firmware_cpu::{CpuAgent, CpuAgentConfig};
use firmware_rcc::{RccAgent, RccAgentConfig};
use protocol::Frame;

/// The agents, built once from black-boxed configurations.
pub struct Agents {
    pub rcc: RccAgent,
    pub cpu: CpuAgent,
}

impl Agents {
    pub fn new() -> Self {
        Self {
            rcc: RccAgent::new(black_box(RccAgentConfig::default())),
            cpu: CpuAgent::new(black_box(CpuAgentConfig::default())),
        }
    }
}

/// One tick of each agent, with up to four received frames built from opaque raw bytes.
pub fn audit(a: &mut Agents) {
    let raw: [(u16, [u8; 64], usize); 4] = black_box([(0u16, [0u8; 64], 0usize); 4]);
    let mut rx: heapless::Vec<Frame, 4> = heapless::Vec::new();
    for (id, data, len) in raw.iter() {
        if let Some(d) = data.get(..*len)
            && let Ok(f) = Frame::new(*id, d)
        {
            let _ = rx.push(f);
        }
    }
    let stamps: [(u32, u8); 4] = black_box([(0, 0); 4]);
    let n = black_box(1usize).min(stamps.len());
    let samples = stamps.map(|(tick, seq)| SampleStamp { tick, seq });
    let can = match black_box(0u8) {
        0 => CanState::ErrorActive,
        1 => CanState::ErrorPassive,
        _ => CanState::BusOff,
    };
    let input = TickInput {
        now_us: black_box(1000),
        counts: black_box([0, 0, 0]),
        samples: samples.get(..n).unwrap_or(&[]),
        drive_fault: black_box(false),
        can,
        rx: &rx,
    };
    let mut out = TickOutput::disabled();
    a.rcc.tick(&input, &mut out);
    black_box(&out);
    a.cpu.tick(&input, &mut out);
    black_box(&out);
    black_box((a.rcc.state(), a.rcc.phase(), a.rcc.fault()));
    black_box((a.cpu.state(), a.cpu.phase(), a.cpu.fault()));
}
