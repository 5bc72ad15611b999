//! Contact geometry for every edge preparation (none, linear or rounded chamfer on the peg, the
//! hole, or both): a peg offset laterally by e is lowered kinematically along the hole axis and
//! the first touch must happen at the closed-form height of the touching features, with the
//! closed-form contact normal.
mod support;
use host_plant::contact::{ContactGeometry, ContactSet, Profile, Surface};
use host_plant::params::{Chamfer, ChamferKind, PartsParams};
use nalgebra::Vector3;
use support::*;

fn parts(peg: Chamfer, hole: Chamfer) -> PartsParams {
    let mut p = sharp_parts();
    p.peg_chamfer = peg;
    p.hole_chamfer = hole;
    p
}

fn linear(size: f64) -> Chamfer {
    Chamfer {
        kind: ChamferKind::Linear,
        size_m: size,
        angle_deg: 45.0,
    }
}

fn rounded(size: f64) -> Chamfer {
    Chamfer {
        kind: ChamferKind::Rounded,
        size_m: size,
        angle_deg: 45.0,
    }
}

/// Tip height (hole frame) of the first contact when lowering an upright peg offset by `e` in +x.
fn first_touch(p: &PartsParams, e: f64) -> (f64, ContactSet) {
    let g = ContactGeometry::new(Profile::peg(p), Profile::hole(p));
    let mut set = ContactSet::default();
    let touching = |z: f64, set: &mut ContactSet| {
        g.detect(&peg_pose(Vector3::new(e, 0.0, z), 0.0), set);
        set.len > 0
    };
    let (mut hi, mut lo) = (2e-3, -3e-3);
    assert!(!touching(hi, &mut set) && touching(lo, &mut set));
    for _ in 0..80 {
        let mid = 0.5 * (hi + lo);
        if touching(mid, &mut set) {
            lo = mid
        } else {
            hi = mid
        }
    }
    touching(lo, &mut set);
    (0.5 * (hi + lo), set)
}

const E: f64 = 0.2e-3;

#[test]
fn no_chamfer_lands_on_the_top_face() {
    let p = parts(Chamfer::NONE, Chamfer::NONE);
    let (z, set) = first_touch(&p, E);
    assert!(z.abs() < 1e-12, "{z}");
    assert!(
        set.as_slice()
            .iter()
            .any(|c| matches!(c.surface, Surface::HoleTop | Surface::PegTip))
    );
}

#[test]
fn hole_linear_chamfer_meets_the_peg_rim() {
    // rim point at r = r_p + e meets the 45° cone r = R + (z + h): z = r_p + e − R − h
    let c = 0.5e-3;
    let p = parts(Chamfer::NONE, linear(c));
    let (rp, rh) = (0.5 * p.peg_diameter_m, 0.5 * p.hole_diameter_m);
    let (z, set) = first_touch(&p, E);
    let expect = rp + E - rh - c;
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
    let n = set.as_slice()[0].normal;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((n - Vector3::new(-s, 0.0, s)).norm() < 1e-6, "{n:?}");
    assert_eq!(set.as_slice()[0].surface, Surface::HoleChamfer);
}

#[test]
fn hole_rounded_chamfer_meets_the_peg_rim() {
    // fillet centred (R + w, −w), radius w: (r_p + e − R − w)² + (z + w)² = w²
    let w = 0.5e-3;
    let p = parts(Chamfer::NONE, rounded(w));
    let (rp, rh) = (0.5 * p.peg_diameter_m, 0.5 * p.hole_diameter_m);
    let (z, set) = first_touch(&p, E);
    let dr = rh + w - rp - E;
    let expect = -w + (w * w - dr * dr).sqrt();
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
    let n = set.as_slice()[0].normal;
    let expect_n = Vector3::new(-dr, 0.0, expect + w) / w;
    assert!((n - expect_n).norm() < 1e-5, "{n:?} vs {expect_n:?}");
}

#[test]
fn peg_linear_chamfer_meets_the_hole_edge() {
    // hole edge (R, 0) at R − e from the peg axis meets the peg cone ρ = r_p − w + ζ: ζ = R − e − r_p + w
    let c = 0.5e-3;
    let p = parts(linear(c), Chamfer::NONE);
    let (rp, rh) = (0.5 * p.peg_diameter_m, 0.5 * p.hole_diameter_m);
    let (z, set) = first_touch(&p, E);
    let expect = -(rh - E - rp + c);
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
    assert_eq!(set.as_slice()[0].surface, Surface::PegChamfer);
}

#[test]
fn peg_rounded_chamfer_meets_the_hole_edge() {
    // peg fillet centred (r_p − w, w) (peg frame), radius w; hole edge at ρ = R − e:
    // (R − e − r_p + w)² + (ζ − w)² = w², touching from below: ζ = w − √(w² − (R − e − r_p + w)²)
    let w = 0.5e-3;
    let p = parts(rounded(w), Chamfer::NONE);
    let (rp, rh) = (0.5 * p.peg_diameter_m, 0.5 * p.hole_diameter_m);
    let (z, _) = first_touch(&p, E);
    let dr = rh - E - rp + w;
    let expect = -(w - (w * w - dr * dr).sqrt());
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
}

#[test]
fn both_linear_chamfers_meet_face_to_face() {
    // parallel 45° cones: peg r − z = r_p − w_p + e − z_tip, hole r − z = R + h_h
    let (cp, ch) = (0.3e-3, 0.5e-3);
    let p = parts(linear(cp), linear(ch));
    let (rp, rh) = (0.5 * p.peg_diameter_m, 0.5 * p.hole_diameter_m);
    let (z, set) = first_touch(&p, E);
    let expect = rp - cp + E - rh - ch;
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for c in set.as_slice() {
        assert!(
            (c.normal - Vector3::new(-s, 0.0, s)).norm() < 1e-6,
            "{:?}",
            c.normal
        );
    }
}

#[test]
fn both_rounded_chamfers_meet_at_the_centre_distance() {
    // two fillets touch when their centres are w_p + w_h apart in the meridian plane (offset side)
    let (wp, wh) = (0.3e-3, 0.5e-3);
    let p = parts(rounded(wp), rounded(wh));
    let (rp, rh) = (0.5 * p.peg_diameter_m, 0.5 * p.hole_diameter_m);
    let (z, _) = first_touch(&p, E);
    // peg fillet centre (hole frame, offset side): (r_p − w_p + e, z + w_p); hole: (R + w_h, −w_h)
    let dr = rh + wh - (rp - wp + E);
    let dz = ((wp + wh).powi(2) - dr * dr).sqrt();
    let expect = -wh + dz - wp;
    assert!((z - expect).abs() < 1e-9, "{z} vs {expect}");
}
