//! Records what each agent is given and what it answers, tick by tick, in the reference cell
//! run, for the firmware replay on an emulated Cortex-M4F (`firmware-qemu/`,
//! `scripts/firmware-qemu.sh`).
//!
//! The run is `cell run`'s in-process run of `Scenario::reference()`: the same plant, bus (no
//! loss), supervisor and lockstep loop, with each agent wrapped in a recording [`Agent`] that
//! passes every call through unchanged. The example checks that wrapping changed nothing (the
//! trajectory digest equals an unwrapped `cell::inprocess::run`'s) and that the verdict is
//! "inserted", then writes `rcc.trace` and `cpu.trace` to `--out`.
//!
//! Trace format (one file per agent, little-endian, floats as IEEE-754 bit patterns): a header
//! (magic `PKMTRACE`, version, node, the scenario values the agents' configurations are built
//! from, number of records), then one record per tick: tick, now_us, the three encoder counts,
//! the received frames (id, length, payload), the three duties' bit patterns, the enable, the
//! transmitted frames. The exact layout is documented in `firmware-qemu/src/trace.rs`, the
//! reader and writer shared (by `#[path]`) with the image, whose reader never panics.
//!
//! ```text
//! cargo run --release -p host-plant --example agent_trace -- --out target/firmware-qemu
//! ```

#[path = "../../../boards/firmware-qemu/src/trace.rs"]
mod trace;

use agent_core::io::{Agent, TickInput, TickOutput};
use clap::Parser;
use firmware_cpu::CpuAgent;
use firmware_rcc::RccAgent;
use hal_sim::FaultInjection;
use host_plant::Scenario;
use host_plant::cell::inprocess::{self, InProcessAgents};
use host_plant::cell::lockstep::{self, RunOptions};
use host_plant::cell::{CellError, Verdict, scenario_bridge as bridge};
use protocol::{AgentState, FaultReason, Phase};
use std::path::PathBuf;
use std::process::ExitCode;
use trace::{CellConfig, Header, Record, TraceNode};

#[derive(Parser)]
#[command(about = "Write the reference run's per-agent tick traces (rcc.trace, cpu.trace)")]
struct Args {
    /// Directory the traces are written to (created if missing).
    #[arg(long)]
    out: PathBuf,
}

/// An agent that records every tick's input and output and otherwise is `A`.
struct Recording<A> {
    inner: A,
    records: Vec<Record>,
    /// A tick whose input could not be recorded (more frames than the board hands over).
    overflow: Option<u32>,
}

impl<A> Recording<A> {
    fn new(inner: A) -> Self {
        Self {
            inner,
            records: Vec::new(),
            overflow: None,
        }
    }
}

impl<A: Agent> Agent for Recording<A> {
    fn tick(&mut self, input: &TickInput<'_>) -> TickOutput {
        let out = self.inner.tick(input);
        let tick = u32::try_from(self.records.len()).unwrap_or(u32::MAX);
        match heapless::Vec::from_slice(input.rx) {
            Ok(rx) => self.records.push(Record {
                tick,
                now_us: input.now_us,
                counts: input.counts,
                rx,
                duty_bits: out.duty.map(f32::to_bits),
                enable: out.enable,
                tx: out.tx.clone(),
            }),
            Err(_) => {
                self.overflow.get_or_insert(tick);
            }
        }
        out
    }
    fn state(&self) -> AgentState {
        self.inner.state()
    }
    fn phase(&self) -> Phase {
        self.inner.phase()
    }
    fn fault(&self) -> FaultReason {
        self.inner.fault()
    }
}

/// The serialized trace of one agent.
fn encode(node: TraceNode, config: CellConfig, records: &[Record]) -> Result<Vec<u8>, String> {
    let ticks = u32::try_from(records.len()).map_err(|_| "too many ticks".to_owned())?;
    let mut buf = Vec::new();
    let mut sink = |b: &[u8]| buf.extend_from_slice(b);
    trace::write_header(
        &Header {
            node,
            config,
            ticks,
        },
        &mut sink,
    );
    for r in records {
        trace::write_record(r, &mut sink);
    }
    Ok(buf)
}

/// Reads `bytes` back with the image's reader: it must give back exactly what was written.
fn check_read_back(bytes: &[u8], header: &Header, records: &[Record]) -> Result<(), String> {
    let (h, mut reader) = trace::TraceReader::new(bytes).map_err(|e| format!("{e:?}"))?;
    if h != *header {
        return Err(format!("header reads back as {h:?}"));
    }
    for (i, r) in records.iter().enumerate() {
        match reader.next_record() {
            Ok(Some(got)) if got == *r => {}
            other => return Err(format!("record {i} reads back as {other:?}")),
        }
    }
    match reader.next_record() {
        Ok(None) => Ok(()),
        other => Err(format!("after the last record: {other:?}")),
    }
}

