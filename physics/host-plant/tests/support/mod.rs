//! Shared test fixtures: parts of the reference fit and a planar rigid-peg rig driven by the
//! plant's contact model (the RCC platform cannot rotate, Whitney's peg can).
#![allow(dead_code)]
use host_plant::contact::{ContactGeometry, ContactLaw, ContactSet, FrictionState, Profile};
use host_plant::params::{Chamfer, PartsParams, PlantParams};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The plant of `scenarios/paper-hardest.toml` (the cell crate's scenario tests check the file
/// gives exactly this): the reference cell without the hole chamfer, 5 µm lateral and 0.05° tilt
/// calibration error.
pub fn paper_hardest() -> PlantParams {
    let mut p = PlantParams::reference();
    p.placement.rcc_base_offset_m = [5.0e-6, 0.0, 0.0];
    p.placement.cpu_base_tilt_deg = [0.05, 0.0, 0.0];
    p.parts.hole_chamfer = Chamfer::NONE;
    p
}

/// The plant of `scenarios/hole-not-found.toml` (checked as [`paper_hardest`]): no hole chamfer
/// and a 4 mm lateral error, beyond the translator's search.
pub fn hole_not_found() -> PlantParams {
    let mut p = paper_hardest();
    p.placement.rcc_base_offset_m = [4.0e-3, 0.0, 0.0];
    p
}

/// Ø20 H7/g6 at mean tolerance, 30 mm deep, no chamfers.
pub fn sharp_parts() -> PartsParams {
    let mut p = PlantParams::reference().parts;
    p.peg_chamfer = Chamfer::NONE;
    p.hole_chamfer = Chamfer::NONE;
    p
}

pub fn geometry(p: &PartsParams) -> ContactGeometry {
    ContactGeometry::new(Profile::peg(p), Profile::hole(p))
}

/// Peg pose in the hole frame: tip-face centre `c`, axis tilted by `theta` about y
/// (axis = (−sin θ, 0, cos θ)).
pub fn peg_pose(c: Vector3<f64>, theta: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(c),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -theta),
    )
}

/// A planar rigid peg (x, z, tilt θ about y) with mass m and inertia i about its tip centre,
/// pushed by an applied wrench (F_x, F_z at the tip centre, moment M about y), in contact with
/// the fixed hole through the plant's contact geometry and law. Semi-implicit Euler.
pub struct Rig {
    pub geom: ContactGeometry,
    pub law: ContactLaw,
    pub fr: FrictionState,
    pub set: ContactSet,
    pub x: f64,
    pub z: f64,
    pub th: f64,
    pub vx: f64,
    pub vz: f64,
    pub w: f64,
    pub m: f64,
    pub i: f64,
    pub normal_sum: f64,
}

impl Rig {
    pub fn new(parts: &PartsParams, mu: f64, m: f64, i: f64) -> Rig {
        let params = PlantParams::reference();
        let k = params.contact.stiffness_n_per_m;
        let law = ContactLaw::new(
            k,
            0.7,
            params.contact.damping_ramp_m,
            params.contact.tangential_stiffness_n_per_m,
            mu,
            m,
        );
        Rig {
            geom: geometry(parts),
            law,
            fr: FrictionState::default(),
            set: ContactSet::default(),
            x: 0.0,
            z: 0.0,
            th: 0.0,
            vx: 0.0,
            vz: 0.0,
            w: 0.0,
            m,
            i,
            normal_sum: 0.0,
        }
    }

    pub fn pose(&self) -> Isometry3<f64> {
        peg_pose(Vector3::new(self.x, 0.0, self.z), self.th)
    }

    /// One step with the applied force (fx, fz) at the tip centre and moment my about +y.
    pub fn step(&mut self, fx: f64, fz: f64, my: f64, dt: f64) {
        let pose = self.pose();
        self.geom.detect(&pose, &mut self.set);
        let c = pose.translation.vector;
        let (vx, vz, w) = (self.vx, self.vz, self.w);
        // θ rotates about −y (axis (−sin θ, 0, cos θ)): ω = (0, −θ̇, 0)
        let omega = Vector3::new(0.0, -w, 0.0);
        let rel = |p: &Vector3<f64>| Vector3::new(vx, 0.0, vz) + omega.cross(&(p - c));
        let f = self.law.forces(&self.set, rel, &mut self.fr, dt);
        let mut fxt = fx;
        let mut fzt = fz;
        let mut mth = -my; // moment about +y drives −θ
        self.normal_sum = 0.0;
        for (k, ct) in self.set.as_slice().iter().enumerate() {
            let fc = f.per_contact[k];
            fxt += fc.x;
            fzt += fc.z;
            let r = ct.point - c;
            mth -= r.cross(&fc).y;
            self.normal_sum += f.normal[k];
        }
        self.vx += fxt / self.m * dt;
        self.vz += fzt / self.m * dt;
        self.w += mth / self.i * dt;
        self.x += self.vx * dt;
        self.z += self.vz * dt;
        self.th += self.w * dt;
    }
}

