//! The impact bound as a property over approach speeds: a rigid peg with the translator's
//! reflected axial mass (≈ 72 kg) meets the hole part's top face at a normal speed v. For the
//! linear contact spring the peak force is the closed form F = v·√(k·m) (undamped: all the kinetic
//! energy ½·m·v² stored as ½·F²/k); the law's damping, which ramps in with penetration, may add
//! a little at the peak but never much. The spec's design rule follows: ≤ 50 N at first touch needs
//! ≲ 0.6 mm/s normal to the surface (`shared/spec/mechanics.md` §6).
mod support;
use host_plant::contact::{ContactLaw, ContactSet, FrictionState};
use host_plant::params::PlantParams;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;

const MASS_KG: f64 = 72.0;

/// Peg pose in the hole frame: the tip-face centre `lateral` off the axis along x at height `z`,
/// its axis tilted by `tilt` about y (so the rim's lowest point is on the +x side, on the face).
fn pose(lateral: f64, z: f64, tilt: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(lateral, 0.0, z),
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::y()), tilt),
    )
}

/// Peak of the contact force magnitude over every sub-step of a drop at `v` (only the height is
/// free), started 0.2 µm above first touch, run until the peg has bounced clear or 10 ms passed.
fn drop_peak(v: f64, lateral: f64, tilt: f64) -> f64 {
    let parts = support::sharp_parts();
    let geom = support::geometry(&parts);
    let c = PlantParams::reference().contact;
    let law = ContactLaw::new(
        c.stiffness_n_per_m,
        c.damping_ratio,
        c.damping_ramp_m,
        c.tangential_stiffness_n_per_m,
        0.2,
        MASS_KG,
    );
    // The rim's lowest point: it is at x = lateral + r·cos(tilt), z = tip height − r·sin(tilt).
    let r = 0.5 * parts.peg_diameter_m;
    let mut z = r * tilt.sin() + 2e-7;
    let (mut vz, dt) = (-v, 1e-6);
    let (mut fr, mut set) = (FrictionState::default(), ContactSet::default());
    let mut peak = 0.0f64;
    for _ in 0..10_000 {
        geom.detect(&pose(lateral, z, tilt), &mut set);
        let f = law.forces(&set, |_| Vector3::new(0.0, 0.0, vz), &mut fr, dt);
        peak = peak.max(f.total.norm());
        vz += f.total.z / MASS_KG * dt;
        z += vz * dt;
        if vz > 0.0 && set.len == 0 {
            break;
        }
    }
    peak
}

fn closed_form(v: f64) -> f64 {
    v * (PlantParams::reference().contact.stiffness_n_per_m * MASS_KG).sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Over approach speeds 0.1–3 mm/s the peak is the closed form within −10 % / +15 %:
    /// proportional to the speed. The peg's rim lands on the flat face, with the mouth's rim
    /// (under the peg's tip face) ≥ 4 µm below it — (lateral − c_R)·sin(tilt), more than the
    /// impact's penetration F/k ≤ 2.6 µm — so the touch is one point contact (closer, the mouth's
    /// rim touches the tip face too: two springs, √2 more, which is physics but not this case).
    #[test]
    fn the_first_touch_peak_is_v_times_root_k_m(
        v in 1e-4f64..3e-3,
        lateral in 0.6e-3f64..1.0e-3,
        tilt_deg in 0.4f64..1.0,
    ) {
        let peak = drop_peak(v, lateral, tilt_deg.to_radians());
        let f = closed_form(v);
        prop_assert!(
            peak >= 0.9 * f && peak <= 1.15 * f,
            "v {:.2} mm/s: peak {:.1} N, closed form {:.1} N", v * 1e3, peak, f
        );
    }
}

/// The spec's design numbers: 5 mm/s bounds the touch near 400 N, and a touch ≤ 50 N needs
/// ≲ 0.6 mm/s (the guarded speeds are chosen from this).
#[test]
fn fifty_newtons_at_first_touch_needs_about_half_a_millimetre_per_second() {
    let at = |v: f64| drop_peak(v, 1.0e-3, 0.5f64.to_radians());
    let fast = at(5e-3);
    assert!((360.0..=490.0).contains(&fast), "5 mm/s: {fast:.0} N");
    assert!(at(0.5e-3) <= 50.0, "0.5 mm/s: {:.1} N", at(0.5e-3));
    assert!(at(0.8e-3) > 50.0, "0.8 mm/s: {:.1} N", at(0.8e-3));
}
