//! The cell's run parameters as the agents get them (f32), and the agents' configurations built
//! from them: firmware defaults with the scenario's period, watchdog, activation, task, frame
//! periods and optional gain overrides. One builder, `no_std`, for every place that starts the
//! agents: the host cell (`host-plant`'s scenario bridge converts a scenario into a
//! [`CellConfig`]) and the firmware images (`firmware-qemu` rebuilds the configurations of a
//! recorded run from the [`CellConfig`] its trace carries), so they cannot drift apart.
#![no_std]

use agent_core::config::{ActivationParams, TaskGains, critical_damping};
use firmware_cpu::CpuAgentConfig;
use firmware_rcc::RccAgentConfig;
use protocol::ActivationKind;

/// The scenario's optional gain overrides (absent = the agent's default), in the agents' units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GainOverrides {
    /// 3-RCC Cartesian PID proportional gain \[N/m\]
    pub rcc_kp: Option<f32>,
    /// 3-RCC derivative gain \[N·s/m\]
    pub rcc_kd: Option<f32>,
    /// 3-RCC integral gain \[N/(m·s)\]
    pub rcc_ki: Option<f32>,
    /// 3-RCC lateral impedance stiffness \[N/m\]
    pub impedance_xy: Option<f32>,
    /// 3-RCC impedance damping ratio (critical damping on the task mass × this)
    pub impedance_damping_ratio: Option<f32>,
    /// 3-CPU PID proportional gain \[N·m/rad\]
    pub cpu_kp: Option<f32>,
    /// 3-CPU derivative gain \[N·m·s/rad\]
    pub cpu_kd: Option<f32>,
    /// 3-CPU impedance stiffness \[N·m/rad\]
    pub cpu_impedance: Option<f32>,
}

impl GainOverrides {
    /// The overrides in field order (the order the trace format stores them in).
    pub fn in_order(&self) -> [Option<f32>; 8] {
        [
            self.rcc_kp,
            self.rcc_kd,
            self.rcc_ki,
            self.impedance_xy,
            self.impedance_damping_ratio,
            self.cpu_kp,
            self.cpu_kd,
            self.cpu_impedance,
        ]
    }
}

/// Everything of a scenario the agents' configurations are built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellConfig {
    /// control period \[µs\]
    pub period_us: u32,
    /// ticks without a fresh sensor or peer frame before the watchdog trips
    pub watchdog_ms: u8,
    pub activation: ActivationKind,
    /// activation switch distance \[m\]
    pub switch_distance_m: f32,
    /// activation blend width \[m\]
    pub blend_width_m: f32,
    /// programmed insertion force \[N\]
    pub insertion_force_n: f32,
    /// insertion depth at which the task is complete \[m\]
    pub insertion_depth_m: f32,
    /// the hole's chamfer depth along its axis, from the part's drawing (0: none) \[m\]
    pub hole_chamfer_depth_m: f32,
    /// telemetry frame every N ticks
    pub telemetry_every: u16,
    /// status frame every N ticks (and on every state change)
    pub status_every: u16,
    /// heartbeat frame every N ticks
    pub heartbeat_every: u16,
    pub gains: GainOverrides,
}

/// Both agents' configurations for the cell: firmware defaults with the run's period,
/// watchdog, activation, task, frame periods and gain overrides.
pub fn agent_configs(c: &CellConfig) -> (RccAgentConfig, CpuAgentConfig) {
    let mut rcc = RccAgentConfig::default();
    let mut cpu = CpuAgentConfig::default();
    let activation = ActivationParams {
        kind: c.activation,
        switch_distance_m: c.switch_distance_m,
        blend_width_m: c.blend_width_m,
    };
    for (task, sup) in [
        (&mut rcc.control.task, &mut rcc.control.supervision),
        (&mut cpu.control.task, &mut cpu.control.supervision),
    ] {
        task.activation = activation;
        task.insertion_force_n = c.insertion_force_n;
        task.insertion_depth_m = c.insertion_depth_m;
        sup.watchdog_ms = c.watchdog_ms;
        sup.period_us = c.period_us;
        sup.telemetry_every = c.telemetry_every;
        sup.status_every = c.status_every;
        sup.heartbeat_every = c.heartbeat_every;
    }
    rcc.chamfer_depth_m = c.hole_chamfer_depth_m;
    let g = &c.gains;
    set_all(&mut rcc.control.gains.pid.kp, g.rcc_kp);
    set_all(&mut rcc.control.gains.pid.kd, g.rcc_kd);
    set_all(&mut rcc.control.gains.pid.ki, g.rcc_ki);
    if let Some(k) = g.impedance_xy {
        rcc.control.gains.impedance.kp[0] = k;
        rcc.control.gains.impedance.kp[1] = k;
    }
    if let Some(zeta) = g.impedance_damping_ratio {
        let m = firmware_rcc::config::task_mass(
            &rcc.geometry,
            &nalgebra::Vector3::from(firmware_rcc::config::WORKING_POSE),
            rcc.reflected_mass_kg,
            rcc.moving_mass_kg,
        );
        let imp: TaskGains = rcc.control.gains.impedance;
        for ((kd, kp), m) in rcc.control.gains.impedance.kd.iter_mut().zip(imp.kp).zip(m) {
            *kd = critical_damping(kp, m, zeta);
        }
    }
    set_all(&mut cpu.control.gains.pid.kp, g.cpu_kp);
    set_all(&mut cpu.control.gains.pid.kd, g.cpu_kd);
    if let Some(k) = g.cpu_impedance {
        cpu.control.gains.impedance.kp = [k; 3];
    }
    (rcc, cpu)
}

