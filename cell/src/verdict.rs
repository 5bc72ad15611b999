//! How a run ended, and the process exit code for it.

use protocol::{FaultReason, Node};

/// The outcome of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Both agents report the insertion complete.
    Inserted,
    /// The agents gave up searching for the hole.
    HoleNotFound,
    /// An agent faulted (and the cell went to safe stop).
    Fault { node: Node, reason: FaultReason },
    /// An agent stopped answering the plant.
    AgentSilent { node: Node },
    /// The scenario's time ran out.
    Timeout,
}

impl Verdict {
    /// Process exit code: 0 inserted, 2 hole not found, 3 fault, 4 agent silent, 5 timeout
    /// (1 is left for errors before a verdict, e.g. a bad scenario or a missing interface).
    pub fn exit_code(&self) -> u8 {
        match self {
            Verdict::Inserted => 0,
            Verdict::HoleNotFound => 2,
            Verdict::Fault { .. } => 3,
            Verdict::AgentSilent { .. } => 4,
            Verdict::Timeout => 5,
        }
    }

    /// One word for files and logs.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Inserted => "inserted",
            Verdict::HoleNotFound => "hole-not-found",
            Verdict::Fault { .. } => "fault",
            Verdict::AgentSilent { .. } => "agent-silent",
            Verdict::Timeout => "timeout",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Inserted => write!(f, "inserted"),
            Verdict::HoleNotFound => write!(f, "hole not found"),
            Verdict::Fault { node, reason } => write!(f, "fault: {node:?} {reason:?}"),
            Verdict::AgentSilent { node } => write!(f, "agent {node:?} went silent"),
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

    #[test]
    fn exit_codes_are_distinct_and_only_success_is_zero() {
        let all = [
            Verdict::Inserted,
            Verdict::HoleNotFound,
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
    }
}
