//! The RCC agent's configuration: every gain and limit with its unit and a documented default
//! (the reference cell). The HIL overrides fields from the scenario:
//! `RccConfig { supervision: .., ..RccConfig::default() }`.

use agent_core::config::{ActivationParams, DriveConfig, SupervisionConfig};

/// Everything the RCC agent needs to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RccConfig {
    pub supervision: SupervisionConfig,
    pub drive: DriveConfig,
    pub activation: ActivationParams,
}

impl Default for RccConfig {
    fn default() -> Self {
        Self {
            supervision: SupervisionConfig::default(),
            drive: DriveConfig::default(),
            activation: ActivationParams::default(),
        }
    }
}
