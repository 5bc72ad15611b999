//! Velocity from quantised positions by filtered differences: a first-order low-pass on the
//! backward difference, v_k = α v_{k−1} + (1 − α)(x_k − x_{k−1})/dt, α = exp(−2π f_c dt).
//! One encoder count per millisecond is 0.3 mm/s of raw difference noise; the filter trades that
//! against phase lag at the control bandwidth.

use nalgebra::Vector3;

/// Filtered-difference velocity estimator for a 3-vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffFilter {
    alpha: f32,
    last: Option<Vector3<f32>>,
    /// Current estimate.
    pub vel: Vector3<f32>,
}

impl DiffFilter {
    /// `cutoff_hz` > 0 and `dt` > 0; anything else gives α = 0 (raw differences).
    pub fn new(cutoff_hz: f32, dt: f32) -> Self {
        let a = libm::expf(-2.0 * core::f32::consts::PI * cutoff_hz * dt);
        Self {
            alpha: if a.is_finite() {
                a.clamp(0.0, 1.0)
            } else {
                0.0
            },
            last: None,
            vel: Vector3::zeros(),
        }
    }

    /// Forgets the history (the next sample starts from rest).
    pub fn reset(&mut self) {
        self.last = None;
        self.vel = Vector3::zeros();
    }

    /// Feeds one sample `x` taken `dt` after the previous one; returns the new estimate.
    pub fn update(&mut self, x: &Vector3<f32>, dt: f32) -> Vector3<f32> {
        if let Some(last) = self.last
            && dt > 0.0
        {
            let raw = (x - last) / dt;
            self.vel = self.vel * self.alpha + raw * (1.0 - self.alpha);
        }
        self.last = Some(*x);
        self.vel
    }

    /// Feeds a raw rate measured by other means (e.g. a rotation increment / dt).
    pub fn update_rate(&mut self, raw: &Vector3<f32>) -> Vector3<f32> {
        self.vel = self.vel * self.alpha + raw * (1.0 - self.alpha);
        self.vel
    }
}
