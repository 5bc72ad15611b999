//! Scenario files: everything the plant (and the agents' configuration) needs for one run, in SI
//! units with the unit in each key's name (angles in degrees, the only user-facing non-SI unit).
//!
//! A scenario is parsed with serde (`deny_unknown_fields` on every table, so a misspelt key is an
//! error) and then validated: every number is checked against a physically sensible range and the
//! error names the key, e.g. `contact.stiffness_n_per_m = -1: must be in (1e5, 1e10]`.
//! [`Scenario::reference`] is the default cell of `shared/spec/mechanics.md` §5 and equals
//! `scenarios/reference.toml` (tested).

// Range guards are written `!(x > lo && …)` on purpose: a NaN fails them and is rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use serde::{Deserialize, Serialize};
use std::path::Path;

/// A scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// the file
        path: String,
        /// the OS error
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key, missing key or wrong type (toml's message names the key).
    #[error("scenario parse error: {0}")]
    Parse(String),
    /// A value is outside its range.
    #[error("{key} = {value}: must be in {range}")]
    Range {
        /// dotted key, e.g. `contact.stiffness_n_per_m`
        key: String,
        /// the offending value
        value: f64,
        /// the allowed range in interval notation
        range: String,
    },
    /// A value is inconsistent with another one.
    #[error("{key}: {reason}")]
    Invalid {
        /// dotted key
        key: String,
        /// why
        reason: String,
    },
}

/// 3-RCC translational platform: geometry (nominal = true) and mass properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RccConfig {
    /// centre-to-side distance of the base triangle
    pub a_m: f64,
    /// centre-to-side distance of the platform triangle
    pub b_m: f64,
    /// angle of leg 1
    pub theta0_deg: f64,
    /// height H of the base frame origin above the wrist centre P (world z)
    pub base_height_m: f64,
    /// limb length stroke [min, max] (end stops)
    pub stroke_m: [f64; 2],
    /// platform + gripper + peg
    pub platform_mass_kg: f64,
    /// outer tube + motor of one limb (rotates with the leg angle)
    pub limb_tube_mass_kg: f64,
    /// distance of the tube's centre of mass from the R joint, along the limb
    pub limb_tube_com_m: f64,
    /// tube + motor inertia about the R-joint axis
    pub limb_tube_inertia_kg_m2: f64,
    /// inner rod (moves with the limb length and rotates with the leg angle)
    pub limb_rod_mass_kg: f64,
    /// distance of the rod's centre of mass behind the limb's platform end
    pub limb_rod_com_from_end_m: f64,
    /// rod inertia about its own centre of mass (perpendicular to the limb)
    pub limb_rod_inertia_kg_m2: f64,
}

/// 3-CPU spherical wrist: geometry and mass properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CpuConfig {
    /// constant leg offset (slide position at home)
    pub c_m: f64,
    /// distance P–B_i
    pub d_m: f64,
    /// slide stroke [min, max] (end stops)
    pub stroke_m: [f64; 2],
    /// platform + hole part
    pub platform_mass_kg: f64,
    /// centre of mass in the platform frame (u, v, w)
    pub platform_com_m: [f64; 3],
    /// principal inertia about the centre of mass, platform axes
    pub platform_inertia_kg_m2: [f64; 3],
    /// one leg (slides with a_i, rotates about e_i)
    pub leg_mass_kg: f64,
    /// leg inertia about its slide axis e_i
    pub leg_inertia_kg_m2: f64,
}

/// Where the machines and parts really are, versus the nominal geometry the controllers use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementConfig {
    /// 3-RCC base frame origin error (world frame)
    pub rcc_base_offset_m: [f64; 3],
    /// 3-RCC base frame tilt error, rotation vector (world frame)
    pub rcc_base_tilt_deg: [f64; 3],
    /// 3-CPU fixed frame origin (centre P) error (world frame)
    pub cpu_base_offset_m: [f64; 3],
    /// 3-CPU fixed frame tilt error, rotation vector (world frame)
    pub cpu_base_tilt_deg: [f64; 3],
    /// peg tip offset in the gripper (platform frame)
    pub peg_grasp_offset_m: [f64; 3],
    /// peg axis tilt in the gripper, rotation vector (platform frame)
    pub peg_grasp_tilt_deg: [f64; 3],
    /// hole mouth offset on the wrist platform (platform frame)
    pub hole_grasp_offset_m: [f64; 3],
    /// hole axis tilt on the wrist platform, rotation vector (platform frame)
    pub hole_grasp_tilt_deg: [f64; 3],
    /// true payload masses = nominal × (1 + this), both machines
    pub payload_mass_error_frac: f64,
    /// true drive friction = nominal × (1 + this)
    pub drive_friction_error_frac: f64,
}

