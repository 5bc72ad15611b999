//! Static friction: a peg pressed onto the hole part's flat top face with a normal load N holds
//! against a lateral load below μN (only the elastic pre-sliding of the tangential spring,
//! F/k_t), and slides above it.
mod support;
use host_plant::params::PlantParams;
use support::*;

fn lateral_travel(ratio: f64) -> f64 {
    let parts = sharp_parts();
    let mu = PlantParams::reference().friction.mu;
    let mut rig = Rig::new(&parts, mu, 10.0, 0.01);
    rig.x = 0.025; // 25 mm off the axis: the whole tip face lies on the top face
    rig.z = 0.0;
    let n = 50.0;
    let dt = 1e-5;
    // settle under the normal load
    for _ in 0..3000 {
        rig.step(0.0, -n, 0.0, dt);
    }
    let x0 = rig.x;
    // the lateral load ramps up over 20 ms (quasi-static), then holds for 30 ms
    for k in 0..5000 {
        let ramp = (f64::from(k) / 2000.0).min(1.0);
        rig.step(ramp * ratio * mu * n, -n, 0.0, dt);
    }
    rig.x - x0
}

#[test]
fn static_friction_holds_below_mu_n_and_slides_above() {
    let kt = PlantParams::reference()
        .contact
        .tangential_stiffness_n_per_m;
    let mu = PlantParams::reference().friction.mu;
    for ratio in [0.5, 0.9, 0.98] {
        let dx = lateral_travel(ratio);
        println!("lateral load {ratio:.2}·μN: moved {:.3} µm", dx * 1e6);
        // pre-sliding of the stick spring(s): at most F/k_t per contact, never a creep
        assert!(
            dx.abs() <= ratio * mu * 50.0 / kt * 1.05 + 1e-9,
            "{ratio}: {dx}"
        );
    }
    for ratio in [1.05, 1.5] {
        let dx = lateral_travel(ratio);
        println!("lateral load {ratio:.2}·μN: moved {:.1} µm", dx * 1e6);
        assert!(dx > 20e-6, "{ratio}: must slide, moved {dx}");
    }
}
