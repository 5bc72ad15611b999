//! On the chamfer or the face: the programmed force along the axis (ramped up, governed to the
//! contact speed), the lateral axes soft — the set-point follows the tip, a weak spring toward
//! the nominal axis — so the chamfer slides the peg inward (with a stiff x-y loop it would have to
//! beat K_xy × the lateral error, which it cannot at 15 N beyond ≈ 0.2 mm). The peg is in the bore
//! once it is below the chamfer's corner; a peg that stays still instead is on the face or on the
//! chamfer's lower ridge, and the search takes over.

use super::ticks;
use crate::agent::RccMachine;
use agent_core::machine::PlanContext;
use agent_core::minf;
use nalgebra::Vector3;
use protocol::FaultReason;

impl RccMachine {
    /// One tick in contact before the bore.
    pub(crate) fn on_contact(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let dt = ctx.dt();
        let force = ctx.task().insertion_force_n;
        self.fine.push = minf(self.fine.push + force * dt / c.contact.force_ramp_s, force);
        self.push_along_axis(ctx, self.fine.push, self.contact_speed());
        self.soften_lateral(ctx);
        if self.dropped_in(ctx) || self.distance < -self.bore_floor() {
            self.enter_bore(ctx, true);
            return;
        }
        let f = &mut self.fine;
        if self.distance < f.best_distance - c.contact.stuck_progress_m {
            f.best_distance = self.distance;
            f.since_progress = 0;
        } else {
            f.since_progress += 1;
        }
        if f.since_progress >= ticks(c.contact.stuck_s, dt) {
            // Still after sliding (a tilted peg parked on the chamfer's lower ridge, the mouth
            // within r·θ), or on the face where it touched (the mouth anywhere within the lateral
            // uncertainty).
            let t = self.frame.to_task(&ctx.pose().tip);
            // Slid since the guard band (a chamfer can slide the soft peg before the contact
            // is detected).
            let from = self.fine.band_lat.unwrap_or(self.fine.contact_lat);
            let slid = Vector3::new(t.x, t.y, 0.0) - from;
            let ridge = agent_core::norm(&slid) > c.bore.probe_min_slide_m;
            if ridge && c.cone.enabled {
                self.start_cone();
            } else if c.search.enabled {
                self.start_search(ctx, ridge);
            } else {
                ctx.trip(FaultReason::HoleNotFound);
            }
        }
    }

    /// The governor's speed on the chamfer: slower where the peg's edge meets the chamfer's
    /// lower ridge, the bore's edge (an impact, v·√(k·m), of the whole tilted face's edge).
    fn contact_speed(&self) -> f32 {
        let c = &self.config;
        let at_ridge = (self.distance + c.chamfer_depth_m).abs() < c.contact.ridge_zone_m;
        if c.chamfer_depth_m > 0.0 && at_ridge {
            c.contact.ridge_speed_m_s
        } else {
            c.contact.speed_m_s
        }
    }

    /// In the bore: below where it touched, going down, no longer sliding sideways, for a while.
    pub(crate) fn dropped_in(&mut self, ctx: &PlanContext<'_, Self>) -> bool {
        let c = &self.config.contact;
        let axis = self.frame.axis();
        let along = ctx.rate().dot(&axis);
        let sideways = agent_core::norm(&(ctx.rate() - axis * along));
        let below = self.fine.contact_distance - self.distance;
        let sliding_down = along < -0.5 * c.speed_m_s;
        if below > c.entry_drop_m && sliding_down && sideways < c.settled_sideways_m_s {
            self.fine.dropped_ticks += 1;
        } else {
            self.fine.dropped_ticks = 0;
        }
        self.fine.dropped_ticks >= ticks(c.dropped_s, ctx.dt())
    }

    /// Below this distance the tip is in the bore whatever was seen: below the lowest place the
    /// chamfer's corner can be (the hole as much as the guard band lower than believed).
    pub(crate) fn bore_floor(&self) -> f32 {
        let c = &self.config;
        c.guard.band_m + c.chamfer_depth_m + c.contact.entry_below_contact_m
    }
}
