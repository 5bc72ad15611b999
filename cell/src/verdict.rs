//! How a run ended, judged from the plant's ground truth and compared with what the agents
//! believe, and the process exit code for it.
//!
//! The agents only know their encoders and the nominal geometry: with a calibration error they
//! can report "inserted" with the peg in free air, or "hole not found" with the peg 5 mm in the
//! bore. So the cell takes the agents' report as a claim and checks it against the plant:
//!
//! - [`Truth`]: where the peg really is when the run was decided — its depth along the true hole
//!   axis, its lateral offset from that axis, the contact state and forces — and what that makes
//!   it ([`Place`]: inserted, in the bore, on the face, clear of the part);
//! - [`Belief`]: what the agents reported (their states, fault reasons) and where the translator
//!   believes the peg is (the depth from its own `PegState`);
//! - [`judge`] turns the way the run ended ([`Ending`]), the truth and the belief into a
//!   [`Verdict`]. A claim about the peg ("inserted", "hole not found", a jam) whose depth is more
//!   than [`DEPTH_TOLERANCE_M`] from the plant's, or whose place the plant contradicts, is
//!   [`Verdict::Disagree`] with both sides' numbers.
//!
//! "Inserted" needs the true depth within [`DEPTH_TOLERANCE_M`] of the programmed one: 0.5 mm,
//! the contact-control issue's bound on the insertion depth (the agents stop at their own
//! tolerance below the programmed depth; the plant's contact penetration is micrometres).

use crate::plant_model::PlantSample;
use host_plant::ContactState;
use protocol::{AgentState, FaultReason, Node};

/// How far the true depth may be from the programmed one for "inserted", and the agents'
/// believed depth from the true one before they disagree \[m\].
pub const DEPTH_TOLERANCE_M: f64 = 0.5e-3;

/// The tip is in the bore once it is this far below the end of the mouth's chamfer \[m\]: far
/// beyond the contact penetration of steel on steel (µm), far below any jam worth naming.
pub const BORE_ENTRY_MARGIN_M: f64 = 0.1e-3;

/// The hole as the judge needs it (from the plant's true geometry).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bore {
    /// Bore radius \[m\].
    pub radius_m: f64,
    /// Depth below the mouth plane where the cylinder starts: the chamfer's axial length \[m\].
    pub entry_depth_m: f64,
}

/// What "inserted" means for a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// The depth the agents were told to reach \[m\].
    pub programmed_depth_m: f64,
    /// [`DEPTH_TOLERANCE_M`] unless a caller wants another.
    pub depth_tolerance_m: f64,
    pub bore: Bore,
}

impl Criteria {
    /// The criteria for programmed depth `programmed_depth_m` in `bore`, at
    /// [`DEPTH_TOLERANCE_M`].
    pub fn new(programmed_depth_m: f64, bore: Bore) -> Self {
        Self {
            programmed_depth_m,
            depth_tolerance_m: DEPTH_TOLERANCE_M,
            bore,
        }
    }
}

/// Where the plant has the peg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// In the bore at the programmed depth (within the tolerance).
    Inserted,
    /// In the bore, not at the programmed depth.
    InBore,
    /// Touching the hole part, not in the bore (on the face, the chamfer or the edge).
    OnFace,
    /// Not touching the part, not in the bore.
    Clear,
}

impl Place {
    pub fn label(&self) -> &'static str {
        match self {
            Place::Inserted => "inserted",
            Place::InBore => "in-bore",
            Place::OnFace => "on-face",
            Place::Clear => "clear",
        }
    }
}

/// The plant's ground truth at the tick the run was decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    pub tick: u32,
    /// Depth of the peg tip's centre below the mouth along the true hole axis (≥ 0) \[m\].
    pub depth_m: f64,
    /// Distance of the tip's centre from the true hole axis \[m\].
    pub lateral_m: f64,
    /// Angle between the peg and hole axes \[rad\].
    pub tilt_rad: f64,
    pub contact: ContactState,
    /// Contact force then \[N\].
    pub contact_force_n: f64,
    /// Largest contact force of the run up to then \[N\].
    pub peak_force_n: f64,
}

