//! Smooth set-points: an online, velocity- and acceleration-limited tracker of a (possibly
//! moving) 3-D goal. Each tick the set-point's velocity is steered toward the speed that can
//! still stop at the goal (√(2 a d), capped by v_max and by d/dt so it never overshoots), with the
//! change of velocity limited by a_max·dt. Constant work per tick; deterministic.

use crate::config::MotionLimits;
use nalgebra::Vector3;

/// Set-point state: position and velocity (m, m/s or rad, rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracker {
    pub pos: Vector3<f32>,
    pub vel: Vector3<f32>,
}

impl Tracker {
    /// At rest at `pos`.
    pub fn at(pos: Vector3<f32>) -> Self {
        Self {
            pos,
            vel: Vector3::zeros(),
        }
    }

    /// Advances one period toward `goal`. Returns true when the set-point is at the goal and at
    /// rest.
    pub fn step(&mut self, goal: &Vector3<f32>, lim: &MotionLimits, dt: f32) -> bool {
        let delta = goal - self.pos;
        let dist = crate::norm(&delta);
        if !(dist.is_finite() && dt > 0.0) {
            self.vel = Vector3::zeros();
            return false;
        }
        let speed = if dist > 0.0 {
            crate::minf(
                crate::minf(fpu_sqrt::sqrtf(2.0 * lim.a_max * dist), lim.v_max),
                dist / dt,
            )
        } else {
            0.0
        };
        let v_des = if dist > 0.0 {
            delta * (speed / dist)
        } else {
            Vector3::zeros()
        };
        let dv = v_des - self.vel;
        let dv_max = lim.a_max * dt;
        let n = crate::norm(&dv);
        let dv = if n > dv_max { dv * (dv_max / n) } else { dv };
        self.vel += dv;
        // Never step past the goal (the moving-goal case can ask for it).
        let step = self.vel * dt;
        if crate::norm(&step) >= dist {
            self.pos = *goal;
        } else {
            self.pos += step;
        }
        self.pos == *goal && crate::norm(&self.vel) <= dv_max
    }
}
