//! The activation function f of the paper's Fig. 8 / Eq. 20: 0 while the parts are far apart
//! (PID), 1 in fine motion (impedance), as a function of the mutual z distance.

use crate::config::ActivationParams;
use protocol::ActivationKind;

/// f(distance) ∈ \[0, 1\]. `distance` is the mutual z distance (tip above the mouth is positive).
/// Step: 1 at or below the switch distance (Eq. 20). Smoothstep (C¹) and raised cosine (C¹): 0 at
/// the switch distance, rising to 1 at `switch − blend_width`. Non-finite distance → 0 (the safe,
/// stiff position mode; the caller faults on non-finite values anyway).
pub fn activation(p: &ActivationParams, distance: f32) -> f32 {
    if !distance.is_finite() {
        return 0.0;
    }
    if p.kind == ActivationKind::Step || p.blend_width_m.is_nan() || p.blend_width_m <= 0.0 {
        return if distance <= p.switch_distance_m {
            1.0
        } else {
            0.0
        };
    }
    // Progress through the blend: 0 at the switch distance, 1 a blend width below it.
    let s = ((p.switch_distance_m - distance) / p.blend_width_m).clamp(0.0, 1.0);
    match p.kind {
        ActivationKind::Smoothstep => s * s * (3.0 - 2.0 * s),
        ActivationKind::Cosine => 0.5 - 0.5 * crate::trig::cos(core::f32::consts::PI * s),
        ActivationKind::Step => 1.0,
    }
}

/// Blends a PID gain into an impedance gain: (1 − f)·pid + f·imp.
pub fn blend(pid: f32, imp: f32, f: f32) -> f32 {
    let f = f.clamp(0.0, 1.0);
    (1.0 - f) * pid + f * imp
}
