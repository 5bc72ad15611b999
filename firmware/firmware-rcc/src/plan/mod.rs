//! The translator's planners. Gross motion (`gross`): a smooth set-point to the pre-mate point
//! above the hole mouth the wrist reports, then down the hole axis to the switch distance.
//! Fine motion, one stage at a time:
//!
//! - `approach`: down the axis, fast to the guard band above the expected contact, then at the
//!   guarded speed (the speed at contact decides the impact) with the lateral axes soft, until
//!   the agent's own signals show contact — or the tip is in the bore without one;
//! - `contact`: on the chamfer or the face, the programmed force along the axis, the lateral
//!   set-point following the tip (the chamfer, not a spring, moves the peg), until the peg drops
//!   into the bore — or stays still: "hole not found" (the search, when it is enabled);
//! - `bore`: probe across the mouth for its centre, then push, laterally stiff about that
//!   centre; the lateral offset the wall forces on the peg, over the lever below the wrist's
//!   centre, is the relative tilt, which the wrist is asked to turn away; stop at the depth;
//! - `cone`: a peg stuck on the chamfer's lower ridge (a relative tilt): the wrist sweeps the
//!   hole's axis around a cone until the peg drops in;
//! - `search`: tilt-and-slide, for a peg on the face or on the chamfer's lower ridge.
//!
//! The axial force is programmed through the set-point: held push/K_z beyond the tip, with a
//! speed governor, so the peg pushes with the programmed force whatever the stiffness, never
//! faster than the stage allows (a jam that lets go cannot throw the peg).

mod approach;
mod bore;
mod cone;
mod contact;
mod gross;
mod search;

use crate::agent::RccMachine;
use agent_core::machine::{Plan, PlanContext, Planner};
use nalgebra::Vector3;
use protocol::{AgentState, FaultReason, HolePose, Phase};

pub(crate) use gross::ImpactWatch;
pub use search::SearchStep;

/// Where in the approach/insertion the translator is (within gross and fine motion).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RccStage {
    /// Gross motion: to the point `approach_height` above the mouth.
    PreMate,
    /// Gross motion: down the hole axis to the switch distance.
    Descend,
    /// Fine motion, free: down to the guard band above the expected contact.
    Approach,
    /// Inside the guard band: slow and laterally soft, until contact (or the bore) is detected.
    Guarded,
    /// On the chamfer or the face: pushing, laterally soft.
    Contact,
    /// In the bore: probing the mouth, then inserting and estimating the tilt.
    Bore,
    /// Depth reached: the controlled stop.
    Stopping,
    /// On the chamfer's ridge: the wrist sweeps the hole's axis around a cone.
    Cone,
    /// The tilt-and-slide search.
    Search(SearchStep),
}

/// The fine-motion planner's memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FineState {
    /// The push along the axis now \[N\] (ramps up to the programmed force after contact).
    pub(crate) push: f32,
    /// Ticks the slow-tip contact criterion has held.
    pub(crate) slow_ticks: u32,
    /// The tip has followed the descending set-point in the band: a tip at rest before that has
    /// not been stopped by a contact (it overshot the deceleration into the band and waits,
    /// held by the drives' friction, for the set-point to pass it). Followed from: the tip's
    /// distance when it was last level with or ahead of the set-point.
    pub(crate) kept_up: bool,
    pub(crate) follow_from: f32,
    /// Ticks the tip has gone down without sliding sideways (dropped into the bore).
    pub(crate) dropped_ticks: u32,
    /// The tip slid sideways in the guarded descent (on a chamfer) without a detected contact.
    pub(crate) sliding: bool,
    /// The tip's lateral position (task frame) where it entered the guard band.
    pub(crate) band_lat: Option<Vector3<f32>>,
    /// The mutual distance and the lateral position (task frame, z = 0) where contact began.
    pub(crate) contact_distance: f32,
    pub(crate) contact_lat: Vector3<f32>,
    /// The lateral reference in the bore (task frame, z = 0): the mouth's centre once probed.
    pub(crate) centre: Vector3<f32>,
    /// Probing across the mouth: direction (task frame, unit) and how far the set-point went.
    pub(crate) probe: Option<(Vector3<f32>, f32)>,
    /// After the probe the lateral set-point returns from the far wall to the centre; the tip's
    /// offset is the return's, not the wall's, so the tilt is not estimated until it is there.
    pub(crate) returning: bool,
    /// Stuck and jam detection: the deepest distance so far and the ticks since it last improved.
    pub(crate) best_distance: f32,
    pub(crate) since_progress: u32,
    pub(crate) settle_ticks: u32,
    /// The rotation rate asked of the wrist this tick (W) \[rad/s\].
    pub(crate) turn: Vector3<f32>,
    /// The relative tilt the translator estimates (W, rotation vector that turns the hole onto
    /// the peg) \[rad\]; zero when it has no estimate.
    pub(crate) tilt: Vector3<f32>,
    pub(crate) cone: cone::Cone,
    pub(crate) search: search::Search,
}

