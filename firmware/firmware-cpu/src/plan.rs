//! The wrist's planners. Gross motion: orientation PID with gravity compensation on a smooth,
//! rate- and acceleration-limited rotation that aligns the hole axis with the peg's nominal axis.
//! It follows the translator: fine motion when the translator reports it, inserted when the
//! translator is. In fine motion the wrist stays stiff (its drive friction, ≈ 0.25 N·m about P,
//! would hold a compliant wrist at its calibration tilt: the contact moments it should yield to
//! are smaller) and turns the hole as the translator asks (`PegState::turn`): the translator
//! senses the contact, the wrist acts on it — a remote centre compliance across the bus. In the
//! bore its stiffness is bounded: the goal never leads the measured orientation by more than
//! `bore_yield_rad` and the integral is frozen, so a contact that holds the hole costs at most
//! ≈ 0.5 N·m of wrist moment, not the 2 N·m that jams the peg.

use crate::agent::{CpuMachine, exp_rotation};
use crate::kinematics;
use agent_core::config::ticks_in_s;
use agent_core::machine::{Plan, PlanContext, Planner};
use nalgebra::{Matrix3, Vector3};
use protocol::{AgentState, FaultReason, PegState, Phase};

impl Planner for CpuMachine {
    /// Gross motion: align; fine motion as soon as the translator is in it.
    fn gross(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        self.align(ctx);
        let peer_fine = ctx
            .peer()
            .is_some_and(|p| matches!(p.state, AgentState::FineMotion | AgentState::Inserted));
        if peer_fine {
            ctx.to_fine();
        }
        let plan = if ctx.state() == AgentState::FineMotion {
            self.follow(ctx)
        } else {
            Plan::default()
        };
        self.check_timeout(ctx);
        plan
    }

    /// Fine motion: keep aligning (compliantly), follow the translator's distance and state.
    fn fine(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        self.align(ctx);
        let plan = self.follow(ctx);
        self.check_timeout(ctx);
        plan
    }

    fn phase(&self, state: AgentState, _activation: f32, peg: Option<&PegState>) -> Phase {
        match state {
            AgentState::GrossMotion => Phase::Approach,
            AgentState::FineMotion => peg.map(|p| p.phase).unwrap_or(Phase::Switch),
            AgentState::Inserted => Phase::Seated,
            AgentState::Idle | AgentState::Ready | AgentState::Fault => Phase::None,
        }
    }
}

impl CpuMachine {
    /// Steps the set-point toward the aligned orientation.
    fn align(&self, ctx: &mut PlanContext<'_, Self>) {
        let dt = ctx.dt();
        ctx.tracker_mut()
            .step(&self.goal, &self.config.gross_limits, dt);
    }

    /// The activation from the translator's mutual distance, the turn it asks for (limited to
    /// `max_turn`); inserted when it is.
    fn follow(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        let d = ctx.peer().map(|p| p.distance_z).unwrap_or(0.0);
        ctx.raise_activation(d);
        if let Some(p) = ctx.peer() {
            let turn = Vector3::new(p.turn[0], p.turn[1], p.turn[2]);
            let n = agent_core::norm(&turn);
            let max = self.config.max_turn_rad_s;
            if n.is_finite() && n > 0.0 {
                let turn = if n > max { turn * (max / n) } else { turn };
                self.target = exp_rotation(&(turn * ctx.dt())) * self.target;
                self.goal = kinematics::orientation_error(&self.target, &self.start);
            }
        }
        let in_bore = ctx.peer().is_some_and(|p| p.phase == Phase::LineContact);
        if in_bore {
            self.yield_to_contact(ctx.pose());
        }
        if ctx.peer().is_some_and(|p| p.state == AgentState::Inserted) {
            // The loop holds the pose measured now.
            ctx.to_inserted();
        }
        Plan {
            freeze_integral: in_bore,
            ..Plan::default()
        }
    }

    /// In the bore the goal leads the measured orientation by at most `bore_yield_rad` (and the
    /// integral is frozen there): a two-point contact the hole cannot turn out of holds it off
    /// its set-point, and a stiff wrist answering with its full moment (≈ 2 N·m, its integral's
    /// limit) applies the moment that jams the peg (Whitney's parallelogram). The turn the
    /// translator asks for still leads the hole by up to that much: above the drive friction.
    fn yield_to_contact(&mut self, r: &Matrix3<f32>) {
        let lead = kinematics::orientation_error(&self.target, r);
        let n = agent_core::norm(&lead);
        let max = self.config.bore_yield_rad;
        if n.is_nan() || n <= max {
            return;
        }
        self.target = exp_rotation(&(lead * (max / n))) * r;
        self.goal = kinematics::orientation_error(&self.target, &self.start);
    }

    fn check_timeout(&self, ctx: &mut PlanContext<'_, Self>) {
        if ctx.ticks_in_motion() > ticks_in_s(self.config.timeout_s, ctx.dt()) {
            ctx.trip(FaultReason::Timeout);
        }
    }
}
