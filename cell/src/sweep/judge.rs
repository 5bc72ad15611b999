//! How a trial ended: the cell's own verdict ([`crate::verdict::judge`], from the plant's
//! ground truth compared with the agents' belief), so a sweep's row says what `cell run` says.

use crate::lockstep::RunResult;
use crate::verdict::Verdict;

pub use crate::verdict::DEPTH_TOLERANCE_M;

/// What the one sentence in `summary.json` says of the judge.
pub const JUDGE: &str = "the cell's verdict (as cell run): inserted = the agents report inserted and the plant's true depth is within 0.5 mm of control.insertion_depth_m; jammed = the peg stuck in the bore; on-face = the agents gave up and the peg is not in the bore; disagree = the agents' claim and the plant's truth disagree; fault, silent, timeout = the cell's verdicts";

/// The outcome of a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrialOutcome {
    /// At depth, and the agents say so.
    Inserted,
    /// In the bore, short of the programmed depth (jammed or wedged at that depth).
    Jammed { depth_m: f64 },
    /// Never entered the bore: on the face, hole not found.
    OnFace,
    /// The agents' claim and the plant's truth disagree.
    Disagree,
    /// An agent (or the plant) faulted.
    Fault,
    /// An agent went silent.
    Silent,
    /// The scenario's time ran out.
    Timeout,
}

impl TrialOutcome {
    /// The outcome a verdict stands for.
    pub fn of(verdict: &Verdict) -> TrialOutcome {
        match *verdict {
            Verdict::Inserted { .. } => TrialOutcome::Inserted,
            Verdict::Jammed { depth_m } => TrialOutcome::Jammed { depth_m },
            Verdict::HoleNotFound { .. } => TrialOutcome::OnFace,
            Verdict::Disagree { .. } => TrialOutcome::Disagree,
            Verdict::Fault { .. } => TrialOutcome::Fault,
            Verdict::AgentSilent { .. } => TrialOutcome::Silent,
            Verdict::Timeout => TrialOutcome::Timeout,
        }
    }

    /// The word in trials.csv and summary.json.
    pub fn label(&self) -> &'static str {
        match self {
            TrialOutcome::Inserted => "inserted",
            TrialOutcome::Jammed { .. } => "jammed",
            TrialOutcome::OnFace => "on-face",
            TrialOutcome::Disagree => "disagree",
            TrialOutcome::Fault => "fault",
            TrialOutcome::Silent => "silent",
            TrialOutcome::Timeout => "timeout",
        }
    }

    /// Every label, in the order summary.json lists them.
    pub const LABELS: [&'static str; 7] = [
        "inserted", "jammed", "on-face", "disagree", "fault", "silent", "timeout",
    ];
}

/// The trial's outcome: the run's verdict.
pub fn judge(result: &RunResult) -> TrialOutcome {
    TrialOutcome::of(&result.verdict)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verdict::{Claim, Place};
    use protocol::{FaultReason, Node};

    #[test]
    fn each_verdict_is_its_own_outcome_and_every_label_is_listed() {
        let cases = [
            (Verdict::Inserted { depth_m: 0.02 }, "inserted"),
            (Verdict::Jammed { depth_m: 0.005 }, "jammed"),
            (Verdict::HoleNotFound { lateral_m: 1e-3 }, "on-face"),
            (
                Verdict::Disagree {
                    claim: Claim::Inserted,
                    believed_depth_m: Some(0.02),
                    place: Place::Clear,
                    depth_m: 0.0,
                },
                "disagree",
            ),
            (
                Verdict::Fault {
                    node: Node::Rcc,
                    reason: FaultReason::ForceLimit,
                },
                "fault",
            ),
            (Verdict::AgentSilent { node: Node::Cpu }, "silent"),
            (Verdict::Timeout, "timeout"),
        ];
        for (v, want) in cases {
            assert_eq!(TrialOutcome::of(&v).label(), want, "{v}");
        }
        let labels: Vec<_> = cases.iter().map(|(_, l)| *l).collect();
        assert_eq!(labels, TrialOutcome::LABELS);
    }
}
