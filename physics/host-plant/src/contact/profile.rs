//! The two parts as solids of revolution, described in their meridian half-plane (r, z):
//! boundary primitives (line segments and circular arcs, each with the outward normal of its
//! solid) and probe circles (the solid's convex edges: sharp vertices, or the centre circle of a
//! rounded edge with its radius). The 3-D distance of a point to a solid of revolution equals the
//! 2-D distance of its meridian coordinates to the meridian region, so these descriptions are exact.
//!
//! Peg frame: origin at the tip-face centre, z along the axis into the peg (ζ ≥ 0 is the peg).
//! Hole frame: origin at the mouth centre, z out of the hole (the bore is z ∈ [−depth, 0]).
use crate::params::{ChamferKind, PartsParams};

/// Which surface a primitive is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Surface {
    /// hole part's top face (around the mouth)
    HoleTop,
    /// hole chamfer (cone or fillet)
    HoleChamfer,
    /// bore wall
    HoleWall,
    /// bore bottom
    HoleBottom,
    /// peg tip face
    PegTip,
    /// peg chamfer (cone or fillet)
    PegChamfer,
    /// peg side
    PegSide,
}

/// A boundary piece in the meridian half-plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// segment from `a` to `b` (r, z); `n` = outward unit normal; `b` may have r = ∞ (plane).
    Segment {
        /// start
        a: [f64; 2],
        /// end
        b: [f64; 2],
        /// outward normal
        n: [f64; 2],
    },
    /// arc around `c` with radius `rad`, material inside, valid for outward directions within
    /// the angular sector [lo, hi] (rad, atan2(z, r) of the direction).
    Arc {
        /// centre
        c: [f64; 2],
        /// radius
        rad: f64,
        /// sector start
        lo: f64,
        /// sector end
        hi: f64,
    },
}

/// A boundary primitive of a solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Primitive {
    /// what it is
    pub surface: Surface,
    /// its shape
    pub shape: Shape,
}

impl Primitive {
    /// A plane ⟂ the axis (handled as a distributed contact): (z, σ, r_lo, r_hi), sd = σ(z − z0).
    pub fn as_plane(&self) -> Option<(f64, f64, f64, f64)> {
        match self.shape {
            Shape::Segment { a, b, n } if n[0] == 0.0 => {
                let (lo, hi) = if a[0] <= b[0] {
                    (a[0], b[0])
                } else {
                    (b[0], a[0])
                };
                Some((a[1], n[1], lo, hi))
            }
            _ => None,
        }
    }
}

/// A convex edge of a solid: a circle of radius `r` at height `z` on the axis, swept by a sphere of
/// radius `sweep` (0 for a sharp edge), contacting only in outward directions within [lo, hi].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// circle radius
    pub r: f64,
    /// axial position
    pub z: f64,
    /// sphere radius (rounded edges)
    pub sweep: f64,
    /// outward directions allowed (rounded edges), atan2(z, r)
    pub lo: f64,
    /// outward directions allowed
    pub hi: f64,
    /// belongs to a chamfer (the vertex at the chamfer's far end or a fillet)
    pub chamfer: bool,
}

/// Meridian description of one part.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// boundary primitives
    pub prims: Vec<Primitive>,
    /// convex edges
    pub probes: Vec<Probe>,
    /// the solid's extent, for the inside test
    pub solid: Solid,
}

/// The meridian region of a part (for the inside test of the signed distance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// ζ ∈ (0, length), ρ < radius(ζ)
    Peg {
        /// radius
        r: f64,
        /// chamfer radial width, axial length, kind
        w: f64,
        /// chamfer axial length
        h: f64,
        /// chamfer kind
        kind: ChamferKind,
        /// peg length
        length: f64,
    },
    /// z < −depth, or z < 0 and r > radius(z)
    Hole {
        /// bore radius
        r: f64,
        /// chamfer radial width
        w: f64,
        /// chamfer axial length
        h: f64,
        /// chamfer kind
        kind: ChamferKind,
        /// bore depth
        depth: f64,
    },
}

/// Signed distance of a meridian point to a solid: value (negative inside), outward gradient,
/// the curvature term (r′, z′)ᵀ H (r′, z′) for a direction (r′, z′), and the nearest primitive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdEval {
    /// signed distance
    pub sd: f64,
    /// gradient (outward normal at the nearest point)
    pub g: [f64; 2],
    /// second-derivative term along the given direction
    pub hq: f64,
    /// index of the nearest primitive
    pub prim: usize,
}

