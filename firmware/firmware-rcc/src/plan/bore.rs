//! In the bore. First the mouth's centre: a peg that slid in off the chamfer entered at the
//! mouth's edge on the side it came from, so a slow probe across the mouth along the slide
//! (until the tip stops following: the far wall; across the slide the set-point follows the tip,
//! so the round wall slides it level with the centre) finds the centre half-way. Then the
//! insertion: the programmed force, governed to the insertion speed and slowing toward the
//! programmed depth; laterally stiff about that centre.
//!
//! The tilt. The wrist turns about its centre P at the mouth, and the peg can only translate. If
//! the hole's axis is tilted by θ from the peg's, the bore's wall pushes the peg's tip sideways by
//! ≈ θ·ℓ − c_R at a lever ℓ below P (c_R the radial clearance): the translator's lateral offset
//! from the mouth's centre, over ℓ, is an estimate of the relative tilt — observable from its own
//! encoders, not from the wrist, whose drive friction (≈ 0.25 N·m) hides the contact moment
//! f·ℓ. The wrist is asked to turn the hole onto the peg at gain × that estimate (a remote centre
//! compliance emulated across the bus); it settles where the tip just stops touching, a residual
//! tilt ≤ c_R/ℓ, half of what still fits at that depth, (D − d)/ℓ.

use super::{RccStage, ticks};
use crate::agent::RccMachine;
use agent_core::machine::PlanContext;
use agent_core::{maxf, minf};
use nalgebra::Vector3;
use protocol::FaultReason;

impl RccMachine {
    /// Into the bore (`slid`: off the chamfer, so the mouth's centre is probed first).
    pub(crate) fn enter_bore(&mut self, ctx: &PlanContext<'_, Self>, slid: bool) {
        let c = &self.config;
        let t = self.frame.to_task(&ctx.pose().tip);
        let f = &mut self.fine;
        f.centre = Vector3::new(t.x, t.y, 0.0);
        // Slid since the guard band (the chamfer can slide the soft peg before a contact is seen).
        let slide = f.centre - f.band_lat.unwrap_or(f.contact_lat);
        f.probe = if slid && agent_core::norm(&slide) > c.bore.probe_min_slide_m {
            Some((slide / agent_core::norm(&slide), 0.0))
        } else {
            None
        };
        f.best_distance = self.distance;
        f.since_progress = 0;
        f.returning = false;
        f.push = maxf(
            f.push,
            minf(c.bore.probe_push_n, ctx.task().insertion_force_n),
        );
        self.stage = RccStage::Bore;
    }

    /// One tick in the bore.
    pub(crate) fn in_bore(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let dt = ctx.dt();
        if self.probe_step(ctx) {
            return;
        }
        let force = ctx.task().insertion_force_n;
        let depth = ctx.task().insertion_depth_m;
        // In a stall the push comes back slowly after each relief (stepped, it rings).
        let stalled = self.stalled(dt);
        let ramp_s = if stalled {
            c.bore.relief_s
        } else {
            c.contact.force_ramp_s
        };
        self.fine.push = minf(self.fine.push + force * dt / ramp_s, force);
        let left = maxf(depth + self.distance, 0.0);
        // A push that comes back after a relief may find the peg lifted off what stalls it: it
        // meets it again at the guarded speed, not at the insertion's.
        let v = if stalled {
            c.guard.speed_m_s
        } else {
            minf(
                minf(
                    c.bore.speed_m_s,
                    c.guard.speed_m_s + fpu_sqrt::sqrtf(2.0 * c.bore.decel_m_s2 * left),
                ),
                maxf(c.guard.speed_m_s, c.bore.entry_rate_per_s * -self.distance),
            )
        };
        if self.wedged(dt) {
            // Off, and ramped back afterwards: a push stepped back on would hit like an impact.
            self.fine.push = 0.0;
        }
        self.push_along_axis(ctx, self.fine.push, v);
        let centre = self.fine.centre;
        let step = if self.fine.returning {
            c.bore.probe_speed_m_s * dt
        } else {
            f32::INFINITY
        };
        if self.move_lateral_toward(ctx, &centre, step) {
            self.fine.returning = false;
        }
        if !self.fine.returning {
            self.estimate_tilt(ctx);
        }
        if -self.distance >= depth - c.end.depth_tolerance_m {
            self.begin_stop(ctx);
            return;
        }
        if self.distance < self.fine.best_distance - c.bore.progress_m {
            self.fine.best_distance = self.distance;
            self.fine.since_progress = 0;
        } else {
            self.fine.since_progress += 1;
        }
        if self.fine.since_progress >= ticks(c.bore.jam_s, dt) {
            ctx.trip(FaultReason::Jammed);
        }
    }

