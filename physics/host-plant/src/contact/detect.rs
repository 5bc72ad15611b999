//! Contact detection between the peg and the hole: every probe circle (convex edge) of one part
//! against every boundary primitive of the other, in closed form plus a few Newton steps — no point
//! sampling.
//!
//! A probe circle of radius ρ, centre c and basis (e1, e2) in the other part's frame has the points
//! x(ψ) = c + ρ(cos ψ e1 + sin ψ e2) with meridian coordinates r(ψ) = |x_⊥|, z(ψ) = x_z, and the
//! penetration δ(ψ) = sweep − sd(r, z), sd the exact signed distance of the other solid (the 3-D
//! distance to a solid of revolution is the 2-D distance in its meridian plane, see
//! [`super::profile`]), continuous across the solid's edges. e2 is chosen ⟂ the other axis, so
//! z(ψ) = c_z + ρ e1_z cos ψ exactly and r(ψ) ≈ ρ + P cos ψ + Q sin ψ (P, Q = c_⊥·e1, c_⊥·e2)
//! for near-coaxial parts.
//!
//! - Deepest points (cylinders, cones, fillets): seed ψ₀ = atan2(β, α), the maximum of the first
//!   harmonic of δ against each non-planar primitive (seeds closer than 0.1 rad are merged; the
//!   last evaluation's deepest point is used as a warm start), then ≤ 3 Newton steps on
//!   δ′(ψ) = 0 with the exact r′, r″, z′, z″ and the distance's curvature. The contact belongs to
//!   the nearest primitive; seeds more than 0.3 mm outside the solid are not refined.
//! - Ridges: inside the solid δ is the minimum over its faces, so where a circle crosses a convex
//!   edge (the rim dropping off the chamfer into the bore) its maximum is a kink on the ridge
//!   between two faces, often far from either face's seed. Extra seeds: where the two faces' first
//!   harmonics are equal, and the other part's contact points of the last evaluation (an edge–edge
//!   crossing is seen by both). The kink is solved for (regula falsi on D_a − D_b) and its normal
//!   is the Lagrange blend of the two faces' normals, the exact gradient of ½kδ²: without it the
//!   deepest point is found late, with µm of penetration already built up, and each such tick
//!   puts energy in.
//! - Planes ⟂ the axis (top face, bottom, peg tip face) are flat against a near-coaxial circle, so
//!   the deepest point's location is ill-conditioned (it jumps around the circle).
//!   δ(ψ) = δ₀ + A cos ψ + B sin ψ is exact there; it is integrated in closed form over the arc
//!   where δ > 0 and the circle lies on the face (the radial window from the first harmonic of
//!   r²), and the contact acts at the centroid of that penetration distribution with the depth of
//!   the solid's signed distance at the deepest point near it (k·δ_max: a sliver of an edge
//!   crossing a face is as stiff as a point contact, a flat seat is not softer than one).
//! - Rim crossings (edge on edge: the peg's bottom rim crossing the mouth's rim, no chamfer,
//!   lateral error beyond the clearance): the circle's deepest point is a kink between a plane
//!   and its neighbouring face next to where the circle crosses the plane's edge, µm inside the
//!   radial window, which neither the centroid's nor the faces' seeds reach (the contact was
//!   found late, with µm of penetration built up: kN impacts). Seeds at the window's ends (the
//!   crossings of the circle's projection with the edge circle, closed form, made exact by
//!   Newton on r), bracketed inwards and solved like the ridges; a point contact with the
//!   blended normal, attributed to the plane. It replaces the distributed contact where it is
//!   deeper (the deepest point has left the face), continuously: there λ → 1.
//!
//! Filters: penetration deeper than [`MAX_DEPTH`] is not a contact with that primitive (the point
//! lies deep inside the other solid and belongs to a nearer face); two contacts of one probe at the
//! same place keep the shallower (the true signed distance); an edge–edge crossing seen by both
//! parts' probes keeps both views (locally twice as stiff, but energy-consistent).
use super::profile::{Primitive, Probe, Profile, Shape, Surface};
use nalgebra::{Isometry3, Point3, Vector3};
use std::f64::consts::PI;

/// Penetration beyond which a probe is not considered in contact with that primitive.
pub const MAX_DEPTH: f64 = 5.0e-4;
/// Capacity of a contact set.
pub const MAX_CONTACTS: usize = 16;
const SAME_PLACE_RAD: f64 = 0.05;
/// A probe seed farther than this outside the other solid is not refined.
const GATE: f64 = 3.0e-4;
const MAX_SEEDS: usize = 8;
/// First slot not used by a probe × primitive pair (at most 2 × 4 + 2 × 3 = 14 pairs).
const SPARE_SLOT: u8 = 14;
const SEED_MERGE: f64 = 0.1;

/// One geometric contact, in the hole frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomContact {
    /// slot (stable per probe × seed primitive: one per search; friction state is kept per slot)
    pub slot: u8,
    /// probe belongs to the peg (else to the hole)
    pub peg_probe: bool,
    /// index of the probe in its profile
    pub probe: u8,
    /// the other part's surface
    pub surface: Surface,
    /// probe is a chamfer edge
    pub chamfer_probe: bool,
    /// maximum penetration
    pub depth: f64,
    /// contact point (midway in the overlap), hole frame
    pub point: Vector3<f64>,
    /// unit normal: direction of the normal force on the peg, hole frame
    pub normal: Vector3<f64>,
    /// elastic normal force / stiffness (point: depth; distributed: ∫δ dψ / 2π)
    pub elastic: f64,
    /// elastic energy / stiffness (point: δ²/2; distributed: ∫δ²/2 dψ / 2π)
    pub energy: f64,
    /// weight of the damping (fraction of the circle in contact, ramped in with depth)
    pub damp_weight: f64,
    /// distributed (plane) contact
    pub distributed: bool,
    /// angle on the probe circle
    pub psi: f64,
}

/// The contacts found in one evaluation (fixed capacity, no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSet {
    /// contacts, first `len` valid
    pub items: [GeomContact; MAX_CONTACTS],
    /// number of contacts
    pub len: usize,
}

impl Default for ContactSet {
    fn default() -> Self {
        ContactSet {
            items: [GeomContact {
                slot: 0,
                peg_probe: true,
                probe: 0,
                surface: Surface::HoleTop,
                chamfer_probe: false,
                depth: 0.0,
                point: Vector3::zeros(),
                normal: Vector3::z(),
                elastic: 0.0,
                energy: 0.0,
                damp_weight: 0.0,
                distributed: false,
                psi: 0.0,
            }; MAX_CONTACTS],
            len: 0,
        }
    }
}

