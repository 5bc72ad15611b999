//! Scenario files: everything the plant and the agents' configuration need for one run, in SI
//! units with the unit in each key's name (angles in degrees, the only user-facing non-SI unit).
//!
//! The plant's sections (`rcc`, `cpu`, `placement`, `parts`, `contact`, `friction`, `drive`,
//! `encoder`, `initial`, `integrator`) are the physics' own parameter types
//! ([`host_plant::params`]): their keys are those types' fields, read and written through serde's
//! remote definitions below (which the compiler checks against the types, field by field). The
//! cell's sections are `control` (what the agents are told) and `run` (period, length, seed).
//!
//! A scenario is parsed with serde (`deny_unknown_fields` on every table, so a misspelt key is an
//! error) and then validated section by section: every number is checked against a physically
//! sensible range (the agents' task parameters against the agents' own limits) and the error
//! names the key, e.g. `contact.stiffness_n_per_m = -1: must be in (1e5, 1e10]`. [`Scenario::reference`] is `scenarios/reference.toml`, the default cell of
//! `shared/spec/mechanics.md` §5.

// Range guards are written `!(x > lo && …)` on purpose: a NaN fails them and is rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use host_plant::params::check::{closed, integer, invalid, open_closed};
use host_plant::params::{
    Chamfer, ChamferKind, ContactParams, CpuParams, DriveParams, EncoderParams, FrictionParams,
    InitialState, IntegratorParams, ParamError, PartsParams, PlacementParams, RccParams,
    validate_period_us,
};
use protocol::ActivationKind;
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
    /// A value is out of its range or inconsistent with another one (the error names the key).
    #[error(transparent)]
    Value(#[from] ParamError),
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
    #[serde(with = "RccSection")]
    pub rcc: RccParams,
    /// 3-CPU
    #[serde(with = "CpuSection")]
    pub cpu: CpuParams,
    /// calibration errors
    #[serde(with = "PlacementSection")]
    pub placement: PlacementParams,
    /// peg and hole
    #[serde(with = "PartsSection")]
    pub parts: PartsParams,
    /// contact law
    #[serde(with = "ContactSection")]
    pub contact: ContactParams,
    /// friction
    #[serde(with = "FrictionSection")]
    pub friction: FrictionParams,
    /// drives
    #[serde(with = "DriveSection")]
    pub drive: DriveParams,
    /// encoders
    #[serde(with = "EncoderSection")]
    pub encoder: EncoderParams,
    /// initial state
    #[serde(with = "InitialSection")]
    pub initial: InitialState,
    /// agents' task
    pub control: ControlSection,
    /// run
    pub run: RunSection,
    /// integration
    #[serde(with = "IntegratorSection")]
    pub integrator: IntegratorParams,
}

/// Optional overrides of the agents' default gains (`control.gains`; absent = the agent's
/// default).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSection {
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

/// What the agents are told to do (`control`; sent to them in the `ScenarioParams` frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSection {
    /// mutual distance at which fine motion starts
    pub switch_distance_m: f64,
    /// width of smooth activation blends
    pub blend_width_m: f64,
    /// step | smoothstep | cosine
    #[serde(with = "ActivationName")]
    pub activation: ActivationKind,
    /// axial push during insertion
    pub insertion_force_n: f64,
    /// target insertion depth (below the mouth)
    pub insertion_depth_m: f64,
    /// silence of the plant or the peer longer than this is a fault, and the plant's drive
    /// watchdog cuts an agent's drives after its commands missed this long \[ms\] (each side
    /// converts it to ticks of `run.period_us`)
    pub watchdog_ms: u32,
    /// optional gain overrides
    #[serde(default)]
    pub gains: GainsSection,
}

/// Run length and seed (`run`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// control period (the plant's tick)
    pub period_us: u32,
    /// maximum number of ticks (either this or duration_s)
    pub max_ticks: Option<u64>,
    /// maximum duration (converted to ticks)
    pub duration_s: Option<f64>,
    /// seed for anything random in the harness (the plant itself is deterministic)
    pub seed: u64,
}

/// The bundled reference scenario.
const REFERENCE_TOML: &str = include_str!("../../scenarios/reference.toml");