/// Edge preparation of a part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ChamferKind {
    /// sharp edge
    None,
    /// conical chamfer
    Linear,
    /// circular fillet (radius = size)
    Rounded,
}

/// A chamfer: kind, axial length, and (linear) angle between the chamfer face and the part axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chamfer {
    /// none | linear | rounded
    pub kind: ChamferKind,
    /// axial length of a linear chamfer, radius of a rounded one
    pub size_m: f64,
    /// linear only: angle of the chamfer face to the part axis (45 = the usual 45° chamfer)
    pub angle_deg: f64,
}

impl Chamfer {
    /// A sharp edge.
    pub const NONE: Chamfer = Chamfer {
        kind: ChamferKind::None,
        size_m: 0.0,
        angle_deg: 45.0,
    };
    /// Radial width and axial length (w, h) of the chamfer; (0, 0) for a sharp edge.
    pub fn width_height(&self) -> (f64, f64) {
        match self.kind {
            ChamferKind::None => (0.0, 0.0),
            ChamferKind::Linear => (
                self.size_m * libm::tan(self.angle_deg.to_radians()),
                self.size_m,
            ),
            ChamferKind::Rounded => (self.size_m, self.size_m),
        }
    }
}

/// The peg and the hole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartsConfig {
    /// peg diameter d
    pub peg_diameter_m: f64,
    /// hole diameter D
    pub hole_diameter_m: f64,
    /// platform centre to peg tip face, along the peg
    pub peg_length_m: f64,
    /// bore depth from the mouth to the bottom
    pub hole_depth_m: f64,
    /// hole mouth above P along the platform w axis (nominal)
    pub hole_mouth_offset_m: f64,
    /// peg tip chamfer
    pub peg_chamfer: Chamfer,
    /// hole mouth chamfer
    pub hole_chamfer: Chamfer,
}

/// Peg–hole contact law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// normal penalty stiffness per contact
    pub stiffness_n_per_m: f64,
    /// normal damping ratio on the lightest contact mode's mass
    pub damping_ratio: f64,
    /// depth over which the damping ramps in (Hunt–Crossley: no force jump at touchdown)
    pub damping_ramp_m: f64,
    /// stiffness of the tangential (stick) spring of the friction model
    pub tangential_stiffness_n_per_m: f64,
}

/// Friction coefficients.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionConfig {
    /// Coulomb coefficient peg–hole (static = kinetic)
    pub mu: f64,
}

/// One ball-screw actuator: servo drive, motor, screw (all six are equal).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveConfig {
    /// screw lead
    pub lead_m: f64,
    /// screw efficiency
    pub efficiency: f64,
    /// motor torque constant
    pub torque_constant_n_m_per_a: f64,
    /// peak torque (duty = ±1)
    pub peak_torque_n_m: f64,
    /// maximum motor speed
    pub max_speed_rpm: f64,
    /// rotor inertia
    pub rotor_inertia_kg_m2: f64,
    /// screw (+ coupling) inertia
    pub screw_inertia_kg_m2: f64,
    /// time constant of the current loop
    pub current_loop_time_constant_s: f64,
    /// Coulomb friction torque (motor side)
    pub coulomb_torque_n_m: f64,
    /// viscous friction (motor side)
    pub viscous_n_m_s_per_rad: f64,
    /// pre-sliding stiffness of the Coulomb friction, on the actuator axis
    pub friction_stiffness_n_per_m: f64,
    /// stroke end stop stiffness
    pub end_stop_stiffness_n_per_m: f64,
    /// stroke end stop damping ratio (on the reflected mass)
    pub end_stop_damping_ratio: f64,
}