impl Truth {
    /// The truth of `sample` (the plant after tick `tick`).
    pub fn of(tick: u32, sample: &PlantSample, peak_force_n: f64) -> Self {
        let [x, y, _] = sample.tip_task;
        Self {
            tick,
            depth_m: sample.depth_m,
            lateral_m: x.hypot(y),
            tilt_rad: sample.tilt_rad,
            contact: sample.contact,
            contact_force_n: sample.contact_force_n(),
            peak_force_n,
        }
    }

    /// Whether the tip is inside the bore's cylinder.
    pub fn in_bore(&self, bore: &Bore) -> bool {
        self.depth_m > bore.entry_depth_m + BORE_ENTRY_MARGIN_M && self.lateral_m < bore.radius_m
    }

    /// Where this puts the peg.
    pub fn place(&self, c: &Criteria) -> Place {
        if self.in_bore(&c.bore) {
            if (self.depth_m - c.programmed_depth_m).abs() <= c.depth_tolerance_m {
                Place::Inserted
            } else {
                Place::InBore
            }
        } else if self.contact == ContactState::Free {
            Place::Clear
        } else {
            Place::OnFace
        }
    }
}

/// What one agent last reported of itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AgentReport {
    pub state: AgentState,
    /// The reason from its status frame (`None` until one said `Fault`).
    pub fault: FaultReason,
}

/// What the agents believe at the tick the run was decided.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Belief {
    pub rcc: AgentReport,
    pub cpu: AgentReport,
    /// The translator's own insertion depth: from its latest `PegState`, −(mutual z distance),
    /// at least 0 (`None` if it never sent one) \[m\].
    pub depth_m: Option<f64>,
}

impl Belief {
    /// The depth `distance_z` (mutual distance along the hole axis, positive above) means.
    pub fn depth_from_distance(distance_z: f32) -> f64 {
        (-f64::from(distance_z)).max(0.0)
    }
}

/// How the run ended, as the cell saw it happen — before it is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// The plant's state stopped being finite.
    PlantNonFinite,
    /// An agent stopped answering the plant (or its process exited).
    Silent(Node),
    /// An agent faulted first, for this reason (from its status frame; `None` if no status
    /// frame with the reason arrived).
    Fault { node: Node, reason: FaultReason },
    /// Both agents report the insertion complete.
    Inserted,
    /// The cell supervisor gave up arming or starting this agent.
    NeverStarted(Node),
    /// The scenario's time ran out first.
    TimeRanOut,
}

/// What the agents claim about the peg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Claim {
    /// Both report the insertion complete.
    Inserted,
    /// The translator gave up: the peg stopped on the face.
    HoleNotFound,
    /// The translator gave up: the peg is stuck in the bore (`Jammed`, or a `Timeout` there).
    Jammed,
}

impl Claim {
    pub fn label(&self) -> &'static str {
        match self {
            Claim::Inserted => "inserted",
            Claim::HoleNotFound => "hole-not-found",
            Claim::Jammed => "jammed",
        }
    }
}

/// The outcome of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// The agents report the insertion complete and the plant agrees.
    Inserted { depth_m: f64 },
    /// The peg is stuck in the bore, short of (or past) the programmed depth.
    Jammed { depth_m: f64 },
    /// The agents gave up searching and the peg is not in the bore.
    HoleNotFound { lateral_m: f64 },
    /// What the agents claim about the peg is not where the plant has it.
    Disagree {
        claim: Claim,
        /// The translator's believed depth \[m\].
        believed_depth_m: Option<f64>,
        place: Place,
        /// The true depth \[m\].
        depth_m: f64,
    },
    /// An agent faulted and the cell went to safe stop (`reason` `None`: no status frame with
    /// the reason arrived).
    Fault { node: Node, reason: FaultReason },
    /// An agent stopped answering the plant.
    AgentSilent { node: Node },
    /// The scenario's time ran out.
    Timeout,
}

