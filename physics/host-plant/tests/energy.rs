//! Energy: with friction, damping and drives off, free motion of both machines (gravity, the
//! reflected drive inertias, the moving legs, elastic end stops) conserves the total energy;
//! with them on and no input (drives disabled), the energy never increases — also through
//! contact.
mod support;
use host_plant::plant::rotation_xyz;
use host_plant::{DriveCommands, Plant, PlantParams};
use nalgebra::Vector3;

fn conservative(mut params: PlantParams) -> PlantParams {
    params.drive.coulomb_torque_n_m = 0.0;
    params.drive.viscous_n_m_s_per_rad = 0.0;
    params.drive.end_stop_damping_ratio = 0.0;
    params.contact.damping_ratio = 0.0;
    params
}

fn launch(plant: &mut Plant) {
    plant.set_state(
        Vector3::new(0.01, -0.005, 0.30),
        Vector3::new(0.05, -0.03, 0.02),
        rotation_xyz(&[5f64.to_radians(), -3f64.to_radians(), 2f64.to_radians()]),
        Vector3::new(0.3, -0.2, 0.4),
    );
}

#[test]
fn free_motion_conserves_energy() {
    // Tolerance: 3e-4 of the largest kinetic energy reached, over 2 s (2000 ticks, the platform
    // falling onto its stroke end stops and bouncing, the wrist swinging as a pendulum).
    // Measured: 1.8e-4 (1.4e-3 J of 8.0 J) with the default step (ω·dt = 0.14 near the stops).
    let params = conservative(PlantParams::reference());
    let mut plant = Plant::new(&params).unwrap();
    plant.set_contact_enabled(false);
    launch(&mut plant);
    let e0 = plant.energy().total;
    let (mut kmax, mut drift) = (0.0f64, 0.0f64);
    let mut hit_stop = false;
    for _ in 0..2000 {
        plant.step(&DriveCommands::default());
        let e = plant.energy();
        kmax = kmax.max(e.kinetic);
        drift = drift.max((e.total - e0).abs());
        hit_stop |= e.drive_springs > 1e-6;
        assert_eq!(e.work_in, 0.0);
    }
    println!(
        "free motion: max |ΔE| = {drift:.3e} J, max kinetic {kmax:.3e} J, relative {:.2e}",
        drift / kmax
    );
    assert!(hit_stop, "the test must exercise the end stops");
    assert!(
        drift < 2e-4 * kmax,
        "energy drift {drift} J vs kinetic {kmax} J"
    );
}

#[test]
fn free_motion_energy_error_shrinks_with_the_step() {
    // Velocity Verlet with velocity-dependent (Coriolis/centrifugal) forces evaluated at the
    // half-step velocity: the energy error converges (measured ∝ dt); halving the step must
    // shrink it.
    let mut errs = Vec::new();
    for n in [5u32, 10, 20] {
        let mut params = conservative(PlantParams::reference());
        params.integrator.free_substeps = n;
        let mut plant = Plant::new(&params).unwrap();
        plant.set_contact_enabled(false);
        launch(&mut plant);
        let e0 = plant.energy().total;
        let mut drift = 0.0f64;
        for _ in 0..300 {
            plant.step(&DriveCommands::default());
            drift = drift.max((plant.energy().total - e0).abs());
        }
        errs.push(drift);
    }
    println!("max |ΔE| over 0.3 s for 5/10/20 sub-steps: {errs:?}");
    assert!(
        errs[1] < 0.75 * errs[0] && errs[2] < 0.75 * errs[1],
        "{errs:?}"
    );
}

fn assert_non_increasing(mut params: PlantParams, ticks: u32, label: &str) {
    params.initial.rcc_platform_m = [0.0, 0.0, 0.2995]; // tip 0.5 mm above the mouth plane
    let mut plant = Plant::new(&params).unwrap();
    let mut prev = plant.energy().total;
    let e0 = prev;
    let mut worst = 0.0f64;
    let mut contact_ticks = 0;
    for _ in 0..ticks {
        plant.step(&DriveCommands::default());
        let e = plant.energy();
        assert_eq!(e.work_in, 0.0);
        worst = worst.max(e.total - prev);
        prev = e.total;
        if plant.observe().contacts > 0 {
            contact_ticks += 1;
        }
    }
    println!(
        "{label}: E {e0:.6} → {prev:.6} J, largest increase over a tick {worst:.2e} J, {contact_ticks} ticks in contact"
    );
    assert!(
        contact_ticks > 10,
        "{label}: the drop must reach the contact"
    );
    assert!(prev < e0);
    // numerical tolerance: 1 µJ per tick (the stored contact energy at 1 µm is 50 µJ)
    assert!(
        worst < 1e-6,
        "{label}: energy rose by {worst} J in one tick"
    );
}

#[test]
fn dissipation_never_increases_energy_on_the_top_face() {
    // Drives disabled: zero current, no input. Drive friction, contact damping and friction on;
    // both machines fall under gravity, the peg lands flat on the hole part's top face.
    assert_non_increasing(support::hole_not_found(), 600, "hole-not-found (top face)");
}

#[test]
fn dissipation_never_increases_energy_on_the_chamfer() {
    // The reference hole: the peg falls onto the 45° chamfer, slides down it and into the bore
    // (default step). The rim dropping off the chamfer edge is the hard part: the deepest point
    // lies on the ridge between chamfer and bore (contact::detect). Measured: largest per-tick
    // increase 1.1e-14 J (rounding), also at the other step sizes of the next test.
    assert_non_increasing(PlantParams::reference(), 600, "reference (chamfer)");
}

#[test]
fn dissipation_gains_are_bounded_on_the_chamfer() {
    // Same fall (drives disabled, no input) for several step sizes, up to twice the default:
    // the energy falls overall, and the sum of all per-tick increases stays below 1 % of the
    // energy dissipated (measured: ≤ 4e-13 J against 0.19 J, rounding, at every step size).
    for omega_dt in [0.3, 0.2, 0.14, 0.1, 0.07] {
        let mut params = PlantParams::reference();
        params.initial.rcc_platform_m = [0.0, 0.0, 0.2995];
        params.integrator.omega_dt = omega_dt;
        let mut plant = Plant::new(&params).unwrap();
        let e0 = plant.energy().total;
        let (mut prev, mut gains, mut worst) = (e0, 0.0f64, 0.0f64);
        for _ in 0..1000 {
            plant.step(&DriveCommands::default());
            let e = plant.energy().total;
            gains += (e - prev).max(0.0);
            worst = worst.max(e - prev);
            prev = e;
        }
        let dissipated = e0 - prev;
        println!(
            "ω·dt = {omega_dt}: dissipated {dissipated:.4} J, sum of gains {gains:.2e} J, worst tick {worst:.2e} J"
        );
        assert!(dissipated > 0.0);
        assert!(gains < 1e-2 * dissipated, "{gains} vs {dissipated}");
    }
}
