//! The tilt-and-slide search (mechanics.md §6), for a peg that rests on the hole's face (no
//! chamfer, a lateral error beyond the clearance) or on the chamfer's lower ridge (a tilted peg the
//! chamfer centred off the axis — the chamfer alone cannot tell an offset from a tilt).
//!
//! The translator cannot tilt the peg; the wrist can tilt the hole. With a relative tilt β the
//! peg's face meets the hole's at a single leading corner instead of a circle, and a peg moved a
//! distance δ away from that corner's side has the corner over the mouth. Down until it touches,
//! then slide toward the corner's side: the corner drops into the mouth and, sliding on, catches
//! the bore's far wall, whose curvature centres it — the translator now knows where the mouth is,
//! within the clearance. Then the wrist rights the hole while the peg is pushed down and toward
//! the far wall, and the insertion goes on in the bore from the mouth's centre.
//!
//! Steps: lift along the axis (the rim rises r·β as the hole tilts); offset while the wrist
//! tilts; descend (guarded); slide; right. The search gives up — hole not found — when every
//! lead's slide has gone its reach without catching a wall, or when its time budget
//! (`budget_s`) is spent; it first lifts the peg and has the wrist right the hole, so the safe
//! stop leaves the hole part level.

use super::{FineState, GOVERNOR_SPAN, RccStage, rate_limited_tilt, ticks};
use crate::agent::RccMachine;
use crate::config::{RccAgentConfig, SearchConfig};
use agent_core::machine::PlanContext;
use nalgebra::Vector3;
use protocol::FaultReason;

/// The lead directions tried in turn (task frame x, y): one, the one square to it (each covers
/// the holes that are not nearly square to it), then their opposites.
const LEADS: [[f32; 2]; 4] = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];

/// The longest the search may take before the slide of its last lead ends \[s\]: per lead, the
/// lift, the largest move to the next offset or tilt change (whichever is longer), the descent
/// (graded, then at the flat face's speed until nothing is under the peg) and the whole slide, with a margin; a search still
/// going then gives up.
pub(crate) fn budget_s(c: &RccAgentConfig) -> f32 {
    let s: &SearchConfig = &c.search;
    let v = s.move_limits.v_max;
    let ramp = 2.0 * v / s.move_limits.a_max;
    let lift = s.lift_m / v + ramp;
    let offset = s.offset_face_m.max(s.offset_ridge_m);
    let shift = (offset + s.reach_m) / v + ramp;
    let turn = 2.0 * s.tilt_rad / s.tilt_rate_rad_s;
    let flat = c.guard.flat_speed_m_s;
    let g = s.descend_grade_per_s;
    let graded = libm::logf(1.0 + g * (s.lift_m - s.descend_band_m).max(0.0) / flat) / g;
    let descend = graded + nothing_below(c) / flat;
    let slide = (offset + s.reach_m) / s.slide_speed_m_s;
    let per_lead = lift + shift.max(turn) + descend + slide;
    BUDGET_MARGIN * per_lead * LEADS.len() as f32
}

/// How far below the slow zone's top the descent goes before there is nothing under the peg:
/// the zone and as far below the stuck point as the tilted face can fall across the peg, r·β.
fn nothing_below(c: &RccAgentConfig) -> f32 {
    let s = &c.search;
    2.0 * s.descend_band_m + c.peg_radius_m * s.tilt_rad
}

/// The budget's margin over the sum of the steps' nominal times.
const BUDGET_MARGIN: f32 = 1.25;

/// The steps of the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchStep {
    /// Back off along the axis.
    Lift,
    /// The peg moves δ away from the leading corner's side while the wrist tilts the hole by β.
    Offset,
    /// Down (guarded) until the peg touches the face.
    Descend,
    /// Toward the corner's side until the corner catches the bore's far wall.
    Slide,
    /// The wrist rights the hole.
    Right,
    /// Not found: lift off, the wrist rights the hole, then the safe stop.
    GiveUp,
}

/// The search's memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Search {
    /// The leading corner's direction (task frame, lateral unit vector).
    pub(crate) lead: Vector3<f32>,
    /// How far the peg is moved away from it before going down \[m\].
    pub(crate) offset: f32,
    /// The tilt asked of the wrist so far and the tilt wanted (W, rotation vectors) \[rad\].
    pub(crate) asked: Vector3<f32>,
    pub(crate) want: Vector3<f32>,
    /// Where the step started (task frame): the stuck point, then the touch point.
    pub(crate) start: Vector3<f32>,
    /// The stuck point (task frame), where each attempt starts from.
    pub(crate) origin: Vector3<f32>,
    /// Which of the lead directions is being tried.
    pub(crate) attempt: usize,
    /// Ticks since the search started.
    pub(crate) elapsed: u32,
    /// Ticks in the step, and ticks the far-wall criterion has held.
    pub(crate) ticks: u32,
    pub(crate) blocked_ticks: u32,
}