impl ContactSet {
    /// The valid contacts.
    pub fn as_slice(&self) -> &[GeomContact] {
        &self.items[..self.len]
    }
    /// Deepest penetration (0 when free).
    pub fn max_depth(&self) -> f64 {
        self.as_slice().iter().fold(0.0, |m, c| m.max(c.depth))
    }
}

/// A probe circle placed in the other part's frame.
#[derive(Debug, Clone, Copy)]
struct Circle {
    c: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    rho: f64,
}

impl Circle {
    fn new(probe: &Probe, t: &Isometry3<f64>) -> Circle {
        let c = (t * Point3::new(0.0, 0.0, probe.z)).coords;
        let a = t.rotation * Vector3::z();
        let h = Vector3::new(a.y, -a.x, 0.0); // a × z
        let hn = h.norm();
        let e2 = if hn > 1e-12 {
            h / hn
        } else {
            // axes parallel: a fixed horizontal direction (keeps the basis continuous in practice)
            Vector3::y()
        };
        let e1 = e2.cross(&a);
        Circle {
            c,
            e1,
            e2,
            rho: probe.r,
        }
    }

    /// A disc in the other part's meridian plane that holds the whole circle: centre (r, z) and
    /// radius. With e2 horizontal, z(ψ) = c_z + ρ e1_z cos ψ and
    /// ρ√(1 − e1_z²) − |c_⊥| ≤ r(ψ) ≤ ρ + |c_⊥|.
    fn meridian_bound(&self) -> (f64, f64, f64) {
        let cp = (self.c.x * self.c.x + self.c.y * self.c.y).sqrt();
        let ez = self.e1.z.abs();
        let r_lo = (self.rho * (1.0 - ez * ez).max(0.0).sqrt() - cp).max(0.0);
        let r_hi = self.rho + cp;
        let dz = self.rho * ez;
        let dr = r_hi - r_lo;
        (
            0.5 * (r_lo + r_hi),
            self.c.z,
            0.5 * (dr * dr + 4.0 * dz * dz).sqrt(),
        )
    }

    /// point, first and second derivative in ψ
    fn at(&self, psi: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (s, co) = libm::sincos(psi);
        let u = self.e1 * co + self.e2 * s;
        let du = self.e2 * co - self.e1 * s;
        (self.c + u * self.rho, du * self.rho, -u * self.rho)
    }
}

/// Meridian coordinates and their ψ-derivatives: (r, z, r′, z′, r″, z″).
fn meridian(x: &Vector3<f64>, dx: &Vector3<f64>, ddx: &Vector3<f64>) -> [f64; 6] {
    let r = (x.x * x.x + x.y * x.y).sqrt().max(1e-15);
    let rd = (x.x * dx.x + x.y * dx.y) / r;
    let rdd = (dx.x * dx.x + dx.y * dx.y + x.x * ddx.x + x.y * ddx.y - rd * rd) / r;
    [r, x.z, rd, dx.z, rdd, ddx.z]
}

/// Result of a probe–primitive test, in the primitive's frame.
#[derive(Clone, Copy)]
struct Raw {
    depth: f64,
    point: Vector3<f64>,
    normal: Vector3<f64>, // outward normal of the primitive's solid
    elastic: f64,
    energy: f64,
    damp_weight: f64,
    distributed: bool,
    psi: f64,
}

fn normal3(x: &Vector3<f64>, g: [f64; 2]) -> Vector3<f64> {
    let r = (x.x * x.x + x.y * x.y).sqrt();
    let (ux, uy) = if r > 1e-15 {
        (x.x / r, x.y / r)
    } else {
        (1.0, 0.0)
    };
    Vector3::new(g[0] * ux, g[0] * uy, g[1])
}

/// The deepest point found on a probe circle.
struct Found {
    psi: f64,
    x: Vector3<f64>,
    e: super::profile::SdEval,
    /// the deepest point lies on a ridge (see [`ridge`]): the meridian gradient of −δ there
    /// (not unit) and the primitive it is attributed to
    ridge: Option<([f64; 2], usize)>,
}

/// Newton steps on δ′(ψ) = 0 for δ(ψ) = sweep − sd_solid(r(ψ), z(ψ)) from `psi`; None if the
/// start is far outside the solid. Inside the solid δ = min over the primitives, so its maximum
/// can be a kink (the circle crosses the ridge above a convex edge, e.g. the rim dropping off
/// the chamfer into the bore): a Newton step from one primitive's piece that lands on another's
/// (a linear piece overshoots) may bracket it; [`ridge`] solves for it and checks that it is a
/// maximum inside the solid.
///
/// `plane_ridges`: a kink on a plane's edge ends the search too (else it is stepped over, as the
/// distributed contact's own refinement wants: its kinks are [`edge_kinks`]).
fn refine(
    ci: &Circle,
    sweep: f64,
    other: &Profile,
    mut psi: f64,
    plane_ridges: bool,
) -> Option<Found> {
    // previous iterate: ψ, primitive, δ′, sd
    let mut prev: Option<(f64, usize, f64, f64)> = None;
    for it in 0..4 {
        let (x, dx, ddx) = ci.at(psi);
        let m = meridian(&x, &dx, &ddx);
        let e = other.sd(m[0], m[1], m[2], m[3]);
        if it == 0 && sweep - e.sd < -GATE {
            return None; // far from this solid: no Newton steps
        }
        let d1 = -(e.g[0] * m[2] + e.g[1] * m[3]);
        if let Some((pp, pprim, pd1, psd)) = prev
            && pprim != e.prim
            && (psd < 0.0 || e.sd < 0.0)
            && pd1 * (psi - pp) > 0.0
            && (plane_ridges
                || (other.prims[pprim].as_plane().is_none()
                    && other.prims[e.prim].as_plane().is_none()))
            && let Some(f) = ridge(ci, other, (pp, pprim), (psi, e.prim))
        {
            return Some(f);
        }
        if it == 3 {
            return Some(Found {
                psi,
                x,
                e,
                ridge: None,
            });
        }
        let d2 = -(e.g[0] * m[4] + e.g[1] * m[5] + e.hq);
        let step = if d2 < -1e-30 {
            -d1 / d2
        } else {
            d1.signum() * 0.05
        };
        if step.abs() < 1e-10 {
            // converged (1e-10 rad = 1 pm on the rim)
            return Some(Found {
                psi,
                x,
                e,
                ridge: None,
            });
        }
        prev = Some((psi, e.prim, d1, e.sd));
        psi += step.clamp(-0.3, 0.3);
    }
    None
}

