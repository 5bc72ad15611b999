//! Contact force law: penalty normal force with Hunt–Crossley-type damping, and Coulomb friction
//! with stick–slip through an elastic tangential spring (Cundall–Strack), which holds static
//! friction exactly below μN.
//!
//! Normal: F_n = max(0, k·δ + c·w(δ)·δ̇), w = min(1, δ/δ_ramp) (× the fraction of the circle in
//! contact for distributed contacts), so the force starts from zero at touchdown like
//! Hunt–Crossley's k δⁿ(1 + α δ̇) and never pulls; c = 2ζ√(k m) on the lightest contact mode mass.
//! Tangential: per contact slot a spring deflection ξ (hole frame) is kept in the tangent plane
//! and advanced by the sliding velocity; F_t = −k_t ξ − c_t v_t while |F_t| ≤ μF_n (stick);
//! otherwise F_t = μF_n along the trial force and ξ is shortened to hold exactly that (slip).
//! Forces act equal and opposite on the two parts (the caller applies −F to the hole).
use super::detect::{ContactSet, MAX_CONTACTS};
use nalgebra::Vector3;

/// Parameters of the contact law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// normal stiffness
    pub k: f64,
    /// normal damping
    pub c: f64,
    /// damping ramp depth
    pub ramp: f64,
    /// tangential stiffness
    pub k_t: f64,
    /// tangential damping (stick)
    pub c_t: f64,
    /// Coulomb coefficient
    pub mu: f64,
}

impl ContactLaw {
    /// Law with damping ratio ζ on the mass `m_eff`.
    pub fn new(k: f64, zeta: f64, ramp: f64, k_t: f64, mu: f64, m_eff: f64) -> ContactLaw {
        ContactLaw {
            k,
            c: 2.0 * zeta * (k * m_eff).sqrt(),
            ramp,
            k_t,
            c_t: 2.0 * zeta * (k_t * m_eff).sqrt(),
            mu,
        }
    }
}

/// Per-slot tangential spring state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionState {
    /// spring deflection per slot (hole frame)
    pub xi: [Vector3<f64>; MAX_CONTACTS],
    /// slot sticking (last evaluation)
    pub stick: [bool; MAX_CONTACTS],
}

impl Default for FrictionState {
    fn default() -> Self {
        FrictionState {
            xi: [Vector3::zeros(); MAX_CONTACTS],
            stick: [false; MAX_CONTACTS],
        }
    }
}

/// Resulting forces (hole frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForces {
    /// force on the peg at each contact of the set (same order)
    pub per_contact: [Vector3<f64>; MAX_CONTACTS],
    /// normal force magnitude at each contact
    pub normal: [f64; MAX_CONTACTS],
    /// total force on the peg
    pub total: Vector3<f64>,
    /// elastic energy (normal penalty + tangential springs)
    pub energy: f64,
}

impl Default for ContactForces {
    fn default() -> Self {
        ContactForces {
            per_contact: [Vector3::zeros(); MAX_CONTACTS],
            normal: [0.0; MAX_CONTACTS],
            total: Vector3::zeros(),
            energy: 0.0,
        }
    }
}

impl ContactLaw {
    /// Forces for a contact set; `rel_vel(point)` is the velocity of the peg's material point
    /// relative to the hole's at `point` (hole frame); advances the friction state by `dt`.
    pub fn forces(
        &self,
        set: &ContactSet,
        rel_vel: impl Fn(&Vector3<f64>) -> Vector3<f64>,
        fr: &mut FrictionState,
        dt: f64,
    ) -> ContactForces {
        let mut out = ContactForces::default();
        let mut used = [false; MAX_CONTACTS];
        for (i, c) in set.as_slice().iter().enumerate() {
            let s = usize::from(c.slot) % MAX_CONTACTS;
            used[s] = true;
            let n = c.normal;
            let v = rel_vel(&c.point);
            let vn = v.dot(&n);
            let depth_rate = -vn;
            let mean = if c.damp_weight > 0.0 {
                c.elastic / c.damp_weight
            } else {
                0.0
            };
            let w = c.damp_weight * (mean / self.ramp).min(1.0);
            let fn_ = (self.k * c.elastic + self.c * w * depth_rate).max(0.0);
            // tangential spring, kept in the current tangent plane
            let vt = v - n * vn;
            let mut xi = fr.xi[s];
            xi -= n * xi.dot(&n);
            xi += vt * dt;
            let mut ft = -xi * self.k_t - vt * (self.c_t * w.min(1.0));
            let lim = self.mu * fn_;
            let fm = ft.norm();
            let stick = fm <= lim;
            if !stick {
                ft = if fm > 0.0 {
                    ft * (lim / fm)
                } else {
                    Vector3::zeros()
                };
                // the spring holds the slip force, but never stretches beyond its trial
                // deflection: the damping part of the trial force is no spring energy (taking
                // it into ξ would store energy no work put in)
                let hold = -ft / self.k_t;
                let (hn, tn) = (hold.norm(), xi.norm());
                xi = if hn > tn && hn > 0.0 {
                    hold * (tn / hn)
                } else {
                    hold
                };
            }
            fr.xi[s] = xi;
            fr.stick[s] = stick;
            let f = n * fn_ + ft;
            out.per_contact[i] = f;
            out.normal[i] = fn_;
            out.total += f;
            out.energy += self.k * c.energy + 0.5 * self.k_t * xi.norm_squared();
        }
        for (s, u) in used.iter().enumerate() {
            if !u {
                fr.xi[s] = Vector3::zeros();
                fr.stick[s] = false;
            }
        }
        out
    }
}
