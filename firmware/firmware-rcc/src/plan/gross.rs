//! Gross motion: the pre-mate point above the mouth, then down the hole axis to the switch
//! distance. A guarded move: a tip that lags its set-point by more than a contact could explain
//! has hit something — the part higher than the agents believe — and stops (`Collision`).

use super::{RccStage, ticks};
use crate::agent::RccMachine;
use agent_core::machine::PlanContext;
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
        let h = c.approach_height_m.max(sw + 0.005);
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
        if agent_core::norm(&(tip - ctx.tracker().pos)) > self.config.guard.collision_lag_m * 1.5 {
            ctx.trip(FaultReason::Collision);
        }
        if ctx.ticks_in_state() > ticks(self.config.gross_timeout_s, dt) {
            ctx.trip(FaultReason::Timeout);
        }
    }
}