/// The deepest point of a circle inside the solid where δ = sweep + min(D_a, D_b) has a kink
/// (D_i the distance to primitive i), bracketed by ψ_a (a nearest, slope towards ψ_b) and ψ_b:
/// the crossing D_a = D_b by Illinois regula falsi (the difference is smooth). The potential
/// ½kδ² there has the gradient of the Lagrangian of max_ψ min(δ_a, δ_b): −(λ∇δ_a + (1−λ)∇δ_b)
/// with λ from ψ-stationarity, λδ_a′ + (1−λ)δ_b′ = 0 — a blend of the two faces' normals that
/// moves continuously from one face to the other (using the nearest face's normal alone is not
/// the gradient and pumps energy in). None if it is not a maximum. A plane may be one of the two
/// faces: a rim crossing the plane's edge (see [`edge_kinks`]).
fn ridge(
    ci: &Circle,
    other: &Profile,
    (pa, a): (f64, usize),
    (pb, b): (f64, usize),
) -> Option<Found> {
    let gap = |psi: f64| {
        let (x, dx, ddx) = ci.at(psi);
        let m = meridian(&x, &dx, &ddx);
        other.prim_distance(a, m[0], m[1]).0 - other.prim_distance(b, m[0], m[1]).0
    };
    let (mut lo, mut hi) = (pa, pb);
    let (mut flo, mut fhi) = (gap(lo), gap(hi));
    if !(flo < 0.0 && fhi > 0.0) {
        return None;
    }
    let mut psi = lo;
    let mut side = 0i8;
    for _ in 0..40 {
        psi = (lo * fhi - hi * flo) / (fhi - flo);
        let f = gap(psi);
        if f == 0.0 {
            break;
        }
        if f < 0.0 {
            lo = psi;
            flo = f;
            if side < 0 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = psi;
            fhi = f;
            if side > 0 {
                flo *= 0.5;
            }
            side = 1;
        }
        if (hi - lo).abs() < 1e-12 || f.abs() < 1e-15 {
            break;
        }
    }
    let (x, dx, ddx) = ci.at(psi);
    let m = meridian(&x, &dx, &ddx);
    let e = other.sd(m[0], m[1], m[2], m[3]);
    let (da, ua) = other.prim_distance(a, m[0], m[1]);
    let (db, ub) = other.prim_distance(b, m[0], m[1]);
    // inside: the outward gradient of sd is −(direction from the nearest point)
    let (ga, gb) = ([-ua[0], -ua[1]], [-ub[0], -ub[1]]);
    if e.sd >= 0.0
        || e.sd.is_nan()
        || (e.prim != a && e.prim != b)
        || (e.sd + da.min(db)).abs() > 1e-12
    {
        return None; // another primitive is nearer
    }
    let sa = -(ga[0] * m[2] + ga[1] * m[3]);
    let sb = -(gb[0] * m[2] + gb[1] * m[3]);
    let dir = pb - pa;
    if sa * dir < 0.0 || sb * dir > 0.0 || sb == sa {
        return None; // the maximum is a smooth one of a single face
    }
    let lam = sb / (sb - sa);
    let g = [
        lam * ga[0] + (1.0 - lam) * gb[0],
        lam * ga[1] + (1.0 - lam) * gb[1],
    ];
    Some(Found {
        psi,
        x,
        e,
        ridge: Some((g, if lam >= 0.5 { a } else { b })),
    })
}

/// Deepest point of a probe circle in the other solid, searched from the seed given by the
/// first harmonic of δ against primitive `seed` (a cylinder, cone or fillet). The search uses the
/// exact signed distance of the whole solid, so it is continuous across the solid's edges; the
/// contact is attributed to the nearest primitive (planes are left to [`plane`]).
/// Seed angle on the probe circle: the maximum of the first harmonic of δ against `seed`.
fn seed_angle(ci: &Circle, seed: &Shape) -> f64 {
    let p = ci.c.x * ci.e1.x + ci.c.y * ci.e1.y;
    let q = ci.c.x * ci.e2.x + ci.c.y * ci.e2.y;
    let g0 = match *seed {
        Shape::Segment { n, .. } => n,
        Shape::Arc { c, .. } => {
            let (dr, dz) = (ci.rho - c[0], ci.c.z - c[1]);
            let d = (dr * dr + dz * dz).sqrt().max(1e-15);
            [dr / d, dz / d]
        }
    };
    let alpha = -g0[0] * p - g0[1] * ci.rho * ci.e1.z;
    let beta = -g0[0] * q;
    libm::atan2(beta, alpha)
}

fn deepest(ci: &Circle, sweep: f64, other: &Profile, psi0: f64) -> Option<(Raw, usize)> {
    point_contact(refine(ci, sweep, other, psi0, true)?, sweep, other)
}

/// The point contact at a deepest point, and the primitive it is attributed to.
fn point_contact(found: Found, sweep: f64, other: &Profile) -> Option<(Raw, usize)> {
    let Found { psi, x, e, ridge } = found;
    let depth = sweep - e.sd;
    let prim = ridge.map_or(e.prim, |r| r.1);
    // a smooth deepest point on a plane is that plane's distributed contact ([`plane`]); a kink
    // on a plane's edge is a point contact
    if !(depth > 0.0 && depth <= MAX_DEPTH)
        || (ridge.is_none() && other.prims[prim].as_plane().is_some())
    {
        return None;
    }
    // on a ridge the force is k·δ·|g| along g (g the blended gradient), U = ½kδ² still
    let (n, elastic) = match ridge {
        Some((g, _)) => {
            let gn = (g[0] * g[0] + g[1] * g[1]).sqrt();
            (normal3(&x, [g[0] / gn, g[1] / gn]), depth * gn)
        }
        None => (normal3(&x, e.g), depth),
    };
    Some((
        Raw {
            depth,
            point: x - n * (sweep - 0.5 * depth),
            normal: n,
            elastic,
            energy: 0.5 * depth * depth,
            damp_weight: 1.0,
            distributed: false,
            psi,
        },
        prim,
    ))
}

/// An arc on the circle: centre angle and half width (≥ π: the whole circle).
#[derive(Clone, Copy)]
struct ArcSet {
    c: f64,
    hw: f64,
}

