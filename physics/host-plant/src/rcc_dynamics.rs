//! 3-RCC translational dynamics (f64), the plant's own model of the machine — independent of the
//! firmware's f32 kinematics (tests check that the two agree).
//!
//! Generalised coordinates: the platform centre p in the (true) base frame; the platform only
//! translates. Leg i (θ_i = θ0 + (i−1)·120°, r_i radial, e = a − b) is a planar body in the plane
//! spanned by r_i and z through its R joint A_i = a·r_i: the limb vector
//! w_i = (r_i·p − e) r_i + p_z z has length d_i (the actuated ball-screw length) and elevation
//! φ_i = atan2(p_z, e − r_i·p). With u_i = w_i/d_i and n_i = ∂u_i/∂φ_i (in-plane, ⟂ u_i):
//!
//!   ḋ_i = u_i·ṗ,   φ̇_i = n_i·ṗ / d_i   (so ∇d_i = u_i, ∇φ_i = n_i/d_i).
//!
//! Kinetic energy (virtual work / Lagrange): platform + gripper + peg m_p; per leg the mass m_d
//! moving with ḋ (rotor + screw inertia reflected through the lead, (J_r + J_s)(2π/lead)², plus the
//! inner rod) and the inertia I_φ(d) = I_tube + I_rod + m_rod (d − l_r)² rotating with φ̇ (outer
//! tube + motor about the R joint, rod about its centre of mass at d − l_r from A_i):
//!
//!   T = ½ m_p |ṗ|² + Σ_i [ ½ m_d ḋ_i² + ½ I_φ(d_i) φ̇_i² ]  =  ½ ṗᵀ M(p) ṗ,
//!   M(p) = m_p I + Σ_i [ m_d u_i u_iᵀ + I_φ(d_i)/d_i² n_i n_iᵀ ].
//!
//! Lagrange's equations. For a scalar coordinate y(p) with ẏ = ∇yᵀṗ and constant inertia m the
//! term d/dt ∂T/∂ṗ − ∂T/∂p reduces to m ÿ ∇y, ÿ = ∇yᵀ p̈ + (q̇ᵀ H_y q̇) — the Hessian terms of
//! Ṁ ṗ and ½ ∇(ṗᵀMṗ) cancel except for that convective acceleration. In polar coordinates of
//! the limb plane (w is linear in p, so ẅ_conv = 0): d̈_conv = d φ̇², φ̈_conv = −2 ḋ φ̇ / d. The
//! d-dependence of I_φ adds I′ ḋ φ̇ ∇φ − ½ I′ φ̇² ∇d, I′ = 2 m_rod (d − l_r). Hence
//!
//!   M p̈ = Q − Σ_i [ m_d d̈_conv u_i + (I_φ φ̈_conv + I′ ḋ φ̇) n_i/d_i − ½ I′ φ̇² u_i ],
//!   Q = m_p g_b + F_contact + Σ_i [ (f_i + m_rod g_b·u_i) u_i + τ_φ,i n_i/d_i ],
//!   τ_φ,i = (m_tube l_t + m_rod (d_i − l_r)) g_b·n_i,
//!
//! with f_i the actuator force along the limb (drive thrust, friction, end stop) and g_b gravity in
//! the base frame. Potential V = −m_p g_b·p − Σ_i (m_tube l_t + m_rod (d_i − l_r)) g_b·u_i.
//! Joint limits of the R joints and passive slides are not modelled (the stroke end stops are).
use crate::params::RccParams;
use nalgebra::{Matrix3, Vector3};

/// Per-leg kinematic quantities at a platform position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RccLeg {
    /// limb length
    pub d: f64,
    /// limb unit vector (base frame), ∇d
    pub u: Vector3<f64>,
    /// in-plane unit vector ⟂ u, ∂u/∂φ
    pub n: Vector3<f64>,
}

impl RccLeg {
    /// Limb elevation φ (R-joint angle): u = (−cos φ r, sin φ), n = (sin φ r, cos φ).
    pub fn phi(&self) -> f64 {
        libm::atan2(self.u.z, self.n.z)
    }
}

/// Geometry and inertia of the 3-RCC (true values).
#[derive(Debug, Clone, PartialEq)]
pub struct RccModel {
    /// a − b
    pub e: f64,
    /// b, the platform triangle's centre-to-side distance (drawing only: the dynamics need e)
    pub b: f64,
    /// radial unit vectors r_i
    pub r: [Vector3<f64>; 3],
    /// platform + gripper + peg
    pub m_platform: f64,
    /// mass moving with ḋ (reflected actuator + rod)
    pub m_d: f64,
    /// rod mass
    pub m_rod: f64,
    /// rod centre of mass behind the limb end
    pub l_rod: f64,
    /// tube first moment m_tube · l_t
    pub tube_moment: f64,
    /// I_tube (about the R joint) + I_rod (about its centre of mass)
    pub i_phi0: f64,
}