/// Judges a run: how it ended, the plant's truth and the agents' belief then (module docs).
pub fn judge(c: &Criteria, ending: Ending, truth: &Truth, belief: &Belief) -> Verdict {
    let place = truth.place(c);
    let claim = match ending {
        Ending::PlantNonFinite => {
            return Verdict::Fault {
                node: Node::Plant,
                reason: FaultReason::NonFinite,
            };
        }
        Ending::Silent(node) => return Verdict::AgentSilent { node },
        Ending::NeverStarted(node) => {
            return Verdict::Fault {
                node,
                reason: FaultReason::Timeout,
            };
        }
        Ending::TimeRanOut => return Verdict::Timeout,
        Ending::Inserted => Claim::Inserted,
        Ending::Fault {
            reason: FaultReason::HoleNotFound,
            ..
        } => Claim::HoleNotFound,
        // The translator declares a jam (`Jammed`), judged against where the peg truly is; a
        // `Timeout` in the bore is one too, anywhere else a plain fault.
        Ending::Fault {
            node: Node::Rcc,
            reason: FaultReason::Jammed,
        } => Claim::Jammed,
        Ending::Fault {
            node: Node::Rcc,
            reason: FaultReason::Timeout,
        } if place == Place::InBore => Claim::Jammed,
        Ending::Fault { node, reason } => return Verdict::Fault { node, reason },
    };
    let disagree = Verdict::Disagree {
        claim,
        believed_depth_m: belief.depth_m,
        place,
        depth_m: truth.depth_m,
    };
    if belief
        .depth_m
        .is_some_and(|b| (b - truth.depth_m).abs() > c.depth_tolerance_m)
    {
        return disagree;
    }
    match (claim, place) {
        (Claim::Inserted, Place::Inserted) => Verdict::Inserted {
            depth_m: truth.depth_m,
        },
        (Claim::HoleNotFound | Claim::Jammed, Place::InBore) => Verdict::Jammed {
            depth_m: truth.depth_m,
        },
        (Claim::HoleNotFound, Place::OnFace | Place::Clear) => Verdict::HoleNotFound {
            lateral_m: truth.lateral_m,
        },
        _ => disagree,
    }
}

/// One exit code of `cell run` (and `cell plant`, `cell trace`): the code, the verdict's
/// [`Verdict::label`] it stands for (or [`ERROR_LABEL`]), and what it means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExitCodeRow {
    pub code: u8,
    pub label: &'static str,
    pub meaning: &'static str,
}

/// The label of the row for errors before a verdict.
pub const ERROR_LABEL: &str = "error";
/// The exit code of an error before a verdict.
pub const ERROR_EXIT_CODE: u8 = 1;

/// The exit codes, one row per verdict and one for errors before a verdict: the one table
/// ([`Verdict::exit_code`] reads it, `cell run --help` prints it). A new verdict is a new row.
pub const EXIT_CODES: &[ExitCodeRow] = &[
    ExitCodeRow {
        code: 0,
        label: "inserted",
        meaning: "inserted: both agents report the insertion complete and the plant has the peg \
                  at the programmed depth (within 0.5 mm)",
    },
    ExitCodeRow {
        code: ERROR_EXIT_CODE,
        label: ERROR_LABEL,
        meaning: "error before a verdict: bad arguments or scenario, a missing interface, \
                  an output file (or stdout) that cannot be written",
    },
    ExitCodeRow {
        code: 2,
        label: "hole-not-found",
        meaning: "hole not found: the agents gave up searching and the peg is not in the bore",
    },
    ExitCodeRow {
        code: 3,
        label: "fault",
        meaning: "fault: an agent faulted (the reason is printed) and the cell went to safe stop",
    },
    ExitCodeRow {
        code: 4,
        label: "agent-silent",
        meaning: "agent silent: an agent stopped answering the plant",
    },
    ExitCodeRow {
        code: 5,
        label: "timeout",
        meaning: "timeout: the scenario's time ran out",
    },
    ExitCodeRow {
        code: 6,
        label: "jammed",
        meaning: "jammed: the peg is stuck in the bore short of the programmed depth \
                  (the depth is printed)",
    },
    ExitCodeRow {
        code: 7,
        label: "disagree",
        meaning: "agents and plant disagree: what the agents report is not where the plant has \
                  the peg (both sides are printed)",
    },
];

