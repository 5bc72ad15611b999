//! One trial's row of trials.csv: its draws, its inputs as physical quantities, its outcome
//! and what the plant measured.

use super::dist::Cell;
use super::judge::{DEPTH_TOLERANCE_M, judge};
use crate::lockstep::RunResult;
use crate::scenario::Scenario;
use crate::scenario_bridge::plant_params;
use host_plant::ContactState;
use host_plant::world::World;
use nalgebra::{UnitQuaternion, Vector3};

/// A trial's inputs as the physical quantities of the map and the figures, computed from its
/// scenario (so they are right whichever keys a spec varies): the true misalignment of the peg
/// to the hole at the nominal mating pose (3-RCC platform where its nominal peg tip meets the
/// nominal hole mouth, wrist at home), with every placement error of the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// D − d.
    pub clearance_m: f64,
    /// The peg tip's distance from the hole axis.
    pub lateral_error_m: f64,
    /// The angle between the peg's and the hole's axes.
    pub tilt_error_deg: f64,
    pub mu: f64,
    /// The hole chamfer's radial width (0 without one).
    pub hole_chamfer_width_m: f64,
}

impl Inputs {
    pub fn of(sc: &Scenario) -> Inputs {
        let world = World::new(&plant_params(sc));
        let p = Vector3::new(
            0.0,
            0.0,
            sc.rcc.base_height_m - sc.parts.peg_length_m - sc.parts.hole_mouth_offset_m,
        );
        let rel = world.hole_pose(&UnitQuaternion::identity()).inverse() * world.peg_pose(&p);
        let tip = rel.translation.vector;
        let axis = rel.rotation * Vector3::z();
        Inputs {
            clearance_m: sc.parts.hole_diameter_m - sc.parts.peg_diameter_m,
            lateral_error_m: tip.x.hypot(tip.y),
            tilt_error_deg: axis.z.clamp(-1.0, 1.0).acos().to_degrees(),
            mu: sc.friction.mu,
            hole_chamfer_width_m: sc.parts.hole_chamfer.width_height().0,
        }
    }
}

/// One row of trials.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRow {
    pub index: u64,
    /// The draws (as [`super::spec::SweepSpec::columns`]).
    pub draws: Vec<Cell>,
    pub inputs: Inputs,
    /// [`super::judge::TrialOutcome::label`].
    pub outcome: String,
    /// The cell's verdict's label ([`crate::verdict::Verdict::label`]).
    pub verdict: String,
    /// First tick the plant saw any contact \[s\].
    pub first_contact_s: Option<f64>,
    /// First tick the plant's true depth came within tolerance of the programmed one \[s\].
    pub inserted_s: Option<f64>,
    /// `inserted_s − first_contact_s`.
    pub contact_to_inserted_s: Option<f64>,
    /// When both agents reported the insertion complete \[s\].
    pub agents_inserted_s: Option<f64>,
    pub peak_force_n: f64,
    /// The plant's final sample: the peg tip in the task frame (x, y), the tilt, the depth.
    pub final_x_m: f64,
    pub final_y_m: f64,
    pub final_tilt_deg: f64,
    pub final_depth_m: f64,
    pub ticks: u32,
    pub digest: u64,
}

impl TrialRow {
    /// The row of trial `index` with draws `draws`, scenario `sc` and run `r`.
    pub fn new(index: u64, draws: Vec<Cell>, sc: &Scenario, r: &RunResult) -> TrialRow {
        let s = |time_us: u64| time_us as f64 / 1e6;
        let ticks = &r.recorder.ticks;
        let first_contact_s = ticks
            .iter()
            .find(|t| t.plant.contact != ContactState::Free)
            .map(|t| s(t.plant.time_us));
        let target = sc.control.insertion_depth_m - DEPTH_TOLERANCE_M;
        let inserted_s = ticks
            .iter()
            .find(|t| t.plant.depth_m >= target)
            .map(|t| s(t.plant.time_us));
        let last = r.final_sample().copied().unwrap_or_default();
        TrialRow {
            index,
            draws,
            inputs: Inputs::of(sc),
            outcome: judge(r).label().to_owned(),
            verdict: r.verdict.label().to_owned(),
            first_contact_s,
            inserted_s,
            contact_to_inserted_s: first_contact_s.zip(inserted_s).map(|(c, i)| i - c),
            agents_inserted_s: r
                .inserted_tick
                .map(|k| f64::from(k + 1) * f64::from(r.period_us) / 1e6),
            peak_force_n: r.peak_force_n,
            final_x_m: last.tip_task[0],
            final_y_m: last.tip_task[1],
            final_tilt_deg: last.tilt_rad.to_degrees(),
            final_depth_m: last.depth_m,
            ticks: r.ticks_run,
            digest: r.digest,
        }
    }

    /// Judged inserted.
    pub fn inserted(&self) -> bool {
        self.outcome == "inserted"
    }
}
