//! Gross motion: the pre-mate point above the mouth, then down the hole axis to the switch
//! distance. A guarded move: a tip that lags its set-point by more than a contact could explain
//! has hit something — the part higher than the agents believe — and stops (`Collision`); so does
//! a tip stopped short by an impact, which a chamfer may otherwise throw on into the bore.

use super::{RccStage, ticks};
use crate::agent::RccMachine;
use agent_core::machine::PlanContext;
use agent_core::maxf;
use protocol::FaultReason;

impl RccMachine {
    /// One tick of gross motion. Both ends of the path must be inside the safe set before the
    /// platform moves there.
    pub(crate) fn gross_motion(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = &self.config;
        let tip = ctx.pose().tip;
        let axis = self.frame.axis();
        let sw = ctx.task().activation.switch_distance_m;
        let depth = ctx.task().insertion_depth_m;
        let h = maxf(c.approach_height_m, sw + 0.002);
        let aligned = ctx.peer().is_some_and(|h| h.aligned);
        let premate = self.frame.mouth + axis * h;
        let bottom = self.frame.mouth - axis * depth;
        let goals = [self.platform_of(&premate), self.platform_of(&bottom)];
        if self.safe_goals != Some(goals) {
            for goal in &goals {
                if let Err(e) =
                    crate::kinematics::check_workspace_with(&c.geometry, &self.legs, goal)
                {
                    ctx.trip(match FaultReason::from(e) {
                        FaultReason::NonFinite => FaultReason::NonFinite,
                        _ => FaultReason::Unreachable,
                    });
                    return;
                }
            }
            self.safe_goals = Some(goals);
        }
        let dt = ctx.dt();
        match self.stage {
            RccStage::PreMate => {
                let arrived = ctx.tracker_mut().step(&premate, &c.gross_limits, dt);
                let near = agent_core::norm(&(tip - premate)) <= c.premate_tolerance_m;
                if arrived && near && agent_core::norm(ctx.rate()) <= c.premate_speed_m_s && aligned
                {
                    self.stage = RccStage::Descend;
                }
            }
            _ => {
                let goal = self.frame.mouth - axis * depth;
                ctx.tracker_mut().step(&goal, &c.approach_limits, dt);
                if self.distance <= sw {
                    ctx.to_fine();
                }
            }
        }
        let lagging = agent_core::norm(&(tip - ctx.tracker().pos)) > c.guard.collision_lag_m * 1.5;
        if lagging || self.stopped_by_impact(ctx) {
            ctx.trip(FaultReason::Collision);
        }
        if ctx.ticks_in_state() > ticks(self.config.gross_timeout_s, dt) {
            ctx.trip(FaultReason::Timeout);
        }
    }

    /// A fast descent stopped short by an impact (see [`crate::config::GuardConfig::stop_s`]).
    pub(crate) fn stopped_by_impact(&mut self, ctx: &PlanContext<'_, Self>) -> bool {
        let g = &self.config.guard;
        let axis = self.frame.axis();
        let v_sp = ctx.tracker().vel.dot(&axis);
        let v_tip = ctx.rate().dot(&axis);
        let lag = (ctx.pose().tip - ctx.tracker().pos).dot(&axis);
        let w = &mut self.impact;
        if v_sp >= -g.stop_speed_m_s {
            *w = ImpactWatch::default();
        } else if v_tip <= 0.75 * v_sp {
            w.tracked_lag = Some(lag);
            w.stopped_ticks = 0;
        } else if let Some(l0) = w.tracked_lag
            && v_tip > 0.5 * v_sp
            && lag - l0 > g.stop_lag_m
        {
            w.stopped_ticks = w.stopped_ticks.saturating_add(1);
        }
        w.stopped_ticks >= ticks(g.stop_s, ctx.dt())
    }
}

/// Impact detection in a fast descent: only a tip that was keeping up with its set-point can be
/// stopped short (one still breaking away from its drives' friction lags without any contact).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct ImpactWatch {
    /// The tip's lag when it last descended at ≥ 3/4 of the set-point's speed (the servo's own
    /// lag, or lead, at that speed) \[m\].
    tracked_lag: Option<f32>,
    /// Ticks since then it descended at < 1/2 of it with the set-point gaining on it by more
    /// than the stop lag.
    stopped_ticks: u32,
}
