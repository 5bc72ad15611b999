//! The global view: both machines in an orthographic view of W from the side and a little above,
//! drawn from their skeletons (the legs as they extend), with the two parts as solids.

use super::canvas::{Area, Drawn, color};
use crate::outputs::palette::{self, Rgb};
use host_plant::Skeleton;
use nalgebra::{Isometry3, Point3, Vector3};
use plotters::prelude::*;

/// The camera: screen axes in W and the pixel mapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// screen right, screen up (W, unit)
    ex: Vector3<f64>,
    ey: Vector3<f64>,
    /// pixels per metre
    k: f64,
    /// screen coordinates (m) of the panel's top-left corner
    left: f64,
    top: f64,
}

/// Azimuth and elevation of the camera \[rad\]: beside the 3-RCC's leg 1 and its x axis, a little
/// above the base plane.
const AZIMUTH: f64 = -0.95;
const ELEVATION: f64 = 0.24;

impl View {
    /// A view that fits `points` (W) into a `w` × `h` pixel panel with a margin.
    pub fn fit(points: impl Iterator<Item = Point3<f64>>, w: u32, h: u32, margin: f64) -> View {
        let (ca, sa, ce, se) = (
            AZIMUTH.cos(),
            AZIMUTH.sin(),
            ELEVATION.cos(),
            ELEVATION.sin(),
        );
        let ex = Vector3::new(-sa, ca, 0.0);
        let ey = Vector3::new(-se * ca, -se * sa, ce);
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            let (x, y) = (p.coords.dot(&ex), p.coords.dot(&ey));
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let (w, h) = (f64::from(w) - 2.0 * margin, f64::from(h) - 2.0 * margin);
        let k = (w / (x1 - x0).max(1e-6)).min(h / (y1 - y0).max(1e-6));
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        View {
            ex,
            ey,
            k,
            left: cx - 0.5 * (w + 2.0 * margin) / k,
            top: cy + 0.5 * (h + 2.0 * margin) / k,
        }
    }

    pub fn px(&self, p: &Point3<f64>) -> (i32, i32) {
        let (x, y) = (p.coords.dot(&self.ex), p.coords.dot(&self.ey));
        (
            ((x - self.left) * self.k).round() as i32,
            ((self.top - y) * self.k).round() as i32,
        )
    }
}

/// Every point of a skeleton, for fitting the view.
pub fn points(s: &Skeleton) -> Vec<Point3<f64>> {
    let (r, c) = (&s.rcc, &s.cpu);
    let mut v = Vec::with_capacity(24);
    v.extend(r.base_corners);
    v.extend(r.platform_corners);
    v.extend(r.limb_ends);
    v.extend(c.drives);
    v.extend(c.u_joints);
    v.push(Point3::from(s.peg.translation.vector));
    v
}

