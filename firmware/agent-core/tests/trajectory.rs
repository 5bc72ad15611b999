//! The set-point tracker respects its limits and reaches the goal without overshoot.

use agent_core::config::MotionLimits;
use agent_core::trajectory::Tracker;
use nalgebra::Vector3;
use proptest::prelude::*;

proptest! {
    #[test]
    fn limits_hold_and_the_goal_is_reached(
        gx in -0.1f32..0.1, gy in -0.1f32..0.1, gz in -0.1f32..0.1,
        v in 0.005f32..0.1, a in 0.05f32..1.0,
    ) {
        let lim = MotionLimits { v_max: v, a_max: a };
        let dt = 0.001;
        let goal = Vector3::new(gx, gy, gz);
        let mut t = Tracker::at(Vector3::zeros());
        let d0 = goal.norm();
        // Closed-form trapezoid time (+ slack for the discrete stop).
        let t_max = d0 / v + v / a + 0.05;
        let n_max = (t_max / dt) as usize + 10;
        let mut prev_v = Vector3::zeros();
        let mut prev_d = d0;
        let mut done = false;
        for _ in 0..n_max {
            done = t.step(&goal, &lim, dt);
            prop_assert!(t.vel.norm() <= v * 1.0001 + 1e-6);
            prop_assert!((t.vel - prev_v).norm() <= a * dt * 1.001 + 1e-6);
            let d = (goal - t.pos).norm();
            prop_assert!(d <= prev_d + 1e-6, "moved away from the goal");
            prev_v = t.vel;
            prev_d = d;
            if done { break; }
        }
        prop_assert!(done, "not at the goal after {n_max} ticks (d = {prev_d})");
        prop_assert_eq!(t.pos, goal);
    }
}

#[test]
fn non_finite_goal_stops_the_set_point() {
    let lim = MotionLimits {
        v_max: 0.1,
        a_max: 1.0,
    };
    let mut t = Tracker::at(Vector3::zeros());
    t.vel = Vector3::new(0.05, 0.0, 0.0);
    assert!(!t.step(&Vector3::new(f32::NAN, 0.0, 0.0), &lim, 0.001));
    assert_eq!(t.vel, Vector3::zeros());
    assert_eq!(t.pos, Vector3::zeros());
}
