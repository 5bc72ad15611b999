//! The close-up: a section through the hole axis, in the hole frame (the hole part stands still,
//! the peg moves), drawn to scale or with the lateral deviations exaggerated.
//!
//! The section plane holds the hole axis z and a horizontal direction u (hole frame); a point P
//! is drawn at (s, z) = (P·u, P·z). Both parts are solids of revolution about their axes, so the
//! hole part's section is the same in every such plane: the plane can turn with the peg's
//! deviation ([`plane_direction`]) and keep the contacts in it. Exaggerated by a gain X, the drawing maps lateral offsets
//! from the coaxial position through ψ(δ) = X·δ within the radial clearance c and δ ± (X − 1)·c
//! beyond it: the clearance (and every tilt inside it) is drawn X times wider, the parts
//! themselves at their true size, and a part touching the other still touches it in the drawing.
//! The peg is mapped rigidly at each height (its axis offset through ψ, its width unchanged), the
//! hole part's surfaces by their offset from the peg's radius.

use crate::recorder::ContactRecord;
use nalgebra::{Isometry3, Point3, Vector3};

/// A section of the two parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Peg meridian (ρ, ζ) in the peg frame.
    pub peg: Vec<[f64; 2]>,
    /// Hole part meridian (r, z) in the hole frame.
    pub hole: Vec<[f64; 2]>,
    pub peg_radius: f64,
    /// Radial clearance c.
    pub clearance: f64,
    /// Lateral gain X (1: to scale).
    pub gain: f64,
}

/// A contact as drawn: where (s, z) and the force's in-plane components (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnContact {
    pub at: [f64; 2],
    pub force: [f64; 2],
}

impl Section {
    /// ψ: a lateral offset from the coaxial position as drawn.
    pub fn lateral(&self, delta: f64) -> f64 {
        let c = self.clearance.max(0.0);
        if delta.abs() <= c {
            self.gain * delta
        } else {
            delta + delta.signum() * (self.gain - 1.0) * c
        }
    }

    /// The hole part's two halves (right, left) as drawn polygons.
    pub fn hole_halves(&self) -> [Vec<[f64; 2]>; 2] {
        let r0 = self.peg_radius;
        let right: Vec<[f64; 2]> = self
            .hole
            .iter()
            .map(|&[r, z]| {
                let s = if r >= r0 {
                    r0 + self.lateral(r - r0)
                } else {
                    r
                };
                [s, z]
            })
            .collect();
        let left = right.iter().map(|&[s, z]| [-s, z]).collect();
        [right, left]
    }

    /// A point of the peg at axis point `axis` offset by `off` (hole frame), as drawn in the
    /// plane of `u`.
    fn peg_point(&self, u: &Vector3<f64>, axis: &Vector3<f64>, off: &Vector3<f64>) -> [f64; 2] {
        [self.lateral(axis.dot(u)) + off.dot(u), axis.z + off.z]
    }

    /// The peg's outline as a drawn polygon, for the peg pose `peg` in the hole frame, in the
    /// plane of `u`.
    pub fn peg_outline(&self, u: &Vector3<f64>, peg: &Isometry3<f64>) -> Vec<[f64; 2]> {
        let c = peg.translation.vector;
        let a = peg.rotation * Vector3::z();
        // the in-plane unit ⟂ the peg axis: the direction of the peg's right side
        let n = u - a * u.dot(&a);
        let n = if n.norm() > 1e-12 { n.normalize() } else { *u };
        let right = self
            .peg
            .iter()
            .map(|&[rho, zeta]| self.peg_point(u, &(c + a * zeta), &(n * rho)));
        let left = self
            .peg
            .iter()
            .rev()
            .map(|&[rho, zeta]| self.peg_point(u, &(c + a * zeta), &(n * -rho)));
        right.chain(left).collect()
    }