impl Verdict {
    /// Process exit code: the verdict's row of [`EXIT_CODES`].
    pub fn exit_code(&self) -> u8 {
        // Every verdict has a row (tested).
        EXIT_CODES
            .iter()
            .find(|r| r.label == self.label())
            .map_or(ERROR_EXIT_CODE, |r| r.code)
    }

    /// One word for files and logs.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Inserted { .. } => "inserted",
            Verdict::Jammed { .. } => "jammed",
            Verdict::HoleNotFound { .. } => "hole-not-found",
            Verdict::Disagree { .. } => "disagree",
            Verdict::Fault { .. } => "fault",
            Verdict::AgentSilent { .. } => "agent-silent",
            Verdict::Timeout => "timeout",
        }
    }

    /// True for [`Verdict::Inserted`].
    pub fn is_inserted(&self) -> bool {
        matches!(self, Verdict::Inserted { .. })
    }
}

fn mm(m: f64) -> String {
    format!("{:.3} mm", m * 1e3)
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Inserted { depth_m } => write!(f, "inserted ({} deep)", mm(*depth_m)),
            Verdict::Jammed { depth_m } => write!(f, "jammed in the bore at {}", mm(*depth_m)),
            Verdict::HoleNotFound { lateral_m } => write!(
                f,
                "hole not found (the peg is not in the bore, {} off the hole axis)",
                mm(*lateral_m)
            ),
            Verdict::Disagree {
                claim,
                believed_depth_m,
                place,
                depth_m,
            } => {
                let claim = match claim {
                    Claim::Inserted => "inserted",
                    Claim::HoleNotFound => "hole not found",
                    Claim::Jammed => "jammed",
                };
                let believed = believed_depth_m.map_or("?".to_owned(), mm);
                let place = match place {
                    Place::Inserted => "inserted",
                    Place::InBore => "in the bore",
                    Place::OnFace => "on the part, not in the bore",
                    Place::Clear => "clear of the part",
                };
                write!(
                    f,
                    "agents and plant disagree: the agents report {claim} at {believed} deep, \
                     the plant has the peg {place} at {}",
                    mm(*depth_m)
                )
            }
            Verdict::Fault {
                node,
                reason: FaultReason::None,
            } => write!(
                f,
                "fault: {} (no status frame gave the reason)",
                node_name(*node)
            ),
            Verdict::Fault { node, reason } => write!(f, "fault: {} {reason:?}", node_name(*node)),
            Verdict::AgentSilent { node } => write!(f, "agent {} went silent", node_name(*node)),
            Verdict::Timeout => write!(f, "timeout"),
        }
    }
}