impl Solid {
    /// Whether a meridian point is inside the material.
    pub fn inside(&self, r: f64, z: f64) -> bool {
        match *self {
            Solid::Peg {
                r: rp,
                w,
                h,
                kind,
                length,
            } => {
                if !(z > 0.0 && z < length) {
                    return false;
                }
                let rad = if z >= h {
                    rp
                } else {
                    match kind {
                        ChamferKind::None => rp,
                        ChamferKind::Linear => rp - w + z * w / h,
                        ChamferKind::Rounded => {
                            rp - w + (w * w - (w - z) * (w - z)).max(0.0).sqrt()
                        }
                    }
                };
                r < rad
            }
            Solid::Hole {
                r: rh,
                w,
                h,
                kind,
                depth,
            } => {
                if z < -depth {
                    return true;
                }
                if z >= 0.0 {
                    return false;
                }
                let rad = if z <= -h {
                    rh
                } else {
                    match kind {
                        ChamferKind::None => rh,
                        ChamferKind::Linear => rh + (z + h) * w / h,
                        ChamferKind::Rounded => {
                            rh + w - (w * w - (z + w) * (z + w)).max(0.0).sqrt()
                        }
                    }
                };
                r > rad
            }
        }
    }
}

impl Profile {
    /// Exact signed distance of the meridian point (r, z) to this solid; (rd, zd) is the direction
    /// for the curvature term.
    pub fn sd(&self, r: f64, z: f64, rd: f64, zd: f64) -> SdEval {
        let inside = self.solid.inside(r, z);
        let sign = if inside { -1.0 } else { 1.0 };
        let mut best = SdEval {
            sd: f64::INFINITY,
            g: [0.0, 1.0],
            hq: 0.0,
            prim: 0,
        };
        // nearest primitive by squared distance; the gradient and curvature for that one only
        let mut nearest = None;
        let mut best_d2 = f64::INFINITY;
        for (i, p) in self.prims.iter().enumerate() {
            let (q, vertex_like, arc) = nearest_point(&p.shape, r, z);
            let (dr, dz) = (r - q[0], z - q[1]);
            let d2 = dr * dr + dz * dz;
            if d2 < best_d2 {
                best_d2 = d2;
                nearest = Some((i, dr, dz, vertex_like, arc));
            }
        }
        if let Some((i, dr, dz, vertex_like, arc)) = nearest {
            let d = best_d2.sqrt();
            let g = if d > 1e-15 {
                [sign * dr / d, sign * dz / d]
            } else {
                // on the surface: the primitive's own outward normal
                outward(&self.prims[i].shape, r, z)
            };
            let along = rd * g[0] + zd * g[1];
            let hq = match arc {
                Some(dist_c) if !vertex_like => {
                    (rd * rd + zd * zd - along * along) / dist_c.max(1e-15)
                }
                _ if vertex_like => sign * (rd * rd + zd * zd - along * along) / d.max(1e-15),
                _ => 0.0,
            };
            best = SdEval {
                sd: sign * d,
                g,
                hq,
                prim: i,
            };
        }
        best
    }
}

impl Profile {
    /// Distance of the meridian point (r, z) to primitive `i` alone and the unit direction from
    /// its nearest point to (r, z) (the primitive's own normal when on it).
    pub fn prim_distance(&self, i: usize, r: f64, z: f64) -> (f64, [f64; 2]) {
        let shape = &self.prims[i].shape;
        let (q, _, _) = nearest_point(shape, r, z);
        let (dr, dz) = (r - q[0], z - q[1]);
        let d = (dr * dr + dz * dz).sqrt();
        if d > 1e-15 {
            (d, [dr / d, dz / d])
        } else {
            (d, outward(shape, r, z))
        }
    }
}

/// Nearest point of a primitive to (r, z); whether it is an end point; for arcs the distance to
/// the centre.
fn nearest_point(shape: &Shape, r: f64, z: f64) -> ([f64; 2], bool, Option<f64>) {
    match *shape {
        Shape::Segment { a, b, .. } => {
            if b[0].is_infinite() {
                // ray from a along +r
                return if r <= a[0] {
                    (a, true, None)
                } else {
                    ([r, a[1]], false, None)
                };
            }
            let (tx, tz) = (b[0] - a[0], b[1] - a[1]);
            let t = ((r - a[0]) * tx + (z - a[1]) * tz) / (tx * tx + tz * tz);
            if t <= 0.0 {
                (a, true, None)
            } else if t >= 1.0 {
                (b, true, None)
            } else {
                ([a[0] + t * tx, a[1] + t * tz], false, None)
            }
        }
        Shape::Arc { c, rad, lo, hi } => {
            let (dr, dz) = (r - c[0], z - c[1]);
            let ang = libm::atan2(dz, dr);
            let dc = (dr * dr + dz * dz).sqrt();
            if ang >= lo && ang <= hi {
                (
                    [c[0] + rad * libm::cos(ang), c[1] + rad * libm::sin(ang)],
                    false,
                    Some(dc),
                )
            } else {
                // the nearer sector end
                let pa = [c[0] + rad * libm::cos(lo), c[1] + rad * libm::sin(lo)];
                let pb = [c[0] + rad * libm::cos(hi), c[1] + rad * libm::sin(hi)];
                let da = libm::hypot(r - pa[0], z - pa[1]);
                let db = libm::hypot(r - pb[0], z - pb[1]);
                (if da <= db { pa } else { pb }, true, None)
            }
        }
    }
}