fn run(args: &Args) -> Result<(), String> {
    let sc = Scenario::reference();
    let e = |e: CellError| e.to_string();
    let params = bridge::scenario_params(&sc).map_err(e)?;
    // The header carries what the configurations are built from; the image rebuilds them with
    // the same builder (cell_config::agent_configs) the cell uses.
    let cell = bridge::cell_config(&sc, &params);
    let (rcc_cfg, cpu_cfg) = cell_config::agent_configs(&cell);

    // `cell run`'s in-process run (inprocess::run), the agents wrapped.
    let faults = FaultInjection {
        seed: sc.run.seed,
        ..FaultInjection::NONE
    };
    let (mut agents, mut port) = InProcessAgents::with_agents(
        Recording::new(RccAgent::new(rcc_cfg)),
        Recording::new(CpuAgent::new(cpu_cfg)),
        sc.run.period_us,
        faults,
    );
    let mut plant = bridge::plant(&sc).map_err(e)?;
    let opts = RunOptions::default();
    let max_ticks = bridge::max_ticks(&sc).map_err(e)?;
    let r = lockstep::run(
        &mut plant,
        &mut port,
        &mut agents,
        params,
        max_ticks,
        &opts,
        &mut |_| {},
    )
    .map_err(e)?;

    // The wrapper must be transparent: an unwrapped run gives the same trajectory.
    let plain = inprocess::run(&sc, &opts, faults, &mut |_| {}).map_err(e)?;
    if plain.digest != r.digest {
        return Err(format!(
            "recorded run's digest {:016x} differs from cell run's {:016x}",
            r.digest, plain.digest
        ));
    }
    if r.verdict != Verdict::Inserted {
        return Err(format!("verdict {:?}, not inserted", r.verdict));
    }
    let phases: Vec<String> = r
        .timeline
        .first_entries()
        .iter()
        .map(|(t, p)| format!("{p:?}@{t}"))
        .collect();
    println!(
        "agent_trace: reference run: {} ticks, verdict inserted, digest {:016x}\n  phases: {}",
        r.ticks_run,
        r.digest,
        phases.join(" ")
    );

    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let rcc = agents.rcc.agent();
    let cpu = agents.cpu.agent();
    for (name, node, records, overflow) in [
        ("rcc.trace", TraceNode::Rcc, &rcc.records, rcc.overflow),
        ("cpu.trace", TraceNode::Cpu, &cpu.records, cpu.overflow),
    ] {
        if let Some(t) = overflow {
            return Err(format!(
                "{name}: tick {t} had more frames than a board hands over"
            ));
        }
        let bytes = encode(node, cell, records)?;
        let header = Header {
            node,
            config: cell,
            ticks: u32::try_from(records.len()).map_err(|_| "too many ticks".to_owned())?,
        };
        check_read_back(&bytes, &header, records).map_err(|e| format!("{name}: {e}"))?;
        let path = args.out.join(name);
        std::fs::write(&path, &bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        let frames: usize = records.iter().map(|r| r.rx.len() + r.tx.len()).sum();
        println!(
            "  {}: {} ticks, {} frames, {} bytes",
            path.display(),
            records.len(),
            frames,
            bytes.len()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("agent_trace: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    //! The trace format: `cargo test --release -p host-plant --example agent_trace`.
    use super::*;
    use proptest::prelude::*;
    use protocol::{ActivationKind, Frame};
    use trace::{GainOverrides, TraceError, TraceReader};

    fn config() -> CellConfig {
        CellConfig {
            period_us: 1000,
            watchdog_ticks: 20,
            activation: ActivationKind::Smoothstep,
            switch_distance_m: 0.01,
            blend_width_m: 0.004,
            insertion_force_n: 10.0,
            insertion_depth_m: 0.02,
            telemetry_every: 20,
            status_every: 50,
            heartbeat_every: 50,
            gains: GainOverrides {
                rcc_kp: Some(5.0e4),
                impedance_damping_ratio: Some(0.7),
                cpu_impedance: Some(-0.0),
                ..GainOverrides::default()
            },
        }
    }

    fn frame(id: u16, len: usize, seed: u8) -> Frame {
        let data: Vec<u8> = (0..len).map(|i| seed.wrapping_add(i as u8)).collect();
        Frame::new(id, &data).unwrap()
    }

    fn records() -> Vec<Record> {
        (0..3u32)
            .map(|k| Record {
                tick: k,
                now_us: u64::from(k) * 1000 + (1 << 40),
                counts: [i32::MIN, -1, i32::MAX - k as i32],
                rx: (0..k as usize * 7 + 1)
                    .map(|i| frame(0x7FF - i as u16, [0, 8, 64][i % 3], i as u8))
                    .collect(),
                // -0.0, a NaN payload and a subnormal: bit patterns, not values, round-trip.
                duty_bits: [(-0.0f32).to_bits(), 0x7FC0_1234, 1],
                enable: k % 2 == 1,
                tx: (0..k as usize * 4)
                    .map(|i| frame(i as u16, [12, 48][i % 2], 0xF0))
                    .collect(),
            })
            .collect()
    }

    fn header(n: usize) -> Header {
        Header {
            node: TraceNode::Cpu,
            config: config(),
            ticks: n as u32,
        }
    }

    fn bytes() -> Vec<u8> {
        let r = records();
        encode(TraceNode::Cpu, config(), &r).unwrap()
    }

    /// Reads the whole trace; the first error, if any.
    fn read_all(b: &[u8]) -> Result<(Header, Vec<Record>), TraceError> {
        let (h, mut r) = TraceReader::new(b)?;
        let mut v = Vec::new();
        while let Some(rec) = r.next_record()? {
            v.push(rec);
        }
        Ok((h, v))
    }

    /// Offset of the first record (header length): magic 8, version 2, node 1, period 4,
    /// watchdog 1, activation 1, four f32 16, three u16 6, eight gains × 5 40, ticks 4.
    const HEADER_LEN: usize = 8 + 2 + 1 + 4 + 1 + 1 + 16 + 6 + 40 + 4;

    #[test]
    fn what_is_written_reads_back_bit_for_bit() {
        let (h, v) = read_all(&bytes()).unwrap();
        assert_eq!(h, header(3));
        assert_eq!(v, records());
        assert_eq!(v[0].duty_bits[1], 0x7FC0_1234);
        assert_eq!(v[2].rx.len(), 15);
        assert_eq!(v[2].tx.len(), 8);
    }

    #[test]
    fn the_header_has_its_documented_length() {
        let b = encode(TraceNode::Rcc, config(), &[]).unwrap();
        assert_eq!(b.len(), HEADER_LEN);
        assert_eq!(&b[..8], b"PKMTRACE");
        let (h, v) = read_all(&b).unwrap();
        assert_eq!((h.node, h.ticks, v.len()), (TraceNode::Rcc, 0, 0));
    }

    #[test]
    fn every_truncation_is_an_error() {
        let b = bytes();
        for n in 0..b.len() {
            assert!(
                matches!(read_all(&b[..n]), Err(TraceError::Truncated { .. })),
                "prefix of {n} bytes"
            );
        }
    }

    #[test]
    fn bytes_after_the_last_record_are_an_error() {
        let mut b = bytes();
        let end = b.len();
        b.push(0);
        assert_eq!(read_all(&b), Err(TraceError::TrailingBytes { at: end }));
    }

    #[test]
    fn wrong_magic_version_node_activation_and_flags_are_errors() {
        let b = bytes();
        let with = |at: usize, v: u8| {
            let mut c = b.clone();
            c[at] = v;
            read_all(&c)
        };
        assert_eq!(with(0, b'X'), Err(TraceError::BadMagic));
        assert_eq!(with(8, 2), Err(TraceError::BadVersion(2)));
        assert_eq!(with(10, 2), Err(TraceError::BadValue { at: 10 }));
        assert_eq!(with(16, 3), Err(TraceError::BadValue { at: 16 }));
        // first gain override's presence flag
        assert_eq!(with(39, 2), Err(TraceError::BadValue { at: 39 }));
    }

    /// Offsets inside the first record (tick 0: one rx frame of 0 bytes, no tx frame).
    const RX_COUNT: usize = HEADER_LEN + 4 + 8 + 12;

    #[test]
    fn invalid_frames_and_too_many_frames_are_errors() {
        let b = bytes();
        let with = |at: usize, v: &[u8]| {
            let mut c = b.clone();
            c[at..at + v.len()].copy_from_slice(v);
            read_all(&c)
        };
        // the rx frame's id above 11 bits
        assert_eq!(
            with(RX_COUNT + 1, &0x800u16.to_le_bytes()),
            Err(TraceError::BadFrame { at: RX_COUNT + 1 })
        );
        // 17 rx frames of 0 bytes: more than a board hands over
        let mut c = b[..RX_COUNT].to_vec();
        c.push(17);
        for _ in 0..17 {
            c.extend_from_slice(&[0x10, 0, 0]);
        }
        assert_eq!(
            read_all(&c),
            Err(TraceError::TooManyFrames { at: RX_COUNT })
        );
        // a 9-byte frame is not a CAN FD length: turn the empty frame into 9 bytes of the
        // following fields
        assert_eq!(
            with(RX_COUNT + 3, &[9]),
            Err(TraceError::BadFrame { at: RX_COUNT + 1 })
        );
        // the enable flag (after the frame and the three duties)
        let enable = RX_COUNT + 1 + 3 + 12;
        assert_eq!(with(enable, &[7]), Err(TraceError::BadValue { at: enable }));
        // 9 tx frames of 0 bytes each fit the bytes but not the agent's 8
        let mut c = b[..enable + 1].to_vec();
        c.push(9);
        for _ in 0..9 {
            c.extend_from_slice(&[0x10, 0, 0]);
        }
        assert_eq!(
            read_all(&c),
            Err(TraceError::TooManyFrames { at: enable + 1 })
        );
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(b in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = read_all(&b);
        }

        #[test]
        fn any_mutation_of_a_valid_trace_never_panics(at in 0usize..2000, v in any::<u8>()) {
            let mut b = bytes();
            let at = at % b.len();
            b[at] = v;
            let _ = read_all(&b);
        }
    }
}
