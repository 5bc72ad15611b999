//! Whitney's quasi-static peg-in-hole results (shared/spec/mechanics.md §3) reproduced by the
//! plant's contact model:
//! - two-point contact onset depth h₂ = (D cos θ − d)/sin θ for tilts 0.25°, 0.5°, 1°;
//! - the jamming parallelogram at ℓ = 10 mm, μ = 0.2 (slide vs jam);
//! - wedging inside the wedging interval (θ > c/μ), free release below it.
mod support;
use host_plant::contact::{ContactState, Surface, classify};
use nalgebra::Vector3;
use support::*;

/// Kinematically drive a peg at fixed tilt θ down the bore, keeping its wall-side tip corner on
/// the wall (1 nm into it), and return the corner's depth where the hole rim first touches
/// the peg's opposite side (the second contact).
fn two_point_onset(theta: f64) -> f64 {
    let parts = sharp_parts();
    let g = geometry(&parts);
    let (rh, rp) = (0.5 * parts.hole_diameter_m, 0.5 * parts.peg_diameter_m);
    let n = Vector3::new(theta.cos(), 0.0, theta.sin()); // tip-face radial direction towards the wall
    let mut set = Default::default();
    let mut state_at = |h: f64| {
        let corner = Vector3::new(rh + 1e-9, 0.0, -h);
        let pose = peg_pose(corner - n * rp, theta);
        g.detect(&pose, &mut set);
        let tip = set
            .as_slice()
            .iter()
            .any(|c| c.peg_probe && c.surface == Surface::HoleWall);
        let rim = set
            .as_slice()
            .iter()
            .any(|c| !c.peg_probe && c.surface == Surface::PegSide);
        (tip, rim, classify(&set))
    };
    let step = 1e-6;
    let mut h = 0.2e-3;
    loop {
        let (tip, rim, state) = state_at(h);
        assert!(tip, "the tip corner must stay on the wall at h = {h}");
        if rim {
            assert_eq!(state, ContactState::TwoPoint, "at h = {h}");
            return h;
        }
        assert_eq!(state, ContactState::OnePoint, "at h = {h}");
        h += step;
        assert!(h < 0.03, "no second contact found");
    }
}

#[test]
fn two_point_onset_depth_matches_whitney() {
    let parts = sharp_parts();
    let (dh, dp) = (parts.hole_diameter_m, parts.peg_diameter_m);
    for deg in [0.25f64, 0.5, 1.0] {
        let th = deg.to_radians();
        let h2 = (dh * th.cos() - dp) / th.sin();
        let h = two_point_onset(th);
        let err = (h - h2) / h2;
        println!(
            "θ = {deg}°: onset {:.4} mm, Whitney h₂ = {:.4} mm, error {:+.3} %",
            h * 1e3,
            h2 * 1e3,
            err * 100.0
        );
        assert!(err.abs() < 0.05, "θ = {deg}°: {h} vs {h2}");
    }
}

