//! The phase timeline of a run: the agents' supervisory states and the plant's contact state,
//! merged into the paper's phases (gross motion, switch, approach, chamfer crossing, one-point,
//! two-point, line contact, inserted).

use host_plant::ContactState;
use protocol::{AgentState, FaultReason, Phase};

/// What the cell knows of one agent (from its frames).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AgentView {
    pub state: AgentState,
    pub phase: Phase,
    pub fault: FaultReason,
}

/// A phase of the whole cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CellPhase {
    Setup,
    GrossMotion,
    Switch,
    Approach,
    ChamferCrossing,
    OnePoint,
    TwoPoint,
    LineContact,
    Seated,
    Inserted,
    SafeStop,
}

impl CellPhase {
    pub fn label(&self) -> &'static str {
        match self {
            CellPhase::Setup => "setup",
            CellPhase::GrossMotion => "gross motion",
            CellPhase::Switch => "switch",
            CellPhase::Approach => "approach",
            CellPhase::ChamferCrossing => "chamfer crossing",
            CellPhase::OnePoint => "one-point contact",
            CellPhase::TwoPoint => "two-point contact",
            CellPhase::LineContact => "line contact",
            CellPhase::Seated => "seated",
            CellPhase::Inserted => "inserted",
            CellPhase::SafeStop => "safe stop",
        }
    }
}

/// Most transitions kept (contact states can chatter; the first entries are what matter).
const MAX_ENTRIES: usize = 4096;

/// Transitions between cell phases.
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    /// (tick, phase entered), in order.
    pub entries: Vec<(u32, CellPhase)>,
    current: Option<CellPhase>,
    /// Transitions not kept because the list was full.
    pub dropped: u32,
}

impl Timeline {
    /// Classifies tick `tick` and records a transition. Returns the phase if it is entered for the
    /// first time in the run (what the progress display prints).
    pub fn update(
        &mut self,
        tick: u32,
        rcc: &AgentView,
        cpu: &AgentView,
        contact: ContactState,
    ) -> Option<CellPhase> {
        let phase = classify(self.current, rcc, cpu, contact);
        if Some(phase) == self.current {
            return None;
        }
        self.current = Some(phase);
        let first = self.first_tick(phase).is_none();
        if self.entries.len() < MAX_ENTRIES {
            self.entries.push((tick, phase));
        } else {
            self.dropped += 1;
        }
        first.then_some(phase)
    }

    pub fn current(&self) -> Option<CellPhase> {
        self.current
    }

    /// The phase the cell was in at (the end of) tick `tick`, as far as the kept transitions
    /// tell.
    pub fn phase_at(&self, tick: u32) -> Option<CellPhase> {
        let n = self.entries.partition_point(|e| e.0 <= tick);
        n.checked_sub(1).map(|i| self.entries[i].1)
    }

    /// First tick the phase was entered.
    pub fn first_tick(&self, phase: CellPhase) -> Option<u32> {
        self.entries.iter().find(|e| e.1 == phase).map(|e| e.0)
    }

    /// Phases in order of first entry, with their first tick.
    pub fn first_entries(&self) -> Vec<(u32, CellPhase)> {
        let mut out: Vec<(u32, CellPhase)> = Vec::new();
        for &(t, p) in &self.entries {
            if !out.iter().any(|e| e.1 == p) {
                out.push((t, p));
            }
        }
        out
    }
}

fn classify(
    current: Option<CellPhase>,
    rcc: &AgentView,
    cpu: &AgentView,
    contact: ContactState,
) -> CellPhase {
    use AgentState as S;
    if rcc.state == S::Fault || cpu.state == S::Fault {
        return CellPhase::SafeStop;
    }
    if rcc.state == S::Inserted && cpu.state == S::Inserted {
        return CellPhase::Inserted;
    }
    match rcc.state {
        S::Idle | S::Ready => CellPhase::Setup,
        S::GrossMotion => CellPhase::GrossMotion,
        S::FineMotion | S::Inserted | S::Fault => match contact {
            ContactState::Free => match current {
                Some(CellPhase::GrossMotion | CellPhase::Setup) | None => CellPhase::Switch,
                _ => CellPhase::Approach,
            },
            ContactState::ChamferCrossing => CellPhase::ChamferCrossing,
            ContactState::OnePoint => CellPhase::OnePoint,
            ContactState::TwoPoint => CellPhase::TwoPoint,
            ContactState::LineContact => CellPhase::LineContact,
            ContactState::Seated => CellPhase::Seated,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(state: AgentState) -> AgentView {
        AgentView {
            state,
            ..AgentView::default()
        }
    }

    #[test]
    fn a_normal_assembly_walks_the_papers_phases_in_order() {
        use AgentState as S;
        let mut t = Timeline::default();
        let steps = [
            (S::Idle, S::Idle, ContactState::Free),
            (S::GrossMotion, S::GrossMotion, ContactState::Free),
            (S::FineMotion, S::FineMotion, ContactState::Free),
            (S::FineMotion, S::FineMotion, ContactState::Free),
            (S::FineMotion, S::FineMotion, ContactState::ChamferCrossing),
            (S::FineMotion, S::FineMotion, ContactState::OnePoint),
            (S::FineMotion, S::FineMotion, ContactState::TwoPoint),
            (S::FineMotion, S::FineMotion, ContactState::OnePoint),
            (S::FineMotion, S::FineMotion, ContactState::LineContact),
            (S::Inserted, S::Inserted, ContactState::LineContact),
        ];
        for (k, (r, c, contact)) in steps.into_iter().enumerate() {
            t.update(k as u32, &v(r), &v(c), contact);
        }
        let phases: Vec<CellPhase> = t.first_entries().into_iter().map(|e| e.1).collect();
        use CellPhase as P;
        assert_eq!(
            phases,
            vec![
                P::Setup,
                P::GrossMotion,
                P::Switch,
                P::Approach,
                P::ChamferCrossing,
                P::OnePoint,
                P::TwoPoint,
                P::LineContact,
                P::Inserted
            ]
        );
        assert_eq!(t.first_tick(P::Switch), Some(2));
        assert_eq!(t.phase_at(6), Some(P::TwoPoint));
        assert_eq!(t.phase_at(7), Some(P::OnePoint));
        assert_eq!(t.phase_at(1000), Some(P::Inserted));
        // The one-point re-entry is a transition but not a first entry.
        assert_eq!(t.entries.len(), 10);
    }

    #[test]
    fn any_fault_is_a_safe_stop() {
        let mut t = Timeline::default();
        t.update(
            0,
            &v(AgentState::FineMotion),
            &v(AgentState::Fault),
            ContactState::OnePoint,
        );
        assert_eq!(t.current(), Some(CellPhase::SafeStop));
    }
}
