//! Everything a run records: every frame on the bus (by the tick in its header), the plant's
//! state and the commands per tick, the agents' views and telemetry. From this come the digest,
//! the bus load, the CSV, the plots and the candump log; and, for the 3-D scene and Fig. 10, the
//! machines' configuration and the contacts per tick ([`SceneLog`]).

use crate::digest::Fnv64;
use crate::plant_model::PlantSample;
use crate::timeline::AgentView;
use hal_sim::buslen::{BitRates, fd_frame_time_exact_ns, fd_frame_time_ns};
use host_plant::DriveCommands;
use protocol::{Frame, Message, Node};

/// One frame of the bus log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedFrame {
    /// Tick from the frame's header (frames that do not decode: the tick they were seen at).
    pub tick: u32,
    /// Order of arrival (breaks ties within a tick and ID).
    pub seq: u64,
    pub frame: Frame,
}

/// Latest telemetry of one agent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TelemetryView {
    pub error: [f32; 3],
    pub effort: [f32; 3],
    pub activation: f32,
}

/// One tick of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    pub tick: u32,
    /// Plant state after integrating this tick.
    pub plant: PlantSample,
    /// Commands applied during this tick.
    pub cmd: DriveCommands,
    /// Whether each agent's command for this tick arrived in time (rcc, cpu).
    pub arrived: [bool; 2],
    pub rcc: AgentView,
    pub cpu: AgentView,
    pub rcc_tel: TelemetryView,
    pub cpu_tel: TelemetryView,
}

/// The recorder.
#[derive(Debug, Default)]
pub struct Recorder {
    pub frames: Vec<LoggedFrame>,
    pub ticks: Vec<TickRecord>,
    pub plant_digests: Vec<u64>,
    pub rcc: AgentView,
    pub cpu: AgentView,
    pub rcc_tel: TelemetryView,
    pub cpu_tel: TelemetryView,
    /// Frames that did not decode.
    pub undecodable: u64,
    /// The machines' configuration and the contacts per tick (empty for a plant without
    /// geometry).
    pub scene: SceneLog,
    seq: u64,
}

/// The machines' configuration after one tick: from it and the run's
/// [`host_plant::MachineGeometry`] the whole skeleton follows, so a tick costs 64 bytes and the
/// contacts only while there are any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneTick {
    pub tick: u32,
    /// 3-RCC platform position in its (true) base frame \[m\].
    pub p: [f64; 3],
    /// 3-CPU orientation in its (true) fixed frame, unit quaternion (i, j, k, w).
    pub q: [f64; 4],
    /// This tick's contacts: `SceneLog::contacts[contacts.0..contacts.1]`.
    pub contacts: (u32, u32),
}

/// One contact, in the hole frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    /// Contact point \[m\].
    pub point: [f64; 3],
    /// Force on the peg \[N\].
    pub force: [f64; 3],
}

/// What the 3-D scene and the Fig. 10 animation need per tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneLog {
    pub ticks: Vec<SceneTick>,
    pub contacts: Vec<ContactRecord>,
}

impl SceneLog {
    /// Records the configuration and the contacts after tick `tick`.
    pub fn push(
        &mut self,
        tick: u32,
        p: [f64; 3],
        q: [f64; 4],
        contacts: impl Iterator<Item = ContactRecord>,
    ) {
        let start = self.contacts.len() as u32;
        self.contacts.extend(contacts);
        self.ticks.push(SceneTick {
            tick,
            p,
            q,
            contacts: (start, self.contacts.len() as u32),
        });
    }

    /// The contacts of a recorded tick.
    pub fn contacts_of(&self, t: &SceneTick) -> &[ContactRecord] {
        self.contacts
            .get(t.contacts.0 as usize..t.contacts.1 as usize)
            .unwrap_or(&[])
    }
}

impl Recorder {
    /// Logs a frame seen at tick `seen_at` and updates the agent views from it.
    pub fn frame(&mut self, seen_at: u32, frame: Frame) -> Option<Message> {
        let msg = Message::decode(&frame).ok();
        // An agent's presence announcement from before the run is not part of it.
        if msg.is_some_and(|m| m.header().tick == hal_sim::host::ANNOUNCE_TICK) {
            return None;
        }
        self.seq += 1;
        let tick = msg.map_or(seen_at, |m| m.header().tick);
        if msg.is_none() {
            self.undecodable += 1;
        }
        self.frames.push(LoggedFrame {
            tick,
            seq: self.seq,
            frame,
        });
        if let Some(m) = msg {
            self.observe(&m);
        }
        msg
    }

