//! The agent trace format: what one agent was given and what it answered, tick by tick, in a
//! cell run. Written on the host by `cell trace` (the cell crate's `agent_trace`), replayed on
//! the emulated Cortex-M4F by `boards/firmware-qemu`. `no_std`, no alloc, and the reader never
//! panics: every read is bounds-checked and a malformed trace is a [`TraceError`].
//!
//! Layout (all integers little-endian, floats as their IEEE-754 bit patterns):
//!
//! ```text
//! header  magic  b"PKMTRACE"                      8 bytes
//!         version u16 (= VERSION)
//!         node    u8  (0 = 3-RCC, 1 = 3-CPU)
//!         cell configuration (see CellConfig):
//!           period_us u32, watchdog_ms u8, activation u8 (0 step, 1 smoothstep, 2 cosine),
//!           switch_distance_m f32, blend_width_m f32, insertion_force_n f32,
//!           insertion_depth_m f32, hole_chamfer_depth_m f32, telemetry_every u16,
//!           status_every u16, heartbeat_every u16,
//!           8 gain overrides, each: present u8 (0/1) + value f32 (0 when absent), in the order
//!           of GainOverrides' fields
//!         ticks   u32 (number of records that follow)
//! record  tick u32, now_us u64, counts 3 × i32,
//!         rx_count u8 (≤ RX_CAPACITY), rx_count × frame,
//!         duty 3 × f32, enable u8 (0/1),
//!         tx_count u8 (≤ MAX_TX_FRAMES), tx_count × frame
//! frame   id u16 (11-bit), len u8 (a CAN FD length), len payload bytes
//! ```
//!
//! Nothing may follow the last record.
//!
//! The board's other inputs to a tick are not recorded: the replay derives the encoder sample
//! stamps and the drive-fault level from the plant's sensor frames in `rx`, as the HIL board does
//! (`agent_core::hil_sensor::SensorLatch`), and takes the CAN controller as error active (`cell
//! trace` refuses a run where it was not).
#![no_std]
#![forbid(unsafe_code)]

use agent_core::board::RX_CAPACITY;
use agent_core::io::MAX_TX_FRAMES;
use protocol::{ActivationKind, Frame};

/// First bytes of every trace.
pub const MAGIC: [u8; 8] = *b"PKMTRACE";
/// Format version.
pub const VERSION: u16 = 2;

/// Why a trace could not be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceError {
    /// The trace ends inside a field (at this byte offset).
    Truncated { at: usize },
    /// Not a trace (wrong magic).
    BadMagic,
    /// A version this reader does not know.
    BadVersion(u16),
    /// A field holds a value outside its range (at this byte offset).
    BadValue { at: usize },
    /// A frame that is not a valid CAN FD frame (at this byte offset).
    BadFrame { at: usize },
    /// More frames in one tick than the board hands over or the agent may send.
    TooManyFrames { at: usize },
    /// Bytes after the last record.
    TrailingBytes { at: usize },
}

/// Which agent a trace is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceNode {
    Rcc,
    Cpu,
}

// The scenario's part of the header: what the agents' configurations are built from (the
// shared builder, `cell_config::agent_configs`).
pub use cell_config::{CellConfig, GainOverrides};

/// A trace's header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    pub node: TraceNode,
    pub config: CellConfig,
    /// Records that follow.
    pub ticks: u32,
}

/// One tick of one agent: its input and its output.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub tick: u32,
    pub now_us: u64,
    pub counts: [i32; 3],
    pub rx: heapless::Vec<Frame, RX_CAPACITY>,
    /// The commanded duties' bit patterns (compared bit for bit, so -0.0 ≠ 0.0).
    pub duty_bits: [u32; 3],
    pub enable: bool,
    pub tx: heapless::Vec<Frame, MAX_TX_FRAMES>,
}

// ---------------------------------------------------------------- writing

/// Writes the header to `out`.
pub fn write_header(h: &Header, out: &mut impl FnMut(&[u8])) {
    out(&MAGIC);
    out(&VERSION.to_le_bytes());
    out(&[match h.node {
        TraceNode::Rcc => 0,
        TraceNode::Cpu => 1,
    }]);
    let c = &h.config;
    out(&c.period_us.to_le_bytes());
    out(&[c.watchdog_ms, c.activation as u8]);
    for v in [
        c.switch_distance_m,
        c.blend_width_m,
        c.insertion_force_n,
        c.insertion_depth_m,
        c.hole_chamfer_depth_m,
    ] {
        out(&v.to_bits().to_le_bytes());
    }
    for v in [c.telemetry_every, c.status_every, c.heartbeat_every] {
        out(&v.to_le_bytes());
    }
    for g in c.gains.in_order() {
        out(&[u8::from(g.is_some())]);
        out(&g.unwrap_or(0.0).to_bits().to_le_bytes());
    }
    out(&h.ticks.to_le_bytes());
}

/// Writes one record to `out`.
pub fn write_record(r: &Record, out: &mut impl FnMut(&[u8])) {
    out(&r.tick.to_le_bytes());
    out(&r.now_us.to_le_bytes());
    for c in r.counts {
        out(&c.to_le_bytes());
    }
    write_frames(&r.rx, out);
    for d in r.duty_bits {
        out(&d.to_le_bytes());
    }
    out(&[u8::from(r.enable)]);
    write_frames(&r.tx, out);
}