fn wrap(a: f64) -> f64 {
    let mut x = a % (2.0 * PI);
    if x > PI {
        x -= 2.0 * PI;
    } else if x <= -PI {
        x += 2.0 * PI;
    }
    x
}

/// Arc where `k0 + m cos(ψ − c) ≥ 0`; None if empty.
fn arc_where(k0: f64, m: f64, c: f64) -> Option<ArcSet> {
    if m <= 1e-300 {
        return if k0 >= 0.0 {
            Some(ArcSet { c: 0.0, hw: PI })
        } else {
            None
        };
    }
    let x = -k0 / m;
    if x <= -1.0 {
        Some(ArcSet { c: 0.0, hw: PI })
    } else if x >= 1.0 {
        None
    } else {
        Some(ArcSet {
            c,
            hw: libm::acos(x),
        })
    }
}

/// Intersection of two arcs: up to two intervals [lo, hi].
fn intersect(a: ArcSet, b: ArcSet, out: &mut [(f64, f64); 2]) -> usize {
    if a.hw >= PI {
        out[0] = (b.c - b.hw.min(PI), b.c + b.hw.min(PI));
        return 1;
    }
    if b.hw >= PI {
        out[0] = (a.c - a.hw, a.c + a.hw);
        return 1;
    }
    let d = wrap(b.c - a.c);
    let mut n = 0;
    for k in [-1.0, 0.0, 1.0] {
        let lo = (-a.hw).max(d - b.hw + 2.0 * PI * k);
        let hi = a.hw.min(d + b.hw + 2.0 * PI * k);
        if hi > lo && n < 2 {
            out[n] = (a.c + lo, a.c + hi);
            n += 1;
        }
    }
    n
}

/// A plane ⟂ the other axis: sd = σ(z − z0) on its radial window [r_lo, r_hi].
#[derive(Clone, Copy)]
struct PlaneFace {
    z0: f64,
    sigma: f64,
    r_lo: f64,
    r_hi: f64,
}

/// Contacts of a probe circle with a plane ⟂ the other axis (primitive `qi`): the kinks where
/// the circle crosses the face's edge with a maximum there ([`edge_kinks`]), and the distributed
/// contact ([`distributed`]) unless a kink is deeper (then the circle's deepest point is on the
/// edge, not on the face: its refinement stopped short of it).
fn plane(ci: &Circle, sweep: f64, face: PlaneFace, other: &Profile, qi: usize) -> [Option<Raw>; 3] {
    let [k0, k1] = edge_kinks(ci, sweep, face, other, qi);
    let kink = [k0, k1]
        .iter()
        .flatten()
        .fold(0.0f64, |m, r| m.max(r.depth));
    let dist = distributed(ci, sweep, face, other, qi).filter(|d| d.depth >= kink);
    [dist, k0, k1]
}

/// Radial window of a plane face on a probe circle: the arc where r ≥ r_lo (or r ≤ r_hi), from
/// the first harmonic r² ≈ K0 + 2ρ(P cos ψ + Q sin ψ), with K0 and the amplitude 2ρ√(P² + Q²).
fn radial_window(ci: &Circle, r_lo: f64, r_hi: f64) -> (Option<ArcSet>, f64, f64) {
    let p = ci.c.x * ci.e1.x + ci.c.y * ci.e1.y;
    let q = ci.c.x * ci.e2.x + ci.c.y * ci.e2.y;
    let k0 = ci.c.x * ci.c.x
        + ci.c.y * ci.c.y
        + ci.rho * ci.rho * (1.0 - 0.5 * (ci.e1.z * ci.e1.z + ci.e2.z * ci.e2.z));
    let m = 2.0 * ci.rho * (p * p + q * q).sqrt();
    let phw = libm::atan2(q, p);
    let win = if r_lo > 0.0 {
        arc_where(k0 - r_lo * r_lo, m, phw)
    } else if r_hi.is_finite() {
        arc_where(r_hi * r_hi - k0, m, phw + PI)
    } else {
        Some(ArcSet { c: 0.0, hw: PI })
    };
    (win, k0, m)
}

/// Distributed contact of a probe circle with a plane face whose deepest point is a smooth one
/// on the face.
fn distributed(
    ci: &Circle,
    sweep: f64,
    PlaneFace {
        z0,
        sigma,
        r_lo,
        r_hi,
    }: PlaneFace,
    other: &Profile,
    qi: usize,
) -> Option<Raw> {
    // δ(ψ) = δ0 + A cos ψ + B sin ψ
    let d0 = sweep - sigma * (ci.c.z - z0);
    let a = -sigma * ci.rho * ci.e1.z;
    let b = -sigma * ci.rho * ci.e2.z;
    let amp = (a * a + b * b).sqrt();
    // nowhere in contact, or everywhere deeper than MAX_DEPTH (the probe lies deep inside the
    // plane's half-space, behind another face: the tip rim in the bore against the top face)
    if d0 + amp <= 0.0 || d0 - amp > MAX_DEPTH {
        return None;
    }
    let pos = arc_where(d0, amp, libm::atan2(b, a))?;
    let (win, k0, m) = radial_window(ci, r_lo, r_hi);
    let win = win?;
    let mut iv = [(0.0, 0.0); 2];
    let n = intersect(pos, win, &mut iv);
    let (mut i0, mut ic, mut is, mut i2, mut len, mut dmax) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0f64);
    let peak = libm::atan2(b, a);
    for &(l, u) in &iv[..n] {
        let (sl, cl) = libm::sincos(l);
        let (su, cu) = libm::sincos(u);
        let (s2l, s2u) = (libm::sin(2.0 * l), libm::sin(2.0 * u));
        let hc = 0.5 * (u - l) + 0.25 * (s2u - s2l); // ∫cos²
        let hs = 0.5 * (u - l) - 0.25 * (s2u - s2l); // ∫sin²
        let sc = 0.5 * (su * su - sl * sl); // ∫sin cos
        let j0 = d0 * (u - l) + a * (su - sl) - b * (cu - cl);
        i0 += j0;
        ic += d0 * (su - sl) + a * hc + b * sc;
        is += -d0 * (cu - cl) + a * sc + b * hs;
        i2 += d0 * d0 * (u - l)
            + 2.0 * d0 * (a * (su - sl) - b * (cu - cl))
            + a * a * hc
            + 2.0 * a * b * sc
            + b * b * hs;
        len += u - l;
        let dl = d0 + a * cl + b * sl;
        let du = d0 + a * cu + b * su;
        dmax = dmax.max(dl).max(du);
        let mid = 0.5 * (l + u);
        if wrap(peak - mid).abs() <= 0.5 * (u - l) {
            dmax = dmax.max(d0 + amp);
        }
    }
    // Near the face's edge the deepest point is nearer to the neighbouring face than to this
    // plane (the largest radial distance to the window's edge is smaller than the axial depth):
    // then it is that face's contact (found by [`deepest`]), as the signed distance says.
    let r_edge = if r_lo > 0.0 {
        (k0 + m).max(0.0).sqrt() - r_lo
    } else if r_hi.is_finite() {
        r_hi - (k0 - m).max(0.0).sqrt()
    } else {
        f64::INFINITY
    };
    if !(i0 > 0.0 && dmax > 0.0) || dmax > MAX_DEPTH || dmax > r_edge {
        return None;
    }
    // The depth is the solid's exact signed distance at the circle's deepest point near the
    // centroid (so U = ½kδ² and the force along the plane normal are consistent, also where the
    // circle leaves the face), attributed to this plane; only the point of application is the
    // centroid of the distribution (well conditioned when the circle lies flat).
    // from the centroid, else from the face's deepest point (the harmonic's peak, when on the
    // arc): a few µm from the face's edge the steps from the centroid overshoot past the edge
    let on_face = |f: &Found| f.e.prim == qi && f.ridge.is_none();
    let found = refine(ci, sweep, other, libm::atan2(is, ic), false)
        .filter(on_face)
        .or_else(|| {
            let inside = iv[..n]
                .iter()
                .any(|&(l, u)| wrap(peak - 0.5 * (l + u)).abs() <= 0.5 * (u - l));
            inside
                .then(|| refine(ci, sweep, other, peak, false))
                .flatten()
                .filter(on_face)
        })?;
    let e = found.e;
    let dmax = sweep - e.sd;
    if !(dmax > 0.0 && dmax <= MAX_DEPTH) {
        return None;
    }
    let normal = Vector3::new(0.0, 0.0, sigma);
    let centroid = ci.c + (ci.e1 * ic + ci.e2 * is) * (ci.rho / i0);
    let mean = i0 / len;
    let point = centroid - normal * (sweep - 0.5 * mean);
    let _ = i2;
    Some(Raw {
        depth: dmax,
        point,
        normal,
        elastic: dmax,
        energy: 0.5 * dmax * dmax,
        damp_weight: 1.0,
        distributed: true,
        psi: libm::atan2(is, ic),
    })
}

