//! The translator's planners. Gross motion: a smooth set-point to the pre-mate point above the
//! hole mouth the wrist reports (Cartesian PID with gravity compensation, f = 0), then a descent
//! along the hole axis down to the switch distance. Fine motion: the shared law blends into
//! impedance — stiff x, y with integral action, compliant z with a programmed insertion force —
//! until the depth is reached and the peg has settled; a peg that stops on the hole's face ends in
//! `Fault(HoleNotFound)` instead of pushing on, one stuck inside the bore is pushed harder, then
//! declared jammed (`Timeout`).

use crate::agent::RccMachine;
use agent_core::machine::{Plan, PlanContext, Planner};
use agent_core::trajectory::Tracker;
use protocol::{AgentState, FaultReason, HolePose, Phase};

/// Where in the approach/insertion the translator is (within gross and fine motion).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RccStage {
    /// To the point `approach_height` above the mouth.
    PreMate,
    /// Down the hole axis to the switch distance.
    Descend,
    /// Fine motion: inserting with the programmed force.
    Insert,
    /// Depth reached: holding still until settled.
    Stopping,
}

impl Planner for RccMachine {
    fn enter(&mut self, state: AgentState) {
        if state == AgentState::GrossMotion {
            self.stage = RccStage::PreMate;
        }
    }

    /// Gross motion: pre-mate point, then down the axis; switches to fine motion at the switch
    /// distance. Both ends of the path must be inside the safe set before the platform moves.
    fn gross(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        let c = &self.config;
        let tip = ctx.pose().tip;
        let axis = self.frame.axis();
        let sw = ctx.task().activation.switch_distance_m;
        let depth = ctx.task().insertion_depth_m;
        let h = c.approach_height_m.max(sw + 0.005);
        let aligned = ctx.peer().is_some_and(|h| h.aligned);
        let premate = self.frame.mouth + axis * h;
        let bottom = self.frame.mouth - axis * depth;
        for goal in [premate, bottom] {
            if let Err(e) =
                crate::kinematics::check_workspace(&c.geometry, &self.platform_of(&goal))
            {
                ctx.trip(match FaultReason::from(e) {
                    FaultReason::NonFinite => FaultReason::NonFinite,
                    _ => FaultReason::Unreachable,
                });
                return Plan::default();
            }
        }
        let dt = ctx.dt();
        match self.stage {
            RccStage::PreMate => {
                let arrived = ctx.tracker_mut().step(&premate, &c.gross_limits, dt);
                let near = (tip - premate).norm() <= c.premate_tolerance_m;
                if arrived && near && ctx.rate().norm() <= c.premate_speed_m_s && aligned {
                    self.stage = RccStage::Descend;
                }
            }
            _ => {
                let goal = self.frame.mouth - axis * depth;
                ctx.tracker_mut().step(&goal, &c.approach_limits, dt);
                if self.distance <= sw && ctx.to_fine() {
                    self.stage = RccStage::Insert;
                    self.best_distance = self.distance;
                    self.stall = 0;
                    self.boost = 1.0;
                }
            }
        }
        if ctx.ticks_in_state() > self.config.gross_timeout_ticks {
            ctx.trip(FaultReason::Timeout);
        }
        Plan::default()
    }

    /// Fine motion: the activation follows the mutual distance; inside the hole the wall, not the
    /// set-point, decides the lateral position (the integral is frozen).
    fn fine(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        let ticks = ctx.ticks_in_state();
        ctx.raise_activation(self.distance);
        self.insert(ctx);
        if ticks > self.config.fine_timeout_ticks {
            ctx.trip(FaultReason::Timeout);
        }
        Plan {
            freeze_integral: self.distance < 0.0,
            ..Plan::default()
        }
    }

