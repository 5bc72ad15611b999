//! The translator's task frame: origin at the hole mouth, z along the hole axis (out of the hole),
//! from the hole pose the wrist reports.

use nalgebra::{Matrix3, Vector3};

/// The task frame: origin at the hole mouth, columns of `r` = task axes in W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskFrame {
    pub mouth: Vector3<f32>,
    pub r: Matrix3<f32>,
}

impl TaskFrame {
    /// W itself (before any hole pose is known, and the rest axes outside a task).
    pub fn world() -> Self {
        Self {
            mouth: Vector3::zeros(),
            r: Matrix3::identity(),
        }
    }

    /// A right-handed frame with z along `axis` (need not be unit). None if degenerate.
    pub fn from_axis(mouth: Vector3<f32>, axis: Vector3<f32>) -> Option<Self> {
        let z = agent_core::try_normalize(&axis, 1.0e-6)?;
        let seed = if libm::fabsf(z.x) < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let x = agent_core::try_normalize(&(seed - z * seed.dot(&z)), 1.0e-6)?;
        let y = z.cross(&x);
        Some(Self {
            mouth,
            r: Matrix3::from_columns(&[x, y, z]),
        })
    }

    /// The hole axis (task z) in W.
    pub fn axis(&self) -> Vector3<f32> {
        self.r.column(2).into_owned()
    }

    /// A point of W in task coordinates (z: the mutual distance along the axis).
    pub fn to_task(&self, w: &Vector3<f32>) -> Vector3<f32> {
        self.r.tr_mul(&(w - self.mouth))
    }

    /// A point in task coordinates in W.
    pub fn to_world(&self, t: &Vector3<f32>) -> Vector3<f32> {
        self.mouth + self.r * t
    }

    /// A direction of the task frame in W.
    pub fn dir_to_world(&self, t: &Vector3<f32>) -> Vector3<f32> {
        self.r * t
    }

    /// A direction of W in the task frame.
    pub fn dir_to_task(&self, w: &Vector3<f32>) -> Vector3<f32> {
        self.r.tr_mul(w)
    }
}
