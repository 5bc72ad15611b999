//! From the scenario file to what crosses the bus and what the agents are built with, and the
//! plant as the lockstep runner drives it.

use super::error::CellError;
use super::plant_model::{Contact, DriveCmd, PlantModel, PlantSample, SensorSample};
use crate::scenario::{Activation, Scenario};
use crate::{ContactState, DriveCommands, Plant};
use agent_core::config::{ActivationParams, TaskGains, critical_damping};
use firmware_cpu::CpuConfig;
use firmware_rcc::RccConfig;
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

fn set_all(v: &mut [f32; 3], x: Option<f64>) {
    if let Some(x) = x {
        *v = [x as f32; 3];
    }
}

/// The agents' configurations: firmware defaults, with the scenario's period, watchdog,
/// activation and task, and its optional gain overrides (`control.gains`).
pub fn agent_configs(sc: &Scenario, params: &ScenarioParams) -> (RccConfig, CpuConfig) {
    let mut rcc = RccConfig::default();
    let mut cpu = CpuConfig::default();
    let activation = ActivationParams {
        kind: params.activation,
        switch_distance_m: params.switch_distance_m,
        blend_width_m: params.blend_width_m,
    };
    for (task, sup) in [
        (&mut rcc.task, &mut rcc.supervision),
        (&mut cpu.task, &mut cpu.supervision),
    ] {
        task.activation = activation;
        task.insertion_force_n = params.insertion_force_n;
        task.insertion_depth_m = params.insertion_depth_m;
        sup.watchdog_ticks = params.watchdog_ticks;
        sup.period_us = sc.run.period_us;
        // The control loop (sensor + actuator frames) and the cooperation frames run at 1 kHz
        // and take ~45 % of a 1/5 Mbit/s CAN FD bus; the rest is rationed so the bus stays under
        // half load: telemetry at 50 Hz (monitoring only: the figures come from the plant),
        // status and heartbeat at 20 Hz (status is also sent on every state change, and peer
        // liveness is watched on the 1 kHz cooperation frames).
        sup.telemetry_every = TELEMETRY_EVERY;
        sup.status_every = STATUS_EVERY;
        sup.heartbeat_every = STATUS_EVERY;
    }
    let g = &sc.control.gains;
    set_all(&mut rcc.gains.pid.kp, g.rcc_kp_n_per_m);
    set_all(&mut rcc.gains.pid.kd, g.rcc_kd_n_s_per_m);
    set_all(&mut rcc.gains.pid.ki, g.rcc_ki_n_per_m_s);
    if let Some(k) = g.impedance_xy_n_per_m {
        rcc.gains.impedance.kp[0] = k as f32;
        rcc.gains.impedance.kp[1] = k as f32;
    }
    if let Some(zeta) = g.impedance_damping_ratio {
        let m = firmware_rcc::config::task_mass(
            &rcc.geometry,
            &nalgebra::Vector3::from(firmware_rcc::config::WORKING_POSE),
            rcc.reflected_mass_kg,
            rcc.moving_mass_kg,
        );
        let imp: TaskGains = rcc.gains.impedance;
        for ((kd, kp), m) in rcc.gains.impedance.kd.iter_mut().zip(imp.kp).zip(m) {
            *kd = critical_damping(kp, m, zeta as f32);
        }
    }
    set_all(&mut cpu.gains.pid.kp, g.cpu_kp_n_m_per_rad);
    set_all(&mut cpu.gains.pid.kd, g.cpu_kd_n_m_s_per_rad);
    if let Some(k) = g.cpu_impedance_n_m_per_rad {
        cpu.gains.impedance.kp = [k as f32; 3];
    }
    (rcc, cpu)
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
