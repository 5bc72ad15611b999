//! Fine motion before contact: one continuous descent along the hole axis whose speed limit falls
//! smoothly to the guarded speed at the top of the guard band (never stopping there: drives at rest
//! would first have to break away from their friction, and then lurch), laterally soft inside the
//! band; contact is detected from the agent's own signals:
//!
//! - the tip lags the descending set-point (the axial spring is being compressed by something);
//! - it lags a little and moves clearly slower than the set-point for a few ticks (it has been
//!   stopped: the impact lasts ≈ 3 ms);
//! - it moves sideways although the lateral axes are soft (a chamfer pushes it).
//!
//! A tip that lags by a collision's margin above the band, or is stopped short by an impact there,
//! hit the part where it cannot be if the calibration is within its stated uncertainty:
//! `Collision`, a safe stop.

use super::{RccStage, ticks};
use crate::agent::RccMachine;
use agent_core::config::MotionLimits;
use agent_core::machine::PlanContext;
use agent_core::{maxf, minf};
use nalgebra::Vector3;
use protocol::FaultReason;

impl RccMachine {
    /// One tick of the approach and the guarded descent.
    pub(crate) fn approach(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let g = c.guard;
        let axis = self.frame.axis();
        // The set-point leads the tip by the servo's lag: slow it down by the nearer of the two,
        // so the tip, not only the set-point, arrives at the band at the guarded speed.
        let sp_distance = self.setpoint_distance(ctx);
        let above = maxf(minf(self.distance, sp_distance) - g.band_m, 0.0);
        let v_max = self.guarded_speed(sp_distance) + fpu_sqrt::sqrtf(2.0 * g.decel_m_s2 * above);
        let lim = MotionLimits {
            v_max: minf(v_max, c.approach_limits.v_max),
            a_max: c.approach_limits.a_max,
        };
        self.stage = if above > 0.0 {
            RccStage::Approach
        } else {
            RccStage::Guarded
        };
        // A goal below the guard's floor, so the set-point never stops in the band.
        let floor = self.bore_floor();
        let depth = ctx.task().insertion_depth_m;
        let goal = self.frame.mouth - axis * (depth + floor + c.search.lift_m);
        let dt = ctx.dt();
        ctx.tracker_mut().step(&goal, &lim, dt);
        if self.stage == RccStage::Guarded {
            self.soften_lateral(ctx);
        }
        let lag = (ctx.pose().tip - ctx.tracker().pos).dot(&axis);
        if self.stage == RccStage::Approach {
            if lag > g.collision_lag_m || self.stopped_by_impact(ctx) {
                ctx.trip(FaultReason::Collision);
            }
            return;
        }
        if self.touched(ctx, lag) {
            self.begin_contact(ctx, lag);
        } else if self.fine.sliding && self.dropped_in(ctx) {
            // Slid off the chamfer into the bore at the guarded push alone.
            self.enter_bore(ctx, true);
        } else if self.distance < -floor {
            // In the bore without a contact (a lateral error within the clearance).
            self.enter_bore(ctx, self.fine.sliding);
        }
    }

    /// The set-point's speed in the band where the tip is: on the face's height the flat face may
    /// be met; below it, with a chamfer, only the chamfer (its 45° lowers the normal speed); below
    /// the lowest first contact (the chamfer's bottom, the hole a band lower than believed)
    /// nothing but the bore's wall, met at the tilt's angle. Without a chamfer the flat face is
    /// met where it is believed to be, give or take its tilt across the peg: slowest there, from
    /// where the set-point (it leads the tip) enters that zone to where the tip leaves it.
    fn guarded_speed(&self, sp_distance: f32) -> f32 {
        let c = &self.config;
        let g = &c.guard;
        let chamfered = c.chamfer_depth_m > 0.0;
        let in_flat_zone =
            minf(self.distance, sp_distance) < g.flat_zone_m && self.distance > -g.flat_zone_m;
        if self.distance < -(g.band_m + c.chamfer_depth_m) {
            g.below_speed_m_s
        } else if self.distance < 0.0 && chamfered {
            g.chamfer_speed_m_s
        } else if !chamfered && in_flat_zone {
            g.flat_speed_m_s
        } else {
            g.outer_speed_m_s
        }
    }

    /// The set-point's distance above the mouth along the hole axis (the tip's plus its lag).
    fn setpoint_distance(&self, ctx: &PlanContext<'_, Self>) -> f32 {
        self.distance + (ctx.tracker().pos - ctx.pose().tip).dot(&self.frame.axis())
    }

    /// The contact criteria of the guarded descent (see the module's documentation).
    fn touched(&mut self, ctx: &PlanContext<'_, Self>, lag: f32) -> bool {
        let g = self.config.guard;
        let axis = self.frame.axis();
        let v_sp = ctx.tracker().vel.dot(&axis);
        let v_tip = ctx.rate().dot(&axis);
        // Descending at least half the guarded speed where it is (the flat face's is slower);
        // the set-point is `lag` below the tip.
        let descending = v_sp < -0.5 * minf(g.speed_m_s, self.guarded_speed(self.distance - lag));
        self.note_following(lag);
        let slow =
            descending && self.fine.kept_up && v_tip > g.slow_frac * v_sp && lag > g.slow_lag_m;
        if slow {
            self.fine.slow_ticks += 1;
        } else {
            self.fine.slow_ticks = 0;
        }
        // A sideways rate alone is also velocity noise: a contact slows the descent as well. A
        // slide (a distance, not a rate) without that is a chamfer too — the guarded push alone
        // slides the soft peg: noted, so its drop into the bore is seen.
        let t = self.frame.to_task(&ctx.pose().tip);
        let lat = Vector3::new(t.x, t.y, 0.0);
        let f = &mut self.fine;
        match f.band_lat {
            None => f.band_lat = Some(lat),
            Some(at) if !f.sliding && agent_core::norm(&(lat - at)) > g.slid_m => {
                f.sliding = true;
                f.contact_distance = self.distance;
                f.contact_lat = at;
            }
            Some(_) => {}
        }
        let sideways =
            agent_core::norm(&(ctx.rate() - axis * v_tip)) > g.sideways_m_s && lag > g.slow_lag_m;
        lag > g.lag_m || sideways || self.fine.slow_ticks >= ticks(g.slow_s, ctx.dt())
    }

    /// Notes once the tip has followed the set-point down by `follow_m` (a distance: at the
    /// flat face's speed the rate is one encoder count a tick, all noise).
    fn note_following(&mut self, lag: f32) {
        let follow_m = self.config.guard.follow_m;
        let f = &mut self.fine;
        // From the band's top, or from where the tip was last level with the set-point (it
        // overshoots each slowing, the flat face's zone's too, and may rest there).
        if lag <= 0.0 || f.band_lat.is_none() {
            f.follow_from = self.distance;
            f.kept_up = false;
        } else if f.follow_from - self.distance > follow_m {
            f.kept_up = true;
        }
    }

    /// Contact: from now on the programmed force, starting from what the impedance pushes.
    fn begin_contact(&mut self, ctx: &mut PlanContext<'_, Self>, lag: f32) {
        let (kp, _, _) = self.config.control.gains.at(ctx.activation());
        let f = &mut self.fine;
        f.push = agent_core::clampf(kp[2] * lag, 0.0, ctx.task().insertion_force_n);
        f.contact_distance = self.distance;
        let t = self.frame.to_task(&ctx.pose().tip);
        f.contact_lat = Vector3::new(t.x, t.y, 0.0);
        f.best_distance = self.distance;
        f.since_progress = 0;
        self.stage = RccStage::Contact;
    }
}
