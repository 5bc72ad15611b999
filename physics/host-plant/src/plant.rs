//! The plant: both machines, the six drives and the contact, advanced in whole control ticks.
//!
//! Integration: velocity Verlet (kick–drift–kick) with one force evaluation per sub-step (the
//! accelerations of the end of a sub-step start the next); the orientation by the exact
//! exponential R ← exp([ω dt]) R. Second order: the energy error of free motion is O(dt²)
//! (tests/energy.rs). Fixed sub-steps per tick, chosen per tick from the contact proximity (a
//! deterministic function of the state): `free_substeps` while the peg's lowest point is above the
//! hole's top face by more than the margin (+ two ticks of travel), else the contact step.
//!
//! Contact step size. The contact stiffness k acts on the reduced mass of the two machines at the
//! contact. On the 3-RCC side the reflected drive inertia, (J_r + J_s)(2π/lead)² ≈ 57 kg per
//! actuator, dominates: M(p) ≈ m_p I + m_d J_tᵀJ_t, lightest eigenvalue ≈ 37 kg (lateral) at
//! the reference cell's initial pose, ≈ 120 kg axially. The wrist's effective mass at a point r
//! from P is λ_min(M_cpu)/r² (≥ 500 kg at the far end of the bore). The plant computes both at
//! start-up (`contact_mass`: m_red ≈ 32 kg for the reference cell), and with two contacts in
//! parallel ω_c = √(2k/m_red) ≈ 2.5e3 rad/s (≈ 0.4 kHz — not the 1.6 kHz of a lone 1 kg peg).
//! The contact sub-step (`contact_substeps`) is sized for ω_c·dt ≤ `integrator.omega_dt` =
//! 0.14: 18 sub-steps of 56 µs per 1 ms tick (explicit stability needs ω_c·dt < 2; Verlet's
//! frequency error is ≈ (ω_c·dt)²/24, 0.08 % here). The energy test drops the peg on the
//! chamfer with everything dissipative on and no input: at ω_c·dt = 0.07 … 0.3 the largest
//! per-tick energy rise is ≈ 1e-14 J (rounding; the ridge seeds of [`contact::detect`] find an
//! edge crossing's deepest point before it builds up penetration), so 0.14 is chosen for
//! accuracy, not stability. The same step is used within the margin of a stroke end stop. Free
//! flight: 5 sub-steps of 200 µs.
//!
//! Nothing in [`Plant::step`] allocates: all per-step data are fixed-size arrays.
use crate::contact::{
    self, ContactForces, ContactGeometry, ContactLaw, ContactSet, ContactState, FrictionState,
    MAX_CONTACTS, Profile,
};
use crate::cpu_dynamics::CpuModel;
use crate::digest::Digest;
use crate::drive::{CurrentStep, DriveAxis, DriveState, Encoder, end_stop, end_stop_energy};
use crate::energy::Energy;
use crate::params::{ContactParams, IntegratorParams, ParamError, PartsParams, PlantParams};
use crate::rcc_dynamics::{RccLeg, RccModel};
use crate::skeleton::{MachineGeometry, Skeleton};
use crate::world::{GRAVITY_W, World};
use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};

/// The plant could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// a parameter is out of range
    #[error(transparent)]
    Params(#[from] ParamError),
    /// the initial pose is outside the machines' strokes
    #[error("initial pose: {0}")]
    InitialPose(String),
}

/// What the plant's sensors show in one tick: the encoders and the drives' fault outputs (the
/// cell puts them on the bus as each agent's `SensorReadings` frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlantSensors {
    /// 3-RCC limb encoders
    pub rcc_counts: [i32; 3],
    /// 3-CPU slide encoders
    pub cpu_counts: [i32; 3],
    /// a 3-RCC drive reports a fault
    pub rcc_drive_fault: bool,
    /// a 3-CPU drive reports a fault
    pub cpu_drive_fault: bool,
}

/// Commands to the six drives for one tick: duty ∈ [−1, 1] of the peak current, and enables (the
/// cell takes them from each agent's `ActuatorCommand` frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveCommands {
    /// 3-RCC duties
    pub rcc: [f64; 3],
    /// 3-RCC drives enabled
    pub rcc_enable: bool,
    /// 3-CPU duties
    pub cpu: [f64; 3],
    /// 3-CPU drives enabled
    pub cpu_enable: bool,
}