impl Default for FineState {
    fn default() -> Self {
        Self {
            push: 0.0,
            slow_ticks: 0,
            kept_up: false,
            follow_from: 0.0,
            dropped_ticks: 0,
            sliding: false,
            band_lat: None,
            contact_distance: 0.0,
            contact_lat: Vector3::zeros(),
            centre: Vector3::zeros(),
            probe: None,
            returning: false,
            best_distance: 0.0,
            since_progress: 0,
            settle_ticks: 0,
            turn: Vector3::zeros(),
            tilt: Vector3::zeros(),
            cone: cone::Cone::default(),
            search: search::Search::default(),
        }
    }
}

/// The push falls from full at the governed speed to zero this fraction above it, and turns
/// into a brake of up to the same force beyond.
pub(crate) const GOVERNOR_SPAN: f32 = 0.25;

/// Ticks in `seconds` at the control period `dt` (at least one).
pub(crate) fn ticks(seconds: f32, dt: f32) -> u32 {
    agent_core::config::ticks_in_s(seconds, dt)
}

impl Planner for RccMachine {
    fn enter(&mut self, state: AgentState) {
        if state == AgentState::GrossMotion {
            self.stage = RccStage::PreMate;
        }
        self.fine.turn = Vector3::zeros();
        // Entered with the set-point latched at rest.
        self.setpoint_vel = Vector3::zeros();
    }

    fn gross(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        self.gross_motion(ctx);
        if ctx.state() == AgentState::FineMotion {
            self.fine = FineState::default();
            self.stage = RccStage::Approach;
        }
        self.smooth_move(ctx, true)
    }

    /// Fine motion: the activation follows the mutual distance; in contact the integral is
    /// frozen (the part, not the set-point, decides the position).
    fn fine(&mut self, ctx: &mut PlanContext<'_, Self>) -> Plan {
        ctx.raise_activation(self.distance);
        self.fine.turn = Vector3::zeros();
        self.fine.tilt = Vector3::zeros();
        let in_contact = match self.stage {
            RccStage::Contact => {
                self.on_contact(ctx);
                true
            }
            RccStage::Bore => {
                self.in_bore(ctx);
                true
            }
            RccStage::Stopping => {
                self.stopping(ctx);
                true
            }
            RccStage::Cone => {
                self.cone(ctx);
                true
            }
            RccStage::Search(step) => {
                self.search(ctx, step);
                true
            }
            RccStage::PreMate | RccStage::Descend | RccStage::Approach | RccStage::Guarded => {
                self.approach(ctx);
                false
            }
        };
        if ctx.ticks_in_state() > ticks(self.config.fine_timeout_s, ctx.dt()) {
            ctx.trip(FaultReason::Timeout);
        }
        Plan {
            freeze_integral: in_contact || self.distance < 0.0,
            ..self.smooth_move(ctx, !in_contact)
        }
    }