fn set_all(v: &mut [f32; 3], x: Option<f32>) {
    if let Some(x) = x {
        *v = [x; 3];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> CellConfig {
        CellConfig {
            period_us: 500,
            watchdog_ms: 17,
            activation: ActivationKind::Cosine,
            switch_distance_m: 0.012,
            blend_width_m: 0.003,
            insertion_force_n: 12.5,
            insertion_depth_m: 0.018,
            hole_chamfer_depth_m: 4.0e-4,
            telemetry_every: 20,
            status_every: 50,
            heartbeat_every: 40,
            gains: GainOverrides::default(),
        }
    }

    #[test]
    fn the_run_parameters_reach_both_agents_and_the_gains_stay_default() {
        let c = base();
        let (rcc, cpu) = agent_configs(&c);
        assert_eq!(rcc.control.gains, RccAgentConfig::default().control.gains);
        assert_eq!(cpu.control.gains, CpuAgentConfig::default().control.gains);
        for (task, sup) in [
            (&rcc.control.task, &rcc.control.supervision),
            (&cpu.control.task, &cpu.control.supervision),
        ] {
            assert_eq!(task.activation.kind, ActivationKind::Cosine);
            assert_eq!(task.activation.switch_distance_m, 0.012);
            assert_eq!(task.activation.blend_width_m, 0.003);
            assert_eq!(task.insertion_force_n, 12.5);
            assert_eq!(task.insertion_depth_m, 0.018);
            assert_eq!(rcc.chamfer_depth_m, 4.0e-4);
            assert_eq!(sup.period_us, 500);
            assert_eq!(sup.watchdog_ms, 17);
            assert_eq!(
                (sup.telemetry_every, sup.status_every, sup.heartbeat_every),
                (20, 50, 40)
            );
        }
    }

    #[test]
    fn every_gain_override_lands_in_the_field_it_names() {
        let mut c = base();
        c.gains = GainOverrides {
            rcc_kp: Some(4.0e4),
            rcc_kd: Some(1.3e3),
            rcc_ki: Some(2.0e5),
            impedance_xy: Some(3.3e4),
            impedance_damping_ratio: Some(0.8),
            cpu_kp: Some(900.0),
            cpu_kd: Some(12.5),
            cpu_impedance: Some(45.0),
        };
        let (rcc, cpu) = agent_configs(&c);
        let (d_rcc, d_cpu) = (RccAgentConfig::default(), CpuAgentConfig::default());
        assert_eq!(rcc.control.gains.pid.kp, [4.0e4; 3]);
        assert_eq!(rcc.control.gains.pid.kd, [1.3e3; 3]);
        assert_eq!(rcc.control.gains.pid.ki, [2.0e5; 3]);
        // lateral only: the axial impedance is the insertion's, not the scenario's
        let k = rcc.control.gains.impedance.kp;
        assert_eq!(k, [3.3e4, 3.3e4, d_rcc.control.gains.impedance.kp[2]]);
        // critical damping × ζ on the task-space mass at the working pose: c = 2ζ√(k m)
        let m = firmware_rcc::config::task_mass(
            &rcc.geometry,
            &nalgebra::Vector3::from(firmware_rcc::config::WORKING_POSE),
            rcc.reflected_mass_kg,
            rcc.moving_mass_kg,
        );
        for i in 0..3 {
            let want = 2.0 * 0.8 * (f64::from(k[i]) * f64::from(m[i])).sqrt();
            let got = f64::from(rcc.control.gains.impedance.kd[i]);
            assert!(
                (got - want).abs() <= 1e-6 * want,
                "axis {i}: {got} vs {want}"
            );
        }
        assert_eq!(cpu.control.gains.pid.kp, [900.0; 3]);
        assert_eq!(cpu.control.gains.pid.kd, [12.5; 3]);
        assert_eq!(cpu.control.gains.pid.ki, d_cpu.control.gains.pid.ki);
        assert_eq!(cpu.control.gains.impedance.kp, [45.0; 3]);
        assert_eq!(
            cpu.control.gains.impedance.kd,
            d_cpu.control.gains.impedance.kd
        );
    }

    #[test]
    fn in_order_lists_the_fields_in_declaration_order() {
        let g = GainOverrides {
            rcc_kp: Some(1.0),
            rcc_kd: Some(2.0),
            rcc_ki: Some(3.0),
            impedance_xy: Some(4.0),
            impedance_damping_ratio: Some(5.0),
            cpu_kp: Some(6.0),
            cpu_kd: Some(7.0),
            cpu_impedance: Some(8.0),
        };
        let want: [Option<f32>; 8] = core::array::from_fn(|i| Some(i as f32 + 1.0));
        assert_eq!(g.in_order(), want);
    }
}
