//! 3-CPU rotational dynamics about the centre of rotation P (f64), the plant's own model.
//!
//! State: orientation R of the platform in the (true) fixed frame P-xyz and its angular velocity ω
//! (fixed frame). Leg i: C joint along e_i (slide a_i, actuated), U joint at
//! B_i = d·R·b_i with b₁ = −v, b₂ = −w, b₃ = −u:
//!
//!   a_i = c + e_i·B_i,   ȧ_i = (B_i × e_i)·ω   (row i of J_s),
//!   ä_i,conv = (e_i·ω)(ω·B_i) − (e_i·B_i)|ω|².
//!
//! Each leg is one body that slides with a_i (mass m_a = reflected actuator + leg) and turns about
//! e_i with the angle ψ_i of B_i's projection on the plane ⟂ e_i (inertia I_l about e_i, centre of
//! mass on the axis). With s = e·B, B⊥ = B − s e, N = |B⊥|²:
//!
//!   ψ̇ = g_ψ·ω,  g_ψ = e − s B⊥/N,
//!   ψ̈_conv = −(ṡ (B⊥·ω) − s ṡ (e·ω))/N + s (B⊥·ω) Ṅ/N²,  ṡ = ȧ, Ṅ = 2 B⊥·(ω × B).
//!
//! Equations of motion by d'Alembert's principle with the virtual rotation δθ (each scalar
//! coordinate y with ẏ = g·ω contributes the inertial torque m ÿ g, ÿ = g·ω̇ + ÿ_conv), plus the
//! platform + part as a rigid body about P (world-frame inertia I_P = R I_body Rᵀ, gyroscopic term):
//!
//!   [I_P + Σ m_a J_iᵀJ_i + Σ I_l g_ψ g_ψᵀ] ω̇ = τ − ω × I_P ω − Σ m_a J_iᵀ ä_conv − Σ I_l g_ψ ψ̈_conv,
//!   τ = r_c × m g + Σ_i (f_i + m_leg g·e_i) J_iᵀ + τ_contact.
//!
//! Potential V = −m g·r_c − Σ m_leg (g·e_i) a_i. The kinetic energy is ½ ωᵀ[…]ω.
use crate::params::CpuParams;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Per-leg quantities at an orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpuLeg {
    /// slide position a_i
    pub a: f64,
    /// B_i (fixed frame)
    pub b: Vector3<f64>,
    /// row of J_s: ȧ = j·ω
    pub j: Vector3<f64>,
    /// leg rotation gradient g_ψ
    pub g_psi: Vector3<f64>,
}

/// Geometry and inertia of the 3-CPU (true values).
#[derive(Debug, Clone, PartialEq)]
pub struct CpuModel {
    /// constant leg offset
    pub c: f64,
    /// P–B distance
    pub d: f64,
    /// platform + part mass
    pub m: f64,
    /// centre of mass, platform frame
    pub com: Vector3<f64>,
    /// inertia about P, platform frame (parallel-axis shifted)
    pub i_body_p: Matrix3<f64>,
    /// mass moving with ȧ (reflected actuator + leg)
    pub m_a: f64,
    /// leg mass (gravity)
    pub m_leg: f64,
    /// leg inertia about its slide axis
    pub i_leg: f64,
}

const AXES: [Vector3<f64>; 3] = [
    Vector3::new(1.0, 0.0, 0.0),
    Vector3::new(0.0, 1.0, 0.0),
    Vector3::new(0.0, 0.0, 1.0),
];