    /// A contact (hole frame) as drawn in the plane of `u`, for the peg pose `peg` in the hole
    /// frame. A contact on the hole part's surfaces (at or beyond the peg's radius from the
    /// axis) is revolved into the plane: drawn at its true radius, on the side it is on, where the
    /// drawn hole part has that surface; its force's radial part turns with it. A contact nearer
    /// the axis (the tip face on the bore's bottom) is mapped with the peg at its height.
    pub fn contact(
        &self,
        u: &Vector3<f64>,
        peg: &Isometry3<f64>,
        c: &ContactRecord,
    ) -> DrawnContact {
        let p = Point3::from(c.point).coords;
        let f = Vector3::from(c.force);
        let h = Vector3::new(p.x, p.y, 0.0);
        let rho = h.norm();
        let r0 = self.peg_radius;
        if rho >= r0 && rho > 0.0 {
            let side = if p.dot(u) < 0.0 { -1.0 } else { 1.0 };
            let radial = f.dot(&(h / rho));
            return DrawnContact {
                at: [side * (r0 + self.lateral(rho - r0)), p.z],
                force: [side * radial, f.z],
            };
        }
        let tip = peg.translation.vector;
        let a = peg.rotation * Vector3::z();
        let zeta = if a.z.abs() > 1e-9 {
            (p.z - tip.z) / a.z
        } else {
            0.0
        };
        let axis = tip + a * zeta;
        DrawnContact {
            at: self.peg_point(u, &axis, &(p - axis)),
            force: [f.dot(u), f.z],
        }
    }
}

/// The section plane's horizontal direction for the peg pose `peg` (hole frame) and its
/// contacts: through the two contacts farthest apart around the axis (two-point contact), else
/// along the peg's deviation (the tip's offset plus the tilt over `reach`), else through the
/// contacts' side; turned to within 90° of `prev`, so the drawing does not flip between frames.
pub fn plane_direction(
    peg: &Isometry3<f64>,
    contacts: &[ContactRecord],
    reach: f64,
    prev: Option<Vector3<f64>>,
) -> Vector3<f64> {
    let horizontal = |v: &Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
    let pts: Vec<Vector3<f64>> = contacts
        .iter()
        .map(|c| horizontal(&Vector3::from(c.point)))
        .collect();
    let mut best = (0.0, Vector3::zeros());
    for (i, a) in pts.iter().enumerate() {
        for b in &pts[i + 1..] {
            let d = a - b;
            if d.norm() > best.0 {
                best = (d.norm(), d);
            }
        }
    }
    let mean: Vector3<f64> = pts.iter().sum();
    let radius = pts.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let deviation =
        horizontal(&peg.translation.vector) + horizontal(&(peg.rotation * Vector3::z())) * reach;
    let w = if best.0 > radius {
        best.1
    } else if deviation.norm() > 1e-9 {
        deviation
    } else {
        mean
    };
    let u = if w.norm() > 1e-12 {
        w.normalize()
    } else {
        prev.unwrap_or_else(Vector3::x)
    };
    match prev {
        Some(p) if u.dot(&p) < 0.0 => -u,
        _ => u,
    }
}