/// Short machine name for messages.
pub fn node_name(node: Node) -> &'static str {
    match node {
        Node::Plant => "plant",
        Node::Rcc => "rcc",
        Node::Cpu => "cpu",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BORE: Bore = Bore {
        radius_m: 0.01,
        entry_depth_m: 0.5e-3,
    };

    fn criteria() -> Criteria {
        Criteria::new(0.02, BORE)
    }

    fn truth(depth_m: f64, lateral_m: f64, contact: ContactState) -> Truth {
        Truth {
            tick: 100,
            depth_m,
            lateral_m,
            tilt_rad: 0.0,
            contact,
            contact_force_n: 10.0,
            peak_force_n: 20.0,
        }
    }

    fn believing(depth_m: f64) -> Belief {
        Belief {
            depth_m: Some(depth_m),
            ..Belief::default()
        }
    }

    fn fault(node: Node, reason: FaultReason) -> Ending {
        Ending::Fault { node, reason }
    }

    #[test]
    fn exit_codes_are_distinct_and_only_success_is_zero() {
        let all = [
            Verdict::Inserted { depth_m: 0.02 },
            Verdict::Jammed { depth_m: 0.001 },
            Verdict::HoleNotFound { lateral_m: 2e-4 },
            Verdict::Disagree {
                claim: Claim::Inserted,
                believed_depth_m: Some(0.02),
                place: Place::Clear,
                depth_m: 0.0,
            },
            Verdict::Fault {
                node: Node::Rcc,
                reason: FaultReason::ForceLimit,
            },
            Verdict::AgentSilent { node: Node::Cpu },
            Verdict::Timeout,
        ];
        let codes: Vec<u8> = all.iter().map(|v| v.exit_code()).collect();
        let mut dedup = codes.clone();
        dedup.sort();
        dedup.dedup();
        assert_eq!(dedup.len(), codes.len());
        assert_eq!(codes.iter().filter(|&&c| c == 0).count(), 1);
        assert!(!codes.contains(&1), "1 is for errors before a verdict");
        // Each verdict has its own row, and the table nothing else but the error row.
        for v in all {
            let rows: Vec<_> = EXIT_CODES.iter().filter(|r| r.label == v.label()).collect();
            assert_eq!(rows.len(), 1, "{v}");
        }
        assert_eq!(EXIT_CODES.len(), all.len() + 1);
        let mut table: Vec<u8> = EXIT_CODES.iter().map(|r| r.code).collect();
        table.sort();
        table.dedup();
        assert_eq!(
            table.len(),
            EXIT_CODES.len(),
            "codes in the table are distinct"
        );
    }

    #[test]
    fn inserted_needs_the_plant_at_the_programmed_depth_within_half_a_millimetre() {
        let c = criteria();
        let ok = judge(
            &c,
            Ending::Inserted,
            &truth(0.0204, 1e-5, ContactState::LineContact),
            &believing(0.0200),
        );
        assert_eq!(ok, Verdict::Inserted { depth_m: 0.0204 });
        // 0.6 mm short, the agents believing the same: still not inserted.
        let short = judge(
            &c,
            Ending::Inserted,
            &truth(0.0194, 1e-5, ContactState::LineContact),
            &believing(0.0194),
        );
        assert!(
            matches!(
                short,
                Verdict::Disagree {
                    claim: Claim::Inserted,
                    place: Place::InBore,
                    ..
                }
            ),
            "{short}"
        );
    }

    /// Issue 11: with the hole 50 mm (10 mm) lower than the agents think, they reported
    /// "inserted", exit 0, with the peg in free air (9.7 mm in).
    #[test]
    fn inserted_claimed_with_the_peg_above_the_part_or_half_in_is_a_disagreement() {
        let c = criteria();
        for (t, place) in [
            (truth(0.0, 0.0, ContactState::Free), Place::Clear),
            (truth(0.0097, 0.0, ContactState::TwoPoint), Place::InBore),
        ] {
            let v = judge(&c, Ending::Inserted, &t, &believing(0.02));
            assert_eq!(
                v,
                Verdict::Disagree {
                    claim: Claim::Inserted,
                    believed_depth_m: Some(0.02),
                    place,
                    depth_m: t.depth_m
                }
            );
            assert_eq!(v.exit_code(), 7);
            let s = v.to_string();
            assert!(s.contains("20.000 mm") && s.contains(&mm(t.depth_m)), "{s}");
        }
    }

    /// Issue 11: a jam ~1 mm below the mouth was reported as "hole not found".
    #[test]
    fn hole_not_found_with_the_peg_in_the_bore_is_a_jam_at_its_depth() {
        let c = criteria();
        let t = truth(0.000995, 2.6e-5, ContactState::TwoPoint);
        let v = judge(
            &c,
            fault(Node::Rcc, FaultReason::HoleNotFound),
            &t,
            &believing(0.00099),
        );
        assert_eq!(v, Verdict::Jammed { depth_m: 0.000995 });
        assert_eq!(v.to_string(), "jammed in the bore at 0.995 mm");
        // The planner's own jam (Timeout in the bore) is the same verdict.
        let v = judge(
            &c,
            fault(Node::Rcc, FaultReason::Timeout),
            &truth(0.002, 1e-5, ContactState::TwoPoint),
            &believing(0.002),
        );
        assert_eq!(v, Verdict::Jammed { depth_m: 0.002 });
    }

    /// Issue 11: with the hole 5 mm higher than the agents think they said "hole not found"
    /// with the peg 5.6 mm in the bore.
    #[test]
    fn hole_not_found_believed_on_the_face_with_the_peg_deep_in_is_a_disagreement() {
        let v = judge(
            &criteria(),
            fault(Node::Rcc, FaultReason::HoleNotFound),
            &truth(0.0056, 1e-5, ContactState::TwoPoint),
            &believing(0.0006),
        );
        assert!(
            matches!(
                v,
                Verdict::Disagree {
                    claim: Claim::HoleNotFound,
                    place: Place::InBore,
                    ..
                }
            ),
            "{v}"
        );
    }

    #[test]
    fn hole_not_found_on_the_face_or_in_the_chamfer_is_hole_not_found() {
        let c = criteria();
        for t in [
            truth(0.0, 2e-4, ContactState::OnePoint),
            // in the chamfer (0.5 mm), not past it
            truth(0.45e-3, 3e-4, ContactState::ChamferCrossing),
        ] {
            let v = judge(
                &c,
                fault(Node::Rcc, FaultReason::HoleNotFound),
                &t,
                &believing(t.depth_m),
            );
            assert_eq!(
                v,
                Verdict::HoleNotFound {
                    lateral_m: t.lateral_m
                }
            );
        }
    }

    #[test]
    fn faults_silence_and_timeouts_keep_their_cause() {
        let c = criteria();
        let t = truth(0.005, 0.0, ContactState::TwoPoint);
        let b = believing(0.005);
        assert_eq!(
            judge(&c, fault(Node::Cpu, FaultReason::StrokeLimit), &t, &b),
            Verdict::Fault {
                node: Node::Cpu,
                reason: FaultReason::StrokeLimit
            }
        );
        // A timeout outside the bore (gross motion) is a fault, not a jam.
        let clear = truth(0.0, 0.0, ContactState::Free);
        assert_eq!(
            judge(&c, fault(Node::Rcc, FaultReason::Timeout), &clear, &b),
            Verdict::Fault {
                node: Node::Rcc,
                reason: FaultReason::Timeout
            }
        );
        assert_eq!(
            judge(&c, Ending::Silent(Node::Rcc), &t, &b),
            Verdict::AgentSilent { node: Node::Rcc }
        );
        assert_eq!(judge(&c, Ending::TimeRanOut, &t, &b), Verdict::Timeout);
        assert_eq!(
            judge(&c, Ending::PlantNonFinite, &t, &b),
            Verdict::Fault {
                node: Node::Plant,
                reason: FaultReason::NonFinite
            }
        );
        let unknown = Verdict::Fault {
            node: Node::Rcc,
            reason: FaultReason::None,
        };
        assert!(unknown.to_string().contains("no status frame"), "{unknown}");
    }

    #[test]
    fn a_translator_that_never_sent_its_depth_is_judged_by_the_plant_alone() {
        let v = judge(
            &criteria(),
            Ending::Inserted,
            &truth(0.02, 0.0, ContactState::LineContact),
            &Belief::default(),
        );
        assert_eq!(v, Verdict::Inserted { depth_m: 0.02 });
    }
}