/// Tilt θ at which two-point contact happens at insertion ℓ (along the peg): ℓ₂(θ) = (D − d cos θ)/sin θ.
fn tilt_for_l2(l: f64, dh: f64, dp: f64) -> f64 {
    let (mut lo, mut hi) = (1e-6f64, 0.04f64); // ℓ₂ decreases with θ
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let l2 = (dh - dp * mid.cos()) / mid.sin();
        if l2 > l { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// Rig placed in two-point contact at tilt θ: the wall-side tip corner `extra` below the two-point
/// onset depth, on the wall.
fn rig_in_two_point(theta: f64, extra: f64, mu: f64) -> Rig {
    let parts = sharp_parts();
    let (dh, dp) = (parts.hole_diameter_m, parts.peg_diameter_m);
    let h2 = (dh * theta.cos() - dp) / theta.sin();
    let n = Vector3::new(theta.cos(), 0.0, theta.sin());
    let corner = Vector3::new(0.5 * dh, 0.0, -(h2 + extra));
    let c = corner - n * (0.5 * dp);
    let mut rig = Rig::new(&parts, mu, 10.0, 0.001);
    rig.x = c.x;
    rig.z = c.z;
    rig.th = theta;
    rig
}

/// Apply (F_x/F_z, M/(r F_z)) with a 10 N push from two-point contact at ℓ = 10 mm and report
/// whether the peg slides on (true) or jams (false).
fn slides(fx_ratio: f64, m_ratio: f64) -> (bool, f64) {
    let parts = sharp_parts();
    let (dh, dp) = (parts.hole_diameter_m, parts.peg_diameter_m);
    let theta = tilt_for_l2(0.010, dh, dp);
    let mut rig = rig_in_two_point(theta, 0.0, 0.2);
    let fz = 10.0;
    let r = 0.5 * dp;
    let dt = 1e-5;
    let (settle, window) = (3000, 3000);
    for _ in 0..settle {
        rig.step(fx_ratio * fz, -fz, m_ratio * r * fz, dt);
    }
    let z0 = rig.z;
    for _ in 0..window {
        rig.step(fx_ratio * fz, -fz, m_ratio * r * fz, dt);
    }
    let sink = z0 - rig.z;
    (sink > 20e-6, sink)
}

#[test]
fn jamming_parallelogram_slide_vs_jam() {
    // λ = ℓ/(μd) = 2.5 at ℓ = 10 mm, μ = 0.2: slides iff |F_x/F_z| ≤ 1/μ and
    // 0.7·F_x/F_z − 2.5 ≤ M/(rF_z) ≤ 0.7·F_x/F_z + 2.5 (for either tilt sense, so only points on
    // the same side of both parallelograms, away from the edges, are used).
    let cases = [
        (0.0, 0.0, true),
        (0.0, 1.5, true),
        (0.0, -1.5, true),
        (1.0, 0.0, true),
        (-1.0, 0.0, true),
        (0.0, 2.2, true),
        (0.0, -2.2, true),
        (0.0, 3.5, false),
        (0.0, -3.5, false),
        (1.0, 4.5, false),
        (-1.0, -4.5, false),
        (1.0, -4.5, false),
        (-1.0, 4.5, false),
    ];
    for (fx, m, expect) in cases {
        let (s, sink) = slides(fx, m);
        println!(
            "F_x/F_z = {fx:+}, M/(rF_z) = {m:+}: sank {:.1} µm → {}",
            sink * 1e6,
            if s { "slides" } else { "jams" }
        );
        assert_eq!(s, expect, "F_x/F_z = {fx}, M/(rF_z) = {m}: sank {sink}");
    }
}

/// Released from a pressed two-point contact with no applied load, does the peg stay wedged?
fn stays_wedged(theta_deg: f64) -> (bool, f64, f64) {
    let mut rig = rig_in_two_point(theta_deg.to_radians(), 0.3e-3, 0.2);
    let dt = 1e-5;
    rig.step(0.0, 0.0, 0.0, dt);
    let n0 = rig.normal_sum;
    for _ in 0..5000 {
        rig.step(0.0, 0.0, 0.0, dt);
    }
    let n1 = rig.normal_sum;
    (n1 > 0.5 * n0, n0, n1)
}

#[test]
fn wedging_inside_the_interval_free_below_it() {
    // c = (D − d)/D = 1.199e-3; μ = 0.2: wedging possible for θ > c/μ = 0.3386° (two-point
    // contact at h₂ ≤ μD).
    let (w, n0, n1) = stays_wedged(0.5);
    println!("θ = 0.5°: normal force {n0:.1} N → {n1:.1} N after 50 ms");
    assert!(
        w,
        "θ = 0.5° is inside the wedging interval: must stay wedged"
    );
    let (w, n0, n1) = stays_wedged(0.2);
    println!("θ = 0.2°: normal force {n0:.1} N → {n1:.1} N after 50 ms");
    assert!(!w, "θ = 0.2° is below the wedging interval: must not wedge");
    assert!(n1 < 0.01 * n0);
}