    fn phase(&self, state: AgentState, activation: f32, _hole: Option<&HolePose>) -> Phase {
        match state {
            AgentState::GrossMotion => Phase::Approach,
            AgentState::FineMotion => {
                if activation < 1.0 {
                    Phase::Switch
                } else if -self.distance >= self.config.end.entry_depth_m {
                    // Inside the bore: contacts there are not observable without a force
                    // sensor; the plant's ContactState has the truth.
                    Phase::LineContact
                } else if self.pushing {
                    Phase::ChamferCrossing
                } else {
                    Phase::Approach
                }
            }
            AgentState::Inserted => Phase::Seated,
            AgentState::Idle | AgentState::Ready | AgentState::Fault => Phase::None,
        }
    }
}

impl RccMachine {
    /// Insertion with the force clamp, end detection, stall detection.
    fn insert(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let end = self.config.end;
        let axis = self.frame.axis();
        if self.stage == RccStage::Stopping {
            self.stop_and_settle(ctx, &axis);
            return;
        }
        let tip = ctx.pose().tip;
        let dt = ctx.dt();
        let (kp, _, _) = self.config.control.gains.at(ctx.activation());
        let kz = kp[2];
        let force = ctx.task().insertion_force_n * self.boost;
        let depth = ctx.task().insertion_depth_m;
        let push_offset = if kz > 0.0 { force / kz } else { 0.0 };
        self.stage = RccStage::Insert;
        let goal = self.frame.mouth - axis * (depth + push_offset);
        let near_mouth =
            self.distance < self.config.contact_zone_m && self.distance > -end.entry_depth_m;
        let lim = if near_mouth {
            self.config.contact_limits
        } else {
            self.config.insertion_limits
        };
        let sp = ctx.tracker_mut();
        sp.step(&goal, &lim, dt);
        // Programmed force: the reference never leads the tip by more than F/K_z.
        let s = (sp.pos - tip).dot(&axis);
        self.pushing = false;
        // While the force is being raised against a jam the reference is held exactly
        // F/K_z below the tip (force control), not left to catch up at insertion speed.
        if kz > 0.0 && (s < -push_offset || self.boost > 1.0) {
            sp.pos += axis * (-push_offset - s);
            let va = sp.vel.dot(&axis);
            sp.vel -= axis * va;
            self.pushing = true;
        }
        if -self.distance >= depth - end.depth_tolerance_m {
            // Depth reached: controlled stop where the tip is.
            self.stage = RccStage::Stopping;
            self.hold = tip;
            *ctx.tracker_mut() = Tracker::at(tip);
            self.settle = 0;
            self.pushing = false;
            return;
        }
        if self.distance < self.best_distance - end.progress_min_m {
            self.best_distance = self.distance;
            self.stall = 0;
        } else if self.pushing {
            self.stall = self.stall.saturating_add(1);
        }
        let on_face = self.distance > -end.entry_depth_m;
        if on_face {
            // On the face a harder push only loads the face: hole not found.
            if self.stall >= end.stall_ticks {
                ctx.trip(FaultReason::HoleNotFound);
            }
        } else {
            // Stuck inside the bore (two-point contact against drive friction in the
            // wrist): raise the force linearly to `jam_force_factor`× over one stall
            // period (the contact moments grow with it and realign the hole), then give
            // up after a second period at full force: a jam.
            let ramp = f32::from(self.stall) / f32::from(end.stall_ticks.max(1));
            let target = 1.0 + (end.jam_force_factor - 1.0) * ramp.min(1.0);
            self.boost = self.boost.max(target);
            if u32::from(self.stall) >= 2 * u32::from(end.stall_ticks) {
                ctx.trip(FaultReason::Timeout);
            }
        }
    }

    /// Depth reached: the controlled stop, until the peg has settled (then inserted).
    fn stop_and_settle(&mut self, ctx: &mut PlanContext<'_, Self>, axis: &nalgebra::Vector3<f32>) {
        let end = self.config.end;
        let dt = ctx.dt();
        ctx.tracker_mut()
            .step(&self.hold, &self.config.insertion_limits, dt);
        if libm::fabsf(ctx.rate().dot(axis)) <= end.settle_speed_m_s {
            self.settle = self.settle.saturating_add(1);
        } else {
            self.settle = 0;
        }
        // Settled: the loop holds the pose measured now.
        if self.settle >= end.settle_ticks {
            ctx.to_inserted();
        }
        self.pushing = false;
    }
}