/// Everything observable about the plant after a tick (world frame W unless noted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// simulated time
    pub time_us: u64,
    /// tick count
    pub tick: u32,
    /// peg tip-face centre
    pub peg_tip: [f64; 3],
    /// peg axis (from the tip into the peg, i.e. up when inserted)
    pub peg_axis: [f64; 3],
    /// hole mouth centre
    pub hole_mouth: [f64; 3],
    /// hole axis (out of the hole)
    pub hole_axis: [f64; 3],
    /// peg tip in the task frame (origin at the mouth, z along the hole axis); z < 0 inserted
    pub tip_in_task: [f64; 3],
    /// angle between the peg axis and the hole axis
    pub tilt_rad: f64,
    /// insertion depth of the tip below the mouth (≥ 0)
    pub insertion_depth_m: f64,
    /// contact state (paper Fig. 6)
    pub contact_state: ContactState,
    /// the peg rests on the hole's top face (no chamfer, lateral error > clearance)
    pub on_top_face: bool,
    /// number of contacts
    pub contacts: u32,
    /// deepest penetration
    pub penetration_m: f64,
    /// contact wrench on the peg, task frame: force, then moment about the peg tip centre
    pub contact_wrench_task: [f64; 6],
    /// motor thrust of each actuator (3-RCC then 3-CPU), N
    pub actuator_forces: [f64; 6],
    /// motor currents, A
    pub motor_currents: [f64; 6],
    /// 3-RCC platform centre in its true base frame
    pub rcc_platform: [f64; 3],
    /// 3-RCC limb lengths
    pub rcc_lengths: [f64; 3],
    /// 3-CPU slide positions
    pub cpu_slides: [f64; 3],
    /// 3-CPU orientation (row-major) in its true fixed frame
    pub cpu_rotation: [[f64; 3]; 3],
    /// 3-CPU Euler angles X-Y-Z (α, β, γ) in its true fixed frame
    pub cpu_euler_rad: [f64; 3],
    /// energy bookkeeping
    pub energy: Energy,
    /// sub-steps used in the last tick
    pub substeps: u32,
    /// largest net contact force on the peg over the last tick's sub-steps, N
    pub peak_contact_force_n: f64,
    /// largest normal force of a single contact over the last tick's sub-steps, N
    pub peak_normal_force_n: f64,
}

/// One contact after the last tick, in the hole frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// contact point (midway in the overlap)
    pub point: Vector3<f64>,
    /// unit normal: direction of the normal force on the peg
    pub normal: Vector3<f64>,
    /// force on the peg (normal and friction)
    pub force: Vector3<f64>,
    /// the surface of the part whose edge does not probe (what the probe touches)
    pub surface: contact::Surface,
}

/// The plant simulator.
#[derive(Debug, Clone)]
pub struct Plant {
    period_us: u32,
    world: World,
    rcc: RccModel,
    cpu: CpuModel,
    rcc_drive: DriveAxis,
    cpu_drive: DriveAxis,
    rcc_enc: Encoder,
    cpu_enc: Encoder,
    geom: ContactGeometry,
    law: ContactLaw,
    g_rcc: Vector3<f64>,
    g_cpu: Vector3<f64>,
    free_substeps: u32,
    contact_substeps: u32,
    margin: f64,
    peg_radius: f64,
    contact_enabled: bool,
    // state
    p: Vector3<f64>,
    v: Vector3<f64>,
    q: UnitQuaternion<f64>,
    w: Vector3<f64>,
    acc: Vector3<f64>,
    alpha: Vector3<f64>,
    drives: [DriveState; 6],
    friction: FrictionState,
    tick: u32,
    digest: Digest,
    work_in: f64,
    // last sub-step results (for observe)
    set: ContactSet,
    forces: ContactForces,
    thrust: [f64; 6],
    substeps: u32,
    /// Largest net contact force and largest single normal force over the last tick's
    /// sub-steps [N]: an impact lasts a few sub-steps, so a per-tick sample misses its peak.
    peak_force: f64,
    peak_normal: f64,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Euler X-Y-Z angles of a rotation (R = Rx(α) Ry(β) Rz(γ)).
pub fn euler_xyz(r: &Matrix3<f64>) -> [f64; 3] {
    let b = libm::asin(r[(0, 2)].clamp(-1.0, 1.0));
    let a = libm::atan2(-r[(1, 2)], r[(2, 2)]);
    let g = libm::atan2(-r[(0, 1)], r[(0, 0)]);
    [a, b, g]
}

/// Rotation from Euler X-Y-Z angles.
pub fn rotation_xyz(e: &[f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), e[0])
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), e[1])
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), e[2])
}