    fn phase(&self, state: AgentState, activation: f32, _hole: Option<&HolePose>) -> Phase {
        match state {
            AgentState::GrossMotion => Phase::Approach,
            AgentState::FineMotion => match self.stage {
                _ if activation < 1.0 => Phase::Switch,
                RccStage::Contact | RccStage::Cone => Phase::ChamferCrossing,
                // Inside the bore the contacts are not observable without a force sensor; the
                // plant's ContactState has the truth.
                RccStage::Bore | RccStage::Stopping => Phase::LineContact,
                RccStage::Search(_) => Phase::Search,
                RccStage::PreMate | RccStage::Descend | RccStage::Approach | RccStage::Guarded => {
                    Phase::Approach
                }
            },
            AgentState::Inserted => Phase::Seated,
            AgentState::Idle | AgentState::Ready | AgentState::Fault => Phase::None,
        }
    }
}

impl RccMachine {
    /// The set-point's acceleration this tick fed forward with the task mass, and whether it
    /// cruises — where it is a smooth move (`smooth`); in contact the planners place it, and its
    /// velocity follows the measured tip, whose rate noise an acceleration would amplify.
    fn smooth_move(&mut self, ctx: &PlanContext<'_, Self>, smooth: bool) -> Plan {
        let c = &self.config;
        let dt = ctx.dt();
        let vel = ctx.tracker().vel;
        let acc = if dt > 0.0 {
            (vel - self.setpoint_vel) / dt
        } else {
            Vector3::zeros()
        };
        self.setpoint_vel = vel;
        if !smooth || !acc.iter().all(|a| a.is_finite()) {
            return Plan::default();
        }
        let a = self.frame.dir_to_task(&acc);
        let m = c.task_mass_kg;
        let cruising = agent_core::norm(&acc) <= c.cruise_max_accel_m_s2
            && agent_core::norm(&vel) >= c.cruise_min_speed_m_s;
        Plan {
            feedforward: Vector3::new(m[0] * a.x, m[1] * a.y, m[2] * a.z),
            cruising,
            ..Plan::default()
        }
    }

    /// The tip and the set-point in task coordinates (z: along the axis, from the mouth).
    pub(crate) fn task_tip_and_setpoint(
        &self,
        ctx: &PlanContext<'_, Self>,
    ) -> (Vector3<f32>, Vector3<f32>) {
        (
            self.frame.to_task(&ctx.pose().tip),
            self.frame.to_task(&ctx.tracker().pos),
        )
    }

    /// How far the lateral servo's tip trails a set-point moving at `speed` (K_d·v/K_p): a tip
    /// that trails by more is held back by something.
    pub(crate) fn lateral_servo_lag_m(&self, ctx: &PlanContext<'_, Self>, speed: f32) -> f32 {
        let (kp, _, kd) = self.config.control.gains.at(ctx.activation());
        kd[0] * speed / kp[0].max(1.0)
    }

    /// Force control along the axis: the set-point held push/K_z beyond the tip, so the peg
    /// pushes with `push` whatever K_z is; the push scaled down while the tip descends faster
    /// than `v_max` (to zero at 1.25 × it, a brake beyond), and damping only beyond `v_max` — a
    /// speed governor.
    /// The lateral part of the set-point is left as it is.
    pub(crate) fn push_along_axis(&self, ctx: &mut PlanContext<'_, Self>, push: f32, v_max: f32) {
        let (kp, _, _) = self.config.control.gains.at(ctx.activation());
        let axis = self.frame.axis();
        let v_along = ctx.rate().dot(&axis);
        let descending = -v_along;
        let governor = if v_max > 0.0 {
            agent_core::clampf(
                ((1.0 + GOVERNOR_SPAN) - descending / v_max) / GOVERNOR_SPAN,
                -1.0,
                1.0,
            )
        } else {
            0.0
        };
        let lead = if kp[2] > 0.0 {
            push * governor / kp[2]
        } else {
            0.0
        };
        let tip = ctx.pose().tip;
        let sp = ctx.tracker_mut();
        let beyond = (sp.pos - tip).dot(&axis) + lead;
        sp.pos -= axis * beyond;
        // The set-point's velocity follows the tip's down to -v_max, never up: a rebound is
        // damped, not followed (a followed rebound bounces the peg on what it hit).
        let va = sp.vel.dot(&axis);
        sp.vel += axis * (agent_core::clampf(v_along, -v_max, 0.0) - va);
    }