impl RccModel {
    /// Model from the machine's parameters; `m_reflected` is the actuator's reflected inertia on the limb axis,
    /// `mass_scale` the payload mass error factor.
    pub fn new(c: &RccParams, m_reflected: f64, mass_scale: f64) -> RccModel {
        let th0 = c.theta0_deg.to_radians();
        let r = core::array::from_fn(|i| {
            let th = th0 + (i as f64) * 2.0 * std::f64::consts::PI / 3.0;
            Vector3::new(libm::cos(th), libm::sin(th), 0.0)
        });
        RccModel {
            e: c.a_m - c.b_m,
            b: c.b_m,
            r,
            m_platform: c.platform_mass_kg * mass_scale,
            m_d: m_reflected + c.limb_rod_mass_kg,
            m_rod: c.limb_rod_mass_kg,
            l_rod: c.limb_rod_com_from_end_m,
            tube_moment: c.limb_tube_mass_kg * c.limb_tube_com_m,
            i_phi0: c.limb_tube_inertia_kg_m2 + c.limb_rod_inertia_kg_m2,
        }
    }

    /// Inverse kinematics with the limb directions (working mode, + root).
    pub fn legs(&self, p: &Vector3<f64>) -> [RccLeg; 3] {
        core::array::from_fn(|i| {
            let r = self.r[i];
            let x = self.e - r.dot(p); // e − s_i  (> 0 in the working mode)
            let z = p.z;
            // x, z are tenths of a metre: no overflow, so no need for hypot's scaling
            let d = (x * x + z * z).sqrt();
            let inv = if d > 0.0 { 1.0 / d } else { 0.0 };
            let (c, s) = (x * inv, z * inv); // cos φ, sin φ
            RccLeg {
                d,
                u: Vector3::new(-c * r.x, -c * r.y, s),
                n: Vector3::new(s * r.x, s * r.y, c),
            }
        })
    }

    /// Rotational inertia of one leg about its R joint at limb length d.
    pub fn i_phi(&self, d: f64) -> f64 {
        let rho = d - self.l_rod;
        self.i_phi0 + self.m_rod * rho * rho
    }

    /// Mass matrix M(p).
    pub fn mass_matrix(&self, legs: &[RccLeg; 3]) -> Matrix3<f64> {
        let mut m = Matrix3::identity() * self.m_platform;
        for l in legs {
            m += l.u * l.u.transpose() * self.m_d;
            m += l.n * l.n.transpose() * (self.i_phi(l.d) / (l.d * l.d));
        }
        m
    }

    /// Generalised forces except the actuator forces: gravity and velocity-product terms
    /// (the right-hand side Q − c(p, ṗ) without Σ f_i u_i and the contact force).
    pub fn passive_forces(
        &self,
        legs: &[RccLeg; 3],
        v: &Vector3<f64>,
        g_b: &Vector3<f64>,
    ) -> Vector3<f64> {
        let mut q = g_b * self.m_platform;
        for l in legs {
            let dd = l.u.dot(v);
            let phid = l.n.dot(v) / l.d;
            let ip = self.i_phi(l.d);
            let di = 2.0 * self.m_rod * (l.d - self.l_rod);
            let d_conv = l.d * phid * phid;
            let phi_conv = -2.0 * dd * phid / l.d;
            // gravity on the leg
            q += l.u * (self.m_rod * g_b.dot(&l.u));
            q += l.n * ((self.tube_moment + self.m_rod * (l.d - self.l_rod)) * g_b.dot(&l.n) / l.d);
            // velocity-product terms
            q -= l.u * (self.m_d * d_conv - 0.5 * di * phid * phid);
            q -= l.n * ((ip * phi_conv + di * dd * phid) / l.d);
        }
        q
    }

    /// Kinetic energy ½ ṗᵀ M ṗ.
    pub fn kinetic_energy(&self, legs: &[RccLeg; 3], v: &Vector3<f64>) -> f64 {
        0.5 * v.dot(&(self.mass_matrix(legs) * v))
    }

    /// Gravitational potential energy (zero at p = 0, legs pointing nowhere in particular).
    pub fn potential_energy(
        &self,
        p: &Vector3<f64>,
        legs: &[RccLeg; 3],
        g_b: &Vector3<f64>,
    ) -> f64 {
        let mut v = -self.m_platform * g_b.dot(p);
        for l in legs {
            v -= (self.tube_moment + self.m_rod * (l.d - self.l_rod)) * g_b.dot(&l.u);
        }
        v
    }
}
