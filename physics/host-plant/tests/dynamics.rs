//! The 3-RCC equations of motion against Lagrange's equations evaluated by finite differences of
//! an independently written kinetic and potential energy (the spec's closed-form inverse
//! kinematics, leg by leg): with zero actuator force the model's acceleration must make
//! d/dt ∂T/∂ṗ − ∂T/∂p + ∂V/∂p vanish. And the 3-CPU kinetic energy against the rigid-body
//! formula plus the legs' slide and turn rates from finite differences of the spec's inverse
//! kinematics.
use host_plant::cpu_dynamics::CpuModel;
use host_plant::drive::DriveAxis;
use host_plant::params::PlantParams;
use host_plant::plant::rotation_xyz;
use host_plant::rcc_dynamics::RccModel;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

struct Ref {
    e: f64,
    th: [f64; 3],
    m_p: f64,
    m_d: f64,
    m_rod: f64,
    l_rod: f64,
    tube_moment: f64,
    i0: f64,
    g: Vector3<f64>,
}

impl Ref {
    fn new(params: &PlantParams) -> Ref {
        let c = &params.rcc;
        let th0 = c.theta0_deg.to_radians();
        Ref {
            e: c.a_m - c.b_m,
            th: [
                th0,
                th0 + 2.0 * std::f64::consts::PI / 3.0,
                th0 + 4.0 * std::f64::consts::PI / 3.0,
            ],
            m_p: c.platform_mass_kg,
            m_d: DriveAxis::reflected_mass(&params.drive) + c.limb_rod_mass_kg,
            m_rod: c.limb_rod_mass_kg,
            l_rod: c.limb_rod_com_from_end_m,
            tube_moment: c.limb_tube_mass_kg * c.limb_tube_com_m,
            i0: c.limb_tube_inertia_kg_m2 + c.limb_rod_inertia_kg_m2,
            g: Vector3::new(0.0, 0.0, 9.81), // base z points down
        }
    }
    /// (d_i, φ_i, u_i) from the spec's closed form
    fn leg(&self, i: usize, p: &Vector3<f64>) -> (f64, f64, Vector3<f64>) {
        let (c, s) = (self.th[i].cos(), self.th[i].sin());
        let si = p.x * c + p.y * s;
        let d = ((si - self.e).powi(2) + p.z * p.z).sqrt();
        let phi = p.z.atan2(self.e - si);
        let u = Vector3::new((si - self.e) * c, (si - self.e) * s, p.z) / d;
        (d, phi, u)
    }
    /// T with the limb rates from the chain rule of the closed form: ḋ = u·ṗ (spec Jacobian rows),
    /// φ̇ = ((e − s) ṗ_z + p_z ṡ)/d², ṡ = r·ṗ
    fn t(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let mut t = 0.5 * self.m_p * v.norm_squared();
        for i in 0..3 {
            let (d, _, u) = self.leg(i, p);
            let (c, s) = (self.th[i].cos(), self.th[i].sin());
            let si = p.x * c + p.y * s;
            let sd = v.x * c + v.y * s;
            let dd = u.dot(v);
            let fd = ((self.e - si) * v.z + p.z * sd) / (d * d);
            t += 0.5 * self.m_d * dd * dd
                + 0.5 * (self.i0 + self.m_rod * (d - self.l_rod).powi(2)) * fd * fd;
        }
        t
    }
    fn v(&self, p: &Vector3<f64>) -> f64 {
        let mut v = -self.m_p * self.g.dot(p);
        for i in 0..3 {
            let (d, _, u) = self.leg(i, p);
            v -= self
                .g
                .dot(&(u * (self.tube_moment + self.m_rod * (d - self.l_rod))));
        }
        v
    }
}

fn grad(f: impl Fn(&Vector3<f64>) -> f64, x: &Vector3<f64>, h: f64) -> Vector3<f64> {
    Vector3::from_fn(|i, _| {
        let mut a = *x;
        let mut b = *x;
        a[i] += h;
        b[i] -= h;
        (f(&a) - f(&b)) / (2.0 * h)
    })
}

