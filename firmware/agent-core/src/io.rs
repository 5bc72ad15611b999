//! The sans-IO boundary of an agent: what one control tick takes in and gives out. The board layer
//! ([`crate::board`]) owns the peripherals; the agent only ever sees these values.

use protocol::{AgentState, FaultReason, Frame, Phase};

/// Most frames an agent sends in one tick (cooperation, status, heartbeat, telemetry, with room).
pub const MAX_TX_FRAMES: usize = 8;

/// Most encoder sample stamps handed to the agent in one tick.
pub const MAX_SAMPLES: usize = 4;

/// When the encoder counts were sampled, as the board tells it: the control tick of the sample
/// and a wrapping sequence byte that advances by one per tick (a gap is a lost sample). The agent
/// supervises these as the plant's stream: liveness, gaps, repeats and stale samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SampleStamp {
    pub tick: u32,
    pub seq: u8,
}

/// The CAN controller's fault-confinement state (ISO 11898-1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CanState {
    /// Normal operation.
    #[default]
    ErrorActive,
    /// Error counters above 127: still sends and receives, but only passive error flags.
    ErrorPassive,
    /// Transmit error counter above 255: takes no part in the bus until it has recovered.
    BusOff,
}

/// Everything an agent is given for one control tick.
#[derive(Debug, Clone, Copy)]
pub struct TickInput<'a> {
    /// Time of this tick from the board's control clock \[µs\] (in the HIL the simulation's:
    /// the plant owns the clock; nothing reads a wall clock).
    pub now_us: u64,
    /// Encoder counts of the three actuators, from each actuator's zero.
    pub counts: [i32; 3],
    /// Stamps of the encoder samples taken since the previous tick, oldest first (see
    /// [`crate::board::SampleSource`]); `counts` is the newest of them, or the last one kept
    /// when there is none.
    pub samples: &'a [SampleStamp],
    /// A drive signals a fault (its fault input).
    pub drive_fault: bool,
    /// The CAN controller's state.
    pub can: CanState,
    /// Frames received since the previous tick, in arrival order.
    pub rx: &'a [Frame],
}

/// What an agent commands for one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TickOutput {
    /// Current command per actuator as a signed fraction of the drive's peak current, in
    /// \[-1, 1\]. Always finite.
    pub duty: [f32; 3],
    /// Drive enable (false: drives de-energised, duty ignored).
    pub enable: bool,
    /// Frames to transmit this tick (the board sends them in order).
    pub tx: heapless::Vec<Frame, MAX_TX_FRAMES>,
}

impl TickOutput {
    /// Drives off, nothing to send.
    pub fn disabled() -> Self {
        Self {
            duty: [0.0; 3],
            enable: false,
            tx: heapless::Vec::new(),
        }
    }

    /// Back to drives off, nothing to send (what a tick starts from), in place.
    pub fn clear(&mut self) {
        self.duty = [0.0; 3];
        self.enable = false;
        self.tx.clear();
    }
}

/// A control agent: one call per control period.
pub trait Agent {
    /// Runs one control tick, writing its output into `out`, which it overwrites entirely (what
    /// `out` held before does not matter). Never panics; the duties are finite and within
    /// \[-1, 1\]. The caller owns the output: returned by value, its ≈ 0.6 KiB would be copied
    /// every tick.
    fn tick(&mut self, input: &TickInput<'_>, out: &mut TickOutput);
    /// Supervisory state after the last tick.
    fn state(&self) -> AgentState;
    /// Assembly phase estimate after the last tick.
    fn phase(&self) -> Phase;
    /// Why the agent is in fault (`FaultReason::None` when healthy).
    fn fault(&self) -> FaultReason;
}
