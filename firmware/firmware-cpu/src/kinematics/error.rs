//! The typed errors of the 3-CPU kinematics: every way of leaving the safe set.
use core::fmt;

/// Why a kinematic query was refused. Leg indices are 0-based (leg 0 slides along x).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KinError {
    /// An input (orientation, slide, torque, guess) was NaN or infinite.
    NonFinite,
    /// The matrix given as an orientation is not a rotation (RᵀR ≠ I or det R ≠ 1).
    NotARotation,
    /// The orientation is outside the ball around home.
    OutsideWorkspace,
    /// A slide a_i is outside the actuator stroke.
    StrokeLimit { leg: u8 },
    /// det J_s / d³ is below the floor (actuation/constraint singularity ahead).
    Singular,
    /// The slides have no working-mode orientation.
    NoSolution,
    /// Newton's iteration did not reach the tolerance within its bounded iteration count.
    NotConverged,
}

impl fmt::Display for KinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinError::NonFinite => write!(f, "non-finite input"),
            KinError::NotARotation => write!(f, "matrix is not a rotation"),
            KinError::OutsideWorkspace => write!(f, "orientation outside the workspace ball"),
            KinError::StrokeLimit { leg } => write!(f, "slide {} outside its stroke", leg + 1),
            KinError::Singular => write!(
                f,
                "too close to a singularity (det J_s / d^3 below the floor)"
            ),
            KinError::NoSolution => write!(f, "slides have no working-mode solution"),
            KinError::NotConverged => write!(f, "Newton iteration did not converge"),
        }
    }
}

/// The reason the status frame reports for a kinematics refusal.
impl From<KinError> for protocol::FaultReason {
    fn from(e: KinError) -> Self {
        use protocol::FaultReason as F;
        match e {
            KinError::NonFinite | KinError::NotARotation => F::NonFinite,
            KinError::StrokeLimit { .. } => F::StrokeLimit,
            KinError::Singular | KinError::NotConverged => F::Singularity,
            KinError::OutsideWorkspace | KinError::NoSolution => F::Unreachable,
        }
    }
}

impl agent_core::machine::KinematicsError for KinError {
    fn is_not_converged(&self) -> bool {
        *self == KinError::NotConverged
    }
}