fn write_frames(frames: &[Frame], out: &mut impl FnMut(&[u8])) {
    // Both vectors hold at most 16 frames, and a frame at most 64 bytes: the casts are exact.
    out(&[frames.len() as u8]);
    for f in frames {
        out(&f.id().to_le_bytes());
        out(&[f.data().len() as u8]);
        out(f.data());
    }
}

// ---------------------------------------------------------------- reading

/// A bounds-checked little-endian cursor.
struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], TraceError> {
        let end = self
            .pos
            .checked_add(n)
            .ok_or(TraceError::Truncated { at: self.pos })?;
        let s = self
            .buf
            .get(self.pos..end)
            .ok_or(TraceError::Truncated { at: self.pos })?;
        self.pos = end;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], TraceError> {
        let at = self.pos;
        <[u8; N]>::try_from(self.take(N)?).map_err(|_| TraceError::Truncated { at })
    }

    fn u8(&mut self) -> Result<u8, TraceError> {
        Ok(u8::from_le_bytes(self.array()?))
    }

    fn u16(&mut self) -> Result<u16, TraceError> {
        Ok(u16::from_le_bytes(self.array()?))
    }

    fn u32(&mut self) -> Result<u32, TraceError> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    fn u64(&mut self) -> Result<u64, TraceError> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    fn i32(&mut self) -> Result<i32, TraceError> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    fn f32(&mut self) -> Result<f32, TraceError> {
        Ok(f32::from_bits(self.u32()?))
    }

    fn bool(&mut self) -> Result<bool, TraceError> {
        let at = self.pos;
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(TraceError::BadValue { at }),
        }
    }

    fn frames<const N: usize>(&mut self) -> Result<heapless::Vec<Frame, N>, TraceError> {
        let at = self.pos;
        let n = self.u8()?;
        let mut v = heapless::Vec::new();
        for _ in 0..n {
            let at_frame = self.pos;
            let id = self.u16()?;
            let len = self.u8()?;
            let data = self.take(usize::from(len))?;
            let f = Frame::new(id, data).map_err(|_| TraceError::BadFrame { at: at_frame })?;
            v.push(f).map_err(|_| TraceError::TooManyFrames { at })?;
        }
        Ok(v)
    }
}

/// Reads a trace record by record.
pub struct TraceReader<'a> {
    cur: Cursor<'a>,
    left: u32,
}

impl<'a> TraceReader<'a> {
    /// Reads the header of `buf`.
    pub fn new(buf: &'a [u8]) -> Result<(Header, Self), TraceError> {
        let mut cur = Cursor { buf, pos: 0 };
        if cur.array::<8>()? != MAGIC {
            return Err(TraceError::BadMagic);
        }
        let version = cur.u16()?;
        if version != VERSION {
            return Err(TraceError::BadVersion(version));
        }
        let at = cur.pos;
        let node = match cur.u8()? {
            0 => TraceNode::Rcc,
            1 => TraceNode::Cpu,
            _ => return Err(TraceError::BadValue { at }),
        };
        let period_us = cur.u32()?;
        let watchdog_ms = cur.u8()?;
        let at = cur.pos;
        let activation = match cur.u8()? {
            0 => ActivationKind::Step,
            1 => ActivationKind::Smoothstep,
            2 => ActivationKind::Cosine,
            _ => return Err(TraceError::BadValue { at }),
        };
        let switch_distance_m = cur.f32()?;
        let blend_width_m = cur.f32()?;
        let insertion_force_n = cur.f32()?;
        let insertion_depth_m = cur.f32()?;
        let hole_chamfer_depth_m = cur.f32()?;
        let telemetry_every = cur.u16()?;
        let status_every = cur.u16()?;
        let heartbeat_every = cur.u16()?;
        let mut g = [None; 8];
        for slot in &mut g {
            let present = cur.bool()?;
            let v = cur.f32()?;
            *slot = present.then_some(v);
        }
        let [
            rcc_kp,
            rcc_kd,
            rcc_ki,
            impedance_xy,
            impedance_damping_ratio,
            cpu_kp,
            cpu_kd,
            cpu_impedance,
        ] = g;
        let ticks = cur.u32()?;
        let header = Header {
            node,
            config: CellConfig {
                period_us,
                watchdog_ms,
                activation,
                switch_distance_m,
                blend_width_m,
                insertion_force_n,
                insertion_depth_m,
                hole_chamfer_depth_m,
                telemetry_every,
                status_every,
                heartbeat_every,
                gains: GainOverrides {
                    rcc_kp,
                    rcc_kd,
                    rcc_ki,
                    impedance_xy,
                    impedance_damping_ratio,
                    cpu_kp,
                    cpu_kd,
                    cpu_impedance,
                },
            },
            ticks,
        };
        Ok((header, Self { cur, left: ticks }))
    }

    /// The next record; `None` after the last (and an error if bytes follow it).
    pub fn next_record(&mut self) -> Result<Option<Record>, TraceError> {
        if self.left == 0 {
            if self.cur.pos < self.cur.buf.len() {
                return Err(TraceError::TrailingBytes { at: self.cur.pos });
            }
            return Ok(None);
        }
        self.left -= 1;
        let c = &mut self.cur;
        let tick = c.u32()?;
        let now_us = c.u64()?;
        let counts = [c.i32()?, c.i32()?, c.i32()?];
        let rx = c.frames()?;
        let duty_bits = [c.u32()?, c.u32()?, c.u32()?];
        let enable = c.bool()?;
        let tx = c.frames()?;
        Ok(Some(Record {
            tick,
            now_us,
            counts,
            rx,
            duty_bits,
            enable,
            tx,
        }))
    }
}