/// Incremental encoders on the actuators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderConfig {
    /// counts per motor revolution
    pub counts_per_rev: u32,
    /// 3-RCC limb length at count 0
    pub rcc_zero_m: f64,
    /// 3-CPU slide position at count 0
    pub cpu_zero_m: f64,
}

/// Initial state (at rest).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// 3-RCC platform centre in its (true) base frame
    pub rcc_platform_m: [f64; 3],
    /// 3-CPU orientation, Euler X-Y-Z (α, β, γ) relative to its (true) fixed frame
    pub cpu_euler_deg: [f64; 3],
}

/// Fine-motion activation profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// the paper's switch
    Step,
    /// C¹ blend over `blend_width_m`
    Smoothstep,
    /// raised-cosine blend over `blend_width_m`
    Cosine,
}

/// Optional overrides of the agents' default gains (absent = the agent's default).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainOverrides {
    /// 3-RCC position stiffness
    pub rcc_kp_n_per_m: Option<f64>,
    /// 3-RCC damping
    pub rcc_kd_n_s_per_m: Option<f64>,
    /// 3-RCC integral gain
    pub rcc_ki_n_per_m_s: Option<f64>,
    /// 3-RCC lateral impedance stiffness in fine motion
    pub impedance_xy_n_per_m: Option<f64>,
    /// impedance damping ratio
    pub impedance_damping_ratio: Option<f64>,
    /// 3-CPU orientation stiffness
    pub cpu_kp_n_m_per_rad: Option<f64>,
    /// 3-CPU damping
    pub cpu_kd_n_m_s_per_rad: Option<f64>,
    /// 3-CPU orientation impedance in fine motion
    pub cpu_impedance_n_m_per_rad: Option<f64>,
}

/// What the agents are told to do (fed to them by the HIL harness).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    /// mutual distance at which fine motion starts
    pub switch_distance_m: f64,
    /// width of smooth activation blends
    pub blend_width_m: f64,
    /// step | smoothstep | cosine
    pub activation: Activation,
    /// axial push during insertion
    pub insertion_force_n: f64,
    /// target insertion depth (below the mouth)
    pub insertion_depth_m: f64,
    /// ticks without a peer frame before the watchdog trips
    pub watchdog_ticks: u32,
    /// optional gain overrides
    #[serde(default)]
    pub gains: GainOverrides,
}

/// Run length and seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// control period (the plant's tick)
    pub period_us: u32,
    /// maximum number of ticks (either this or duration_s)
    pub max_ticks: Option<u64>,
    /// maximum duration (converted to ticks)
    pub duration_s: Option<f64>,
    /// seed for anything random in the harness (the plant itself is deterministic)
    pub seed: u64,
}

/// Integration step choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorConfig {
    /// sub-steps per tick while the parts are far apart
    pub free_substeps: u32,
    /// sub-steps per tick near/in contact; 0 = derived from the contact mode frequency
    pub contact_substeps: u32,
    /// target ω·dt of the stiffest contact mode when derived automatically
    pub omega_dt: f64,
    /// gap below which the contact step is used (plus the distance travelled in two ticks)
    pub proximity_margin_m: f64,
}

/// A complete scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// short name
    pub name: String,
    /// one-line description
    pub description: String,
    /// 3-RCC
    pub rcc: RccConfig,
    /// 3-CPU
    pub cpu: CpuConfig,
    /// calibration errors
    pub placement: PlacementConfig,
    /// peg and hole
    pub parts: PartsConfig,
    /// contact law
    pub contact: ContactConfig,
    /// friction
    pub friction: FrictionConfig,
    /// drives
    pub drive: DriveConfig,
    /// encoders
    pub encoder: EncoderConfig,
    /// initial state
    pub initial: InitialConfig,
    /// agents' task
    pub control: ControlConfig,
    /// run
    pub run: RunConfig,
    /// integration
    pub integrator: IntegratorConfig,
}

