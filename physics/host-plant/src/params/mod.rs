//! The plant's parameters: the true geometry, masses, drives, contact and integrator of one cell,
//! in SI units with the unit in each field's name (angles in degrees). Plain values: where they
//! come from (a scenario file, a test, a sweep) is the caller's business.
//!
//! [`PlantParams::validate`] checks every value against a physically sensible range; an error
//! names the field by its dotted path, e.g. `contact.stiffness_n_per_m = -1: must be in (1e5,
//! 1e10]`. [`crate::Plant::new`] validates before it builds anything.

pub mod check;
mod start;
mod validate;

pub use check::ParamError;
pub use validate::validate_period_us;

/// 3-RCC translational platform: geometry (nominal = true) and mass properties.
#[derive(Debug, Clone, PartialEq)]
pub struct RccParams {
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
#[derive(Debug, Clone, PartialEq)]
pub struct CpuParams {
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
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementParams {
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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChamferKind {
    /// sharp edge
    None,
    /// conical chamfer
    Linear,
    /// circular fillet (radius = size)
    Rounded,
}

/// A chamfer: kind, axial length, and (linear) angle between the chamfer face and the part axis.
#[derive(Debug, Clone, Copy, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
pub struct PartsParams {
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
#[derive(Debug, Clone, PartialEq)]
pub struct ContactParams {
    /// normal penalty stiffness per contact
    pub stiffness_n_per_m: f64,
    /// normal damping ratio on the lightest contact mode's mass
    pub damping_ratio: f64,
    /// depth over which the damping ramps in (Hunt–Crossley: no force jump at touchdown)
    pub damping_ramp_m: f64,
    /// stiffness of the tangential (stick) spring of the friction model
    pub tangential_stiffness_n_per_m: f64,
}

/// Peg–hole friction.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionParams {
    /// Coulomb coefficient peg–hole (static = kinetic)
    pub mu: f64,
}

/// One ball-screw actuator: servo drive, motor, screw (all six are equal).
#[derive(Debug, Clone, PartialEq)]
pub struct DriveParams {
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
#[derive(Debug, Clone, PartialEq)]
pub struct EncoderParams {
    /// counts per motor revolution
    pub counts_per_rev: u32,
    /// 3-RCC limb length at count 0
    pub rcc_zero_m: f64,
    /// 3-CPU slide position at count 0
    pub cpu_zero_m: f64,
}

/// Initial state (at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// 3-RCC platform centre in its (true) base frame
    pub rcc_platform_m: [f64; 3],
    /// 3-CPU orientation, Euler X-Y-Z (α, β, γ) relative to its (true) fixed frame
    pub cpu_euler_deg: [f64; 3],
}

/// Integration step choice.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratorParams {
    /// sub-steps per tick while the parts are far apart
    pub free_substeps: u32,
    /// sub-steps per tick near/in contact; 0 = derived from the contact mode frequency
    pub contact_substeps: u32,
    /// target ω·dt of the stiffest contact mode when derived automatically
    pub omega_dt: f64,
    /// gap below which the contact step is used (plus the distance travelled in two ticks)
    pub proximity_margin_m: f64,
}

/// Everything the plant is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantParams {
    /// control period: the plant's tick
    pub period_us: u32,
    /// 3-RCC
    pub rcc: RccParams,
    /// 3-CPU
    pub cpu: CpuParams,
    /// calibration errors
    pub placement: PlacementParams,
    /// peg and hole
    pub parts: PartsParams,
    /// contact law
    pub contact: ContactParams,
    /// friction
    pub friction: FrictionParams,
    /// drives
    pub drive: DriveParams,
    /// encoders
    pub encoder: EncoderParams,
    /// initial state
    pub initial: InitialState,
    /// integration
    pub integrator: IntegratorParams,
}

impl PlantParams {
    /// The reference cell (shared/spec/mechanics.md §5): H7/g6 Ø20, hole chamfer 45° × 0.5 mm,
    /// 0.1 mm lateral and 0.2° tilt calibration error; the plant of `scenarios/reference.toml`
    /// (the cell crate tests that they are equal).
    pub fn reference() -> PlantParams {
        PlantParams {
            period_us: 1000,
            rcc: RccParams {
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
            cpu: CpuParams {
                c_m: 0.15,
                d_m: 0.10,
                stroke_m: [0.09, 0.21],
                platform_mass_kg: 1.5,
                platform_com_m: [0.0, 0.0, -0.02],
                platform_inertia_kg_m2: [0.004, 0.004, 0.006],
                leg_mass_kg: 0.8,
                leg_inertia_kg_m2: 0.0027,
            },
            placement: PlacementParams {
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
            parts: PartsParams {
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
            contact: ContactParams {
                stiffness_n_per_m: 1.0e8,
                damping_ratio: 0.5,
                damping_ramp_m: 1.0e-6,
                tangential_stiffness_n_per_m: 5.0e7,
            },
            friction: FrictionParams { mu: 0.2 },
            drive: DriveParams {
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
            encoder: EncoderParams {
                counts_per_rev: 16384,
                rcc_zero_m: 0.25,
                cpu_zero_m: 0.15,
            },
            initial: InitialState {
                rcc_platform_m: [0.0, 0.0, 0.25],
                cpu_euler_deg: [0.0, 0.0, 0.0],
            },
            integrator: IntegratorParams {
                free_substeps: 5,
                contact_substeps: 0,
                omega_dt: 0.14,
                proximity_margin_m: 0.001,
            },
        }
    }
}
