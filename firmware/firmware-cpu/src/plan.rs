//! The wrist's planners. Gross motion: orientation PID with gravity compensation on a smooth,
//! rate- and acceleration-limited rotation that aligns the hole axis with the peg's nominal axis.
//! It follows the translator: fine motion when the translator reports it (the shared law blends
//! pitch and yaw into a compliant impedance, roll uncontrolled: damping only), inserted when the
//! translator is.

use crate::agent::CpuMachine;
use agent_core::machine::{Plan, PlanContext, Planner};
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

    /// The activation from the translator's mutual distance; inserted when it is. The integral
    /// is frozen: in contact the parts, not the set-point, decide the orientation.
    fn follow(&self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        let d = ctx.peer().map(|p| p.distance_z).unwrap_or(0.0);
        ctx.raise_activation(d);
        if ctx.peer().is_some_and(|p| p.state == AgentState::Inserted) {
            // The loop holds the pose measured now.
            ctx.to_inserted();
        }
        Plan {
            freeze_integral: true,
            ..Plan::default()
        }
    }

    fn check_timeout(&self, ctx: &mut PlanContext<'_, Self>) {
        if ctx.ticks_in_motion() > self.config.timeout_ticks {
            ctx.trip(FaultReason::Timeout);
        }
    }
}