impl Scenario {
    /// The reference cell (shared/spec/mechanics.md §5): H7/g6 Ø20, hole chamfer 45° × 0.5 mm,
    /// 0.1 mm lateral and 0.2° tilt calibration error. Equal to `scenarios/reference.toml`.
    pub fn reference() -> Scenario {
        Scenario {
            name: "reference".into(),
            description: "Reference cell: H7/g6 Ø20, hole chamfer 45° x 0.5 mm, 0.1 mm lateral and 0.2° tilt calibration error".into(),
            rcc: RccConfig {
                a_m: 0.30,
                b_m: 0.10,
                theta0_deg: 90.0,
                base_height_m: 0.38,
                stroke_m: [0.25, 0.50],
                platform_mass_kg: 3.0,
                limb_tube_mass_kg: 2.5,
                limb_tube_com_m: 0.10,
                limb_tube_inertia_kg_m2: 0.038,
                limb_rod_mass_kg: 0.6,
                limb_rod_com_from_end_m: 0.15,
                limb_rod_inertia_kg_m2: 0.0045,
            },
            cpu: CpuConfig {
                c_m: 0.15,
                d_m: 0.10,
                stroke_m: [0.09, 0.21],
                platform_mass_kg: 1.5,
                platform_com_m: [0.0, 0.0, -0.02],
                platform_inertia_kg_m2: [0.004, 0.004, 0.006],
                leg_mass_kg: 0.8,
                leg_inertia_kg_m2: 0.0027,
            },
            placement: PlacementConfig {
                rcc_base_offset_m: [1.0e-4, 0.0, 0.0],
                rcc_base_tilt_deg: [0.0, 0.0, 0.0],
                cpu_base_offset_m: [0.0, 0.0, 0.0],
                cpu_base_tilt_deg: [0.2, 0.0, 0.0],
                peg_grasp_offset_m: [0.0, 0.0, 0.0],
                peg_grasp_tilt_deg: [0.0, 0.0, 0.0],
                hole_grasp_offset_m: [0.0, 0.0, 0.0],
                hole_grasp_tilt_deg: [0.0, 0.0, 0.0],
                payload_mass_error_frac: 0.05,
                drive_friction_error_frac: 0.1,
            },
            parts: PartsConfig {
                peg_diameter_m: 0.0199865,
                hole_diameter_m: 0.0200105,
                peg_length_m: 0.08,
                hole_depth_m: 0.030,
                hole_mouth_offset_m: 0.0,
                peg_chamfer: Chamfer::NONE,
                hole_chamfer: Chamfer {
                    kind: ChamferKind::Linear,
                    size_m: 0.0005,
                    angle_deg: 45.0,
                },
            },
            contact: ContactConfig {
                stiffness_n_per_m: 1.0e8,
                damping_ratio: 0.5,
                damping_ramp_m: 1.0e-6,
                tangential_stiffness_n_per_m: 5.0e7,
            },
            friction: FrictionConfig { mu: 0.2 },
            drive: DriveConfig {
                lead_m: 0.005,
                efficiency: 0.9,
                torque_constant_n_m_per_a: 0.45,
                peak_torque_n_m: 1.91,
                max_speed_rpm: 4500.0,
                rotor_inertia_kg_m2: 2.09e-5,
                screw_inertia_kg_m2: 1.5e-5,
                current_loop_time_constant_s: 2.0e-4,
                coulomb_torque_n_m: 0.002,
                viscous_n_m_s_per_rad: 2.0e-5,
                friction_stiffness_n_per_m: 1.0e7,
                end_stop_stiffness_n_per_m: 2.0e7,
                end_stop_damping_ratio: 0.5,
            },
            encoder: EncoderConfig {
                counts_per_rev: 16384,
                rcc_zero_m: 0.25,
                cpu_zero_m: 0.15,
            },
            initial: InitialConfig {
                rcc_platform_m: [0.0, 0.0, 0.25],
                cpu_euler_deg: [0.0, 0.0, 0.0],
            },
            control: ControlConfig {
                switch_distance_m: 0.010,
                blend_width_m: 0.002,
                activation: Activation::Step,
                // 30 N, not 10: with the 0.2° hole tilt (> the 1.2e-3 clearance ratio) the peg
                // reaches two-point contact at ~7 mm (Whitney h₂) and the wrist, held by its
                // drives' friction, only turns into line once the push is ≳ 20 N (HIL runs:
                // 10 and 15 N jam, 20 and 30 N insert).
                insertion_force_n: 30.0,
                insertion_depth_m: 0.020,
                watchdog_ticks: 20,
                gains: GainOverrides::default(),
            },
            run: RunConfig {
                period_us: 1000,
                max_ticks: Some(20000),
                duration_s: None,
                seed: 1,
            },
            integrator: IntegratorConfig {
                free_substeps: 5,
                contact_substeps: 0,
                omega_dt: 0.14,
                proximity_margin_m: 0.001,
            },
        }
    }