impl Default for Search {
    fn default() -> Self {
        Self {
            lead: Vector3::x(),
            offset: 0.0,
            asked: Vector3::zeros(),
            want: Vector3::zeros(),
            start: Vector3::zeros(),
            origin: Vector3::zeros(),
            attempt: 0,
            elapsed: 0,
            ticks: 0,
            blocked_ticks: 0,
        }
    }
}

impl RccMachine {
    /// Starts the search from where the peg stands (`ridge`: stuck after sliding on a chamfer,
    /// so the mouth is near).
    pub(crate) fn start_search(&mut self, ctx: &PlanContext<'_, Self>, ridge: bool) {
        let s = &self.config.search;
        let start = self.frame.to_task(&ctx.pose().tip);
        self.fine.search = Search {
            lead: Vector3::new(LEADS[0][0], LEADS[0][1], 0.0),
            offset: if ridge {
                s.offset_ridge_m
            } else {
                s.offset_face_m
            },
            start,
            origin: start,
            ..Search::default()
        };
        self.goto_step(SearchStep::Lift);
    }

    /// The next lead direction from the stuck point, or "hole not found" when all were tried.
    /// Moved away from its lead by the offset, the peg's leading corner is over the mouth for a
    /// hole anywhere within the offset, except nearly square to the lead: there the far rim
    /// lifts the peg as it slides; the next directions cover that.
    fn next_attempt(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let search = &mut self.fine.search;
        search.attempt += 1;
        search.start = self.frame.to_task(&ctx.pose().tip);
        let Some(lead) = LEADS.get(search.attempt) else {
            self.goto_step(SearchStep::GiveUp);
            return;
        };
        search.lead = Vector3::new(lead[0], lead[1], 0.0);
        self.goto_step(SearchStep::Lift);
    }

    fn goto_step(&mut self, step: SearchStep) {
        self.fine.search.ticks = 0;
        self.fine.search.blocked_ticks = 0;
        self.stage = RccStage::Search(step);
    }

    /// One tick of the search.
    pub(crate) fn search(&mut self, ctx: &mut PlanContext<'_, Self>, step: SearchStep) {
        self.fine.search.ticks += 1;
        self.fine.search.elapsed += 1;
        let searching = !matches!(step, SearchStep::Right | SearchStep::GiveUp);
        if searching && self.fine.search.elapsed > ticks(budget_s(&self.config), ctx.dt()) {
            self.fine.search.start = self.frame.to_task(&ctx.pose().tip);
            self.goto_step(SearchStep::GiveUp);
            return;
        }
        match step {
            SearchStep::Lift => self.search_lift(ctx),
            SearchStep::Offset => self.search_offset(ctx),
            SearchStep::Descend => self.search_descend(ctx),
            SearchStep::Slide => self.search_slide(ctx),
            SearchStep::Right => self.search_right(ctx),
            SearchStep::GiveUp => self.search_give_up(ctx),
        }
    }

    /// Where the peg backs off to from the step's start: `lift` along the axis, above the stuck
    /// point too (a slide may end lower on the tilted face).
    fn lifted(&self) -> Vector3<f32> {
        let s = &self.fine.search;
        let z = s.start.z.max(s.origin.z) + self.config.search.lift_m;
        Vector3::new(s.start.x, s.start.y, z)
    }

    /// Asks the wrist for a step toward the wanted tilt, at most `rate`; true once there.
    fn ask_tilt(&mut self, dt: f32, rate: f32) -> bool {
        let f: &mut FineState = &mut self.fine;
        let (turn, there) = rate_limited_tilt(&mut f.search.asked, &f.search.want, rate, dt);
        f.turn = turn;
        there
    }

    /// Moves the set-point to `goal` (task frame) at the search's move limits; true once there.
    fn move_to(&self, ctx: &mut PlanContext<'_, Self>, goal: &Vector3<f32>) -> bool {
        let dt = ctx.dt();
        let w = self.frame.to_world(goal);
        ctx.tracker_mut()
            .step(&w, &self.config.search.move_limits, dt)
    }

    fn search_lift(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let up = self.lifted();
        if self.move_to(ctx, &up) {
            let s = &self.config.search;
            let lead = self.frame.dir_to_world(&self.fine.search.lead);
            // The hole's face highest on the lead side: its axis leans away from the corner.
            self.fine.search.want = lead.cross(&self.frame.axis()) * s.tilt_rad;
            self.goto_step(SearchStep::Offset);
        }
    }

