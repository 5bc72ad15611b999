//! What each agent is given and what it answers, tick by tick, in a cell run: the traces the
//! firmware replay on an emulated Cortex-M4F feeds to the real agents (`boards/firmware-qemu`,
//! `scripts/firmware-qemu.sh`), in the format of the `agent-trace` crate.
//!
//! The run is `cell run`'s in-process run ([`crate::inprocess::run`]): the same plant, bus (no
//! loss), supervisor and lockstep loop, with each agent wrapped in a recording [`Agent`] that
//! passes every call through unchanged. [`record`] checks that wrapping changed nothing (the
//! trajectory digest equals an unwrapped run's).

use crate::error::CellError;
use crate::inprocess;
use crate::lockstep::{RunOptions, RunResult};
use crate::scenario::Scenario;
use crate::scenario_bridge as bridge;
use agent_core::io::{Agent, CanState, TickInput, TickOutput};
use agent_trace::{CellConfig, Header, Record, TraceNode};
use firmware_cpu::CpuAgent;
use firmware_rcc::RccAgent;
use hal_sim::FaultInjection;
use protocol::{AgentState, FaultReason, Phase};
use std::path::{Path, PathBuf};

/// An agent that records every tick's input and output and otherwise is `A`.
pub struct Recording<A> {
    inner: A,
    records: Vec<Record>,
    /// A tick whose input could not be recorded (more frames than the board hands over).
    overflow: Option<u32>,
    /// A tick whose board values the trace does not carry: the replay derives the samples and
    /// the drive-fault line from the recorded sensor frames, as the HIL board does, and takes
    /// the CAN controller as error active.
    not_replayable: Option<u32>,
}

impl<A> Recording<A> {
    /// Wraps `inner`.
    pub fn new(inner: A) -> Self {
        Self {
            inner,
            records: Vec::new(),
            overflow: None,
            not_replayable: None,
        }
    }

    /// The ticks recorded so far.
    pub fn records(&self) -> &[Record] {
        &self.records
    }
}

impl<A: Agent> Agent for Recording<A> {
    fn tick(&mut self, input: &TickInput<'_>, out: &mut TickOutput) {
        self.inner.tick(input, out);
        let tick = u32::try_from(self.records.len()).unwrap_or(u32::MAX);
        if input.can != CanState::ErrorActive {
            self.not_replayable.get_or_insert(tick);
        }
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

/// One agent's trace.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentTrace {
    /// Which agent.
    pub node: TraceNode,
    /// What its configuration is built from (the image rebuilds it with the same builder,
    /// `cell_config::agent_configs`).
    pub config: CellConfig,
    /// One record per tick.
    pub records: Vec<Record>,
}

impl AgentTrace {
    /// The trace `rec` recorded of `node`.
    fn of<A>(node: TraceNode, config: CellConfig, rec: &Recording<A>) -> Result<Self, CellError> {
        if let Some(t) = rec.overflow {
            return Err(CellError::Output(format!(
                "trace of {node:?}: tick {t} had more frames than a board hands over"
            )));
        }
        if let Some(t) = rec.not_replayable {
            return Err(CellError::Output(format!(
                "trace of {node:?}: at tick {t} its CAN controller was not error active (a trace \
                 replays only a healthy bus)"
            )));
        }
        Ok(AgentTrace {
            node,
            config,
            records: rec.records.clone(),
        })
    }

    /// The trace's header.
    pub fn header(&self) -> Result<Header, CellError> {
        Ok(Header {
            node: self.node,
            config: self.config,
            ticks: u32::try_from(self.records.len())
                .map_err(|_| CellError::Output("trace: too many ticks".to_owned()))?,
        })
    }

    /// The serialized trace, checked by reading it back with the image's reader.
    pub fn encode(&self) -> Result<Vec<u8>, CellError> {
        let header = self.header()?;
        let mut buf = Vec::new();
        let mut sink = |b: &[u8]| buf.extend_from_slice(b);
        agent_trace::write_header(&header, &mut sink);
        for r in &self.records {
            agent_trace::write_record(r, &mut sink);
        }
        self.check_read_back(&buf, &header)
            .map_err(|e| CellError::Output(format!("trace of {:?}: {e}", self.node)))?;
        Ok(buf)
    }

    /// Reads `bytes` back: it must give back exactly what was written.
    fn check_read_back(&self, bytes: &[u8], header: &Header) -> Result<(), String> {
        let (h, mut reader) = agent_trace::TraceReader::new(bytes).map_err(|e| format!("{e:?}"))?;
        if h != *header {
            return Err(format!("header reads back as {h:?}"));
        }
        for (i, r) in self.records.iter().enumerate() {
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
}

/// A recorded run: its result and both agents' traces.
pub struct RecordedRun {
    /// The run, as `cell run` would report it.
    pub result: RunResult,
    /// The 3-RCC agent's trace.
    pub rcc: AgentTrace,
    /// The 3-CPU agent's trace.
    pub cpu: AgentTrace,
}

impl RecordedRun {
    /// Writes `rcc.trace` and `cpu.trace` into `dir` (created if missing); returns the paths.
    pub fn write(&self, dir: &Path) -> Result<[PathBuf; 2], CellError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| CellError::Output(format!("{}: {e}", dir.display())))?;
        let mut paths = [dir.join("rcc.trace"), dir.join("cpu.trace")];
        for (path, trace) in paths.iter_mut().zip([&self.rcc, &self.cpu]) {
            std::fs::write(&*path, trace.encode()?)
                .map_err(|e| CellError::Output(format!("{}: {e}", path.display())))?;
        }
        Ok(paths)
    }
}

/// Runs `sc` in process (as `cell run` does, `opts` as given) with both agents recorded.
pub fn record(sc: &Scenario, opts: &RunOptions) -> Result<RecordedRun, CellError> {
    let config = bridge::cell_config(sc, &bridge::scenario_params(sc)?);
    let faults = FaultInjection {
        seed: sc.run.seed,
        ..FaultInjection::NONE
    };
    let recorded = |rcc, cpu| {
        (
            Recording::new(RccAgent::new(rcc)),
            Recording::new(CpuAgent::new(cpu)),
        )
    };
    let (result, agents) = inprocess::run_with(sc, opts, faults, recorded, &mut |_| {})?;

    // The wrapper must be transparent: an unwrapped run gives the same trajectory.
    let plain = inprocess::run(sc, opts, faults, &mut |_| {})?;
    if plain.digest != result.digest {
        return Err(CellError::Output(format!(
            "the recorded run's digest {:016x} differs from cell run's {:016x}",
            result.digest, plain.digest
        )));
    }
    Ok(RecordedRun {
        result,
        rcc: AgentTrace::of(TraceNode::Rcc, config, agents.rcc.agent())?,
        cpu: AgentTrace::of(TraceNode::Cpu, config, agents.cpu.agent())?,
    })
}
