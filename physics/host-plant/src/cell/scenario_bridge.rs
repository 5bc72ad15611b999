//! From the scenario file to what crosses the bus and what the agents are built with, and the
//! plant as the lockstep runner drives it.

use super::error::CellError;
use super::plant_model::{Contact, DriveCmd, PlantModel, PlantSample, SensorSample};
use crate::scenario::{Activation, Scenario};
use crate::{ContactState, DriveCommands, Plant};
use cell_config::{CellConfig, GainOverrides};
use firmware_cpu::CpuAgentConfig;
use firmware_rcc::RccAgentConfig;
use protocol::{ActivationKind, Header, ScenarioParams};

/// Telemetry every this many ticks in the HIL.
pub const TELEMETRY_EVERY: u16 = 20;
/// Status and heartbeat every this many ticks in the HIL (status also on every change).
pub const STATUS_EVERY: u16 = 50;

/// The scenario's `ScenarioParams` frame (sent by the supervisor before `Arm`).
pub fn scenario_params(sc: &Scenario) -> Result<ScenarioParams, CellError> {
    let c = &sc.control;
    let watchdog_ticks = u8::try_from(c.watchdog_ticks).map_err(|_| {
        CellError::Scenario(format!(
            "control.watchdog_ticks = {} does not fit the bus frame (1..=255)",
            c.watchdog_ticks
        ))
    })?;
    if watchdog_ticks == 0 {
        return Err(CellError::Scenario(
            "control.watchdog_ticks must be at least 1".to_owned(),
        ));
    }
    Ok(ScenarioParams {
        header: Header::default(),
        switch_distance_m: c.switch_distance_m as f32,
        blend_width_m: c.blend_width_m as f32,
        insertion_force_n: c.insertion_force_n as f32,
        insertion_depth_m: c.insertion_depth_m as f32,
        activation: match c.activation {
            Activation::Step => ActivationKind::Step,
            Activation::Smoothstep => ActivationKind::Smoothstep,
            Activation::Cosine => ActivationKind::Cosine,
        },
        watchdog_ticks,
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
        watchdog_ticks: p.watchdog_ticks,
        activation: p.activation,
        switch_distance_m: p.switch_distance_m,
        blend_width_m: p.blend_width_m,
        insertion_force_n: p.insertion_force_n,
        insertion_depth_m: p.insertion_depth_m,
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

/// A plant for the scenario.
pub fn plant(sc: &Scenario) -> Result<Plant, CellError> {
    Plant::new(sc).map_err(|e| CellError::Plant(e.to_string()))
}

impl PlantModel for Plant {
    fn period_us(&self) -> u32 {
        Plant::period_us(self)
    }

    fn sensors(&self) -> SensorSample {
        let s = Plant::sensors(self);
        SensorSample {
            rcc_counts: s.rcc_counts,
            cpu_counts: s.cpu_counts,
            rcc_drive_fault: s.rcc_drive_fault,
            cpu_drive_fault: s.cpu_drive_fault,
        }
    }

    fn step(&mut self, cmd: &DriveCmd) {
        Plant::step(
            self,
            &DriveCommands {
                rcc: cmd.rcc,
                rcc_enable: cmd.rcc_enable,
                cpu: cmd.cpu,
                cpu_enable: cmd.cpu_enable,
            },
        );
    }

    fn sample(&self) -> PlantSample {
        let o = self.observe();
        let f = o.actuator_forces;
        PlantSample {
            time_us: o.time_us,
            tip_task: o.tip_in_task,
            tilt_rad: o.tilt_rad,
            depth_m: o.insertion_depth_m,
            contact: match o.contact_state {
                ContactState::Free => Contact::Free,
                ContactState::ChamferCrossing => Contact::ChamferCrossing,
                ContactState::OnePoint => Contact::OnePoint,
                ContactState::TwoPoint => Contact::TwoPoint,
                ContactState::LineContact => Contact::LineContact,
                ContactState::Seated => Contact::Seated,
            },
            penetration_m: o.penetration_m,
            wrench_task: o.contact_wrench_task,
            rcc_forces: [f[0], f[1], f[2]],
            cpu_forces: [f[3], f[4], f[5]],
            peg_height_m: o.peg_tip[2] - o.hole_mouth[2],
        }
    }

    fn digest(&self) -> u64 {
        Plant::digest(self)
    }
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