/// Where a probe circle crosses a plane face's edge with its deepest point beyond the face
/// (a rim crossing the other part's rim, edge on edge: the peg's bottom rim over the mouth), the
/// maximum of δ = min(D_plane, D_neighbour) is a kink next to the crossing point, often only µm
/// from it, which neither face's smooth search reaches. Seeded at the crossings of the circle's
/// projection with the edge circle (the window's ends, closed form, then exact by Newton on r),
/// bracketed inwards by the first-order distance to the kink, and solved by [`ridge`]: a point
/// contact with the blended normal, attributed to the plane (a stable slot), continuous with the
/// distributed contact where the deepest point leaves the face (there λ → 1).
fn edge_kinks(
    ci: &Circle,
    sweep: f64,
    face: PlaneFace,
    other: &Profile,
    qi: usize,
) -> [Option<Raw>; 2] {
    let mut out = [None, None];
    let (Some(win), _, _) = radial_window(ci, face.r_lo, face.r_hi) else {
        return out;
    };
    let (edge, lower) = if face.r_lo > 0.0 {
        (face.r_lo, true)
    } else if face.r_hi.is_finite() {
        (face.r_hi, false)
    } else {
        return out;
    };
    if win.hw >= PI || win.hw <= 0.0 {
        return out;
    }
    // the neighbouring face at the edge: the next primitive (the last one's is the previous)
    let nb = if qi + 1 < other.prims.len() {
        qi + 1
    } else {
        qi.wrapping_sub(1)
    };
    if nb >= other.prims.len() || other.prims[nb].as_plane().is_some() {
        return out;
    }
    for (slot, end) in out.iter_mut().zip([win.c + win.hw, win.c - win.hw]) {
        *slot = edge_kink(ci, sweep, face, other, (qi, nb), (edge, lower, win.hw), end);
    }
    out
}

/// One kink of [`edge_kinks`], from the window's end `psi` (the edge radius, whether it bounds
/// the face from below, the window's half width).
fn edge_kink(
    ci: &Circle,
    sweep: f64,
    face: PlaneFace,
    other: &Profile,
    (qi, nb): (usize, usize),
    (edge, lower, hw): (f64, bool, f64),
    mut psi: f64,
) -> Option<Raw> {
    let merid = |psi: f64| {
        let (x, dx, ddx) = ci.at(psi);
        meridian(&x, &dx, &ddx)
    };
    // the exact crossing r(ψ) = edge (the window is first-order in r²)
    for _ in 0..2 {
        let m = merid(psi);
        if m[2].abs() < 1e-12 {
            return None; // tangent to the edge circle
        }
        psi -= ((m[0] - edge) / m[2]).clamp(-0.05, 0.05);
    }
    let m = merid(psi);
    // the circle's point inside the solid beyond the plane, by `inside`
    let inside = -face.sigma * (m[1] - face.z0);
    if !(inside > 0.0 && inside <= MAX_DEPTH) || m[2].abs() < 1e-12 {
        return None;
    }
    // inwards: towards the face (r growing on a lower edge)
    let dir = if (m[2] > 0.0) == lower { 1.0 } else { -1.0 };
    // D_nb grows at |r′| and D_plane changes at −σz′ (first order): the kink's distance
    let closing = m[2].abs() + dir * face.sigma * m[3];
    if closing <= 1e-15 {
        return None; // the face's penetration grows inwards as fast: no kink near the edge
    }
    // the kink lies within the window (else the deepest point is on the face)
    let s_max = 2.0 * hw;
    let mut s = (1.5 * inside / closing).min(s_max);
    for _ in 0..6 {
        let mm = merid(psi + dir * s);
        let gap = other.prim_distance(nb, mm[0], mm[1]).0 - other.prim_distance(qi, mm[0], mm[1]).0;
        if gap > 0.0 {
            let found = ridge(ci, other, (psi, nb), (psi + dir * s, qi))?;
            let (raw, _) = point_contact(found, sweep, other)?;
            return Some(raw);
        }
        if s >= s_max {
            break;
        }
        s = (2.0 * s).min(s_max);
    }
    None
}

