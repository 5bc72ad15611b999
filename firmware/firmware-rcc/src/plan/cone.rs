//! The cone: for a peg parked on the chamfer's lower ridge. A peg tilted by θ relative to the
//! hole is centred by the chamfer r·θ off the true axis, where its edge straddles the corner of
//! chamfer and bore at two points and friction holds it (mechanics.md §6; seen for θ ≳ 0.15°
//! with a lateral error). The chamfer cannot tell that offset from a lateral error, and the
//! translator cannot tilt the peg — but the wrist can tilt the hole. So the translator asks the
//! wrist to sweep the hole's axis around a cone of half-angle A while it keeps pushing, laterally
//! soft: where the sweep passes −θ the relative tilt is |θ| − A, the chamfer centres the peg on
//! the axis and it drops into the bore, where the tilt servo takes over from the tilt the cone
//! left. The cones' half-angles cover the tilt range in steps the chamfer tolerates.

use super::{RccStage, rate_limited_tilt};
use crate::agent::RccMachine;
use agent_core::machine::PlanContext;
use nalgebra::Vector3;
use protocol::FaultReason;

/// The cone sweep's memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Which cone (index into the configured half-angles).
    pub(crate) ring: usize,
    /// The sweep's angle around the axis so far on this cone \[rad\].
    pub(crate) swept: f32,
    /// Two lateral unit vectors (W) fixed at the start: the cone's directions.
    pub(crate) e1: Vector3<f32>,
    pub(crate) e2: Vector3<f32>,
    /// The tilt asked of the wrist so far (W, rotation vector) \[rad\].
    pub(crate) asked: Vector3<f32>,
}

impl Default for Cone {
    fn default() -> Self {
        Self {
            ring: 0,
            swept: 0.0,
            e1: Vector3::x(),
            e2: Vector3::y(),
            asked: Vector3::zeros(),
        }
    }
}

impl RccMachine {
    /// Starts the cone sweep from the ridge.
    pub(crate) fn start_cone(&mut self) {
        self.fine.cone = Cone {
            e1: self.frame.dir_to_world(&Vector3::x()),
            e2: self.frame.dir_to_world(&Vector3::y()),
            ..Cone::default()
        };
        self.stage = RccStage::Cone;
    }

    /// One tick of the cone: the contact's push and soft lateral axes, the wrist asked one step
    /// along the cone; into the bore when the peg drops.
    pub(crate) fn cone(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let push = self.fine.push;
        self.push_along_axis(ctx, push, c.contact.speed_m_s);
        self.soften_lateral(ctx);
        if self.dropped_in(ctx) || self.distance < -self.bore_floor() {
            self.enter_bore(ctx, true);
            return;
        }
        let k = &c.cone;
        let dt = ctx.dt();
        let cone = &mut self.fine.cone;
        let Some(&half_angle) = k.half_angles_rad.get(cone.ring) else {
            // Not a ridge the cones can free (no chamfer: the corner is on the rim's edge): the
            // search, from the tilt the wrist is at.
            if c.search.enabled {
                let asked = cone.asked;
                self.start_search(ctx, true);
                self.fine.search.asked = asked;
            } else {
                ctx.trip(FaultReason::HoleNotFound);
            }
            return;
        };
        // agent-core's f32 trig: libm's sinf/cosf compute in f64 (soft-float on the M4F).
        let (sin, cos) = agent_core::trig::sin_cos(cone.swept);
        let dir = cone.e1 * cos + cone.e2 * sin;
        let want = dir * half_angle;
        let (turn, on_cone) = rate_limited_tilt(&mut cone.asked, &want, k.radial_rate_rad_s, dt);
        if on_cone {
            // On the cone: sweep around it.
            cone.swept += core::f32::consts::TAU * dt / k.period_s;
            if cone.swept >= core::f32::consts::TAU {
                cone.swept = 0.0;
                cone.ring += 1;
            }
        }
        self.fine.turn = turn;
    }
}
