//! The skeleton (what a viewer draws) against the plant's own observations along a real
//! insertion of the reference cell (calibration errors on): the limbs have the lengths the
//! plant observes, the joints sit where the machines' structure puts them, the parts' poses are
//! the plant's, and the per-contact forces sum to the observed contact wrench.
mod support;
use host_plant::{Plant, PlantParams, Skeleton};
use nalgebra::{Point3, Vector3};
use support::TestController;

const TOL: f64 = 1e-12;

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= TOL, "{what}: {a} vs {b}");
}

fn midpoint(a: &Point3<f64>, b: &Point3<f64>) -> Point3<f64> {
    Point3::from((a.coords + b.coords) * 0.5)
}

fn check(plant: &Plant, s: &Skeleton) {
    let o = plant.observe();
    let (peg, hole) = plant.part_poses();
    assert_eq!(s.peg, peg);
    assert_eq!(s.hole, hole);
    let (p, _, q, _) = plant.state();
    let r = &s.rcc;
    // The platform frame is the base frame moved to p, unrotated.
    assert!((r.platform.translation.vector - (r.base * Point3::from(p)).coords).norm() <= TOL);
    assert_eq!(r.platform.rotation, r.base.rotation);
    let z_base = r.base.rotation * Vector3::z();
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        close(
            (r.limb_ends[i] - r.r_joints[i]).norm(),
            o.rcc_lengths[i],
            "limb length",
        );
        // A_i is the midpoint of the base side opposite corner i; likewise on the platform.
        let m = midpoint(&r.base_corners[j], &r.base_corners[k]);
        assert!((m - r.r_joints[i]).norm() <= TOL, "base side {i}");
        let m = midpoint(&r.platform_corners[j], &r.platform_corners[k]);
        assert!(
            (m - r.platform_joints[i]).norm() <= TOL,
            "platform side {i}"
        );
        // The C joint slides along the side (t_i): ⟂ to the radial direction and to base z.
        let slide = r.platform_joints[i] - r.limb_ends[i];
        let radial = r.r_joints[i].coords - r.base.translation.vector;
        assert!(slide.dot(&radial).abs() <= TOL && slide.dot(&z_base).abs() <= TOL);
    }
    let c = &s.cpu;
    let centre = Point3::from(c.base.translation.vector);
    assert!((c.platform.translation.vector - centre.coords).norm() <= TOL);
    assert!(c.platform.rotation.angle_to(&(c.base.rotation * q)) <= TOL);
    let d = plant.cpu_model().d;
    for i in 0..3 {
        close(
            (c.carriages[i] - c.drives[i]).norm(),
            o.cpu_slides[i],
            "slide",
        );
        let axis = (c.carriages[i] - c.drives[i]).normalize();
        // The carriage is on its axis through P; the leg stands ⟂ to the axis; |P B_i| = d.
        assert!((c.carriages[i] - centre).cross(&axis).norm() <= TOL);
        assert!((c.u_joints[i] - c.carriages[i]).dot(&axis).abs() <= TOL);
        close((c.u_joints[i] - centre).norm(), d, "P–B");
    }
}

#[test]
fn the_skeleton_agrees_with_the_plant_through_an_insertion() {
    let mut plant = Plant::new(&PlantParams::reference()).unwrap();
    let geometry = plant.machine_geometry();
    let ctl = TestController {
        push_n: 40.0,
        fine_gap: 0.003,
        d_push: 2.0e4,
        v_fine: 0.003,
        ..TestController::default()
    };
    let (mut checked, mut in_contact) = (0, 0);
    for k in 0..6000 {
        plant.step(&ctl.command(&plant));
        if k % 97 != 0 && plant.contacts().next().is_none() {
            continue;
        }
        let s = plant.skeleton();
        let (p, _, q, _) = plant.state();
        assert_eq!(geometry.at(&p, &q), s, "the geometry's copy draws the same");
        check(&plant, &s);
        checked += 1;
        let w = plant.observe().contact_wrench_task;
        let f: Vector3<f64> = plant.contacts().map(|c| c.force).sum();
        if plant.contacts().next().is_some() {
            in_contact += 1;
            assert!((f - Vector3::new(w[0], w[1], w[2])).norm() <= 1e-9 * f.norm().max(1.0));
        }
        if plant.observe().insertion_depth_m > 0.010 {
            break;
        }
    }
    assert!(checked > 50 && in_contact > 20, "{checked} {in_contact}");
}