/// The probe's own outward direction must lie in its allowed sector (rounded edges).
fn sector_ok(probe: &Probe, dir_in_probe_frame: &Vector3<f64>, centre: &Vector3<f64>) -> bool {
    if probe.sweep <= 0.0 {
        return true;
    }
    let r = libm::hypot(centre.x, centre.y).max(1e-15);
    let radial = (dir_in_probe_frame.x * centre.x + dir_in_probe_frame.y * centre.y) / r;
    let ang = libm::atan2(dir_in_probe_frame.z, radial);
    ang >= probe.lo - 1e-9 && ang <= probe.hi + 1e-9
}

/// Seeds on the ridge between two adjacent faces (cones or cylinders) of the other solid: where
/// the first harmonics of the two faces' penetrations are equal. The deepest point of a circle
/// crossing a convex edge lies there, often far from either face's own maximum (the rim dropping
/// off the chamfer into the bore: the chamfer's maximum is where the rim is lowest, in the free
/// bore, the wall's where it is highest, above the edge), so neither face's seed reaches it.
fn ridge_seeds(ci: &Circle, a: &Primitive, b: &Primitive) -> [Option<f64>; 2] {
    let p = ci.c.x * ci.e1.x + ci.c.y * ci.e1.y;
    let q = ci.c.x * ci.e2.x + ci.c.y * ci.e2.y;
    // δ_i ≈ K + α cos ψ + β sin ψ for a face through `o` with outward normal `n`
    let harmonic = |pr: &Primitive| match pr.shape {
        Shape::Segment { a: o, n, .. } if pr.as_plane().is_none() => Some((
            -n[0] * (ci.rho - o[0]) - n[1] * (ci.c.z - o[1]),
            -n[0] * p - n[1] * ci.rho * ci.e1.z,
            -n[0] * q,
        )),
        _ => None,
    };
    let (Some(ha), Some(hb)) = (harmonic(a), harmonic(b)) else {
        return [None, None];
    };
    let (dk, da, db) = (ha.0 - hb.0, ha.1 - hb.1, ha.2 - hb.2);
    let m = (da * da + db * db).sqrt();
    if m <= 1e-300 || dk.abs() >= m {
        return [None, None];
    }
    let phi = libm::atan2(db, da);
    let h = libm::acos(-dk / m);
    [Some(phi + h), Some(phi - h)]
}

/// Whether no point of the probe circle can be a contact: the whole circle is farther outside
/// the other solid than the refinement gate, or deeper inside than [`MAX_DEPTH`]. The signed
/// distance is 1-Lipschitz, so one evaluation at the centre of the circle's meridian disc bounds
/// it everywhere; every search of such a probe would end at the gate or the depth filter, so
/// skipping it changes no result (tens of µm of lateral offset against a 0.5 mm chamfer or the
/// bore's far end: most of the hole's edges during an insertion).
fn out_of_reach(probe: &Probe, ci: &Circle, other: &Profile) -> bool {
    let (r, z, h) = ci.meridian_bound();
    let sd = other.sd(r, z, 0.0, 0.0).sd;
    sd - h > probe.sweep + GATE || sd + h < probe.sweep - MAX_DEPTH
}

/// Candidates per probe: one per primitive, two ridge seeds per pair of adjacent primitives.
const MAX_CAND: usize = 16;
/// Cross seeds taken from the other part's contacts.
const MAX_CROSS: usize = 4;

/// All candidate contacts of one probe circle with the other solid: the per-primitive searches
/// ([`test_pair`], `warm` the last evaluation's deepest point per primitive) and the deepest
/// points from the ridge seeds between adjacent faces.
fn probe_candidates(
    probe: &Probe,
    ci: &Circle,
    other: &Profile,
    warm: impl Fn(usize) -> Option<f64>,
    cross: &[Vector3<f64>],
    out: &mut [Option<(Raw, usize)>; MAX_CAND],
) -> usize {
    let (mut seeds, mut ns) = ([0.0; MAX_SEEDS], 0);
    let mut n = 0;
    let np = other.prims.len();
    for qi in 0..np {
        for c in test_pair(probe, ci, other, qi, &mut seeds, &mut ns, warm(qi))
            .into_iter()
            .flatten()
        {
            if n < MAX_CAND {
                out[n] = Some(c);
                n += 1;
            }
        }
    }
    // ridge seeds between adjacent faces, then the other part's contact points of the last
    // evaluation (an edge–edge crossing is seen by both parts' probes; the other view locates
    // this one's deepest point)
    let ridges = (0..np.saturating_sub(1))
        .flat_map(|qi| ridge_seeds(ci, &other.prims[qi], &other.prims[qi + 1]))
        .flatten();
    let crossings = cross.iter().map(|x| {
        let d = x - ci.c;
        libm::atan2(d.dot(&ci.e2), d.dot(&ci.e1))
    });
    for psi0 in ridges.chain(crossings) {
        // a deepest point already found there (it converged from a nearby seed)
        if out[..n]
            .iter()
            .flatten()
            .any(|(r, _)| wrap(r.psi - psi0).abs() < SEED_MERGE)
        {
            continue;
        }
        if let Some(c) = deepest(ci, probe.sweep, other, psi0)
            && n < MAX_CAND
        {
            out[n] = Some(c);
            n += 1;
        }
    }
    n
}

/// Probe against one primitive of `other`: a distributed plane contact, or the deepest point
/// seeded from that primitive; returns the contact and the primitive it is attributed to.
/// Seeds within `SEED_MERGE` of one already refined for this probe are skipped (they converge to
/// the same deepest point).
fn test_pair(
    probe: &Probe,
    ci: &Circle,
    other: &Profile,
    qi: usize,
    seeds: &mut [f64; MAX_SEEDS],
    nseeds: &mut usize,
    warm: Option<f64>,
) -> [Option<(Raw, usize)>; 3] {
    let prim = &other.prims[qi];
    if let Some((z0, sigma, r_lo, r_hi)) = prim.as_plane() {
        let face = PlaneFace {
            z0,
            sigma,
            r_lo,
            r_hi,
        };
        plane(ci, probe.sweep, face, other, qi).map(|r| r.map(|r| (r, qi)))
    } else {
        // warm start from the last evaluation's deepest point on this pair, if any
        let psi0 = warm.unwrap_or_else(|| seed_angle(ci, &prim.shape));
        if seeds[..*nseeds]
            .iter()
            .any(|s| wrap(s - psi0).abs() < SEED_MERGE)
        {
            return [None; 3];
        }
        if *nseeds < MAX_SEEDS {
            seeds[*nseeds] = psi0;
            *nseeds += 1;
        }
        [deepest(ci, probe.sweep, other, psi0), None, None]
    }
}

