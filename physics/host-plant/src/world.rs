//! The cell in the world frame W (docs/architecture.md "Cell layout"): where each machine's base
//! frame and each part really are, i.e. the nominal placement composed with the calibration errors
//! of [`crate::params::PlacementParams`] (which the controllers do not know).
//!
//! Frames used by the plant:
//! - 3-RCC base frame: nominal origin (0, 0, H), rotated 180° about x (base z points down);
//!   true = nominal origin + offset, rotation = exp(tilt) · Rx(π).
//! - 3-RCC platform frame: the base frame translated to the platform centre p (it never rotates).
//! - Peg frame: origin at the tip-face centre, z along the peg axis from the tip towards the
//!   platform. Nominal: at (0, 0, L) in the platform frame, axis −z_base. The grasp error shifts the
//!   tip and tilts the axis about the tip.
//! - 3-CPU fixed frame: nominal = W (origin at the centre of rotation P); true = offset + tilt.
//! - Hole frame: origin at the hole mouth centre, z along the hole axis out of the hole; nominal at
//!   (0, 0, h) in the wrist platform frame. The grasp error shifts the mouth and tilts the axis.
use crate::params::PlantParams;
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Gravity in the world frame.
pub const GRAVITY_W: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// Rotation from a rotation vector given in degrees.
pub fn rotvec_deg(v: &[f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(
        Vector3::new(v[0], v[1], v[2]) * (std::f64::consts::PI / 180.0),
    )
}

/// True placement of both machines and both parts.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// 3-RCC base frame → W
    pub rcc_base: Isometry3<f64>,
    /// 3-CPU fixed frame → W
    pub cpu_base: Isometry3<f64>,
    /// peg frame → 3-RCC platform frame
    pub peg_in_platform: Isometry3<f64>,
    /// hole frame → 3-CPU platform frame
    pub hole_in_platform: Isometry3<f64>,
}

impl World {
    /// The true cell of the parameters.
    pub fn new(params: &PlantParams) -> World {
        let pl = &params.placement;
        let flip = UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(
            &Vector3::x_axis(),
            std::f64::consts::PI,
        ));
        let rcc_rot = rotvec_deg(&pl.rcc_base_tilt_deg) * flip;
        let o = pl.rcc_base_offset_m;
        let rcc_base = Isometry3::from_parts(
            Translation3::new(o[0], o[1], params.rcc.base_height_m + o[2]),
            rcc_rot,
        );
        let o = pl.cpu_base_offset_m;
        let cpu_base = Isometry3::from_parts(
            Translation3::new(o[0], o[1], o[2]),
            rotvec_deg(&pl.cpu_base_tilt_deg),
        );
        let g = pl.peg_grasp_offset_m;
        // peg axis = −z of the platform (the peg hangs down): Rx(π), then the grasp tilt.
        let peg_in_platform = Isometry3::from_parts(
            Translation3::new(g[0], g[1], params.parts.peg_length_m + g[2]),
            rotvec_deg(&pl.peg_grasp_tilt_deg) * flip,
        );
        let g = pl.hole_grasp_offset_m;
        let hole_in_platform = Isometry3::from_parts(
            Translation3::new(g[0], g[1], params.parts.hole_mouth_offset_m + g[2]),
            rotvec_deg(&pl.hole_grasp_tilt_deg),
        );
        World {
            rcc_base,
            cpu_base,
            peg_in_platform,
            hole_in_platform,
        }
    }

    /// Peg frame → W for platform position `p` (true base frame).
    pub fn peg_pose(&self, p: &Vector3<f64>) -> Isometry3<f64> {
        self.rcc_base * Translation3::from(*p) * self.peg_in_platform
    }

    /// Hole frame → W for wrist orientation `r` (relative to the true fixed frame).
    pub fn hole_pose(&self, r: &UnitQuaternion<f64>) -> Isometry3<f64> {
        self.cpu_base * Isometry3::from_parts(Translation3::identity(), *r) * self.hole_in_platform
    }
}
