//! Geometry of the 3-CPU wrist and the limits of its safe set.

/// Geometry and limits of a 3-CPU spherical wrist. Lengths in m, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CpuGeometry {
    /// Constant leg offset: slide position a_i at home (m).
    pub c: f32,
    /// Distance from the centre of rotation P to each U joint B_i (m).
    pub d: f32,
    /// Largest rotation angle from home in the safe set (rad).
    pub ball_max: f32,
    /// Floor on det J_s / d³ (1 at home, 0 at a singularity).
    pub det_min: f32,
    /// Slide stroke (min, max) (m).
    pub stroke: (f32, f32),
}

const DEG: f32 = core::f32::consts::PI / 180.0;

impl CpuGeometry {
    /// The reference cell (mechanics.md §5): c = 0.15 m, d = 0.10 m, a 30° ball around home,
    /// det J_s/d³ ≥ 0.3 (Newton reaches the f32 floor in 3 iterations there), stroke
    /// [0.09, 0.21] m (the 30° ball needs [0.10, 0.20]).
    pub const REFERENCE: CpuGeometry = CpuGeometry {
        c: 0.15,
        d: 0.10,
        ball_max: 30.0 * DEG,
        det_min: 0.3,
        stroke: (0.09, 0.21),
    };

    /// The reference limits with another c and d (for design studies); the stroke is scaled
    /// to stay [c − 0.6 d, c + 0.6 d].
    pub fn with_offsets(c: f32, d: f32) -> CpuGeometry {
        CpuGeometry {
            c,
            d,
            stroke: (c - 0.6 * d, c + 0.6 * d),
            ..CpuGeometry::REFERENCE
        }
    }
}
