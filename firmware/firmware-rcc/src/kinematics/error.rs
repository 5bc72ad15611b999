//! The typed errors of the 3-RCC kinematics: every way of leaving the safe set.
use core::fmt;

/// Why a kinematic query was refused. Leg indices are 0-based (leg 0 at θ0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KinError {
    /// An input (pose, limb length, force, guess) was NaN or infinite.
    NonFinite,
    /// The pose is outside the workspace: p_z ≤ 0, ρ ≥ ρ_max·e, or a limb not leaning inward.
    OutsideWorkspace,
    /// A limb length is outside the actuator stroke.
    StrokeLimit { leg: u8 },
    /// An R-joint angle φ or a passive slide q is outside its limit.
    JointLimit { leg: u8 },
    /// J_t is singular or too badly conditioned (inverse condition number below the floor).
    Singular,
    /// The limb lengths have no working-mode solution.
    NoSolution,
    /// Newton's iteration did not reach the tolerance within its bounded iteration count.
    NotConverged,
}

impl fmt::Display for KinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinError::NonFinite => write!(f, "non-finite input"),
            KinError::OutsideWorkspace => {
                write!(
                    f,
                    "outside the workspace (rho >= rho_max, p_z <= 0 or a limb leaning outward)"
                )
            }
            KinError::StrokeLimit { leg } => write!(f, "limb {} outside its stroke", leg + 1),
            KinError::JointLimit { leg } => {
                write!(f, "leg {} joint (phi or q) outside its limit", leg + 1)
            }
            KinError::Singular => write!(f, "singular or badly conditioned Jacobian"),
            KinError::NoSolution => write!(f, "limb lengths have no working-mode solution"),
            KinError::NotConverged => write!(f, "Newton iteration did not converge"),
        }
    }
}

/// The reason the status frame reports for a kinematics refusal.
impl From<KinError> for protocol::FaultReason {
    fn from(e: KinError) -> Self {
        use protocol::FaultReason as F;
        match e {
            KinError::NonFinite => F::NonFinite,
            KinError::StrokeLimit { .. } | KinError::JointLimit { .. } => F::StrokeLimit,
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