    /// No progress for `relief_after_s`: a stall, relieved (see `BoreConfig::relief_s`).
    fn stalled(&self, dt: f32) -> bool {
        self.fine.since_progress >= ticks(self.config.bore.relief_after_s, dt)
    }

    /// True while the push is off to relieve a wedge (see `BoreConfig::relief_s`).
    fn wedged(&self, dt: f32) -> bool {
        let b = &self.config.bore;
        let after = ticks(b.relief_after_s, dt);
        let cycle = after + ticks(b.relief_s, dt);
        self.stalled(dt)
            && self
                .fine
                .since_progress
                .checked_rem(cycle)
                .is_some_and(|r| r >= after)
    }

    /// The probe across the mouth: the x-y set-point moves along the slide direction until the
    /// tip stops following it (it lags by more than the servo's own lag at the probe speed plus
    /// `probe_block`); the mouth's centre is half-way along it. Across it the set-point follows
    /// the tip: the peg enters at the mouth's edge wherever the chamfer drops it (a tilt moves
    /// that point round the edge), and the far wall slides it across to the centre's line.
    /// True while probing.
    fn probe_step(&mut self, ctx: &mut PlanContext<'_, Self>) -> bool {
        let Some((dir, gone)) = self.fine.probe else {
            return false;
        };
        let b = self.config.bore;
        let gone = gone + b.probe_speed_m_s * ctx.dt();
        let t = self.frame.to_task(&ctx.pose().tip);
        let lat = Vector3::new(t.x, t.y, 0.0);
        // Across the probe the set-point follows the tip: the round far wall slides it to its
        // point farthest along `dir`, level with the centre across it.
        let ahead = (self.fine.centre - lat).dot(&dir) + gone;
        let target = lat + dir * ahead;
        let servo_lag = self.lateral_servo_lag_m(ctx, b.probe_speed_m_s);
        self.push_along_axis(ctx, b.probe_push_n, self.config.guard.speed_m_s);
        if ahead > servo_lag + b.probe_block_m || gone > b.probe_max_m {
            // Along the probe half-way between the walls; across it where the far wall put the
            // tip. A round wall slides it across by at most the clearance, and it went along at
            // least that far: a tilted bore that pushes it further across is not the mouth.
            let moved = lat - self.fine.centre;
            let along = moved.dot(&dir);
            let mut across = moved - dir * along;
            let n = agent_core::norm(&across);
            let bound = maxf(along, 0.0);
            if n > bound {
                across *= bound / n;
            }
            self.fine.centre += dir * (along * 0.5) + across;
            self.fine.probe = None;
            // Back to the centre from the tip, at the probe's speed.
            self.move_lateral_toward(ctx, &lat, f32::INFINITY);
            self.fine.returning = true;
            return false;
        }
        self.fine.probe = Some((dir, gone));
        self.move_lateral_toward(ctx, &target, f32::INFINITY);
        true
    }

    /// The relative tilt from the tip's lateral offset from the mouth's centre over its lever
    /// below the wrist's centre, and the turn asked of the wrist.
    fn estimate_tilt(&mut self, ctx: &PlanContext<'_, Self>) {
        let c = &self.config;
        let axis = self.frame.axis();
        // The wrist's centre P is W's origin (nominal); the lever is how far the tip is below it.
        let lever = -ctx.pose().tip.dot(&axis);
        if lever < c.bore.tilt_min_lever_m {
            return;
        }
        let t = self.frame.to_task(&ctx.pose().tip);
        let offset = self
            .frame
            .dir_to_world(&(Vector3::new(t.x, t.y, 0.0) - self.fine.centre));
        // Pushed toward +offset by a bore that leans that way going down: the hole's axis must
        // turn about axis × offset.
        self.fine.tilt = axis.cross(&offset) / lever;
        self.fine.turn = self.fine.tilt * c.bore.tilt_gain_per_s;
    }

    /// Depth reached: stop at the programmed depth, laterally where the tip is.
    fn begin_stop(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let depth = ctx.task().insertion_depth_m;
        let t = self.frame.to_task(&ctx.pose().tip);
        self.hold = self.frame.to_world(&Vector3::new(t.x, t.y, -depth));
        let sp = ctx.tracker_mut();
        sp.vel = Vector3::zeros();
        self.fine.settle_ticks = 0;
        self.stage = RccStage::Stopping;
    }
}
