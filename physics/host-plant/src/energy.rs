//! Energy bookkeeping of the plant (J): what is stored, and the work the drives put in.

/// Energy breakdown.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// kinetic energy of both machines (platforms, legs, reflected rotor and screw inertia)
    pub kinetic: f64,
    /// gravitational potential energy of both machines
    pub gravity: f64,
    /// elastic energy in the contact (normal penalty + tangential springs)
    pub contact: f64,
    /// elastic energy in the drives' friction springs and end stops
    pub drive_springs: f64,
    /// total stored energy
    pub total: f64,
    /// cumulative work of the motor thrusts on the axes since the start
    pub work_in: f64,
}