fn outward(shape: &Shape, r: f64, z: f64) -> [f64; 2] {
    match *shape {
        Shape::Segment { n, .. } => n,
        Shape::Arc { c, .. } => {
            let (dr, dz) = (r - c[0], z - c[1]);
            let d = libm::hypot(dr, dz).max(1e-15);
            [dr / d, dz / d]
        }
    }
}

const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;
const PI: f64 = std::f64::consts::PI;

fn unit(x: f64, y: f64) -> [f64; 2] {
    let n = libm::hypot(x, y);
    [x / n, y / n]
}

impl Profile {
    /// The peg: tip face, chamfer, side (peg frame).
    pub fn peg(p: &PartsParams) -> Profile {
        let rp = 0.5 * p.peg_diameter_m;
        let top = p.peg_length_m;
        let (w, h) = p.peg_chamfer.width_height();
        let mut prims = vec![Primitive {
            surface: Surface::PegTip,
            shape: Shape::Segment {
                a: [0.0, 0.0],
                b: [rp - w, 0.0],
                n: [0.0, -1.0],
            },
        }];
        let mut probes = Vec::new();
        match p.peg_chamfer.kind {
            ChamferKind::None => probes.push(sharp(rp, 0.0, false)),
            ChamferKind::Linear => {
                prims.push(Primitive {
                    surface: Surface::PegChamfer,
                    shape: Shape::Segment {
                        a: [rp - w, 0.0],
                        b: [rp, h],
                        n: unit(h, -w),
                    },
                });
                probes.push(sharp(rp - w, 0.0, true));
                probes.push(sharp(rp, h, true));
            }
            ChamferKind::Rounded => {
                prims.push(Primitive {
                    surface: Surface::PegChamfer,
                    shape: Shape::Arc {
                        c: [rp - w, w],
                        rad: w,
                        lo: -HALF_PI,
                        hi: 0.0,
                    },
                });
                probes.push(Probe {
                    r: rp - w,
                    z: w,
                    sweep: w,
                    lo: -HALF_PI,
                    hi: 0.0,
                    chamfer: true,
                });
            }
        }
        prims.push(Primitive {
            surface: Surface::PegSide,
            shape: Shape::Segment {
                a: [rp, h],
                b: [rp, top],
                n: [1.0, 0.0],
            },
        });
        let solid = Solid::Peg {
            r: rp,
            w,
            h,
            kind: p.peg_chamfer.kind,
            length: top,
        };
        Profile {
            prims,
            probes,
            solid,
        }
    }

    /// The hole: top face, chamfer, wall, bottom (hole frame).
    pub fn hole(p: &PartsParams) -> Profile {
        let rh = 0.5 * p.hole_diameter_m;
        let depth = p.hole_depth_m;
        let (w, h) = p.hole_chamfer.width_height();
        let mut prims = vec![Primitive {
            surface: Surface::HoleTop,
            shape: Shape::Segment {
                a: [rh + w, 0.0],
                b: [f64::INFINITY, 0.0],
                n: [0.0, 1.0],
            },
        }];
        let mut probes = Vec::new();
        match p.hole_chamfer.kind {
            ChamferKind::None => probes.push(sharp(rh, 0.0, false)),
            ChamferKind::Linear => {
                prims.push(Primitive {
                    surface: Surface::HoleChamfer,
                    shape: Shape::Segment {
                        a: [rh, -h],
                        b: [rh + w, 0.0],
                        n: unit(-h, w),
                    },
                });
                probes.push(sharp(rh + w, 0.0, true));
                probes.push(sharp(rh, -h, true));
            }
            ChamferKind::Rounded => {
                prims.push(Primitive {
                    surface: Surface::HoleChamfer,
                    shape: Shape::Arc {
                        c: [rh + w, -w],
                        rad: w,
                        lo: HALF_PI,
                        hi: PI,
                    },
                });
                probes.push(Probe {
                    r: rh + w,
                    z: -w,
                    sweep: w,
                    lo: HALF_PI,
                    hi: PI,
                    chamfer: true,
                });
            }
        }
        prims.push(Primitive {
            surface: Surface::HoleWall,
            shape: Shape::Segment {
                a: [rh, -depth],
                b: [rh, -h],
                n: [-1.0, 0.0],
            },
        });
        prims.push(Primitive {
            surface: Surface::HoleBottom,
            shape: Shape::Segment {
                a: [0.0, -depth],
                b: [rh, -depth],
                n: [0.0, 1.0],
            },
        });
        let solid = Solid::Hole {
            r: rh,
            w,
            h,
            kind: p.hole_chamfer.kind,
            depth,
        };
        Profile {
            prims,
            probes,
            solid,
        }
    }
}

fn sharp(r: f64, z: f64, chamfer: bool) -> Probe {
    Probe {
        r,
        z,
        sweep: 0.0,
        lo: -PI,
        hi: PI,
        chamfer,
    }
}
