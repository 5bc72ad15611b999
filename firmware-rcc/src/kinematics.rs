//! Closed-form kinematics (see shared/spec/mechanics.md).