impl Scenario {
    /// The reference cell (shared/spec/mechanics.md §5): `scenarios/reference.toml` — H7/g6 Ø20,
    /// hole chamfer 45° × 0.5 mm, 0.1 mm lateral and 0.2° tilt calibration error.
    pub fn reference() -> Scenario {
        // The bundled file is valid (tests/scenario.rs loads it and checks its plant).
        Scenario::from_toml_str(REFERENCE_TOML).expect("scenarios/reference.toml is valid")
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

    /// Checks every section, in file order; the error names the key. The plant's sections check
    /// themselves ([`host_plant::params`]), then that the peg starts above the hole part; the
    /// cell's sections below, `control` against the agents' own limits.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let within = |section: &'static str| move |e: ParamError| e.within(section);
        self.rcc.validate().map_err(within("rcc"))?;
        self.cpu.validate().map_err(within("cpu"))?;
        self.placement.validate().map_err(within("placement"))?;
        self.parts.validate().map_err(within("parts"))?;
        self.contact.validate().map_err(within("contact"))?;
        self.friction.validate().map_err(within("friction"))?;
        self.drive.validate().map_err(within("drive"))?;
        self.encoder.validate().map_err(within("encoder"))?;
        self.initial
            .validate(&self.rcc)
            .map_err(within("initial"))?;
        crate::scenario_bridge::plant_params(self).validate_start()?;
        self.control
            .validate(&self.parts)
            .map_err(within("control"))?;
        self.run.validate().map_err(within("run"))?;
        if u64::from(self.control.watchdog_ms) * 1000 < u64::from(self.run.period_us) {
            invalid(
                "control.watchdog_ms",
                "must be at least one tick (run.period_us)",
            )?;
        }
        self.integrator.validate().map_err(within("integrator"))?;
        Ok(())
    }
}

impl ControlSection {
    /// What the agents take (their `param_limits`, on the f32 values the `ScenarioParams` frame
    /// carries; a blend for a smooth activation), an insertion no deeper than the bore of
    /// `parts`, a watchdog that fits the frame's u8, non-negative gains.
    pub fn validate(&self, parts: &PartsParams) -> Result<(), ParamError> {
        use agent_limits::*;
        let (switch, blend) = (self.switch_distance_m, self.blend_width_m);
        agent_limit("switch_distance_m", switch, SWITCH_MAX_M, Zero::Refused)?;
        agent_limit("blend_width_m", blend, BLEND_MAX_M, Zero::Taken)?;
        if self.activation != ActivationKind::Step && !(blend as f32 > 0.0) {
            return invalid(
                "blend_width_m",
                "must be > 0 for a smooth activation (smoothstep, cosine); only step has none",
            );
        }
        agent_limit(
            "insertion_force_n",
            self.insertion_force_n,
            FORCE_MAX_N,
            Zero::Refused,
        )?;
        agent_limit(
            "insertion_depth_m",
            self.insertion_depth_m,
            DEPTH_MAX_M,
            Zero::Refused,
        )?;
        if !(self.insertion_depth_m <= parts.hole_depth_m) {
            return invalid("insertion_depth_m", "must not exceed parts.hole_depth_m");
        }
        integer(
            "watchdog_ms",
            u64::from(self.watchdog_ms),
            1,
            u64::from(u8::MAX),
            "[1, 255] (a u8 in the ScenarioParams frame)",
        )?;
        self.gains.validate().map_err(|e| e.within("gains"))
    }
}

/// The agents' own limits on the task parameters, checked here so that a scenario the agents
/// would refuse (`BadParameter`, after the run has started) is an error naming its key.
mod agent_limits {
    pub use agent_core::supervision::param_limits::*;
    use host_plant::params::ParamError;
    use host_plant::params::check::{closed, invalid, open_closed};

    /// Whether the agents take a zero.
    pub enum Zero {
        Taken,
        Refused,
    }

    /// `value` in [0, `max`] or (0, `max`], as the f32 the agents receive.
    pub fn agent_limit(key: &str, value: f64, max: f32, zero: Zero) -> Result<(), ParamError> {
        // The limit as the agents' source writes it (0.1, not 0.10000000149011612). A value at
        // most that rounds to an f32 at most the agents' limit (rounding is monotonic).
        let hi = max.to_string().parse().unwrap_or(f64::from(max));
        match zero {
            Zero::Taken => closed(key, value, 0.0, hi),
            Zero::Refused => {
                open_closed(key, value, 0.0, hi)?;
                if value as f32 > 0.0 {
                    Ok(())
                } else {
                    invalid(key, "is 0 as the f32 the agents receive")
                }
            }
        }
    }
}

impl GainsSection {
    /// Every given gain ≥ 0 (the damping ratio ≤ 10).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (key, v) in [
            ("rcc_kp_n_per_m", self.rcc_kp_n_per_m),
            ("rcc_kd_n_s_per_m", self.rcc_kd_n_s_per_m),
            ("rcc_ki_n_per_m_s", self.rcc_ki_n_per_m_s),
            ("impedance_xy_n_per_m", self.impedance_xy_n_per_m),
            ("cpu_kp_n_m_per_rad", self.cpu_kp_n_m_per_rad),
            ("cpu_kd_n_m_s_per_rad", self.cpu_kd_n_m_s_per_rad),
            ("cpu_impedance_n_m_per_rad", self.cpu_impedance_n_m_per_rad),
        ] {
            if let Some(v) = v {
                closed(key, v, 0.0, 1e9)?;
            }
        }
        if let Some(v) = self.impedance_damping_ratio {
            closed("impedance_damping_ratio", v, 0.0, 10.0)?;
        }
        Ok(())
    }
}