/// The convex hull (counter-clockwise) of pixel points.
pub fn hull(mut p: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    p.sort_unstable();
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (i32, i32), a: (i32, i32), b: (i32, i32)| {
        i64::from(a.0 - o.0) * i64::from(b.1 - o.1) - i64::from(a.1 - o.1) * i64::from(b.0 - o.0)
    };
    let mut h: Vec<(i32, i32)> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let pts: Box<dyn Iterator<Item = &(i32, i32)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in pts {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// A solid of revolution's silhouette: the hull of its end circles of `radius` at `z` (part
/// frame `pose`).
fn silhouette(view: &View, pose: &Isometry3<f64>, radius: f64, z: [f64; 2]) -> Vec<(i32, i32)> {
    let mut pts = Vec::with_capacity(64);
    for zz in z {
        for j in 0..32 {
            let a = std::f64::consts::TAU * f64::from(j) / 32.0;
            pts.push(view.px(&(pose * Point3::new(radius * a.cos(), radius * a.sin(), zz))));
        }
    }
    hull(pts)
}

/// The dimensions of the parts the view draws \[m\]: peg radius and length, hole part outer
/// radius and height below the mouth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartSizes {
    pub peg_radius: f64,
    pub peg_length: f64,
    pub hole_radius: f64,
    pub hole_outer: f64,
    pub hole_height: f64,
}

fn tint(c: Rgb, t: f64) -> RGBColor {
    let m = |x: u8| (f64::from(x) + (255.0 - f64::from(x)) * t).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// Draws both machines and the parts at skeleton `s`; `lw` scales line widths.
pub fn draw(area: &Area<'_>, view: &View, s: &Skeleton, parts: &PartSizes, lw: u32) -> Drawn {
    let px = |p: &Point3<f64>| view.px(p);
    let (r, c) = (&s.rcc, &s.cpu);
    let (rcc, cpu) = (color(palette::RCC), color(palette::CPU));
    let tri = |pts: &[Point3<f64>; 3]| pts.iter().map(px).collect::<Vec<_>>();
    // the wrist, under and behind the parts
    area.draw(&Polygon::new(
        tri(&c.u_joints),
        tint(palette::CPU, 0.6).filled(),
    ))?;
    for i in 0..3 {
        area.draw(&PathElement::new(
            vec![px(&c.drives[i]), px(&c.carriages[i])],
            cpu.stroke_width(4 * lw),
        ))?;
        area.draw(&PathElement::new(
            vec![px(&c.carriages[i]), px(&c.u_joints[i])],
            cpu.stroke_width(2 * lw),
        ))?;
        area.draw(&Circle::new(px(&c.drives[i]), 4 * lw, cpu.filled()))?;
    }
    // the 3-RCC
    area.draw(&Polygon::new(
        tri(&r.base_corners),
        tint(palette::RCC, 0.75).filled(),
    ))?;
    let mut outline = tri(&r.base_corners);
    outline.push(outline[0]);
    area.draw(&PathElement::new(outline, rcc.stroke_width(lw)))?;
    for i in 0..3 {
        area.draw(&PathElement::new(
            vec![px(&r.r_joints[i]), px(&r.limb_ends[i])],
            rcc.stroke_width(4 * lw),
        ))?;
        area.draw(&PathElement::new(
            vec![px(&r.limb_ends[i]), px(&r.platform_joints[i])],
            rcc.stroke_width(2 * lw),
        ))?;
        area.draw(&Circle::new(px(&r.r_joints[i]), 3 * lw, rcc.filled()))?;
    }
    area.draw(&Polygon::new(
        tri(&r.platform_corners),
        tint(palette::RCC, 0.45).filled(),
    ))?;
    // the parts
    let hole = silhouette(view, &s.hole, parts.hole_outer, [0.0, -parts.hole_height]);
    area.draw(&Polygon::new(hole, color(palette::STEEL).filled()))?;
    let mouth: Vec<(i32, i32)> = (0..=32)
        .map(|j| {
            let a = std::f64::consts::TAU * f64::from(j) / 32.0;
            let r = parts.hole_radius;
            px(&(s.hole * Point3::new(r * a.cos(), r * a.sin(), 0.0)))
        })
        .collect();
    area.draw(&PathElement::new(
        mouth,
        RGBColor(60, 60, 60).stroke_width(lw),
    ))?;
    let peg = silhouette(view, &s.peg, parts.peg_radius, [0.0, parts.peg_length]);
    area.draw(&Polygon::new(peg, color(palette::PEG).filled()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_and_its_centre_is_the_square() {
        let h = hull(vec![(0, 0), (2, 0), (2, 2), (0, 2), (1, 1), (1, 0)]);
        assert_eq!(h.len(), 4);
        for corner in [(0, 0), (2, 0), (2, 2), (0, 2)] {
            assert!(h.contains(&corner));
        }
    }

    #[test]
    fn a_fitted_view_keeps_every_point_inside_the_panel() {
        let pts = [
            Point3::new(0.6, 0.0, 0.38),
            Point3::new(-0.3, 0.5, 0.38),
            Point3::new(0.0, 0.0, -0.15),
        ];
        let v = View::fit(pts.iter().copied(), 400, 300, 10.0);
        for p in &pts {
            let (x, y) = v.px(p);
            assert!(
                (10..=390).contains(&x) && (10..=290).contains(&y),
                "{x} {y}"
            );
        }
    }
}