/// Both machines' initial pose lies inside their strokes.
fn check_initial_pose(
    params: &PlantParams,
    legs: &[RccLeg; 3],
    cpu: &CpuModel,
    q: &UnitQuaternion<f64>,
) -> Result<(), PlantError> {
    let (rs, cs) = (params.rcc.stroke_m, params.cpu.stroke_m);
    for (i, l) in legs.iter().enumerate() {
        if !(l.d >= rs[0] && l.d <= rs[1]) {
            return Err(PlantError::InitialPose(format!(
                "3-RCC limb {} length {:.4} m outside rcc.stroke_m",
                i + 1,
                l.d
            )));
        }
    }
    for (i, l) in cpu.legs(q).iter().enumerate() {
        if !(l.a >= cs[0] && l.a <= cs[1]) {
            return Err(PlantError::InitialPose(format!(
                "3-CPU slide {} at {:.4} m outside cpu.stroke_m",
                i + 1,
                l.a
            )));
        }
    }
    Ok(())
}

/// The mass the contact stiffness acts on (see the module docs): the reduced mass of the two
/// machines' lightest modes at the initial pose — the 3-RCC's lightest mass-matrix eigenvalue,
/// and the wrist's lightest inertia over the square of the farthest contact point from P (the
/// bore's bottom edge, `reach`).
fn contact_mass(
    rcc: &RccModel,
    cpu: &CpuModel,
    legs: &[RccLeg; 3],
    q: &UnitQuaternion<f64>,
    parts: &PartsParams,
) -> f64 {
    let m_rcc = rcc.mass_matrix(legs).symmetric_eigenvalues().min();
    let cl = cpu.legs(q);
    let i_min = cpu
        .mass_matrix(&cl, &cpu.body_inertia(q))
        .symmetric_eigenvalues()
        .min();
    let reach = parts.hole_mouth_offset_m.abs() + parts.hole_depth_m + parts.hole_diameter_m;
    let m_cpu = i_min / (reach * reach);
    m_rcc * m_cpu / (m_rcc + m_cpu)
}

/// Sub-steps per tick near contact: the integrator's explicit count, else enough for
/// ω_c·dt ≤ `omega_dt` with ω_c = √(2 k_max / m_red) (two contacts in parallel, the stiffer of
/// the normal and tangential springs); never fewer than in free flight.
fn contact_substeps(
    period_s: f64,
    contact: &ContactParams,
    m_red: f64,
    it: &IntegratorParams,
) -> u32 {
    let n = if it.contact_substeps > 0 {
        it.contact_substeps
    } else {
        let k = contact.stiffness_n_per_m;
        let omega = (2.0 * k.max(contact.tangential_stiffness_n_per_m) / m_red).sqrt();
        ((period_s * omega / it.omega_dt).ceil() as u32).clamp(1, 10_000)
    };
    n.max(it.free_substeps)
}

