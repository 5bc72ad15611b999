//! The peg and the hole part as drawn: their meridian outlines (r, z) from the contact model's own
//! solids (so the chamfers drawn are the ones the contact sees), and the outlines revolved into
//! triangle meshes for the 3-D scene. The hole part's outside (which the contact never touches)
//! is a drawing choice: a cylinder of [`hole_outer_radius`] with a floor under the bore.

use host_plant::contact::profile::Solid;
use host_plant::params::ChamferKind;

/// Points on a rounded chamfer's arc.
const ARC_STEPS: usize = 8;

/// The hole part's outer radius as drawn \[m\].
pub fn hole_outer_radius(r: f64, w: f64) -> f64 {
    (2.5 * r).max(r + w + 5e-3)
}

/// Points of the edge between `from` and `to`: the arc around `centre` for a rounded chamfer,
/// the straight chamfer otherwise (`from` itself is not included).
fn chamfer(kind: ChamferKind, from: [f64; 2], to: [f64; 2], centre: [f64; 2]) -> Vec<[f64; 2]> {
    if kind != ChamferKind::Rounded {
        return vec![to];
    }
    let ang = |p: [f64; 2]| (p[1] - centre[1]).atan2(p[0] - centre[0]);
    let (a0, a1) = (ang(from), ang(to));
    let rad = ((from[0] - centre[0]).powi(2) + (from[1] - centre[1]).powi(2)).sqrt();
    (1..=ARC_STEPS)
        .map(|i| {
            let a = a0 + (a1 - a0) * i as f64 / ARC_STEPS as f64;
            [centre[0] + rad * a.cos(), centre[1] + rad * a.sin()]
        })
        .collect()
}

/// The peg's meridian in its frame (z from the tip face into the peg): tip face, chamfer, side,
/// top, from the axis back to the axis.
pub fn peg_meridian(solid: &Solid) -> Vec<[f64; 2]> {
    let Solid::Peg {
        r,
        w,
        h,
        kind,
        length,
    } = *solid
    else {
        return Vec::new();
    };
    let mut m = vec![[0.0, 0.0], [r - w, 0.0]];
    if w > 0.0 || h > 0.0 {
        m.extend(chamfer(kind, [r - w, 0.0], [r, h], [r - w, h]));
    }
    m.extend([[r, length], [0.0, length]]);
    m
}

/// The hole part's meridian in the hole frame (z out of the hole, the bore below 0): from the
/// outer edge of the top face over the mouth's chamfer, down the bore to its bottom, and back
/// round the outside.
pub fn hole_meridian(solid: &Solid) -> Vec<[f64; 2]> {
    let Solid::Hole {
        r,
        w,
        h,
        kind,
        depth,
    } = *solid
    else {
        return Vec::new();
    };
    let outer = hole_outer_radius(r, w);
    let floor = -depth - 0.4 * depth.max(0.01);
    let mut m = vec![[outer, 0.0], [r + w, 0.0]];
    if w > 0.0 || h > 0.0 {
        m.extend(chamfer(kind, [r + w, 0.0], [r, -h], [r + w, -h]));
    }
    m.extend([[r, -depth], [0.0, -depth], [0.0, floor], [outer, floor]]);
    m
}

/// The surface of revolution of a meridian polyline about z, `steps` around: the vertices (ring
/// by ring, each ring at one meridian point) and the triangles' indices. Segments on the axis
/// give no triangles.
pub fn revolve(meridian: &[[f64; 2]], steps: usize) -> (Vec<[f64; 3]>, Vec<u32>) {
    let steps = steps.max(3);
    let mut points = Vec::with_capacity(meridian.len() * steps);
    for &[r, z] in meridian {
        for j in 0..steps {
            let a = std::f64::consts::TAU * j as f64 / steps as f64;
            points.push([r * a.cos(), r * a.sin(), z]);
        }
    }
    let mut indices = Vec::new();
    let at = |i: usize, j: usize| (i * steps + j % steps) as u32;
    for (i, seg) in meridian.windows(2).enumerate() {
        if seg[0][0] == 0.0 && seg[1][0] == 0.0 {
            continue;
        }
        for j in 0..steps {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if seg[0][0] != 0.0 {
                indices.extend([a, b, d]);
            }
            if seg[1][0] != 0.0 {
                indices.extend([b, c, d]);
            }
        }
    }
    (points, indices)
}

#[cfg(test)]
mod tests {
    use super::*;
    use host_plant::contact::Profile;
    use host_plant::params::{Chamfer, PlantParams};

    #[test]
    fn the_reference_hole_has_its_45_degree_chamfer_at_the_mouth() {
        let p = PlantParams::reference().parts;
        let m = hole_meridian(&Profile::hole(&p).solid);
        let (r, d) = (0.5 * p.hole_diameter_m, p.hole_depth_m);
        // top face → chamfer (0.5 mm × 45°: as wide as deep) → bore wall → bottom
        let near = |q: [f64; 2], want: [f64; 2]| (q[0] - want[0]).hypot(q[1] - want[1]) < 1e-12;
        assert!(near(m[1], [r + 5e-4, 0.0]), "{:?}", m[1]);
        assert!(near(m[2], [r, -5e-4]), "{:?}", m[2]);
        assert_eq!(m[3], [r, -d]);
        assert!(m.iter().all(|q| q[1] <= 0.0));
    }

    #[test]
    fn a_rounded_peg_edge_is_an_arc_of_its_radius() {
        let mut p = PlantParams::reference().parts;
        p.peg_chamfer = Chamfer {
            kind: ChamferKind::Rounded,
            size_m: 1e-3,
            angle_deg: 45.0,
        };
        let m = peg_meridian(&Profile::peg(&p).solid);
        let r = 0.5 * p.peg_diameter_m;
        let centre = [r - 1e-3, 1e-3];
        let on_arc = m
            .iter()
            .filter(|q| {
                let d = ((q[0] - centre[0]).powi(2) + (q[1] - centre[1]).powi(2)).sqrt();
                (d - 1e-3).abs() < 1e-12
            })
            .count();
        assert_eq!(on_arc, ARC_STEPS + 1);
    }

    #[test]
    fn a_revolved_meridian_closes_and_skips_the_axis() {
        let m = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let (pts, idx) = revolve(&m, 12);
        assert_eq!(pts.len(), 4 * 12);
        // bottom disc and top disc one triangle per step, the side two
        assert_eq!(idx.len(), (12 + 2 * 12 + 12) * 3);
        assert!(idx.iter().all(|&i| (i as usize) < pts.len()));
        assert!(
            pts[12..24]
                .iter()
                .all(|p| ((p[0].hypot(p[1])) - 1.0).abs() < 1e-12)
        );
    }
}
