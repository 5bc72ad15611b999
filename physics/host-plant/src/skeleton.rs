//! The machines as a viewer draws them: both machines' frames and joint points in W at a
//! configuration (3-RCC platform position p, wrist orientation R), from the same models the
//! dynamics integrate. Observation only: nothing here feeds back into the plant.
//!
//! - 3-RCC: leg i's R joint sits at A_i = a·r_i in the base frame (the midpoint of a side of the
//!   base triangle, whose corners are at −2a·r_i); the limb of length d_i runs from A_i to its
//!   platform end C_i = A_i + d_i·u_i; the platform-side C joint slides along t_i from C_i to the
//!   platform point p + b·r_i (the midpoint of a side of the platform triangle, corners
//!   p − 2b·r_i).
//! - 3-CPU: leg i's C joint slides along the frame axis e_i; its slide a_i counts from −c·e_i
//!   (the slide's zero, where the drive is drawn), so the carriage is at (a_i − c)·e_i; the leg
//!   reaches from there, perpendicular to e_i, to its U joint B_i = d·R·b_i; the platform
//!   triangle has the corners B_i.
use crate::contact::ContactGeometry;
use crate::cpu_dynamics::CpuModel;
use crate::rcc_dynamics::RccModel;
use crate::world::World;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// The 3-RCC at one configuration (W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RccSkeleton {
    /// base frame → W
    pub base: Isometry3<f64>,
    /// platform frame → W (the base frame translated to p: the platform never rotates)
    pub platform: Isometry3<f64>,
    /// base triangle corners
    pub base_corners: [Point3<f64>; 3],
    /// R joints A_i
    pub r_joints: [Point3<f64>; 3],
    /// limbs' platform ends C_i
    pub limb_ends: [Point3<f64>; 3],
    /// platform points p + b·r_i, where each C joint's slide ends
    pub platform_joints: [Point3<f64>; 3],
    /// platform triangle corners
    pub platform_corners: [Point3<f64>; 3],
}

/// The 3-CPU wrist at one configuration (W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpuSkeleton {
    /// fixed frame → W (origin at the centre of rotation P)
    pub base: Isometry3<f64>,
    /// platform frame → W
    pub platform: Isometry3<f64>,
    /// each slide's zero −c·e_i (the drives)
    pub drives: [Point3<f64>; 3],
    /// the C joints' carriages (a_i − c)·e_i
    pub carriages: [Point3<f64>; 3],
    /// U joints B_i (the platform triangle's corners)
    pub u_joints: [Point3<f64>; 3],
}

/// Both machines and both parts at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Skeleton {
    pub rcc: RccSkeleton,
    pub cpu: CpuSkeleton,
    /// peg frame → W (origin at the tip-face centre, z into the peg)
    pub peg: Isometry3<f64>,
    /// hole frame → W (origin at the mouth centre, z out of the hole)
    pub hole: Isometry3<f64>,
}

impl Skeleton {
    /// The skeleton of the true cell `world` with the models `rcc`, `cpu` at platform position
    /// `p` (3-RCC base frame) and wrist orientation `q` (3-CPU fixed frame).
    pub fn new(
        world: &World,
        rcc: &RccModel,
        cpu: &CpuModel,
        p: &Vector3<f64>,
        q: &UnitQuaternion<f64>,
    ) -> Skeleton {
        Skeleton {
            rcc: rcc_skeleton(world, rcc, p),
            cpu: cpu_skeleton(world, cpu, q),
            peg: world.peg_pose(p),
            hole: world.hole_pose(q),
        }
    }
}

fn rcc_skeleton(world: &World, rcc: &RccModel, p: &Vector3<f64>) -> RccSkeleton {
    let base = world.rcc_base;
    let a = rcc.e + rcc.b;
    let legs = rcc.legs(p);
    let w = |v: Vector3<f64>| base * Point3::from(v);
    let r = rcc.r;
    RccSkeleton {
        base,
        platform: base * Translation3::from(*p),
        base_corners: r.map(|ri| w(ri * (-2.0 * a))),
        r_joints: r.map(|ri| w(ri * a)),
        limb_ends: core::array::from_fn(|i| w(r[i] * a + legs[i].u * legs[i].d)),
        platform_joints: r.map(|ri| w(p + ri * rcc.b)),
        platform_corners: r.map(|ri| w(p - ri * (2.0 * rcc.b))),
    }
}

fn cpu_skeleton(world: &World, cpu: &CpuModel, q: &UnitQuaternion<f64>) -> CpuSkeleton {
    let base = world.cpu_base;
    let legs = cpu.legs(q);
    let w = |v: Vector3<f64>| base * Point3::from(v);
    let axis = |i: usize| Vector3::ith(i, 1.0);
    CpuSkeleton {
        base,
        platform: base * Isometry3::from_parts(Translation3::identity(), *q),
        drives: core::array::from_fn(|i| w(axis(i) * -cpu.c)),
        carriages: core::array::from_fn(|i| w(axis(i) * (legs[i].a - cpu.c))),
        u_joints: legs.map(|l| w(l.b)),
    }
}

/// What drawing the cell at any configuration needs: the true placement, both machines' models
/// and the parts' meridian profiles (the contact model's own, chamfers included).
#[derive(Debug, Clone, PartialEq)]
pub struct MachineGeometry {
    pub world: World,
    pub rcc: RccModel,
    pub cpu: CpuModel,
    pub parts: ContactGeometry,
}

impl MachineGeometry {
    /// The skeleton at platform position `p` and wrist orientation `q`.
    pub fn at(&self, p: &Vector3<f64>, q: &UnitQuaternion<f64>) -> Skeleton {
        Skeleton::new(&self.world, &self.rcc, &self.cpu, p, q)
    }
}
