//! The 11-bit identifier plan. On CAN a lower identifier wins arbitration, so the plan orders
//! priority: safety first, then the lockstep control loop, then cooperation, then supervision
//! chatter, then telemetry.
//!
//! | range  | class                         | messages                                  |
//! |--------|-------------------------------|-------------------------------------------|
//! | 0x000  | safety                        | emergency stop                            |
//! | 0x010  | supervisor                    | supervisor command, scenario parameters   |
//! | 0x100  | control loop (plant ↔ agents) | sensor readings, actuator commands        |
//! | 0x200  | cooperation (agent ↔ agent)   | hole pose, peg state                      |
//! | 0x300  | status                        | agent status                              |
//! | 0x400  | liveness                      | heartbeats                                |
//! | 0x500  | telemetry                     | telemetry stream                          |

/// Which machine (or the plant/supervisor) a frame is from or for.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    postcard::experimental::max_size::MaxSize,
)]
pub enum Node {
    /// The plant simulator / cell supervisor.
    Plant,
    /// The 3-RCC translational platform (carries the peg).
    Rcc,
    /// The 3-CPU spherical wrist (carries the hole part).
    Cpu,
}

/// Every identifier used on the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum MessageId {
    EmergencyStop = 0x000,
    SupervisorCommand = 0x010,
    ScenarioParams = 0x020,
    SensorRcc = 0x100,
    SensorCpu = 0x101,
    ActuatorRcc = 0x110,
    ActuatorCpu = 0x111,
    HolePose = 0x200,
    PegState = 0x210,
    StatusRcc = 0x300,
    StatusCpu = 0x301,
    HeartbeatPlant = 0x400,
    HeartbeatRcc = 0x401,
    HeartbeatCpu = 0x402,
    TelemetryRcc = 0x500,
    TelemetryCpu = 0x501,
}

impl MessageId {
    /// All identifiers, in priority order.
    pub const ALL: [MessageId; 16] = [
        MessageId::EmergencyStop,
        MessageId::SupervisorCommand,
        MessageId::ScenarioParams,
        MessageId::SensorRcc,
        MessageId::SensorCpu,
        MessageId::ActuatorRcc,
        MessageId::ActuatorCpu,
        MessageId::HolePose,
        MessageId::PegState,
        MessageId::StatusRcc,
        MessageId::StatusCpu,
        MessageId::HeartbeatPlant,
        MessageId::HeartbeatRcc,
        MessageId::HeartbeatCpu,
        MessageId::TelemetryRcc,
        MessageId::TelemetryCpu,
    ];

    /// The raw 11-bit identifier.
    pub const fn raw(self) -> u16 {
        self as u16
    }

    /// Looks up an identifier; `None` for one the plan does not define.
    pub fn from_raw(raw: u16) -> Option<Self> {
        Self::ALL.iter().copied().find(|id| id.raw() == raw)
    }

    /// The embedded-can identifier (all plan IDs are < 0x800, so this cannot fail).
    pub fn standard_id(self) -> embedded_can::StandardId {
        // The plan only holds 11-bit values; ZERO is unreachable but keeps this panic-free.
        embedded_can::StandardId::new(self.raw()).unwrap_or(embedded_can::StandardId::ZERO)
    }
}
