//! What the lockstep runner needs from the plant, as a small trait, so the runner is tested on
//! its own (with a toy plant) and the real plant is one adapter ([`crate::cell::plant_model`]'s
//! `impl PlantModel for Plant`).

/// Contact state in the paper's terms (Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum Contact {
    #[default]
    Free,
    ChamferCrossing,
    OnePoint,
    TwoPoint,
    LineContact,
    Seated,
}

impl Contact {
    pub fn label(&self) -> &'static str {
        match self {
            Contact::Free => "free",
            Contact::ChamferCrossing => "chamfer-crossing",
            Contact::OnePoint => "one-point",
            Contact::TwoPoint => "two-point",
            Contact::LineContact => "line-contact",
            Contact::Seated => "seated",
        }
    }
}

/// Encoder counts and drive faults the plant reports for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SensorSample {
    pub rcc_counts: [i32; 3],
    pub cpu_counts: [i32; 3],
    pub rcc_drive_fault: bool,
    pub cpu_drive_fault: bool,
}

/// Drive commands for one tick (fractions of peak current).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveCmd {
    pub rcc: [f64; 3],
    pub rcc_enable: bool,
    pub cpu: [f64; 3],
    pub cpu_enable: bool,
}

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
    pub contact: Contact,
    pub penetration_m: f64,
    /// Contact wrench on the peg in the task frame: force \[N\], torque \[N·m\].
    pub wrench_task: [f64; 6],
    /// Actuator thrusts \[N\].
    pub rcc_forces: [f64; 3],
    pub cpu_forces: [f64; 3],
    /// Peg tip height above the hole mouth in the world frame \[m\] (Fig. 12).
    pub peg_height_m: f64,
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
    fn sensors(&self) -> SensorSample;
    fn step(&mut self, cmd: &DriveCmd);
    fn sample(&self) -> PlantSample;
    /// Running checksum of the plant's state bits.
    fn digest(&self) -> u64;
}