    /// Lifted clear of the face (the lift exceeds the rim's rise under the peg), the move and
    /// the tilt go together.
    fn search_offset(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let s = self.fine.search;
        let up = self.lifted();
        let goal = Vector3::new(s.origin.x, s.origin.y, up.z) - s.lead * s.offset;
        let there = self.move_to(ctx, &goal);
        let tilted = self.ask_tilt(ctx.dt(), self.config.search.tilt_rate_rad_s);
        if there && tilted {
            self.goto_step(SearchStep::Descend);
        }
    }

    /// Down to the face, at the flat face's guarded speed (the touch's impact is v·√(k·m)) where
    /// the face is when the corner is over the mouth: within `descend_band_m` of the stuck
    /// point's height (the calibration tilt's rise across the peg). Above that the speed grows
    /// with the height, `descend_grade_per_s`: a face met there (the tilted rim, up to r·β
    /// higher: the hole is elsewhere) is met no faster than the guarded 0.65 mm/s.
    fn search_descend(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let s = c.search;
        let (_, sp) = self.task_tip_and_setpoint(ctx);
        let origin = self.fine.search.origin.z;
        let above = (sp.z - (origin + s.descend_band_m)).max(0.0);
        let v_max = c.guard.flat_speed_m_s + s.descend_grade_per_s * above;
        let lim = agent_core::config::MotionLimits {
            v_max: v_max.min(s.move_limits.v_max),
            a_max: s.move_limits.a_max,
        };
        let goal = self
            .frame
            .to_world(&(sp - Vector3::new(0.0, 0.0, 4.0 * s.lift_m)));
        let dt = ctx.dt();
        ctx.tracker_mut().step(&goal, &lim, dt);
        let lag = (ctx.pose().tip - ctx.tracker().pos).dot(&self.frame.axis());
        // Fast, the servo lags by about the touch's lag itself (≈ 0.09 mm at 7 mm/s).
        let touch = if v_max > c.guard.speed_m_s {
            c.guard.lag_m
        } else {
            s.touch_m
        };
        if lag > touch {
            self.fine.search.start = self.frame.to_task(&ctx.pose().tip);
            self.fine.push = s.push_n.min(ctx.task().insertion_force_n);
            self.goto_step(SearchStep::Slide);
        } else if sp.z < origin + s.descend_band_m - nothing_below(&c) {
            // Nothing under the peg where the face should be.
            self.next_attempt(ctx);
        }
    }

    fn search_slide(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let s = c.search;
        let dt = ctx.dt();
        self.push_along_axis(ctx, self.fine.push, s.slide_descent_m_s);
        let search = self.fine.search;
        self.hold_above(ctx, search.start.z - s.slide_floor_m);
        let gone = s.slide_speed_m_s * dt * search.ticks as f32;
        let target = search.start + search.lead * gone;
        self.slide_lateral(ctx, &target);
        let t = self.frame.to_task(&ctx.pose().tip);
        let behind = (target - t).dot(&search.lead);
        let servo_lag = self.lateral_servo_lag_m(ctx, s.slide_speed_m_s);
        let v_along = self.frame.dir_to_task(ctx.rate()).dot(&search.lead);
        let blocked = behind > servo_lag + s.slide_block_m
            && v_along < s.slide_block_frac * s.slide_speed_m_s;
        let dropped = search.start.z - t.z > s.drop_m;
        self.fine.search.blocked_ticks = if blocked { search.blocked_ticks + 1 } else { 0 };
        if dropped && self.fine.search.blocked_ticks >= ticks(s.slide_block_s, dt) {
            self.fine.search.want = Vector3::zeros();
            self.goto_step(SearchStep::Right);
        } else if gone > search.offset + s.reach_m {
            self.next_attempt(ctx);
        }
    }

    fn search_right(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = self.config;
        let s = c.search;
        self.push_along_axis(ctx, self.fine.push, c.contact.speed_m_s);
        let (kp, _, _) = c.control.gains.at(ctx.activation());
        let t = self.frame.to_task(&ctx.pose().tip);
        let lead = self.fine.search.lead;
        let press = Vector3::new(t.x, t.y, 0.0) + lead * (s.press_n / kp[0].max(1.0));
        self.move_lateral_toward(ctx, &press, f32::INFINITY);
        if self.ask_tilt(ctx.dt(), s.right_rate_rad_s) {
            // The corner rests against the far wall: probe back across the mouth for the near
            // one (the true clearance is not the nominal); the centre is half-way.
            self.enter_bore(ctx, false);
            self.fine.centre = Vector3::new(t.x, t.y, 0.0);
            self.fine.probe = Some((-lead, 0.0));
        }
    }
}

