//! How a trial ended, judged from the plant's truth — never from the agents' reports alone.
//!
//! Interim: until the cell's own truth-based verdicts (issue 11) land, this one function
//! decides, from the plant's final sample (its true insertion depth) and the run's verdict; it
//! is the only place to change when they do.

use crate::lockstep::RunResult;
use crate::scenario::Scenario;
use crate::verdict::Verdict;

/// A trial counts as inserted when the plant's true depth is within this of the programmed
/// insertion depth (`control.insertion_depth_m`).
pub const DEPTH_TOLERANCE_M: f64 = 0.5e-3;

/// Below the hole chamfer's bottom by more than this, the peg is in the bore.
pub const IN_BORE_MARGIN_M: f64 = 50e-6;

/// What the one sentence in `summary.json` says of the judge.
pub const JUDGE: &str = "interim (until the cell's truth-based verdicts): inserted = the plant's final true depth within 0.5 mm of control.insertion_depth_m and the agents' verdict inserted; jammed = in the bore short of it; on-face = never entered the bore; disagree = the agents' verdict and the plant's depth disagree; fault, silent = the cell's verdicts";

/// The outcome of a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrialOutcome {
    /// At depth, and the agents say so.
    Inserted,
    /// In the bore, short of the programmed depth (jammed or wedged at that depth).
    Jammed { depth_m: f64 },
    /// Never entered the bore: on the face, hole not found.
    OnFace,
    /// The agents report inserted and the plant is not at depth, or the other way round.
    Disagree,
    /// An agent faulted (other than giving up the search).
    Fault,
    /// An agent went silent.
    Silent,
}

impl TrialOutcome {
    /// The word in trials.csv and summary.json.
    pub fn label(&self) -> &'static str {
        match self {
            TrialOutcome::Inserted => "inserted",
            TrialOutcome::Jammed { .. } => "jammed",
            TrialOutcome::OnFace => "on-face",
            TrialOutcome::Disagree => "disagree",
            TrialOutcome::Fault => "fault",
            TrialOutcome::Silent => "silent",
        }
    }

    /// Every label, in the order summary.json lists them.
    pub const LABELS: [&'static str; 6] = [
        "inserted", "jammed", "on-face", "disagree", "fault", "silent",
    ];
}

/// Whether the plant's true depth `depth_m` is the programmed one.
pub fn at_depth(depth_m: f64, sc: &Scenario) -> bool {
    (depth_m - sc.control.insertion_depth_m).abs() <= DEPTH_TOLERANCE_M
}

/// The trial's outcome from the plant's final sample and the run's verdict.
pub fn judge(result: &RunResult, sc: &Scenario) -> TrialOutcome {
    let depth = result.final_sample().map_or(0.0, |s| s.depth_m);
    let plant_inserted = at_depth(depth, sc);
    match result.verdict {
        Verdict::AgentSilent { .. } => TrialOutcome::Silent,
        Verdict::Fault { .. } => TrialOutcome::Fault,
        Verdict::Inserted if plant_inserted => TrialOutcome::Inserted,
        Verdict::Inserted => TrialOutcome::Disagree,
        _ if plant_inserted => TrialOutcome::Disagree,
        _ if depth > sc.parts.hole_chamfer.width_height().1 + IN_BORE_MARGIN_M => {
            TrialOutcome::Jammed { depth_m: depth }
        }
        _ => TrialOutcome::OnFace,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant_model::PlantSample;
    use crate::recorder::TelemetryView;
    use crate::recorder::{BusLoad, Recorder, TickRecord};
    use crate::timeline::{AgentView, Timeline};
    use host_plant::DriveCommands;
    use protocol::{FaultReason, Node};

    /// A run that ended with `verdict` and the peg's true depth at `depth_m`.
    fn ended(verdict: Verdict, depth_m: f64) -> RunResult {
        let mut recorder = Recorder::default();
        recorder.ticks.push(TickRecord {
            tick: 0,
            plant: PlantSample {
                depth_m,
                ..PlantSample::default()
            },
            cmd: DriveCommands::default(),
            arrived: [true; 2],
            rcc: AgentView::default(),
            cpu: AgentView::default(),
            rcc_tel: TelemetryView::default(),
            cpu_tel: TelemetryView::default(),
        });
        RunResult {
            verdict,
            recorder,
            timeline: Timeline::default(),
            period_us: 1000,
            ticks_run: 1,
            start_tick: None,
            inserted_tick: None,
            missed: [0; 2],
            late: [0; 2],
            silent: None,
            silenced_at: None,
            exited: None,
            peak_force_n: 0.0,
            digest: 0,
            bus: BusLoad {
                frames: 0,
                mean: 0.0,
                mean_worst_case: 0.0,
                peak_tick: 0.0,
                frames_per_tick: 0.0,
            },
            geometry: None,
        }
    }

    #[test]
    fn the_plants_depth_decides_and_the_agents_cannot_claim_an_insertion_alone() {
        // the reference: 20 mm programmed, a 0.5 mm deep chamfer
        let sc = Scenario::reference();
        let fault = Verdict::Fault {
            node: Node::Rcc,
            reason: FaultReason::ForceLimit,
        };
        let cases = [
            (Verdict::Inserted, 20.0e-3, TrialOutcome::Inserted),
            (Verdict::Inserted, 19.6e-3, TrialOutcome::Inserted),
            (Verdict::Inserted, 19.4e-3, TrialOutcome::Disagree),
            (Verdict::Inserted, 24.0e-3, TrialOutcome::Disagree),
            (Verdict::Timeout, 20.0e-3, TrialOutcome::Disagree),
            (
                Verdict::Timeout,
                5.0e-3,
                TrialOutcome::Jammed { depth_m: 5.0e-3 },
            ),
            (
                Verdict::HoleNotFound,
                2.0e-3,
                TrialOutcome::Jammed { depth_m: 2.0e-3 },
            ),
            (Verdict::HoleNotFound, 0.0, TrialOutcome::OnFace),
            // resting on the chamfer is not in the bore
            (Verdict::HoleNotFound, 0.5e-3, TrialOutcome::OnFace),
            (Verdict::Timeout, 0.0, TrialOutcome::OnFace),
            (fault, 20.0e-3, TrialOutcome::Fault),
            (
                Verdict::AgentSilent { node: Node::Cpu },
                20.0e-3,
                TrialOutcome::Silent,
            ),
        ];
        for (verdict, depth, want) in cases {
            assert_eq!(
                judge(&ended(verdict, depth), &sc),
                want,
                "{verdict} at {depth} m"
            );
        }
    }
}
