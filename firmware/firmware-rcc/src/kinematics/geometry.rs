//! Geometry of the 3-RCC platform and the limits of its safe set.
// agent-core's f32 sin/cos: libm's sinf/cosf compute in f64 (soft float on the M4F).
use agent_core::trig::sin_cos;
use nalgebra::Vector3;

/// Geometry and limits of a 3-RCC platform. Lengths in m, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RccGeometry {
    /// Centre-to-side distance of the base triangle (m), the paper's base "height".
    pub a: f32,
    /// Centre-to-side distance of the platform triangle (m).
    pub b: f32,
    /// Angle of leg 1's radial direction r_1 about base z (rad); legs at θ0 + k·120°.
    pub theta0: f32,
    /// Actuated limb length stroke (min, max) (m); see [`super::STROKE_TOLERANCE_M`].
    pub stroke: (f32, f32),
    /// R-joint angle (limb elevation) limits (min, max) (rad).
    pub phi_limits: (f32, f32),
    /// Passive platform slide limit |q_i| ≤ q_max (m).
    pub q_max: f32,
    /// Workspace radius as a fraction of e: the safe set has ρ < rho_ratio · e. Must be ≤ 1 to
    /// keep the working mode (every limb leaning inward); the singular cylinder is at 2.
    pub rho_ratio: f32,
    /// Floor on the inverse condition number σ_min/σ_max of J_t.
    pub inv_cond_min: f32,
}

/// Unit vectors of one leg in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegFrame {
    /// Radial direction r_i = [cos θ_i, sin θ_i, 0].
    pub r: Vector3<f32>,
    /// Tangential direction t_i = z × r_i (R-joint axis, passive slide axis).
    pub t: Vector3<f32>,
}

const DEG: f32 = core::f32::consts::PI / 180.0;

impl RccGeometry {
    /// The reference cell (mechanics.md §5): a = 0.30 m, b = 0.10 m (e = 0.20 m), θ0 = 90°,
    /// stroke [0.25, 0.50] m, ρ < e, φ ∈ [15°, 89.5°], |q| ≤ 0.20 m, 1/cond(J_t) ≥ 0.05.
    pub const REFERENCE: RccGeometry = RccGeometry {
        a: 0.30,
        b: 0.10,
        theta0: 90.0 * DEG,
        stroke: (0.25, 0.50),
        phi_limits: (15.0 * DEG, 89.5 * DEG),
        q_max: 0.20,
        rho_ratio: 1.0,
        inv_cond_min: 0.05,
    };

    /// e = a − b (m): the only combination of a and b the kinematics depends on.
    pub fn e(&self) -> f32 {
        self.a - self.b
    }

    /// The reference limits with other triangle sizes (for design studies).
    pub fn with_sides(a: f32, b: f32) -> RccGeometry {
        RccGeometry {
            a,
            b,
            ..RccGeometry::REFERENCE
        }
    }

    /// The three legs' unit vectors (r_i, t_i).
    pub fn legs(&self) -> [LegFrame; 3] {
        let third = 2.0 * core::f32::consts::FRAC_PI_3;
        let leg = |k: f32| {
            let th = self.theta0 + k * third;
            let (s, c) = sin_cos(th);
            LegFrame {
                r: Vector3::new(c, s, 0.0),
                t: Vector3::new(-s, c, 0.0),
            }
        };
        [leg(0.0), leg(1.0), leg(2.0)]
    }
}
