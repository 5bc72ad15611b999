//! What the lockstep runner needs from the plant, as a small trait, so the runner is tested on
//! its own (with a toy plant) and the real plant is one adapter (`impl PlantModel for Plant`).

use crate::recorder::{ContactRecord, SceneLog};
use crate::verdict::Bore;
use host_plant::contact::profile::Solid;
use host_plant::{ContactState, DriveCommands, MachineGeometry, Plant, PlantSensors};

/// What the recorder keeps of the plant's state after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantSample {
    pub time_us: u64,
    /// Peg tip centre in the task frame (origin at the hole mouth, z along the hole axis) \[m\]:
    /// the mutual position errors (x, y) and the mutual z distance.
    pub tip_task: [f64; 3],
    /// Angle between the peg axis and the hole axis \[rad\].
    pub tilt_rad: f64,
    /// Insertion depth (≥ 0) \[m\].
    pub depth_m: f64,
    pub contact: ContactState,
    pub penetration_m: f64,
    /// Contact wrench on the peg in the task frame: force \[N\], torque \[N·m\].
    pub wrench_task: [f64; 6],
    /// Actuator thrusts \[N\].
    pub rcc_forces: [f64; 3],
    pub cpu_forces: [f64; 3],
    /// Peg tip height above the hole mouth in the world frame \[m\] (Fig. 12).
    pub peg_height_m: f64,
    /// Largest net contact force over the tick's sub-steps \[N\] (the physical peak; an impact
    /// lasts a few sub-steps, so the end-of-tick `wrench_task` misses it).
    pub peak_force_n: f64,
}

impl PlantSample {
    /// Magnitude of the contact force \[N\].
    pub fn contact_force_n(&self) -> f64 {
        let [fx, fy, fz, ..] = self.wrench_task;
        (fx * fx + fy * fy + fz * fz).sqrt()
    }

    /// Every value is finite (the plant never diverged).
    pub fn is_finite(&self) -> bool {
        self.tip_task
            .iter()
            .chain(self.wrench_task.iter())
            .chain(self.rcc_forces.iter())
            .chain(self.cpu_forces.iter())
            .chain(
                [
                    self.tilt_rad,
                    self.depth_m,
                    self.penetration_m,
                    self.peg_height_m,
                ]
                .iter(),
            )
            .all(|v| v.is_finite())
    }
}

/// The plant as the runner drives it: exactly one control tick per `step`.
pub trait PlantModel {
    fn period_us(&self) -> u32;
    fn sensors(&self) -> PlantSensors;
    fn step(&mut self, cmd: &DriveCommands);
    fn sample(&self) -> PlantSample;
    /// Running checksum of the plant's state bits.
    fn digest(&self) -> u64;
    /// What drawing the cell needs (the 3-D scene, Fig. 10); `None` for a plant without
    /// geometry (a test double), whose runs then have neither.
    fn machine_geometry(&self) -> Option<MachineGeometry> {
        None
    }
    /// Records the machines' configuration and the contacts after tick `tick` (observation
    /// only).
    fn record_scene(&self, _tick: u32, _log: &mut SceneLog) {}

    /// The true bore (what the verdict judges the peg's place by).
    fn bore(&self) -> Bore;
}

impl PlantModel for Plant {
    fn period_us(&self) -> u32 {
        Plant::period_us(self)
    }

    fn sensors(&self) -> PlantSensors {
        Plant::sensors(self)
    }

    fn step(&mut self, cmd: &DriveCommands) {
        Plant::step(self, cmd);
    }

    fn sample(&self) -> PlantSample {
        let o = self.observe();
        let f = o.actuator_forces;
        PlantSample {
            time_us: o.time_us,
            peak_force_n: o.peak_contact_force_n,
            tip_task: o.tip_in_task,
            tilt_rad: o.tilt_rad,
            depth_m: o.insertion_depth_m,
            contact: o.contact_state,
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

    fn machine_geometry(&self) -> Option<MachineGeometry> {
        Some(Plant::machine_geometry(self))
    }

    fn record_scene(&self, tick: u32, log: &mut SceneLog) {
        let (p, _, q, _) = self.state();
        let c = q.coords;
        let contacts = self.contacts().map(|c| ContactRecord {
            point: c.point.into(),
            force: c.force.into(),
        });
        log.push(tick, p.into(), [c.x, c.y, c.z, c.w], contacts);
    }

    fn bore(&self) -> Bore {
        match self.contact_geometry().hole.solid {
            Solid::Hole { r, h, .. } => Bore {
                radius_m: r,
                entry_depth_m: h,
            },
            // The hole profile is always a hole; a peg's would be a bug, judged as no bore.
            Solid::Peg { .. } => Bore {
                radius_m: 0.0,
                entry_depth_m: f64::INFINITY,
            },
        }
    }
}
