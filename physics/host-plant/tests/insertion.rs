//! The whole plant (both machines, six drives with friction, contact) in an insertion driven by a
//! simple test controller: the reference cell assembles through every phase of the paper's
//! Fig. 6, and with the wrist held rigid the peg stops where Whitney's two-point contact
//! geometry says it must (h₂ for the 0.2° calibration tilt).
mod support;
use host_plant::{Plant, PlantParams};
use std::collections::BTreeSet;
use support::TestController;

fn run(params: &PlantParams, k_rot: f64) -> (f64, BTreeSet<String>, f64) {
    let mut plant = Plant::new(params).unwrap();
    let ctl = TestController {
        push_n: 40.0,
        approach_speed: 0.02,
        fine_gap: 0.003,
        d_push: 2.0e4,
        v_fine: 0.003,
        k_rot,
        d_rot: 3.0 * (k_rot / 20.0).sqrt(),
        ..TestController::default()
    };
    let (mut depth, mut pen, mut states) = (0.0f64, 0.0f64, BTreeSet::new());
    for _ in 0..16000 {
        let c = ctl.command(&plant);
        plant.step(&c);
        let o = plant.observe();
        depth = depth.max(o.insertion_depth_m);
        pen = pen.max(o.penetration_m);
        states.insert(format!("{:?}", o.contact_state));
        if o.insertion_depth_m > 0.020 {
            break;
        }
    }
    (depth, states, pen)
}

#[test]
fn reference_cell_assembles_through_every_phase() {
    let (depth, states, pen) = run(&PlantParams::reference(), 20.0);
    println!(
        "reference: depth {:.2} mm, max penetration {:.2} µm, states {states:?}",
        depth * 1e3,
        pen * 1e6
    );
    assert!(depth > 0.020);
    for s in [
        "Free",
        "ChamferCrossing",
        "OnePoint",
        "TwoPoint",
        "LineContact",
    ] {
        assert!(states.contains(s), "missing {s} in {states:?}");
    }
    assert!(pen < 2.4e-6);
}

#[test]
fn rigid_wrist_stops_at_the_two_point_depth() {
    // With the hole held at its 0.2° calibration tilt (a stiff wrist) the translating peg cannot
    // pass the two-point configuration: its wall-side tip corner stops h₂ below the bore's entry
    // edge (the chamfer's lower edge, 0.5 mm below the mouth). Each µm of contact penetration
    // lets it go 1 µm / sin θ ≈ 0.3 mm deeper, so this test uses a 1e9 N/m contact.
    let mut params = PlantParams::reference();
    params.contact.stiffness_n_per_m = 1.0e9;
    params.contact.tangential_stiffness_n_per_m = 5.0e8;
    let th = (params.placement.cpu_base_tilt_deg[0]).to_radians();
    let (dh, dp) = (params.parts.hole_diameter_m, params.parts.peg_diameter_m);
    let h2 = (dh * th.cos() - dp) / th.sin();
    let expect = h2 + params.parts.hole_chamfer.size_m - 0.5 * dp * th.sin(); // tip centre depth
    let (depth, states, pen) = run(&params, 2.0e4);
    println!(
        "rigid wrist: tip stopped {:.3} mm below the mouth; Whitney h₂(0.2°) + chamfer − r·sin θ = {:.3} mm (penetration {:.3} µm)",
        depth * 1e3,
        expect * 1e3,
        pen * 1e6
    );
    assert!(states.contains("TwoPoint"));
    assert!(
        (depth - expect).abs() < 0.05 * expect,
        "{depth} vs {expect}"
    );
}
