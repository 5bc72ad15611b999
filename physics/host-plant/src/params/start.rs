//! Where a run starts: the peg above the hole part. The contact model's hole part is everything
//! below the plane of its top face (the mouth), except the bore; a peg tip below that plane
//! starts inside the part or in the bore, in contact from the first tick (the reference peg
//! 60 mm longer, `peg_length_m = 0.14`, starts 10 mm deep at 6.2 kN).

use super::check::invalid;
use super::{ParamError, PlantParams};
use crate::plant::rotation_xyz;
use crate::world::World;
use nalgebra::Vector3;

impl PlantParams {
    /// Height of the peg's lowest point (on the rim of its tip face) above the plane of the hole
    /// part's top face at the initial pose, with the true placement (m).
    pub fn start_clearance_m(&self) -> f64 {
        let world = World::new(self);
        let p = Vector3::from(self.initial.rcc_platform_m);
        let q = rotation_xyz(&self.initial.cpu_euler_deg.map(f64::to_radians));
        let peg_in_hole = world.hole_pose(&q).inverse() * world.peg_pose(&p);
        let tip = peg_in_hole.translation.vector;
        let axis = peg_in_hole.rotation * Vector3::z();
        let rim_drop = 0.5 * self.parts.peg_diameter_m * (1.0 - axis.z * axis.z).max(0.0).sqrt();
        tip.z - rim_drop
    }

    /// The peg starts above the hole part (the error's key is `initial.rcc_platform_m`).
    pub fn validate_start(&self) -> Result<(), ParamError> {
        let c = self.start_clearance_m();
        if c > 0.0 {
            return Ok(());
        }
        invalid(
            "initial.rcc_platform_m",
            &format!(
                "the peg's tip starts {:.1} mm below the hole part's top face (inside the part \
                 or its bore): start above it (a smaller p_z, or a shorter parts.peg_length_m)",
                -c * 1e3
            ),
        )
    }
}