#[test]
fn rcc_model_satisfies_lagranges_equations() {
    let params = PlantParams::reference();
    let model = RccModel::new(&params.rcc, DriveAxis::reflected_mass(&params.drive), 1.0);
    let r = Ref::new(&params);
    let cases = [
        (Vector3::new(0.0, 0.0, 0.30), Vector3::new(0.05, -0.02, 0.1)),
        (
            Vector3::new(0.03, -0.05, 0.26),
            Vector3::new(-0.2, 0.15, 0.05),
        ),
        (
            Vector3::new(-0.06, 0.02, 0.35),
            Vector3::new(0.1, 0.3, -0.2),
        ),
    ];
    for (p, v) in cases {
        let legs = model.legs(&p);
        let rhs = model.passive_forces(&legs, &v, &r.g);
        let a = model.mass_matrix(&legs).cholesky().unwrap().solve(&rhs);
        // d/dt ∂T/∂ṗ along p(t) = p + v t + a t²/2
        let ht = 1e-4;
        let dtdv = |t: f64| {
            let pt = p + v * t + a * (0.5 * t * t);
            let vt = v + a * t;
            grad(|w| r.t(&pt, w), &vt, 1e-2) // T is quadratic in ṗ: exact
        };
        let ddt = (dtdv(ht) - dtdv(-ht)) / (2.0 * ht);
        let dtdp = grad(|q| r.t(q, &v), &p, 1e-6);
        let dvdp = grad(|q| r.v(q), &p, 1e-6);
        let residual = ddt - dtdp + dvdp;
        let scale = (r.m_p * 9.81).max(rhs.norm());
        println!(
            "p = {p:?}: residual {:.2e} N (scale {scale:.1} N)",
            residual.norm()
        );
        assert!(residual.norm() < 1e-6 * scale, "{residual:?}");
    }
}

#[test]
fn cpu_kinetic_energy_matches_rigid_body_plus_legs() {
    let params = PlantParams::reference();
    let c = &params.cpu;
    let m_refl = DriveAxis::reflected_mass(&params.drive);
    let model = CpuModel::new(c, m_refl, 1.0);
    // independent: a_i = c + d e_iᵀ R b_i (spec §2), b = (−v, −w, −u); leg turn angle = azimuth
    // of B_i about e_i
    let slides = |q: &UnitQuaternion<f64>| -> ([f64; 3], [f64; 3]) {
        let r = q.to_rotation_matrix();
        let m = r.matrix();
        let bs = [
            -m.column(1).into_owned(),
            -m.column(2).into_owned(),
            -m.column(0).into_owned(),
        ];
        let mut a = [0.0; 3];
        let mut psi = [0.0; 3];
        for i in 0..3 {
            let b = bs[i] * c.d_m;
            a[i] = c.c_m + b[i];
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            psi[i] = b[k].atan2(b[j]);
        }
        (a, psi)
    };
    let com = Vector3::from(c.platform_com_m);
    let ic = Matrix3::from_diagonal(&Vector3::from(c.platform_inertia_kg_m2));
    for (e, w) in [
        ([0.0, 0.0, 0.0], Vector3::new(0.3, -0.2, 0.5)),
        ([0.2, -0.1, 0.15], Vector3::new(-0.4, 0.1, 0.2)),
        ([-0.3, 0.25, -0.2], Vector3::new(0.2, 0.6, -0.3)),
    ] {
        let q = rotation_xyz(&e);
        let h = 1e-6;
        let qp = UnitQuaternion::from_scaled_axis(w * h) * q;
        let qm = UnitQuaternion::from_scaled_axis(-w * h) * q;
        let ((ap, pp), (am, pm)) = (slides(&qp), slides(&qm));
        let r = q.to_rotation_matrix();
        let wb = r.inverse() * w; // body rates
        let vc = w.cross(&(r * com));
        let mut t = 0.5 * c.platform_mass_kg * vc.norm_squared() + 0.5 * wb.dot(&(ic * wb));
        for i in 0..3 {
            let ad = (ap[i] - am[i]) / (2.0 * h);
            let mut dpsi = pp[i] - pm[i];
            if dpsi > std::f64::consts::PI {
                dpsi -= 2.0 * std::f64::consts::PI;
            } else if dpsi < -std::f64::consts::PI {
                dpsi += 2.0 * std::f64::consts::PI;
            }
            let pd = dpsi / (2.0 * h);
            t += 0.5 * (m_refl + c.leg_mass_kg) * ad * ad + 0.5 * c.leg_inertia_kg_m2 * pd * pd;
        }
        let legs = model.legs(&q);
        let t_model = model.kinetic_energy(&legs, &model.body_inertia(&q), &w);
        println!("euler {e:?}: T = {t:.9} J (model {t_model:.9} J)");
        assert!((t - t_model).abs() < 1e-7 * t, "{t} vs {t_model}");
    }
}