impl Plant {
    /// Build the plant at the parameters' initial state (at rest, drives disabled).
    pub fn new(params: &PlantParams) -> Result<Plant, PlantError> {
        params.validate()?;
        let world = World::new(params);
        let m_refl = DriveAxis::reflected_mass(&params.drive);
        let mass_scale = 1.0 + params.placement.payload_mass_error_frac;
        let fric_scale = 1.0 + params.placement.drive_friction_error_frac;
        let rcc = RccModel::new(&params.rcc, m_refl, mass_scale);
        let cpu = CpuModel::new(&params.cpu, m_refl, mass_scale);
        let rcc_drive = DriveAxis::new(&params.drive, params.rcc.stroke_m, rcc.m_d, fric_scale);
        let cpu_drive = DriveAxis::new(&params.drive, params.cpu.stroke_m, cpu.m_a, fric_scale);
        let enc = &params.encoder;
        let rcc_enc = Encoder::new(enc, params.drive.lead_m, enc.rcc_zero_m);
        let cpu_enc = Encoder::new(enc, params.drive.lead_m, enc.cpu_zero_m);
        let p = Vector3::from(params.initial.rcc_platform_m);
        let e = params.initial.cpu_euler_deg.map(f64::to_radians);
        let q = rotation_xyz(&e);
        let legs = rcc.legs(&p);
        check_initial_pose(params, &legs, &cpu, &q)?;
        let m_red = contact_mass(&rcc, &cpu, &legs, &q, &params.parts);
        let c = &params.contact;
        let law = ContactLaw::new(
            c.stiffness_n_per_m,
            c.damping_ratio,
            c.damping_ramp_m,
            c.tangential_stiffness_n_per_m,
            params.friction.mu,
            m_red,
        );
        let period = f64::from(params.period_us) * 1e-6;
        let contact_substeps = contact_substeps(period, c, m_red, &params.integrator);
        let geom = ContactGeometry::new(Profile::peg(&params.parts), Profile::hole(&params.parts));
        let mut plant = Plant {
            period_us: params.period_us,
            g_rcc: world.rcc_base.rotation.inverse() * GRAVITY_W,
            g_cpu: world.cpu_base.rotation.inverse() * GRAVITY_W,
            world,
            rcc,
            cpu,
            rcc_drive,
            cpu_drive,
            rcc_enc,
            cpu_enc,
            geom,
            law,
            free_substeps: params.integrator.free_substeps,
            contact_substeps,
            margin: params.integrator.proximity_margin_m,
            peg_radius: 0.5 * params.parts.peg_diameter_m,
            contact_enabled: true,
            p,
            v: Vector3::zeros(),
            q,
            w: Vector3::zeros(),
            acc: Vector3::zeros(),
            alpha: Vector3::zeros(),
            drives: [DriveState::default(); 6],
            friction: FrictionState::default(),
            tick: 0,
            digest: Digest::default(),
            work_in: 0.0,
            set: ContactSet::default(),
            forces: ContactForces::default(),
            thrust: [0.0; 6],
            substeps: 0,
            peak_force: 0.0,
            peak_normal: 0.0,
        };
        plant.prime_accelerations();
        plant.update_contact_observation();
        Ok(plant)
    }

    /// Control period (µs).
    pub fn period_us(&self) -> u32 {
        self.period_us
    }
    /// Ticks done.
    pub fn tick(&self) -> u32 {
        self.tick
    }
    /// Simulated time (µs).
    pub fn time_us(&self) -> u64 {
        u64::from(self.tick) * u64::from(self.period_us)
    }
    /// Running digest of the state bits (determinism).
    pub fn digest(&self) -> u64 {
        self.digest.0
    }
    /// Sub-steps per tick (free, contact).
    pub fn substeps_per_tick(&self) -> (u32, u32) {
        (self.free_substeps, self.contact_substeps)
    }
    /// The contact law in use (damping derived from the contact mode mass).
    pub fn contact_law(&self) -> &ContactLaw {
        &self.law
    }
    /// The contact geometry.
    pub fn contact_geometry(&self) -> &ContactGeometry {
        &self.geom
    }
    /// The true placement of the cell.
    pub fn world(&self) -> &World {
        &self.world
    }
    /// The 3-RCC drives on their axes.
    pub fn rcc_drive(&self) -> &DriveAxis {
        &self.rcc_drive
    }
    /// The 3-RCC dynamic model.
    pub fn rcc_model(&self) -> &RccModel {
        &self.rcc
    }
    /// The 3-CPU dynamic model.
    pub fn cpu_model(&self) -> &CpuModel {
        &self.cpu
    }

    /// What drawing the cell needs (placement, models, the parts' profiles).
    pub fn machine_geometry(&self) -> MachineGeometry {
        MachineGeometry {
            world: self.world.clone(),
            rcc: self.rcc.clone(),
            cpu: self.cpu.clone(),
            parts: self.geom.clone(),
        }
    }

    /// Both machines' frames and joint points in W now.
    pub fn skeleton(&self) -> Skeleton {
        Skeleton::new(&self.world, &self.rcc, &self.cpu, &self.p, &self.q)
    }