/// Peg and hole geometry, ready for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactGeometry {
    /// the peg's meridian profile
    pub peg: Profile,
    /// the hole's meridian profile
    pub hole: Profile,
}

impl ContactGeometry {
    /// Geometry from the two profiles.
    pub fn new(peg: Profile, hole: Profile) -> ContactGeometry {
        ContactGeometry { peg, hole }
    }

    /// All contacts for the peg pose `peg_in_hole` (peg frame → hole frame).
    pub fn detect(&self, peg_in_hole: &Isometry3<f64>, out: &mut ContactSet) {
        // the previous set's deepest points seed the search (warm start, fewer Newton steps)
        let mut warm = [None; MAX_CONTACTS];
        for c in out.as_slice() {
            if !c.distributed {
                warm[usize::from(c.slot) % MAX_CONTACTS] = Some(c.psi);
            }
        }
        let hole_in_peg = peg_in_hole.inverse();
        // the last evaluation's contact points of each part's probes: cross seeds for the other's
        let (mut of_hole, mut nh_pts) = ([Vector3::zeros(); MAX_CROSS], 0); // hole frame
        let (mut of_peg, mut np_pts) = ([Vector3::zeros(); MAX_CROSS], 0); // peg frame
        for c in out.as_slice() {
            if c.peg_probe && np_pts < MAX_CROSS {
                of_peg[np_pts] = (hole_in_peg * Point3::from(c.point)).coords;
                np_pts += 1;
            } else if !c.peg_probe && nh_pts < MAX_CROSS {
                of_hole[nh_pts] = c.point;
                nh_pts += 1;
            }
        }
        out.len = 0;
        let (peg, hole) = (&self.peg, &self.hole);
        // peg probes against the hole (computed in the hole frame), then hole probes against
        // the peg (computed in the peg frame); slots count on from the peg's
        probe_side(
            ProbeSide {
                peg_probe: true,
                probes: peg,
                other: hole,
                probe_to_other: peg_in_hole,
                other_to_probe: &hole_in_peg,
                slot_base: 0,
                cross: &of_hole[..nh_pts],
            },
            &warm,
            out,
        );
        probe_side(
            ProbeSide {
                peg_probe: false,
                probes: hole,
                other: peg,
                probe_to_other: &hole_in_peg,
                other_to_probe: peg_in_hole,
                slot_base: peg.probes.len() * hole.prims.len(),
                cross: &of_peg[..np_pts],
            },
            &warm,
            out,
        );
        dedup(out);
    }
}

/// One part's probe circles against the other part, and where their contacts go.
struct ProbeSide<'a> {
    /// the probes are the peg's (else the hole's)
    peg_probe: bool,
    /// the part whose probes are tested
    probes: &'a Profile,
    /// the part they are tested against
    other: &'a Profile,
    /// probe part's frame → other part's frame
    probe_to_other: &'a Isometry3<f64>,
    /// other part's frame → probe part's frame
    other_to_probe: &'a Isometry3<f64>,
    /// first slot of this side's probe × primitive pairs
    slot_base: usize,
    /// the last evaluation's contact points of the other part's probes (this side's frame of
    /// computation, the other part's)
    cross: &'a [Vector3<f64>],
}

/// Every contact of one side's probes ([`ProbeSide`]), pushed to `out` in the hole frame with
/// the normal of the force on the peg. The search runs in the other part's frame: for the peg's
/// probes that is the hole frame already; the hole's probes' contacts are turned back into it,
/// and their normal (the peg's outward one, towards the hole) is reversed.
fn probe_side(side: ProbeSide<'_>, warm: &[Option<f64>; MAX_CONTACTS], out: &mut ContactSet) {
    let n_other = side.other.prims.len();
    for (pi, probe) in side.probes.probes.iter().enumerate() {
        let ci = Circle::new(probe, side.probe_to_other);
        if out_of_reach(probe, &ci, side.other) {
            continue;
        }
        let first_slot = side.slot_base + pi * n_other;
        let mut cand = [None; MAX_CAND];
        let n = probe_candidates(
            probe,
            &ci,
            side.other,
            |qi| warm[(first_slot + qi) % MAX_CONTACTS],
            side.cross,
            &mut cand,
        );
        for (raw, qa) in cand[..n].iter().flatten() {
            let dir_probe = side.other_to_probe.rotation * (-raw.normal);
            let point_probe = (side.other_to_probe * Point3::from(raw.point)).coords;
            if !sector_ok(probe, &dir_probe, &point_probe) {
                continue;
            }
            let (point, normal) = if side.peg_probe {
                (raw.point, raw.normal)
            } else {
                (point_probe, dir_probe)
            };
            push(
                out,
                GeomContact {
                    slot: (first_slot + qa) as u8,
                    peg_probe: side.peg_probe,
                    probe: pi as u8,
                    surface: side.other.prims[*qa].surface,
                    chamfer_probe: probe.chamfer,
                    depth: raw.depth,
                    point,
                    normal,
                    elastic: raw.elastic,
                    energy: raw.energy,
                    damp_weight: raw.damp_weight,
                    distributed: raw.distributed,
                    psi: raw.psi,
                },
            );
        }
    }
}

fn push(out: &mut ContactSet, mut c: GeomContact) {
    // two distinct deepest points of one probe on one primitive: the second gets a spare slot
    // (slots above the probe × primitive range), so each keeps its own friction spring
    if out.as_slice().iter().any(|o| o.slot == c.slot) {
        match (SPARE_SLOT..MAX_CONTACTS as u8).find(|s| out.as_slice().iter().all(|o| o.slot != *s))
        {
            Some(s) => c.slot = s,
            None => return,
        }
    }
    if out.len < MAX_CONTACTS {
        out.items[out.len] = c;
        out.len += 1;
    }
}