impl RunSection {
    /// The plant's period range, a tick budget of 1 … 10⁹ ticks or up to 10⁵ s, not both.
    pub fn validate(&self) -> Result<(), ParamError> {
        validate_period_us(self.period_us)?;
        if let Some(n) = self.max_ticks {
            integer("max_ticks", n, 1, 1_000_000_000, "[1, 1e9]")?;
        }
        if let Some(s) = self.duration_s {
            open_closed("duration_s", s, 0.0, 1e5)?;
        }
        if self.max_ticks.is_some() && self.duration_s.is_some() {
            return invalid(
                "duration_s",
                "give either run.max_ticks or run.duration_s, not both",
            );
        }
        Ok(())
    }
}

// The plant's sections in the file: serde remote definitions of the physics' parameter types
// (same fields; serde's derive checks each against the type). The keys' meaning is documented on
// the types' fields.

#[derive(Serialize, Deserialize)]
#[serde(remote = "RccParams", deny_unknown_fields)]
struct RccSection {
    a_m: f64,
    b_m: f64,
    theta0_deg: f64,
    base_height_m: f64,
    stroke_m: [f64; 2],
    platform_mass_kg: f64,
    limb_tube_mass_kg: f64,
    limb_tube_com_m: f64,
    limb_tube_inertia_kg_m2: f64,
    limb_rod_mass_kg: f64,
    limb_rod_com_from_end_m: f64,
    limb_rod_inertia_kg_m2: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "CpuParams", deny_unknown_fields)]
struct CpuSection {
    c_m: f64,
    d_m: f64,
    stroke_m: [f64; 2],
    platform_mass_kg: f64,
    platform_com_m: [f64; 3],
    platform_inertia_kg_m2: [f64; 3],
    leg_mass_kg: f64,
    leg_inertia_kg_m2: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "PlacementParams", deny_unknown_fields)]
struct PlacementSection {
    rcc_base_offset_m: [f64; 3],
    rcc_base_tilt_deg: [f64; 3],
    cpu_base_offset_m: [f64; 3],
    cpu_base_tilt_deg: [f64; 3],
    peg_grasp_offset_m: [f64; 3],
    peg_grasp_tilt_deg: [f64; 3],
    hole_grasp_offset_m: [f64; 3],
    hole_grasp_tilt_deg: [f64; 3],
    payload_mass_error_frac: f64,
    drive_friction_error_frac: f64,
}

/// `kind = "none" | "linear" | "rounded"`.
#[derive(Serialize, Deserialize)]
#[serde(remote = "ChamferKind", rename_all = "lowercase")]
enum ChamferKindName {
    None,
    Linear,
    Rounded,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Chamfer", deny_unknown_fields)]
struct ChamferSection {
    #[serde(with = "ChamferKindName")]
    kind: ChamferKind,
    size_m: f64,
    angle_deg: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "PartsParams", deny_unknown_fields)]
struct PartsSection {
    peg_diameter_m: f64,
    hole_diameter_m: f64,
    peg_length_m: f64,
    hole_depth_m: f64,
    hole_mouth_offset_m: f64,
    #[serde(with = "ChamferSection")]
    peg_chamfer: Chamfer,
    #[serde(with = "ChamferSection")]
    hole_chamfer: Chamfer,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "ContactParams", deny_unknown_fields)]
struct ContactSection {
    stiffness_n_per_m: f64,
    damping_ratio: f64,
    damping_ramp_m: f64,
    tangential_stiffness_n_per_m: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "FrictionParams", deny_unknown_fields)]
struct FrictionSection {
    mu: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "DriveParams", deny_unknown_fields)]
struct DriveSection {
    lead_m: f64,
    efficiency: f64,
    torque_constant_n_m_per_a: f64,
    peak_torque_n_m: f64,
    max_speed_rpm: f64,
    rotor_inertia_kg_m2: f64,
    screw_inertia_kg_m2: f64,
    current_loop_time_constant_s: f64,
    coulomb_torque_n_m: f64,
    viscous_n_m_s_per_rad: f64,
    friction_stiffness_n_per_m: f64,
    end_stop_stiffness_n_per_m: f64,
    end_stop_damping_ratio: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "EncoderParams", deny_unknown_fields)]
struct EncoderSection {
    counts_per_rev: u32,
    rcc_zero_m: f64,
    cpu_zero_m: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "InitialState", deny_unknown_fields)]
struct InitialSection {
    rcc_platform_m: [f64; 3],
    cpu_euler_deg: [f64; 3],
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "IntegratorParams", deny_unknown_fields)]
struct IntegratorSection {
    free_substeps: u32,
    contact_substeps: u32,
    omega_dt: f64,
    proximity_margin_m: f64,
}

/// `activation = "step" | "smoothstep" | "cosine"`: the bus's [`ActivationKind`].
#[derive(Serialize, Deserialize)]
#[serde(remote = "ActivationKind", rename_all = "lowercase")]
enum ActivationName {
    Step,
    Smoothstep,
    Cosine,
}