impl CpuModel {
    /// Model from the machine's parameters; `m_reflected` is the actuator's reflected inertia on the slide axis.
    pub fn new(c: &CpuParams, m_reflected: f64, mass_scale: f64) -> CpuModel {
        let m = c.platform_mass_kg * mass_scale;
        let com = Vector3::from(c.platform_com_m);
        let ic = Matrix3::from_diagonal(&Vector3::from(c.platform_inertia_kg_m2)) * mass_scale;
        let i_body_p = ic + (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * m;
        CpuModel {
            c: c.c_m,
            d: c.d_m,
            m,
            com,
            i_body_p,
            m_a: m_reflected + c.leg_mass_kg,
            m_leg: c.leg_mass_kg,
            i_leg: c.leg_inertia_kg_m2,
        }
    }

    /// Leg quantities (inverse kinematics a_i = c + e_i·B_i and the Jacobian rows).
    pub fn legs(&self, q: &UnitQuaternion<f64>) -> [CpuLeg; 3] {
        self.legs_at(&q.to_rotation_matrix())
    }

    /// [`CpuModel::legs`] from the rotation matrix (the integrator converts once per sub-step).
    pub fn legs_at(&self, r: &Rotation3<f64>) -> [CpuLeg; 3] {
        let m = r.matrix();
        // b1 = −v, b2 = −w, b3 = −u (platform axes = columns of R)
        let bs = [-m.column(1), -m.column(2), -m.column(0)];
        core::array::from_fn(|i| {
            let e = AXES[i];
            let b = bs[i] * self.d;
            let s = e.dot(&b);
            let bp = b - e * s;
            let nn = bp.norm_squared();
            let g_psi = if nn > 1e-18 { e - bp * (s / nn) } else { e };
            CpuLeg {
                a: self.c + s,
                b,
                j: b.cross(&e),
                g_psi,
            }
        })
    }

    /// Inertia of the platform + part about P, fixed frame.
    pub fn body_inertia(&self, q: &UnitQuaternion<f64>) -> Matrix3<f64> {
        self.body_inertia_at(&q.to_rotation_matrix())
    }

    /// [`CpuModel::body_inertia`] from the rotation matrix.
    pub fn body_inertia_at(&self, r: &Rotation3<f64>) -> Matrix3<f64> {
        r.matrix() * self.i_body_p * r.matrix().transpose()
    }

    /// Full inertia matrix (ω̇ coefficient).
    pub fn mass_matrix(&self, legs: &[CpuLeg; 3], i_p: &Matrix3<f64>) -> Matrix3<f64> {
        let mut m = *i_p;
        for l in legs {
            m += l.j * l.j.transpose() * self.m_a;
            m += l.g_psi * l.g_psi.transpose() * self.i_leg;
        }
        m
    }

    /// Gravity and velocity-product torques (everything except actuator and contact torques).
    pub fn passive_torques(
        &self,
        q: &UnitQuaternion<f64>,
        legs: &[CpuLeg; 3],
        i_p: &Matrix3<f64>,
        w: &Vector3<f64>,
        g: &Vector3<f64>,
    ) -> Vector3<f64> {
        let rc = q * self.com;
        let mut t = rc.cross(&(g * self.m)) - w.cross(&(i_p * w));
        for (i, l) in legs.iter().enumerate() {
            let e = AXES[i];
            t += l.j * (self.m_leg * g.dot(&e));
            let a_conv = e.dot(w) * w.dot(&l.b) - e.dot(&l.b) * w.norm_squared();
            t -= l.j * (self.m_a * a_conv);
            if self.i_leg > 0.0 {
                let s = e.dot(&l.b);
                let bp = l.b - e * s;
                let nn = bp.norm_squared();
                if nn > 1e-18 {
                    let sd = l.j.dot(w);
                    let qb = bp.dot(w);
                    let ndot = 2.0 * bp.dot(&w.cross(&l.b));
                    let psi_conv = -(sd * qb - s * sd * e.dot(w)) / nn + s * qb * ndot / (nn * nn);
                    t -= l.g_psi * (self.i_leg * psi_conv);
                }
            }
        }
        t
    }

    /// Kinetic energy.
    pub fn kinetic_energy(&self, legs: &[CpuLeg; 3], i_p: &Matrix3<f64>, w: &Vector3<f64>) -> f64 {
        0.5 * w.dot(&(self.mass_matrix(legs, i_p) * w))
    }

    /// Gravitational potential energy.
    pub fn potential_energy(
        &self,
        q: &UnitQuaternion<f64>,
        legs: &[CpuLeg; 3],
        g: &Vector3<f64>,
    ) -> f64 {
        let mut v = -self.m * g.dot(&(q * self.com));
        for (i, l) in legs.iter().enumerate() {
            v -= self.m_leg * g.dot(&AXES[i]) * l.a;
        }
        v
    }
}