    /// The contacts of the last tick, with the force on the peg at each (what
    /// [`Observation::contact_wrench_task`] sums).
    pub fn contacts(&self) -> impl Iterator<Item = ContactPoint> + '_ {
        self.set
            .as_slice()
            .iter()
            .zip(self.forces.per_contact.iter())
            .map(|(c, f)| ContactPoint {
                point: c.point,
                normal: c.normal,
                force: *f,
                surface: c.surface,
            })
    }

    /// Validation hook: switch the contact off (free-motion tests).
    pub fn set_contact_enabled(&mut self, on: bool) {
        self.contact_enabled = on;
    }

    /// Validation hook: set the machines' state (platform p, ṗ in the 3-RCC base frame;
    /// orientation and ω in the 3-CPU fixed frame).
    pub fn set_state(
        &mut self,
        p: Vector3<f64>,
        v: Vector3<f64>,
        q: UnitQuaternion<f64>,
        w: Vector3<f64>,
    ) {
        self.p = p;
        self.v = v;
        self.q = q;
        self.w = w;
        self.prime_accelerations();
        self.update_contact_observation();
    }

    /// Machines' state (p, ṗ, R, ω).
    pub fn state(
        &self,
    ) -> (
        Vector3<f64>,
        Vector3<f64>,
        UnitQuaternion<f64>,
        Vector3<f64>,
    ) {
        (self.p, self.v, self.q, self.w)
    }

    /// Encoder readings and drive faults.
    pub fn sensors(&self) -> PlantSensors {
        let rl = self.rcc.legs(&self.p);
        let cl = self.cpu.legs(&self.q);
        PlantSensors {
            rcc_counts: core::array::from_fn(|i| self.rcc_enc.counts(rl[i].d)),
            cpu_counts: core::array::from_fn(|i| self.cpu_enc.counts(cl[i].a)),
            rcc_drive_fault: self.drives[..3].iter().any(|d| d.fault),
            cpu_drive_fault: self.drives[3..].iter().any(|d| d.fault),
        }
    }

    /// Poses of the peg and hole frames in W.
    pub fn part_poses(&self) -> (Isometry3<f64>, Isometry3<f64>) {
        (self.world.peg_pose(&self.p), self.world.hole_pose(&self.q))
    }

    /// A stroke end stop is within the margin (+ two ticks of travel): use the fine step.
    fn near_stop(&self) -> bool {
        let travel = 2.0 * f64::from(self.period_us) * 1e-6;
        let rl = self.rcc.legs(&self.p);
        let cl = self.cpu.legs(&self.q);
        let near = |d: &DriveAxis, q: f64, v: f64| {
            let m = self.margin + travel * v.abs();
            q < d.stroke[0] + m || q > d.stroke[1] - m
        };
        (0..3).any(|i| {
            near(&self.rcc_drive, rl[i].d, rl[i].u.dot(&self.v))
                || near(&self.cpu_drive, cl[i].a, cl[i].j.dot(&self.w))
        })
    }

    fn near_contact(&self) -> bool {
        let (peg, hole) = self.part_poses();
        let pih = hole.inverse() * peg;
        let c = pih.translation.vector;
        let a = pih.rotation * Vector3::z();
        let low = c.z - self.peg_radius * (1.0 - a.z * a.z).max(0.0).sqrt();
        let speed = self.v.norm() + self.w.norm() * 0.1;
        let travel = 2.0 * speed * f64::from(self.period_us) * 1e-6;
        low < self.margin + travel
    }

    /// Advance exactly one control tick with the given commands.
    pub fn step(&mut self, cmd: &DriveCommands) {
        for i in 0..3 {
            self.drives[i].command(&self.rcc_drive, cmd.rcc[i], cmd.rcc_enable);
            self.drives[3 + i].command(&self.cpu_drive, cmd.cpu[i], cmd.cpu_enable);
        }
        let contact = self.contact_enabled && self.near_contact();
        let n = if contact || self.near_stop() {
            self.contact_substeps
        } else {
            self.free_substeps
        };
        let dt = f64::from(self.period_us) * 1e-6 / f64::from(n);
        let cs_r = CurrentStep::new(self.rcc_drive.tau, dt);
        let cs_c = CurrentStep::new(self.cpu_drive.tau, dt);
        if !contact {
            self.set.len = 0;
            self.forces = ContactForces::default();
            self.friction = FrictionState::default();
        }
        self.peak_force = 0.0;
        self.peak_normal = 0.0;
        for _ in 0..n {
            self.substep(dt, &cs_r, &cs_c, contact);
        }
        self.substeps = n;
        self.tick = self.tick.wrapping_add(1);
        let d = &mut self.digest;
        for x in self.p.iter().chain(self.v.iter()).chain(self.w.iter()) {
            d.add_f64(*x);
        }
        for x in self.q.coords.iter() {
            d.add_f64(*x);
        }
        for dr in &self.drives {
            d.add_f64(dr.current);
            d.add_f64(dr.xi);
        }
        d.add_u64(u64::from(self.tick));
    }

    fn substep(&mut self, dt: f64, cs_r: &CurrentStep, cs_c: &CurrentStep, contact: bool) {
        // velocity Verlet (kick–drift–kick), forces evaluated once per sub-step at the new
        // positions with the half-step velocities
        self.v += self.acc * (0.5 * dt);
        self.w += self.alpha * (0.5 * dt);
        self.p += self.v * dt;
        self.q = UnitQuaternion::from_scaled_axis(self.w * dt) * self.q;
        self.q.renormalize_fast();
        let rl = self.rcc.legs(&self.p);
        let rot = self.q.to_rotation_matrix();
        let cl = self.cpu.legs_at(&rot);
        let mut rhs = self.rcc.passive_forces(&rl, &self.v, &self.g_rcc);
        let i_p = self.cpu.body_inertia_at(&rot);
        let mut rhs_c = self
            .cpu
            .passive_torques(&self.q, &cl, &i_p, &self.w, &self.g_cpu);
        let mut power = 0.0;
        for i in 0..3 {
            let vi = rl[i].u.dot(&self.v);
            let f = self.drives[i].force(&self.rcc_drive, cs_r, rl[i].d, vi, dt);
            rhs += rl[i].u * f;
            let th = self.drives[i].current * self.rcc_drive.thrust_per_amp;
            self.thrust[i] = th;
            power += th * vi;
            let vc = cl[i].j.dot(&self.w);
            let f = self.drives[3 + i].force(&self.cpu_drive, cs_c, cl[i].a, vc, dt);
            rhs_c += cl[i].j * f;
            let th = self.drives[3 + i].current * self.cpu_drive.thrust_per_amp;
            self.thrust[3 + i] = th;
            power += th * vc;
        }
        self.work_in += power * dt;
        if contact {
            let (f_b, tau_c) = self.contact_step(dt);
            self.peak_force = self.peak_force.max(self.forces.total.norm());
            let n = self.set.len.min(MAX_CONTACTS);
            for f in &self.forces.normal[..n] {
                self.peak_normal = self.peak_normal.max(*f);
            }
            rhs += f_b;
            rhs_c += tau_c;
        }
        let m = self.rcc.mass_matrix(&rl);
        let acc = m
            .cholesky()
            .map(|c| c.solve(&rhs))
            .unwrap_or_else(Vector3::zeros);
        let mc = self.cpu.mass_matrix(&cl, &i_p);
        let alpha = mc
            .cholesky()
            .map(|c| c.solve(&rhs_c))
            .unwrap_or_else(Vector3::zeros);
        // second half kick; the accelerations are reused for the next sub-step's first half kick
        self.v += acc * (0.5 * dt);
        self.w += alpha * (0.5 * dt);
        self.acc = acc;
        self.alpha = alpha;
    }

    /// Accelerations of the current state from gravity, the velocity-product terms and the end
    /// stops (no drive or contact state is advanced), for the first half kick of the integrator.
    fn prime_accelerations(&mut self) {
        let rl = self.rcc.legs(&self.p);
        let cl = self.cpu.legs(&self.q);
        let mut rhs = self.rcc.passive_forces(&rl, &self.v, &self.g_rcc);
        let i_p = self.cpu.body_inertia(&self.q);
        let mut rhs_c = self
            .cpu
            .passive_torques(&self.q, &cl, &i_p, &self.w, &self.g_cpu);
        for i in 0..3 {
            rhs += rl[i].u * end_stop(&self.rcc_drive, rl[i].d, rl[i].u.dot(&self.v));
            rhs_c += cl[i].j * end_stop(&self.cpu_drive, cl[i].a, cl[i].j.dot(&self.w));
        }
        let m = self.rcc.mass_matrix(&rl);
        self.acc = m
            .cholesky()
            .map(|c| c.solve(&rhs))
            .unwrap_or_else(Vector3::zeros);
        let mc = self.cpu.mass_matrix(&cl, &i_p);
        self.alpha = mc
            .cholesky()
            .map(|c| c.solve(&rhs_c))
            .unwrap_or_else(Vector3::zeros);
    }

    /// Contact forces for the current state: (force on the platform, base frame; torque on the
    /// wrist about P, fixed frame).
    fn contact_step(&mut self, dt: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (peg, hole) = self.part_poses();
        let pih = hole.inverse() * peg;
        self.geom.detect(&pih, &mut self.set);
        if self.set.len == 0 {
            self.forces = ContactForces::default();
            self.friction = FrictionState::default();
            return (Vector3::zeros(), Vector3::zeros());
        }
        // everything in the hole frame: the relative velocity at x is v_peg − ω × (x − P) with
        // P (the wrist's centre) at −o in hole coordinates; one rotation back per part at the end
        let r_h = hole.rotation;
        let v_h = r_h.inverse() * (self.world.rcc_base.rotation * self.v);
        let w_h = r_h.inverse() * (self.world.cpu_base.rotation * self.w);
        let o = r_h.inverse() * (hole.translation.vector - self.world.cpu_base.translation.vector);
        let rel = |x: &Vector3<f64>| v_h - w_h.cross(&(x + o));
        self.forces = self.law.forces(&self.set, rel, &mut self.friction, dt);
        let mut tau_h = Vector3::zeros();
        for (c, f) in self
            .set
            .as_slice()
            .iter()
            .zip(self.forces.per_contact.iter())
        {
            tau_h -= (c.point + o).cross(f);
        }
        let f_w = r_h * self.forces.total;
        let tau_w = r_h * tau_h;
        (
            self.world.rcc_base.rotation.inverse() * f_w,
            self.world.cpu_base.rotation.inverse() * tau_w,
        )
    }

    fn update_contact_observation(&mut self) {
        if !self.contact_enabled {
            self.set.len = 0;
            return;
        }
        let (peg, hole) = self.part_poses();
        self.geom.detect(&(hole.inverse() * peg), &mut self.set);
    }

    /// Energy bookkeeping.
    pub fn energy(&self) -> Energy {
        let rl = self.rcc.legs(&self.p);
        let cl = self.cpu.legs(&self.q);
        let i_p = self.cpu.body_inertia(&self.q);
        let kinetic =
            self.rcc.kinetic_energy(&rl, &self.v) + self.cpu.kinetic_energy(&cl, &i_p, &self.w);
        let gravity = self.rcc.potential_energy(&self.p, &rl, &self.g_rcc)
            + self.cpu.potential_energy(&self.q, &cl, &self.g_cpu);
        let mut springs = 0.0;
        for i in 0..3 {
            springs += self.drives[i].spring_energy(&self.rcc_drive)
                + end_stop_energy(&self.rcc_drive, rl[i].d);
            springs += self.drives[3 + i].spring_energy(&self.cpu_drive)
                + end_stop_energy(&self.cpu_drive, cl[i].a);
        }
        let contact = if self.set.len > 0 {
            self.forces.energy
        } else {
            0.0
        };
        Energy {
            kinetic,
            gravity,
            contact,
            drive_springs: springs,
            total: kinetic + gravity + contact + springs,
            work_in: self.work_in,
        }
    }

    /// The observable state after the last tick.
    pub fn observe(&self) -> Observation {
        let (peg, hole) = self.part_poses();
        let tip = peg.translation.vector;
        let pa = peg.rotation * Vector3::z();
        let mouth = hole.translation.vector;
        let ha = hole.rotation * Vector3::z();
        let tip_task = hole.inverse() * Point3::from(tip);
        let tilt = libm::acos(pa.dot(&ha).clamp(-1.0, 1.0));
        // wrench on the peg in the task frame, moment about the tip centre
        let tip_h = tip_task.coords;
        let mut f = Vector3::zeros();
        let mut m = Vector3::zeros();
        for (c, fc) in self
            .set
            .as_slice()
            .iter()
            .zip(self.forces.per_contact.iter())
        {
            f += fc;
            m += (c.point - tip_h).cross(fc);
        }
        let rl = self.rcc.legs(&self.p);
        let cl = self.cpu.legs(&self.q);
        let rot = self.q.to_rotation_matrix();
        let rm = rot.matrix();
        let n = self.set.len.min(MAX_CONTACTS);
        Observation {
            time_us: self.time_us(),
            tick: self.tick,
            peg_tip: arr(&tip),
            peg_axis: arr(&pa),
            hole_mouth: arr(&mouth),
            hole_axis: arr(&ha),
            tip_in_task: arr(&tip_task.coords),
            tilt_rad: tilt,
            insertion_depth_m: (-tip_task.z).max(0.0),
            contact_state: contact::classify(&self.set),
            on_top_face: contact::on_top_face(&self.set),
            contacts: n as u32,
            penetration_m: self.set.max_depth(),
            contact_wrench_task: [f.x, f.y, f.z, m.x, m.y, m.z],
            actuator_forces: self.thrust,
            motor_currents: self.drives.map(|d| d.current),
            rcc_platform: arr(&self.p),
            rcc_lengths: rl.map(|l| l.d),
            cpu_slides: cl.map(|l| l.a),
            cpu_rotation: [
                [rm[(0, 0)], rm[(0, 1)], rm[(0, 2)]],
                [rm[(1, 0)], rm[(1, 1)], rm[(1, 2)]],
                [rm[(2, 0)], rm[(2, 1)], rm[(2, 2)]],
            ],
            cpu_euler_rad: euler_xyz(rm),
            energy: self.energy(),
            substeps: self.substeps,
            peak_contact_force_n: self.peak_force,
            peak_normal_force_n: self.peak_normal,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference cell's models at its initial pose, and its parameters.
    fn reference() -> (
        RccModel,
        CpuModel,
        [RccLeg; 3],
        UnitQuaternion<f64>,
        PlantParams,
    ) {
        let p = PlantParams::reference();
        let m_refl = DriveAxis::reflected_mass(&p.drive);
        let scale = 1.0 + p.placement.payload_mass_error_frac;
        let rcc = RccModel::new(&p.rcc, m_refl, scale);
        let cpu = CpuModel::new(&p.cpu, m_refl, scale);
        let legs = rcc.legs(&Vector3::from(p.initial.rcc_platform_m));
        let q = rotation_xyz(&p.initial.cpu_euler_deg.map(f64::to_radians));
        (rcc, cpu, legs, q, p)
    }

    #[test]
    fn contact_mass_is_below_both_machines_lightest_modes() {
        let (rcc, cpu, legs, q, p) = reference();
        let m = contact_mass(&rcc, &cpu, &legs, &q, &p.parts);
        let m_rcc = rcc.mass_matrix(&legs).symmetric_eigenvalues().min();
        assert!(m < m_rcc, "{m} vs the 3-RCC's {m_rcc}");
        // the module docs' figures for the reference cell
        assert!((36.0..38.0).contains(&m_rcc), "{m_rcc} kg");
        assert!((31.0..33.0).contains(&m), "{m} kg");
    }

    #[test]
    fn a_deeper_bore_makes_the_wrist_lighter_at_the_contact() {
        let (rcc, cpu, legs, q, mut p) = reference();
        let m = contact_mass(&rcc, &cpu, &legs, &q, &p.parts);
        p.parts.hole_depth_m *= 4.0;
        let deeper = contact_mass(&rcc, &cpu, &legs, &q, &p.parts);
        assert!(deeper < m, "{deeper} vs {m}");
    }

    #[test]
    fn automatic_contact_substeps_are_the_fewest_that_meet_omega_dt() {
        let p = PlantParams::reference();
        let (period, m_red) = (1e-3, 32.0);
        let n = contact_substeps(period, &p.contact, m_red, &p.integrator);
        let omega = (2.0 * p.contact.stiffness_n_per_m / m_red).sqrt();
        let target = p.integrator.omega_dt;
        assert!(omega * period / f64::from(n) <= target, "{n} sub-steps");
        assert!(
            omega * period / f64::from(n - 1) > target,
            "{n} is not the fewest"
        );
        assert_eq!(n, 18, "the module docs' figure");
    }

    #[test]
    fn explicit_contact_substeps_are_kept_but_never_below_free_flight() {
        let mut p = PlantParams::reference();
        p.integrator.contact_substeps = 40;
        assert_eq!(contact_substeps(1e-3, &p.contact, 32.0, &p.integrator), 40);
        p.integrator.contact_substeps = 2;
        assert_eq!(
            contact_substeps(1e-3, &p.contact, 32.0, &p.integrator),
            p.integrator.free_substeps
        );
    }
}