use host_plant::world::GRAVITY_W;
use host_plant::{DriveCommands, Plant};
use nalgebra::Matrix3;

/// A test-only insertion controller with perfect state knowledge (it reads the plant's state,
/// not the encoders): gravity compensation from the plant's model, an approach in position
/// control, then an RCC-like fine motion: lateral stiffness, a constant axial push with damping;
/// the wrist holds home with a compliant orientation impedance. Forces → duties through J⁻ᵀ.
#[derive(Debug, Clone)]
pub struct TestController {
    pub k_xy: f64,
    pub d_xy: f64,
    pub k_z: f64,
    pub d_z: f64,
    pub approach_speed: f64,
    pub fine_gap: f64,
    pub push_n: f64,
    pub d_push: f64,
    /// fine motion: descend at this speed, the push limited to `push_n` (0: pure push)
    pub v_fine: f64,
    pub k_rot: f64,
    pub d_rot: f64,
    pub pz0: f64,
}

impl Default for TestController {
    fn default() -> Self {
        TestController {
            k_xy: 5.0e4,
            d_xy: 3.0e3,
            k_z: 2.0e5,
            d_z: 8.0e3,
            approach_speed: 0.02,
            fine_gap: 2.0e-3,
            push_n: 20.0,
            d_push: 2.0e3,
            v_fine: 0.0,
            k_rot: 20.0,
            d_rot: 3.0,
            pz0: 0.25,
        }
    }
}

impl TestController {
    pub fn command(&self, plant: &Plant) -> DriveCommands {
        let (p, v, q, w) = plant.state();
        let t = plant.time_us() as f64 * 1e-6;
        let rcc = plant.rcc_model();
        let legs = rcc.legs(&p);
        let g_b = plant.world().rcc_base.rotation.inverse() * GRAVITY_W;
        let g_c = plant.world().cpu_base.rotation.inverse() * GRAVITY_W;
        let mut f = -rcc.passive_forces(&legs, &Vector3::zeros(), &g_b);
        let o = plant.observe();
        let gap = o.tip_in_task[2];
        f.x += -self.k_xy * p.x - self.d_xy * v.x;
        f.y += -self.k_xy * p.y - self.d_xy * v.y;
        if gap > self.fine_gap {
            let pz_d = self.pz0 + self.approach_speed * t;
            f.z += self.k_z * (pz_d - p.z) - self.d_z * v.z;
        } else if self.v_fine > 0.0 {
            f.z += (self.d_push * (self.v_fine - v.z)).min(self.push_n);
        } else {
            f.z += self.push_n - self.d_push * v.z;
        }
        let j = Matrix3::from_rows(&[
            legs[0].u.transpose(),
            legs[1].u.transpose(),
            legs[2].u.transpose(),
        ]);
        let fa = j
            .transpose()
            .try_inverse()
            .map(|m| m * f)
            .unwrap_or_else(Vector3::zeros);
        let peak = plant.rcc_drive().peak_thrust();
        let cpu = plant.cpu_model();
        let cl = cpu.legs(&q);
        let ip = cpu.body_inertia(&q);
        let mut tau = -cpu.passive_torques(&q, &cl, &ip, &Vector3::zeros(), &g_c);
        tau += -q.scaled_axis() * self.k_rot - w * self.d_rot;
        let js = Matrix3::from_rows(&[
            cl[0].j.transpose(),
            cl[1].j.transpose(),
            cl[2].j.transpose(),
        ]);
        let fc = js
            .transpose()
            .try_inverse()
            .map(|m| m * tau)
            .unwrap_or_else(Vector3::zeros);
        DriveCommands {
            rcc: [fa.x / peak, fa.y / peak, fa.z / peak],
            rcc_enable: true,
            cpu: [fc.x / peak, fc.y / peak, fc.z / peak],
            cpu_enable: true,
        }
    }
}
