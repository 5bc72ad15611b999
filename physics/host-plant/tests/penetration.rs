//! Penetration bound: with the default steel stiffness, a normal insertion (a compliant
//! RCC-like push of 40 N through the drives, with their friction, touching down at ≈ 2 mm/s)
//! keeps the penetration within 10 % of the clearance (24 µm → 2.4 µm) at every tick, and the
//! insertion passes through the paper's phases. Note the touchdown is an impact of the ≈ 120 kg
//! axial reflected inertia: its penetration is v·√(m/k) (10 mm/s → ≈ 10 µm), so the approach
//! speed at the switch distance matters as much as the stiffness.
mod support;
use host_plant::{ContactState, Plant, PlantParams};
use std::collections::BTreeSet;
use support::TestController;

struct Run {
    max_pen: f64,
    max_force: f64,
    depth: f64,
    states: BTreeSet<String>,
}

fn insert(params: &PlantParams, ticks: u32) -> Run {
    let mut plant = Plant::new(params).unwrap();
    // approach at 20 mm/s, then from 3 mm above the mouth descend at ≈ 2 mm/s with the push
    // limited to 40 N
    let ctl = TestController {
        push_n: 40.0,
        approach_speed: 0.02,
        fine_gap: 0.003,
        d_push: 2.0e4,
        v_fine: 0.003,
        ..TestController::default()
    };
    let mut run = Run {
        max_pen: 0.0,
        max_force: 0.0,
        depth: 0.0,
        states: BTreeSet::new(),
    };
    for _ in 0..ticks {
        let cmd = ctl.command(&plant);
        plant.step(&cmd);
        let o = plant.observe();
        let w = o.contact_wrench_task;
        run.max_pen = run.max_pen.max(o.penetration_m);
        run.max_force = run
            .max_force
            .max((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt());
        run.depth = run.depth.max(o.insertion_depth_m);
        run.states.insert(format!("{:?}", o.contact_state));
        if o.insertion_depth_m > 0.020 {
            break;
        }
    }
    run
}

#[test]
fn penetration_stays_within_a_tenth_of_the_clearance() {
    let mut aligned = PlantParams::reference();
    aligned.placement.cpu_base_tilt_deg = [0.0; 3]; // the chamfer takes the 0.1 mm lateral error
    let hardest = support::paper_hardest();
    for (name, params) in [
        ("reference, hole not tilted", aligned),
        ("paper-hardest", hardest),
    ] {
        let clearance = params.parts.hole_diameter_m - params.parts.peg_diameter_m;
        let r = insert(&params, 16000);
        println!(
            "{name}: depth {:.2} mm, max penetration {:.3} µm (bound {:.1} µm), peak contact force {:.1} N, states {:?}",
            r.depth * 1e3,
            r.max_pen * 1e6,
            0.1 * clearance * 1e6,
            r.max_force,
            r.states
        );
        assert!(
            r.depth > 0.019,
            "{name}: insertion must get to 20 mm, got {}",
            r.depth
        );
        assert!(r.max_pen <= 0.1 * clearance, "{name}: {} m", r.max_pen);
    }
}

#[test]
fn reference_insertion_shows_the_contact_phases() {
    let mut params = PlantParams::reference();
    params.placement.cpu_base_tilt_deg = [0.0; 3];
    let r = insert(&params, 16000);
    for s in [ContactState::Free, ContactState::ChamferCrossing] {
        assert!(
            r.states.contains(&format!("{s:?}")),
            "missing {s:?} in {:?}",
            r.states
        );
    }
    // inside the bore the peg rides on the wall: one point (tip) or along a line (tip and rim)
    assert!(
        r.states.contains("OnePoint") || r.states.contains("LineContact"),
        "no wall contact in {:?}",
        r.states
    );
}

#[test]
fn static_penetration_is_force_over_stiffness() {
    // penetration at equilibrium is F/k: the peg's tip face flat on the bore bottom (one
    // distributed contact) with a known force, through the contact law alone
    use host_plant::contact::{ContactSet, FrictionState};
    let params = PlantParams::reference();
    let plant = Plant::new(&params).unwrap();
    let law = *plant.contact_law();
    let g = plant.contact_geometry();
    let mut set = ContactSet::default();
    let mut fr = FrictionState::default();
    for f in [5.0, 20.0, 100.0] {
        let target = f / law.k;
        let pose = support::peg_pose(
            nalgebra::Vector3::new(0.0, 0.0, -params.parts.hole_depth_m - target),
            0.0,
        );
        g.detect(&pose, &mut set);
        let forces = law.forces(&set, |_| nalgebra::Vector3::zeros(), &mut fr, 1e-5);
        assert!(
            (forces.total.z - f).abs() < 1e-6 * f,
            "{f}: {:?}",
            forces.total
        );
        assert!((set.max_depth() - target).abs() < 1e-12);
    }
}