    fn view_mut(&mut self, node: Node) -> Option<&mut AgentView> {
        match node {
            Node::Rcc => Some(&mut self.rcc),
            Node::Cpu => Some(&mut self.cpu),
            Node::Plant => None,
        }
    }

    fn observe(&mut self, m: &Message) {
        match m {
            Message::Status(node, s) => {
                if let Some(v) = self.view_mut(*node) {
                    *v = AgentView {
                        state: s.state,
                        phase: s.phase,
                        fault: s.fault,
                    };
                }
            }
            Message::Heartbeat(node, h) => {
                if let Some(v) = self.view_mut(*node) {
                    v.state = h.state;
                }
            }
            Message::PegState(p) => {
                self.rcc.state = p.state;
                self.rcc.phase = p.phase;
            }
            Message::HolePose(h) => self.cpu.state = h.state,
            Message::Telemetry(node, t) => {
                let v = TelemetryView {
                    error: t.error,
                    effort: t.effort,
                    activation: t.activation,
                };
                match node {
                    Node::Rcc => self.rcc_tel = v,
                    Node::Cpu => self.cpu_tel = v,
                    Node::Plant => {}
                }
            }
            _ => {}
        }
    }

    /// Records the end of tick `tick`.
    pub fn tick(
        &mut self,
        tick: u32,
        plant: PlantSample,
        digest: u64,
        cmd: DriveCommands,
        arrived: [bool; 2],
    ) {
        self.plant_digests.push(digest);
        self.ticks.push(TickRecord {
            tick,
            plant,
            cmd,
            arrived,
            rcc: self.rcc,
            cpu: self.cpu,
            rcc_tel: self.rcc_tel,
            cpu_tel: self.cpu_tel,
        });
    }

    /// The bus log in canonical order: by header tick, then identifier (arbitration), then
    /// arrival. This order does not depend on the transport or on process scheduling.
    pub fn canonical_frames(&self) -> Vec<LoggedFrame> {
        let mut v = self.frames.clone();
        v.sort_by_key(|f| (f.tick, f.frame.id(), f.seq));
        v
    }

    /// The trajectory digest (see [`crate::digest`]).
    pub fn digest(&self) -> u64 {
        let mut h = Fnv64::default();
        for d in &self.plant_digests {
            h.write_u64(*d);
        }
        for f in self.canonical_frames() {
            h.write(&f.tick.to_le_bytes());
            h.write(&f.frame.id().to_le_bytes());
            h.write(&[f.frame.data().len() as u8]);
            h.write(f.frame.data());
        }
        h.finish()
    }

    /// Bus load: the time the logged frames occupy a CAN FD 1/5 Mbit/s bus, as a fraction of
    /// the run's duration, on average and in the busiest tick. Each frame's bits are its own
    /// (exact dynamic stuffing of its ID and payload, `can/length.h` fields otherwise); the
    /// worst-case-stuffing figure is the bound for any payload of the same lengths.
    pub fn bus_load(&self, period_us: u32) -> BusLoad {
        let n_ticks = self.ticks.len().max(1) as u64;
        let period_ns = u64::from(period_us) * 1000;
        let (mut total, mut worst) = (0u64, 0u64);
        let mut per_tick: std::collections::BTreeMap<u32, u64> = Default::default();
        for f in &self.frames {
            let t = fd_frame_time_exact_ns(f.frame.id(), f.frame.data(), BitRates::CELL);
            total += t;
            worst += fd_frame_time_ns(f.frame.data().len(), true, BitRates::CELL);
            *per_tick.entry(f.tick).or_default() += t;
        }
        let peak = per_tick.values().copied().max().unwrap_or(0);
        let span = (n_ticks * period_ns) as f64;
        BusLoad {
            frames: self.frames.len() as u64,
            mean: total as f64 / span,
            mean_worst_case: worst as f64 / span,
            peak_tick: peak as f64 / period_ns as f64,
            frames_per_tick: self.frames.len() as f64 / n_ticks as f64,
        }
    }
}

/// Bus load of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BusLoad {
    pub frames: u64,
    /// Mean fraction of bus time used (the frames' own bits).
    pub mean: f64,
    /// The same with worst-case stuffing of every frame.
    pub mean_worst_case: f64,
    /// Fraction of the busiest tick's period used.
    pub peak_tick: f64,
    pub frames_per_tick: f64,
}
