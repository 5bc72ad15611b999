//! 3-CPU: reference geometry, Euler convention, IK against the leg geometry (with the corrected
//! sign of a₃), the leg-chain constraints, det J_s, the singular orientation, and the closed-form
//! DK's eight solutions with exactly one working mode.
#![allow(clippy::needless_range_loop)] // leg loops index several per-leg arrays
mod kin_support;
use firmware_cpu::kinematics::{self as k, CpuGeometry};
use kin_support as r;
use nalgebra::{Matrix3, Vector3};

const G: CpuGeometry = CpuGeometry::REFERENCE;

fn v32(x: f64, y: f64, z: f64) -> Vector3<f32> {
    Vector3::new(x as f32, y as f32, z as f32)
}

#[test]
fn reference_geometry_is_the_spec_cell() {
    assert_eq!((G.c, G.d), (0.15, 0.10));
    assert!((G.ball_max as f64 - r::BALL_DEG.to_radians()).abs() < 1e-7);
    assert!((G.det_min as f64 - r::DET_MIN).abs() < 1e-7);
    assert!((G.stroke.0 as f64 - r::STROKE.0).abs() < 1e-7);
    assert!((G.stroke.1 as f64 - r::STROKE.1).abs() < 1e-7);
}

#[test]
fn euler_convention_and_inverse() {
    for a in [-80.0f64, -30.0, 0.0, 12.5, 45.0, 89.0] {
        for b in [-85.0f64, -20.0, 0.0, 33.0, 70.0] {
            for c in [-170.0f64, -45.0, 0.0, 5.0, 60.0, 179.0] {
                let e = Vector3::new(a.to_radians(), b.to_radians(), c.to_radians());
                let want = r::euler(&e);
                let got = k::rotation_from_euler(&v32(e.x, e.y, e.z));
                assert!((r::to64(&got) - want).amax() < 1e-6, "R({a},{b},{c})");
                let back = k::euler_from_rotation(&r::to32(&want));
                let wrap = |x: f64| {
                    (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI
                };
                for i in 0..3 {
                    assert!(
                        wrap(back[i] as f64 - e[i]).abs() < 2e-5,
                        "euler({a},{b},{c}) -> {back:?}"
                    );
                }
            }
        }
    }
    // Gimbal lock: β = ±90° gives finite angles that rebuild the same rotation.
    for b in [90.0f64, -90.0] {
        let want = r::euler(&Vector3::new(0.3, b.to_radians(), -0.2));
        let back = k::euler_from_rotation(&r::to32(&want));
        let re = r::euler(&back.map(|x| x as f64));
        assert!((re - want).amax() < 1e-5);
    }
}

#[test]
fn home_pose() {
    let a = k::inverse(&G, &Matrix3::identity()).unwrap();
    assert_eq!(a, [0.15, 0.15, 0.15]);
    let j = k::jacobian(&G, &Matrix3::identity());
    let want = Matrix3::new(0.0, 0.0, 0.1, 0.1, 0.0, 0.0, 0.0, 0.1, 0.0);
    assert!((j - want).amax() < 1e-7);
    assert!((k::jacobian_det_ratio(&Matrix3::identity()) - 1.0).abs() < 1e-7);
}

#[test]
fn inverse_matches_the_leg_geometry_with_the_corrected_a3() {
    let mut ocr_differs = false;
    for rm in r::grid(12, 6, 5) {
        let want = r::ik(&rm);
        let got = k::inverse(&G, &r::to32(&rm)).unwrap();
        for i in 0..3 {
            assert!(
                (got[i] as f64 - want[i]).abs() < 2e-8 + 1e-7 * want[i],
                "a_{i}"
            );
        }
        // The OCR's a₃ = c + d(−cα sβ cγ − sα sγ) disagrees with the geometry off-axis.
        let e = k::euler_from_rotation(&r::to32(&rm)).map(|x| x as f64);
        let (sa, ca, sb, sg, cg) = (e.x.sin(), e.x.cos(), e.y.sin(), e.z.sin(), e.z.cos());
        let a3_ocr = r::C + r::D * (-ca * sb * cg - sa * sg);
        let a3_fixed = r::C + r::D * (ca * sb * cg - sa * sg);
        assert!((a3_fixed - want[2]).abs() < 1e-6);
        ocr_differs |= (a3_ocr - want[2]).abs() > 1e-3;
    }
    assert!(ocr_differs);
}

#[test]
fn leg_chain_constraints() {
    // U joint B_i = d·R·b_i: at distance d from P, in the leg plane e_iᵀx = a_i − c, and the
    // platform frame is orthonormal.
    for rm in r::grid(8, 4, 3) {
        let a = k::inverse(&G, &r::to32(&rm)).unwrap();
        for i in 0..3 {
            let bi = r::joint(&rm, i);
            assert!((bi.norm() - r::D).abs() < 1e-12);
            assert!((r::e(i).dot(&bi) - (a[i] as f64 - r::C)).abs() < 5e-8);
        }
    }
}

#[test]
fn determinant_closed_form_and_singularities() {
    let mut min_ball = f64::INFINITY;
    for rm in r::grid(24, 12, 6) {
        let fd = r::det_ratio(&rm);
        let got = k::jacobian_det_ratio(&r::to32(&rm)) as f64;
        assert!((got - fd).abs() < 1e-6, "{got} vs {fd}");
        assert!((k::jacobian(&G, &r::to32(&rm)).determinant() as f64 / 1e-3 - fd).abs() < 1e-5);
        min_ball = min_ball.min(fd);
    }
    eprintln!("CPU min det J_s/d^3 over the 30 deg ball: {min_ball:.4}");
    assert!(
        min_ball >= r::DET_MIN,
        "the 30° ball must clear the det floor"
    );
    // The nearest singular orientation: 60° about (1,1,1)/√3; and 90° about a frame axis.
    let s60 = r::expm(&(Vector3::new(1.0, 1.0, 1.0).normalize() * 60f64.to_radians()));
    assert!(r::det_ratio(&s60).abs() < 1e-9);
    assert!((k::jacobian_det_ratio(&r::to32(&s60)) as f64).abs() < 1e-6);
    assert!(
        (k::jacobian_det_ratio(&r::to32(&r::rx(std::f64::consts::FRAC_PI_2))) as f64).abs() < 1e-6
    );
}

/// Closed-form candidates of `rm`: (number of real solutions, number in the working mode); every
/// candidate must reproduce the slides and the working-mode one must be `rm`.
fn candidates(rm: &Matrix3<f64>) -> (usize, usize) {
    let a = r::ik(rm);
    let cands = k::forward_candidates(&G, &r::a32(a)).unwrap();
    let sols: Vec<_> = cands.iter().flatten().collect();
    let mut working = 0;
    for e in &sols {
        let re = r::euler(&e.map(|x| x as f64));
        let ae = r::ik(&re);
        for i in 0..3 {
            assert!(
                (ae[i] - a[i]).abs() < 1e-5,
                "candidate does not reproduce a"
            );
        }
        let in_mode =
            e.iter().all(|x| x.abs() < std::f32::consts::FRAC_PI_2) && r::det_ratio(&re) > 0.0;
        if in_mode {
            working += 1;
            assert!(r::angle_between(&re, rm) < 1e-4);
        }
    }
    (sols.len(), working)
}

#[test]
fn closed_form_has_eight_solutions_one_working_mode() {
    // Generic orientations well away from the frame planes: 8 real solutions. (Near a plane,
    // e.g. R₁₂ ≈ 0, the non-working root's candidates are ill-conditioned in f32 and may be
    // dropped by the consistency check; the working one never is, see below.)
    for (axis, deg) in [
        ([1.0, 2.0, 3.0], 20.0),
        ([-0.7, 0.4, 1.1], 28.0),
        ([0.2, -1.0, 0.5], 12.0),
    ] {
        let rm = r::expm(&(Vector3::from(axis).normalize() * f64::to_radians(deg)));
        assert_eq!(candidates(&rm), (8, 1), "at {rm:?}");
    }
    // Everywhere in the ball, including the degenerate axis-aligned cases (home: C = 0 is a
    // double root of the cubic; a turn about z alone: cos γ = 0 pairs coincide), exactly one
    // candidate is in the working mode and it is the pose.
    for rm in r::grid(12, 6, 4) {
        assert_eq!(candidates(&rm).1, 1, "at {rm:?}");
    }
}

#[test]
fn forward_any_solves_outside_the_ball() {
    let rm = r::expm(&(Vector3::new(0.3, -1.0, 0.6).normalize() * 50f64.to_radians()));
    let a = r::a32(r::ik(&rm));
    let got = k::forward_any(&G, &a).unwrap();
    assert!(r::angle_between(&r::to64(&got), &rm) < 1e-4);
    assert!(k::forward(&G, &a).is_err());
}

#[test]
fn spec_euler_box_minima() {
    // mechanics.md §2: min det J_s/d³ over Euler boxes of ±30° / ±45° is 0.14 / −0.48 (so the
    // safe set is a ball, not a box).
    let min_over = |half_deg: f64| {
        let n = 60;
        let mut m = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let s =
                        |t: usize| (-half_deg + 2.0 * half_deg * t as f64 / n as f64).to_radians();
                    let e = Vector3::new(s(i), s(j), s(k));
                    m = m.min(
                        k::jacobian_det_ratio(&k::rotation_from_euler(&e.map(|x| x as f32))) as f64,
                    );
                }
            }
        }
        m
    };
    let (m30, m45) = (min_over(30.0), min_over(45.0));
    eprintln!("CPU min det J_s/d^3 over Euler boxes: +-30 deg {m30:.4}, +-45 deg {m45:.4}");
    assert!((m30 - 0.14).abs() < 0.01, "{m30}");
    assert!((m45 + 0.48).abs() < 0.01, "{m45}");
}
