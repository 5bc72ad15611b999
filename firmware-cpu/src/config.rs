//! The CPU agent's configuration: every gain and limit with its unit and a documented default
//! (the reference cell). The HIL overrides fields from the scenario:
//! `CpuConfig { supervision: .., ..CpuConfig::default() }`.

use agent_core::config::{ActivationParams, DriveConfig, SupervisionConfig};

/// Everything the CPU agent needs to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpuConfig {
    pub supervision: SupervisionConfig,
    pub drive: DriveConfig,
    pub activation: ActivationParams,
}

impl Default for CpuConfig {
    fn default() -> Self {
        Self {
            supervision: SupervisionConfig::default(),
            drive: DriveConfig::default(),
            activation: ActivationParams::default(),
        }
    }
}