    /// Lateral admittance: the x-y set-point moves toward the point where the lateral spring
    /// K_xy pulls the tip toward the nominal axis with only `soft_xy` N/m, no faster than
    /// `lateral_speed`, with no lateral velocity of its own (damping toward rest).
    pub(crate) fn soften_lateral(&self, ctx: &mut PlanContext<'_, Self>) {
        let c = &self.config.contact;
        let (kp, _, _) = self.config.control.gains.at(ctx.activation());
        let k = if kp[0] > 0.0 {
            agent_core::clampf(c.soft_xy_n_per_m / kp[0], 0.0, 1.0)
        } else {
            1.0
        };
        let (t, s) = self.task_tip_and_setpoint(ctx);
        let target = Vector3::new(t.x * (1.0 - k), t.y * (1.0 - k), s.z);
        let step = c.lateral_speed_m_s * ctx.dt();
        self.move_lateral_toward(ctx, &target, step);
    }

    /// Moves the set-point's lateral part toward `target`'s (task frame) by at most `step`, with
    /// no lateral velocity; its axial part stays. True when it is there.
    pub(crate) fn move_lateral_toward(
        &self,
        ctx: &mut PlanContext<'_, Self>,
        target: &Vector3<f32>,
        step: f32,
    ) -> bool {
        let (_, s) = self.task_tip_and_setpoint(ctx);
        let mut d = Vector3::new(target.x - s.x, target.y - s.y, 0.0);
        let n = agent_core::norm(&d);
        let there = n <= step;
        if !there && n > 0.0 {
            d *= step / n;
        }
        let vel = self.frame.dir_to_task(&ctx.tracker().vel);
        let pos = self.frame.to_world(&(s + d));
        let sp = ctx.tracker_mut();
        sp.pos = pos;
        sp.vel = self.frame.dir_to_world(&Vector3::new(0.0, 0.0, vel.z));
        there
    }

    /// The controlled stop at the programmed depth: settled → inserted (the loop then holds the
    /// pose measured now).
    fn stopping(&mut self, ctx: &mut PlanContext<'_, Self>) {
        let c = &self.config;
        let dt = ctx.dt();
        ctx.tracker_mut().step(&self.hold, &c.stop_limits, dt);
        let along = ctx.rate().dot(&self.frame.axis());
        if libm::fabsf(along) <= c.end.settle_speed_m_s {
            self.fine.settle_ticks += 1;
        } else {
            self.fine.settle_ticks = 0;
        }
        if self.fine.settle_ticks >= ticks(c.end.settle_s, dt) {
            ctx.to_inserted();
        }
    }
}

/// Moves the tilt asked of the wrist toward `want` by at most `rate`·dt (the wrist follows a
/// rate, not a step); returns the turn rate to send and whether `want` is reached.
pub(crate) fn rate_limited_tilt(
    asked: &mut Vector3<f32>,
    want: &Vector3<f32>,
    rate: f32,
    dt: f32,
) -> (Vector3<f32>, bool) {
    let mut d = want - *asked;
    let n = agent_core::norm(&d);
    let step = rate * dt;
    if n > step {
        d *= step / n;
    }
    *asked += d;
    let turn = if dt > 0.0 { d / dt } else { Vector3::zeros() };
    (turn, n <= step)
}