#[allow(clippy::needless_range_loop)] // pairwise passes over two parallel fixed arrays
fn dedup(out: &mut ContactSet) {
    let n = out.len;
    let mut keep = [true; MAX_CONTACTS];
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = (&out.items[i], &out.items[j]);
            if a.peg_probe == b.peg_probe {
                // one probe on two faces of a convex edge: the nearer face is the signed distance
                let same = a.probe == b.probe
                    && a.surface != Surface::HoleBottom
                    && b.surface != Surface::HoleBottom
                    && wrap(a.psi - b.psi).abs() < SAME_PLACE_RAD;
                if same {
                    if a.depth <= b.depth {
                        keep[j] = false;
                    } else {
                        keep[i] = false;
                    }
                }
            }
        }
    }
    // An edge–edge crossing is seen from both parts (a peg edge in a hole face and a hole edge in
    // a peg face at the same place): both views are kept. Each is a conservative penalty of its
    // own (force = −∇ of its ½kδ²), so the pair is locally twice as stiff but never creates
    // energy; blending or dropping one by distance would (the blend weight has no force).
    let mut w = 0;
    for i in 0..n {
        if keep[i] {
            out.items[w] = out.items[i];
            w += 1;
        }
    }
    out.len = w;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Chamfer, ChamferKind, PlantParams};
    use nalgebra::{Translation3, UnitQuaternion};
    use proptest::prelude::*;

    /// The reference parts with both chamfers of one kind (all three kinds are exercised).
    fn geometry(kind: u8) -> ContactGeometry {
        let mut parts = PlantParams::reference().parts;
        let ch = match kind {
            0 => Chamfer {
                kind: ChamferKind::None,
                size_m: 0.0,
                angle_deg: 45.0,
            },
            1 => Chamfer {
                kind: ChamferKind::Linear,
                size_m: 5e-4,
                angle_deg: 45.0,
            },
            _ => Chamfer {
                kind: ChamferKind::Rounded,
                size_m: 5e-4,
                angle_deg: 45.0,
            },
        };
        parts.peg_chamfer = ch;
        parts.hole_chamfer = ch;
        ContactGeometry::new(Profile::peg(&parts), Profile::hole(&parts))
    }

    /// A peg pose near the hole mouth or in the bore: lateral offset up to 0.4 mm, height from
    /// 3 mm into the bore to 1 mm above, tilt up to 1.5°.
    fn pose(x: f64, y: f64, z: f64, ax: f64, ay: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(ax, ay, 0.0),
        )
    }

    fn pose_strategy() -> impl Strategy<Value = Isometry3<f64>> {
        (
            -4e-4..4e-4f64,
            -4e-4..4e-4f64,
            -3e-3..1e-3f64,
            -0.026..0.026f64,
            -0.026..0.026f64,
        )
            .prop_map(|(x, y, z, ax, ay)| pose(x, y, z, ax, ay))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// The meridian disc holds every point of the circle (sampled every 0.5°).
        #[test]
        fn the_meridian_bound_holds_the_whole_circle(t in pose_strategy(), kind in 0u8..3) {
            let g = geometry(kind);
            for probe in &g.peg.probes {
                let ci = Circle::new(probe, &t);
                let (rc, zc, h) = ci.meridian_bound();
                for k in 0..720 {
                    let (x, _, _) = ci.at(f64::from(k) * PI / 360.0);
                    let (r, z) = ((x.x * x.x + x.y * x.y).sqrt(), x.z);
                    let d = ((r - rc).powi(2) + (z - zc).powi(2)).sqrt();
                    prop_assert!(d <= h * (1.0 + 1e-12) + 1e-15, "point {d} outside bound {h}");
                }
            }
        }

        /// The solids' signed distance is 1-Lipschitz in the meridian plane (what the skip
        /// relies on), checked on random point pairs within 1 mm of the mouth.
        #[test]
        fn the_signed_distance_is_one_lipschitz(
            kind in 0u8..3,
            a in (0.0095..0.0106f64, -1.5e-3..1e-3f64),
            b in (-3e-4..3e-4f64, -3e-4..3e-4f64),
        ) {
            let g = geometry(kind);
            for prof in [&g.peg, &g.hole] {
                let za = if std::ptr::eq(prof, &g.peg) { a.1 + 1e-3 } else { a.1 };
                let sa = prof.sd(a.0, za, 0.0, 0.0).sd;
                let sb = prof.sd(a.0 + b.0, za + b.1, 0.0, 0.0).sd;
                let dist = (b.0 * b.0 + b.1 * b.1).sqrt();
                prop_assert!((sa - sb).abs() <= dist * (1.0 + 1e-9) + 1e-15,
                    "|Δsd| {} > distance {dist}", (sa - sb).abs());
            }
        }

        /// A probe that `out_of_reach` skips would have produced no contact: its full search
        /// (every seed, with and without warm starts) finds nothing.
        #[test]
        fn a_skipped_probe_has_no_contact(t in pose_strategy(), kind in 0u8..3) {
            let g = geometry(kind);
            let inv = t.inverse();
            let sides = [(&g.peg, &g.hole, t), (&g.hole, &g.peg, inv)];
            for (own, other, tf) in sides {
                for probe in &own.probes {
                    let ci = Circle::new(probe, &tf);
                    if !out_of_reach(probe, &ci, other) {
                        continue;
                    }
                    let mut cand = [None; MAX_CAND];
                    let cross = [ci.c + ci.e1 * ci.rho, ci.c - ci.e2 * ci.rho];
                    let n = probe_candidates(probe, &ci, other, |_| None, &cross, &mut cand);
                    prop_assert!(cand[..n].iter().all(Option::is_none));
                    let n = probe_candidates(probe, &ci, other, |_| Some(1.0), &[], &mut cand);
                    prop_assert!(cand[..n].iter().all(Option::is_none));
                }
            }
        }
    }

    /// The skip fires in the state the plant spends most contact time in (else it would be dead
    /// weight), and only there: the chamfered peg 2 mm deep in the bore, 10 µm off centre. The
    /// edges that ride on the wall (the peg's chamfer/side edge, the hole's chamfer/bore edge) are
    /// searched; the chamfers' outer edges, 0.5 mm from the other part, are not.
    #[test]
    fn only_the_edges_away_from_the_wall_are_out_of_reach_in_the_bore() {
        let g = geometry(1);
        let t = pose(1e-5, 0.0, -2e-3, 0.0, 0.0);
        let inv = t.inverse();
        let reach = |own: &Profile, other: &Profile, tf: &Isometry3<f64>| -> Vec<bool> {
            own.probes
                .iter()
                .map(|p| !out_of_reach(p, &Circle::new(p, tf), other))
                .collect()
        };
        // peg: tip-face rim (r − w, 0), chamfer/side edge (r, h)
        assert_eq!(reach(&g.peg, &g.hole, &t), vec![false, true]);
        // hole: top-face rim (R + w, 0), chamfer/bore edge (R, −h)
        assert_eq!(reach(&g.hole, &g.peg, &inv), vec![false, true]);
    }
}