    /// Parse and validate a scenario.
    pub fn from_toml_str(s: &str) -> Result<Scenario, ScenarioError> {
        let sc: Scenario = toml::from_str(s).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        sc.validate()?;
        Ok(sc)
    }

    /// Read, parse and validate a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let p = path.as_ref();
        let text = std::fs::read_to_string(p).map_err(|source| ScenarioError::Io {
            path: p.display().to_string(),
            source,
        })?;
        Scenario::from_toml_str(&text)
    }

    /// Serialise to TOML (round-trips through [`Scenario::from_toml_str`]).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Number of ticks the run lasts (`max_ticks`, else `duration_s`, else 60 s).
    pub fn run_ticks(&self) -> u64 {
        if let Some(n) = self.run.max_ticks {
            return n;
        }
        let secs = self.run.duration_s.unwrap_or(60.0);
        (secs * 1e6 / f64::from(self.run.period_us)).ceil() as u64
    }

    /// Check every range and cross-condition; the error names the key.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let r = &self.rcc;
        open_closed("rcc.a_m", r.a_m, 0.01, 2.0)?;
        open_closed("rcc.b_m", r.b_m, 0.0, 2.0)?;
        if !(r.a_m - r.b_m > 0.005) {
            return invalid(
                "rcc.b_m",
                "a − b (= e) must be > 5 mm: e = 0 adds a rotation freedom",
            );
        }
        closed("rcc.theta0_deg", r.theta0_deg, -360.0, 360.0)?;
        open_closed("rcc.base_height_m", r.base_height_m, 0.05, 5.0)?;
        stroke("rcc.stroke_m", r.stroke_m, 0.01, 3.0)?;
        open_closed("rcc.platform_mass_kg", r.platform_mass_kg, 0.0, 200.0)?;
        closed("rcc.limb_tube_mass_kg", r.limb_tube_mass_kg, 0.0, 100.0)?;
        closed("rcc.limb_tube_com_m", r.limb_tube_com_m, 0.0, 2.0)?;
        closed(
            "rcc.limb_tube_inertia_kg_m2",
            r.limb_tube_inertia_kg_m2,
            0.0,
            100.0,
        )?;
        if r.limb_tube_inertia_kg_m2 < r.limb_tube_mass_kg * r.limb_tube_com_m.powi(2) {
            return invalid(
                "rcc.limb_tube_inertia_kg_m2",
                "must be ≥ mass · com² (inertia about the R joint)",
            );
        }
        closed("rcc.limb_rod_mass_kg", r.limb_rod_mass_kg, 0.0, 100.0)?;
        closed(
            "rcc.limb_rod_com_from_end_m",
            r.limb_rod_com_from_end_m,
            0.0,
            r.stroke_m[0],
        )?;
        closed(
            "rcc.limb_rod_inertia_kg_m2",
            r.limb_rod_inertia_kg_m2,
            0.0,
            100.0,
        )?;

        let c = &self.cpu;
        open_closed("cpu.c_m", c.c_m, 0.01, 2.0)?;
        open_closed("cpu.d_m", c.d_m, 0.01, 2.0)?;
        stroke("cpu.stroke_m", c.stroke_m, -2.0, 4.0)?;
        if !(c.stroke_m[0] < c.c_m && c.c_m < c.stroke_m[1]) {
            return invalid(
                "cpu.stroke_m",
                "the home position c_m must lie inside the stroke",
            );
        }
        open_closed("cpu.platform_mass_kg", c.platform_mass_kg, 0.0, 200.0)?;
        for (k, v) in c.platform_com_m.iter().enumerate() {
            closed(&format!("cpu.platform_com_m[{k}]"), *v, -0.5, 0.5)?;
        }
        let i = c.platform_inertia_kg_m2;
        for (k, v) in i.iter().enumerate() {
            open_closed(&format!("cpu.platform_inertia_kg_m2[{k}]"), *v, 0.0, 100.0)?;
        }
        if i[0] + i[1] < i[2] || i[1] + i[2] < i[0] || i[0] + i[2] < i[1] {
            return invalid(
                "cpu.platform_inertia_kg_m2",
                "violates the triangle inequality",
            );
        }
        closed("cpu.leg_mass_kg", c.leg_mass_kg, 0.0, 100.0)?;
        closed("cpu.leg_inertia_kg_m2", c.leg_inertia_kg_m2, 0.0, 100.0)?;

        let p = &self.placement;
        vec_closed("placement.rcc_base_offset_m", &p.rcc_base_offset_m, 0.05)?;
        vec_closed("placement.rcc_base_tilt_deg", &p.rcc_base_tilt_deg, 10.0)?;
        vec_closed("placement.cpu_base_offset_m", &p.cpu_base_offset_m, 0.05)?;
        vec_closed("placement.cpu_base_tilt_deg", &p.cpu_base_tilt_deg, 10.0)?;
        vec_closed("placement.peg_grasp_offset_m", &p.peg_grasp_offset_m, 0.05)?;
        vec_closed("placement.peg_grasp_tilt_deg", &p.peg_grasp_tilt_deg, 10.0)?;
        vec_closed(
            "placement.hole_grasp_offset_m",
            &p.hole_grasp_offset_m,
            0.05,
        )?;
        vec_closed(
            "placement.hole_grasp_tilt_deg",
            &p.hole_grasp_tilt_deg,
            10.0,
        )?;
        closed(
            "placement.payload_mass_error_frac",
            p.payload_mass_error_frac,
            -0.5,
            1.0,
        )?;
        closed(
            "placement.drive_friction_error_frac",
            p.drive_friction_error_frac,
            -0.9,
            5.0,
        )?;

        let q = &self.parts;
        open_closed("parts.peg_diameter_m", q.peg_diameter_m, 0.001, 0.2)?;
        open_closed("parts.hole_diameter_m", q.hole_diameter_m, 0.001, 0.2)?;
        if !(q.hole_diameter_m > q.peg_diameter_m) {
            return invalid(
                "parts.hole_diameter_m",
                "must be larger than parts.peg_diameter_m (clearance fit)",
            );
        }
        open_closed("parts.peg_length_m", q.peg_length_m, 0.005, 1.0)?;
        open_closed("parts.hole_depth_m", q.hole_depth_m, 0.001, 0.5)?;
        if !(q.hole_depth_m < q.peg_length_m) {
            return invalid(
                "parts.hole_depth_m",
                "must be shorter than parts.peg_length_m",
            );
        }
        closed(
            "parts.hole_mouth_offset_m",
            q.hole_mouth_offset_m,
            -0.2,
            0.2,
        )?;
        chamfer("parts.peg_chamfer", &q.peg_chamfer, q.peg_diameter_m * 0.25)?;
        chamfer(
            "parts.hole_chamfer",
            &q.hole_chamfer,
            q.hole_diameter_m * 0.25,
        )?;

        let k = &self.contact;
        open_closed("contact.stiffness_n_per_m", k.stiffness_n_per_m, 1e5, 1e10)?;
        closed("contact.damping_ratio", k.damping_ratio, 0.0, 2.0)?;
        open_closed("contact.damping_ramp_m", k.damping_ramp_m, 0.0, 1e-3)?;
        open_closed(
            "contact.tangential_stiffness_n_per_m",
            k.tangential_stiffness_n_per_m,
            1e4,
            1e10,
        )?;
        closed("friction.mu", self.friction.mu, 0.0, 2.0)?;

        let d = &self.drive;
        open_closed("drive.lead_m", d.lead_m, 1e-4, 0.1)?;
        open_closed("drive.efficiency", d.efficiency, 0.1, 1.0)?;
        open_closed(
            "drive.torque_constant_n_m_per_a",
            d.torque_constant_n_m_per_a,
            0.0,
            100.0,
        )?;
        open_closed("drive.peak_torque_n_m", d.peak_torque_n_m, 0.0, 1000.0)?;
        open_closed("drive.max_speed_rpm", d.max_speed_rpm, 0.0, 1e5)?;
        open_closed("drive.rotor_inertia_kg_m2", d.rotor_inertia_kg_m2, 0.0, 1.0)?;
        closed("drive.screw_inertia_kg_m2", d.screw_inertia_kg_m2, 0.0, 1.0)?;
        open_closed(
            "drive.current_loop_time_constant_s",
            d.current_loop_time_constant_s,
            1e-6,
            0.1,
        )?;
        closed("drive.coulomb_torque_n_m", d.coulomb_torque_n_m, 0.0, 100.0)?;
        closed(
            "drive.viscous_n_m_s_per_rad",
            d.viscous_n_m_s_per_rad,
            0.0,
            1.0,
        )?;
        open_closed(
            "drive.friction_stiffness_n_per_m",
            d.friction_stiffness_n_per_m,
            1e3,
            1e10,
        )?;
        open_closed(
            "drive.end_stop_stiffness_n_per_m",
            d.end_stop_stiffness_n_per_m,
            1e3,
            1e10,
        )?;
        closed(
            "drive.end_stop_damping_ratio",
            d.end_stop_damping_ratio,
            0.0,
            2.0,
        )?;

        let e = &self.encoder;
        if !(16..=(1u32 << 24)).contains(&e.counts_per_rev) {
            return Err(ScenarioError::Range {
                key: "encoder.counts_per_rev".into(),
                value: f64::from(e.counts_per_rev),
                range: "[16, 16777216]".into(),
            });
        }
        closed("encoder.rcc_zero_m", e.rcc_zero_m, 0.0, 3.0)?;
        closed("encoder.cpu_zero_m", e.cpu_zero_m, -2.0, 4.0)?;

        let ini = &self.initial;
        for (k, v) in ini.rcc_platform_m.iter().enumerate() {
            closed(&format!("initial.rcc_platform_m[{k}]"), *v, -2.0, 3.0)?;
        }
        let ee = self.rcc.a_m - self.rcc.b_m;
        let rho = libm::hypot(ini.rcc_platform_m[0], ini.rcc_platform_m[1]);
        if !(ini.rcc_platform_m[2] > 0.0 && rho < ee) {
            return invalid(
                "initial.rcc_platform_m",
                "must be in the working mode (p_z > 0, |p_xy| < a − b)",
            );
        }
        vec_closed("initial.cpu_euler_deg", &ini.cpu_euler_deg, 30.0)?;

        let ct = &self.control;
        open_closed("control.switch_distance_m", ct.switch_distance_m, 0.0, 0.2)?;
        closed("control.blend_width_m", ct.blend_width_m, 0.0, 0.1)?;
        closed(
            "control.insertion_force_n",
            ct.insertion_force_n,
            0.0,
            500.0,
        )?;
        open_closed("control.insertion_depth_m", ct.insertion_depth_m, 0.0, 0.5)?;
        if !(ct.insertion_depth_m <= self.parts.hole_depth_m) {
            return invalid(
                "control.insertion_depth_m",
                "must not exceed parts.hole_depth_m",
            );
        }
        if !(1..=10_000).contains(&ct.watchdog_ticks) {
            return Err(ScenarioError::Range {
                key: "control.watchdog_ticks".into(),
                value: f64::from(ct.watchdog_ticks),
                range: "[1, 10000]".into(),
            });
        }
        let g = &ct.gains;
        for (key, v) in [
            ("control.gains.rcc_kp_n_per_m", g.rcc_kp_n_per_m),
            ("control.gains.rcc_kd_n_s_per_m", g.rcc_kd_n_s_per_m),
            ("control.gains.rcc_ki_n_per_m_s", g.rcc_ki_n_per_m_s),
            ("control.gains.impedance_xy_n_per_m", g.impedance_xy_n_per_m),
            ("control.gains.cpu_kp_n_m_per_rad", g.cpu_kp_n_m_per_rad),
            ("control.gains.cpu_kd_n_m_s_per_rad", g.cpu_kd_n_m_s_per_rad),
            (
                "control.gains.cpu_impedance_n_m_per_rad",
                g.cpu_impedance_n_m_per_rad,
            ),
        ] {
            if let Some(v) = v {
                closed(key, v, 0.0, 1e9)?;
            }
        }
        if let Some(v) = g.impedance_damping_ratio {
            closed("control.gains.impedance_damping_ratio", v, 0.0, 10.0)?;
        }

        let run = &self.run;
        if !(100..=100_000).contains(&run.period_us) {
            return Err(ScenarioError::Range {
                key: "run.period_us".into(),
                value: f64::from(run.period_us),
                range: "[100, 100000]".into(),
            });
        }
        if let Some(n) = run.max_ticks
            && !(1..=1_000_000_000).contains(&n)
        {
            return Err(ScenarioError::Range {
                key: "run.max_ticks".into(),
                value: n as f64,
                range: "[1, 1e9]".into(),
            });
        }
        if let Some(s) = run.duration_s {
            open_closed("run.duration_s", s, 0.0, 1e5)?;
        }
        if run.max_ticks.is_some() && run.duration_s.is_some() {
            return invalid(
                "run.duration_s",
                "give either run.max_ticks or run.duration_s, not both",
            );
        }

        let it = &self.integrator;
        if !(1..=1000).contains(&it.free_substeps) {
            return Err(ScenarioError::Range {
                key: "integrator.free_substeps".into(),
                value: f64::from(it.free_substeps),
                range: "[1, 1000]".into(),
            });
        }
        if it.contact_substeps > 10_000 {
            return Err(ScenarioError::Range {
                key: "integrator.contact_substeps".into(),
                value: f64::from(it.contact_substeps),
                range: "[0, 10000] (0 = automatic)".into(),
            });
        }
        open_closed("integrator.omega_dt", it.omega_dt, 0.0, 1.0)?;
        closed(
            "integrator.proximity_margin_m",
            it.proximity_margin_m,
            0.0,
            0.1,
        )?;
        Ok(())
    }
}

fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        // 1e10, 1e-6: the way the limits are written in the code
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn range_err(key: &str, value: f64, range: String) -> Result<(), ScenarioError> {
    Err(ScenarioError::Range {
        key: key.to_string(),
        value,
        range,
    })
}

/// value ∈ (lo, hi]
fn open_closed(key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
    if value > lo && value <= hi {
        Ok(())
    } else {
        range_err(key, value, format!("({}, {}]", fmt_num(lo), fmt_num(hi)))
    }
}

/// value ∈ [lo, hi]
fn closed(key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
    if value >= lo && value <= hi {
        Ok(())
    } else {
        range_err(key, value, format!("[{}, {}]", fmt_num(lo), fmt_num(hi)))
    }
}

fn vec_closed(key: &str, v: &[f64; 3], lim: f64) -> Result<(), ScenarioError> {
    for (k, x) in v.iter().enumerate() {
        closed(&format!("{key}[{k}]"), *x, -lim, lim)?;
    }
    Ok(())
}

fn stroke(key: &str, s: [f64; 2], lo: f64, hi: f64) -> Result<(), ScenarioError> {
    closed(&format!("{key}[0]"), s[0], lo, hi)?;
    closed(&format!("{key}[1]"), s[1], lo, hi)?;
    if !(s[0] < s[1]) {
        return invalid(key, "min must be below max");
    }
    Ok(())
}

fn chamfer(key: &str, c: &Chamfer, max_size: f64) -> Result<(), ScenarioError> {
    match c.kind {
        ChamferKind::None => Ok(()),
        ChamferKind::Linear => {
            open_closed(&format!("{key}.size_m"), c.size_m, 0.0, max_size)?;
            open_closed(&format!("{key}.angle_deg"), c.angle_deg, 5.0, 75.0)
        }
        ChamferKind::Rounded => open_closed(&format!("{key}.size_m"), c.size_m, 0.0, max_size),
    }
}

fn invalid(key: &str, reason: &str) -> Result<(), ScenarioError> {
    Err(ScenarioError::Invalid {
        key: key.to_string(),
        reason: reason.to_string(),
    })
}