/// The lateral gain that draws the radial clearance about `target` wide: 1, 2 or 5 × 10ⁿ.
pub fn gain_for(clearance: f64, target: f64) -> f64 {
    if clearance <= 0.0 || target <= clearance {
        return 1.0;
    }
    let want = target / clearance;
    let decade = 10f64.powf(want.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|g| *g <= want)
        .unwrap_or(decade)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn section(gain: f64) -> Section {
        Section {
            peg: vec![[0.0, 0.0], [0.01, 0.0], [0.01, 0.05], [0.0, 0.05]],
            hole: vec![
                [0.03, 0.0],
                [0.010012, 0.0],
                [0.010012, -0.03],
                [0.0, -0.03],
            ],
            peg_radius: 0.01,
            clearance: 12e-6,
            gain,
        }
    }

    #[test]
    fn the_gap_map_scales_the_clearance_and_shifts_beyond_it() {
        let s = section(100.0);
        assert!((s.lateral(6e-6) - 6e-4).abs() < 1e-15);
        assert!((s.lateral(-12e-6) + 1.2e-3).abs() < 1e-15);
        // 0.1 mm off: the clearance × 100, the rest as it is
        assert!((s.lateral(1e-4) - (1e-4 + 99.0 * 12e-6)).abs() < 1e-15);
        assert_eq!(section(1.0).lateral(3e-4), 3e-4);
    }

    #[test]
    fn a_peg_against_the_wall_still_touches_it_when_exaggerated() {
        let s = section(100.0);
        // peg 12 µm to the right, upright, tip 5 mm down the bore
        let peg = Isometry3::from_parts(
            Translation3::new(12e-6, 0.0, -5e-3),
            UnitQuaternion::identity(),
        );
        let outline = s.peg_outline(&Vector3::x(), &peg);
        let right = outline.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
        let wall = s.hole_halves()[0][1][0];
        assert!((right - wall).abs() < 1e-12, "{right} vs {wall}");
        // a contact on that wall is drawn on it
        let c = ContactRecord {
            point: [0.010012, 0.0, -4e-3],
            force: [-3.0, 0.0, 1.0],
        };
        let d = s.contact(&Vector3::x(), &peg, &c);
        assert!((d.at[0] - wall).abs() < 1e-12);
        assert_eq!(d.force, [-3.0, 1.0]);
        // the same contact 60° round the axis is drawn there too, its force turned with it
        let (cs, sn) = (60f64.to_radians().cos(), 60f64.to_radians().sin());
        let turned = ContactRecord {
            point: [0.010012 * cs, 0.010012 * sn, -4e-3],
            force: [-3.0 * cs, -3.0 * sn, 1.0],
        };
        let d = s.contact(&Vector3::x(), &peg, &turned);
        assert!((d.at[0] - wall).abs() < 1e-12);
        assert!((d.force[0] + 3.0).abs() < 1e-12 && d.force[1] == 1.0);
    }

    #[test]
    fn a_tilt_inside_the_clearance_is_drawn_gain_times_steeper() {
        let s = section(100.0);
        let tilt = 2e-4; // rad, about y: the axis leans towards +x going up
        let peg = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, -0.02),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt),
        );
        let o = s.peg_outline(&Vector3::x(), &peg);
        // right side from the tip corner (index 1) to 20 mm up (index 2 is 50 mm up)
        let slope = (o[2][0] - o[1][0]) / (o[2][1] - o[1][1]);
        assert!((slope - 100.0 * tilt.tan()).abs() < 1e-3 * slope, "{slope}");
    }

    #[test]
    fn the_plane_holds_a_two_point_contacts_points_and_keeps_its_side() {
        let upright = Isometry3::identity();
        let at = |x: f64, y: f64, z: f64| ContactRecord {
            point: [x, y, z],
            force: [0.0; 3],
        };
        // tip corner on one side, rim on the other, 30° off the x axis
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let two = [
            at(-0.01 * c, -0.01 * s, -0.005),
            at(0.01 * c, 0.01 * s, 0.0),
        ];
        let u = plane_direction(&upright, &two, 0.03, None);
        assert!((u.x.abs() - c).abs() < 1e-12 && (u.y.abs() - s).abs() < 1e-12);
        let flipped = plane_direction(&upright, &two, 0.03, Some(-u));
        assert!((flipped + u).norm() < 1e-12);
        // one contact: the plane through it
        let one = [at(0.0, 0.01, -0.001)];
        assert!((plane_direction(&upright, &one, 0.03, None) - Vector3::y()).norm() < 1e-12);
        // none: along the tip's offset
        let off = Isometry3::translation(-2e-5, 0.0, 0.01);
        assert!((plane_direction(&off, &[], 0.03, None) + Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn gains_are_round_numbers() {
        assert_eq!(gain_for(12e-6, 1.5e-3), 100.0);
        assert_eq!(gain_for(5e-6, 1.5e-3), 200.0);
        assert_eq!(gain_for(30e-6, 1.5e-3), 50.0);
        assert_eq!(gain_for(1e-3, 1.5e-3), 1.0);
    }
}
