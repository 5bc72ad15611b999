//! From the scenario file to the plant, to what crosses the bus and to what the agents are built
//! with: the edge between the file format and the rest of the cell.

use crate::error::CellError;
use crate::scenario::Scenario;
use cell_config::{CellConfig, GainOverrides};
use firmware_cpu::CpuAgentConfig;
use firmware_rcc::RccAgentConfig;
use host_plant::{Plant, PlantParams};
use protocol::{Header, ScenarioParams};

/// Telemetry every this many ticks in the HIL.
pub const TELEMETRY_EVERY: u16 = 20;
/// Status and heartbeat every this many ticks in the HIL (status also on every change).
pub const STATUS_EVERY: u16 = 50;

/// The scenario's `ScenarioParams` frame (sent by the supervisor before `Arm`).
pub fn scenario_params(sc: &Scenario) -> Result<ScenarioParams, CellError> {
    let c = &sc.control;
    let watchdog_ms = u8::try_from(c.watchdog_ms).map_err(|_| {
        CellError::Scenario(format!(
            "control.watchdog_ms = {} does not fit the bus frame (1..=255)",
            c.watchdog_ms
        ))
    })?;
    if watchdog_ms == 0 {
        return Err(CellError::Scenario(
            "control.watchdog_ms must be at least 1".to_owned(),
        ));
    }
    Ok(ScenarioParams {
        header: Header::default(),
        switch_distance_m: c.switch_distance_m as f32,
        blend_width_m: c.blend_width_m as f32,
        insertion_force_n: c.insertion_force_n as f32,
        insertion_depth_m: c.insertion_depth_m as f32,
        activation: c.activation,
        watchdog_ms,
    })
}

/// The tick budget of the scenario, as a `u32`.
pub fn max_ticks(sc: &Scenario) -> Result<u32, CellError> {
    u32::try_from(sc.run_ticks()).map_err(|_| {
        CellError::Scenario("run.max_ticks / run.duration_s: too many ticks".to_owned())
    })
}

/// What the agents' configurations are built from: the scenario's period, watchdog,
/// activation and task, the frame periods, and its optional gain overrides (`control.gains`).
pub fn cell_config(sc: &Scenario, p: &ScenarioParams) -> CellConfig {
    let g = &sc.control.gains;
    let f = |v: Option<f64>| v.map(|x| x as f32);
    CellConfig {
        period_us: sc.run.period_us,
        watchdog_ms: p.watchdog_ms,
        activation: p.activation,
        switch_distance_m: p.switch_distance_m,
        blend_width_m: p.blend_width_m,
        insertion_force_n: p.insertion_force_n,
        insertion_depth_m: p.insertion_depth_m,
        hole_chamfer_depth_m: sc.parts.hole_chamfer.width_height().1 as f32,
        // The control loop (sensor + actuator frames) and the cooperation frames run at 1 kHz
        // and take ~45 % of a 1/5 Mbit/s CAN FD bus; the rest is rationed so the bus stays under
        // half load: telemetry at 50 Hz (monitoring only: the figures come from the plant),
        // status and heartbeat at 20 Hz (status is also sent on every state change, and peer
        // liveness is watched on the 1 kHz cooperation frames).
        telemetry_every: TELEMETRY_EVERY,
        status_every: STATUS_EVERY,
        heartbeat_every: STATUS_EVERY,
        gains: GainOverrides {
            rcc_kp: f(g.rcc_kp_n_per_m),
            rcc_kd: f(g.rcc_kd_n_s_per_m),
            rcc_ki: f(g.rcc_ki_n_per_m_s),
            impedance_xy: f(g.impedance_xy_n_per_m),
            impedance_damping_ratio: f(g.impedance_damping_ratio),
            cpu_kp: f(g.cpu_kp_n_m_per_rad),
            cpu_kd: f(g.cpu_kd_n_m_s_per_rad),
            cpu_impedance: f(g.cpu_impedance_n_m_per_rad),
        },
    }
}

/// The agents' configurations (the shared no_std builder, [`cell_config::agent_configs`]).
pub fn agent_configs(sc: &Scenario, params: &ScenarioParams) -> (RccAgentConfig, CpuAgentConfig) {
    cell_config::agent_configs(&cell_config(sc, params))
}

/// The plant's parameters: the scenario's plant sections and its period.
pub fn plant_params(sc: &Scenario) -> PlantParams {
    PlantParams {
        period_us: sc.run.period_us,
        rcc: sc.rcc.clone(),
        cpu: sc.cpu.clone(),
        placement: sc.placement.clone(),
        parts: sc.parts.clone(),
        contact: sc.contact.clone(),
        friction: sc.friction.clone(),
        drive: sc.drive.clone(),
        encoder: sc.encoder.clone(),
        initial: sc.initial.clone(),
        integrator: sc.integrator.clone(),
    }
}

/// A plant for the scenario.
pub fn plant(sc: &Scenario) -> Result<Plant, CellError> {
    Plant::new(&plant_params(sc)).map_err(|e| CellError::Plant(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each `control.gains` key of a scenario file reaches the override of the same name (a
    /// swapped pair in the mapping would put a stiffness into a damping).
    #[test]
    fn each_gain_key_maps_to_its_override() {
        let keys = [
            "rcc_kp_n_per_m",
            "rcc_kd_n_s_per_m",
            "rcc_ki_n_per_m_s",
            "impedance_xy_n_per_m",
            "impedance_damping_ratio",
            "cpu_kp_n_m_per_rad",
            "cpu_kd_n_m_s_per_rad",
            "cpu_impedance_n_m_per_rad",
        ];
        let base = Scenario::reference().to_toml_string();
        for (i, key) in keys.iter().enumerate() {
            // a distinct value per key, valid for every one of them
            let v = 0.5 + i as f64 * 0.125;
            let text = base.replace("[control.gains]", &format!("[control.gains]\n{key} = {v}"));
            let sc = Scenario::from_toml_str(&text).expect("valid scenario");
            let c = cell_config(&sc, &scenario_params(&sc).unwrap());
            for (j, got) in c.gains.in_order().iter().enumerate() {
                let want = (i == j).then_some(v as f32);
                assert_eq!(*got, want, "{key}: override {j}");
            }
        }
    }
}
