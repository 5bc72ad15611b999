//! The agents' configurations from a trace's [`CellConfig`]: firmware defaults with the
//! scenario's period, watchdog, activation, task and gain overrides, the same steps as
//! `host-plant/src/cell/scenario_bridge.rs::agent_configs` but in f32 from the values the trace
//! carries. The trace generator checks that both give equal configurations for the traced
//! scenario (it refuses to write a trace otherwise), so a drift between the two shows there.

use crate::trace::CellConfig;
use agent_core::config::{ActivationParams, TaskGains, critical_damping};
use firmware_cpu::CpuConfig;
use firmware_rcc::RccConfig;

/// Both agents' configurations for the traced cell.
pub fn agent_configs(c: &CellConfig) -> (RccConfig, CpuConfig) {
    let mut rcc = RccConfig::default();
    let mut cpu = CpuConfig::default();
    let activation = ActivationParams {
        kind: c.activation,
        switch_distance_m: c.switch_distance_m,
        blend_width_m: c.blend_width_m,
    };
    for (task, sup) in [
        (&mut rcc.task, &mut rcc.supervision),
        (&mut cpu.task, &mut cpu.supervision),
    ] {
        task.activation = activation;
        task.insertion_force_n = c.insertion_force_n;
        task.insertion_depth_m = c.insertion_depth_m;
        sup.watchdog_ticks = c.watchdog_ticks;
        sup.period_us = c.period_us;
        sup.telemetry_every = c.telemetry_every;
        sup.status_every = c.status_every;
        sup.heartbeat_every = c.heartbeat_every;
    }
    let g = &c.gains;
    set_all(&mut rcc.gains.pid.kp, g.rcc_kp);
    set_all(&mut rcc.gains.pid.kd, g.rcc_kd);
    set_all(&mut rcc.gains.pid.ki, g.rcc_ki);
    if let Some(k) = g.impedance_xy {
        rcc.gains.impedance.kp[0] = k;
        rcc.gains.impedance.kp[1] = k;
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
            *kd = critical_damping(kp, m, zeta);
        }
    }
    set_all(&mut cpu.gains.pid.kp, g.cpu_kp);
    set_all(&mut cpu.gains.pid.kd, g.cpu_kd);
    if let Some(k) = g.cpu_impedance {
        cpu.gains.impedance.kp = [k; 3];
    }
    (rcc, cpu)
}

fn set_all(v: &mut [f32; 3], x: Option<f32>) {
    if let Some(x) = x {
        *v = [x; 3];
    }
}