impl RccMachine {
    /// Not found: lift off the face, have the wrist right the hole, then the safe stop.
    fn search_give_up(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let up = self.lifted();
        let lifted = self.move_to(ctx, &up);
        let s = &mut self.fine.search;
        if !lifted {
            s.blocked_ticks = 0;
            return;
        }
        s.want = Vector3::zeros();
        if self.ask_tilt(ctx.dt(), self.config.search.tilt_rate_rad_s) {
            // Asked level: the wrist's loop settles onto it before the stop holds the pose.
            let search = &mut self.fine.search;
            search.blocked_ticks += 1;
            if search.blocked_ticks >= ticks(self.config.search.level_settle_s, ctx.dt()) {
                ctx.trip(FaultReason::HoleNotFound);
            }
        }
    }
}

impl RccMachine {
    /// The slide's lateral set-point: toward `target` (where the slide would be) along the lead,
    /// but no more than `slide_force_n` / K_xy ahead of the tip, and moving at the slide's
    /// velocity. Held
    /// back (a corner caught on the rim), a stiff set-point that ran on would throw the peg at
    /// the far wall once it slips; capped, it pushes with at most that force. Moving, the drives'
    /// friction feed-forward acts and the damping does not drag.
    fn slide_lateral(&self, ctx: &mut PlanContext<'_, Self>, target: &Vector3<f32>) {
        let s = &self.config.search;
        let (kp, _, _) = self.config.control.gains.at(ctx.activation());
        let (t, sp) = self.task_tip_and_setpoint(ctx);
        let lead = self.fine.search.lead;
        let cap = s.slide_force_n / kp[0].max(1.0);
        // Along the lead only: square to it the set-point follows the tip, so the far wall's
        // curvature can centre a peg that meets it off the lead.
        let ahead = (target - t).dot(&lead);
        let mut d = lead * agent_core::clampf(ahead, -cap, cap);
        // A speed governor as along the axis: faster than the slide, the push along the lead
        // falls off and turns into a brake (a corner slipping off the rim is caught, not thrown).
        let v_along = self.frame.dir_to_task(ctx.rate()).dot(&lead);
        let governor = agent_core::clampf(
            ((1.0 + GOVERNOR_SPAN) - v_along / s.slide_speed_m_s) / GOVERNOR_SPAN,
            -1.0,
            1.0,
        );
        if governor < 1.0 {
            d = d * governor.max(0.0) + lead * (cap * governor.min(0.0));
        }
        let v_axis = self.frame.dir_to_task(&ctx.tracker().vel).z;
        let v = lead * (s.slide_speed_m_s * governor.max(0.0));
        let pos = self
            .frame
            .to_world(&Vector3::new(t.x + d.x, t.y + d.y, sp.z));
        let vel = self.frame.dir_to_world(&Vector3::new(v.x, v.y, v_axis));
        let tracker = ctx.tracker_mut();
        tracker.pos = pos;
        tracker.vel = vel;
    }

    /// Keeps the axial set-point at or above `floor` (task z): while the hole is tilted, a
    /// corner that slips off the rim must not be pushed down into the leaning bore.
    fn hold_above(&self, ctx: &mut PlanContext<'_, Self>, floor: f32) {
        let (_, sp) = self.task_tip_and_setpoint(ctx);
        if sp.z >= floor {
            return;
        }
        let vel = self.frame.dir_to_task(&ctx.tracker().vel);
        let pos = self.frame.to_world(&Vector3::new(sp.x, sp.y, floor));
        let vel = self
            .frame
            .dir_to_world(&Vector3::new(vel.x, vel.y, vel.z.max(0.0)));
        let tracker = ctx.tracker_mut();
        tracker.pos = pos;
        tracker.vel = vel;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_search_budget_covers_every_slide_and_ends_before_the_fine_motion_timeout() {
        let c = RccAgentConfig::default();
        let s = &c.search;
        let slides = LEADS.len() as f32 * (s.offset_face_m + s.reach_m) / s.slide_speed_m_s;
        let budget = budget_s(&c);
        assert!(
            budget > slides,
            "budget {budget} s, slides alone {slides} s"
        );
        // The search starts after the approach and the stuck time; the budget must act first.
        assert!(
            budget < 0.8 * c.fine_timeout_s,
            "budget {budget} s, fine-motion timeout {} s",
            c.fine_timeout_s
        );
    }
}
