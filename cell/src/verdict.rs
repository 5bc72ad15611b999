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
        meaning: "inserted: both agents report the insertion complete",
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
        meaning: "hole not found: the agents gave up searching for the hole",
    },
    ExitCodeRow {
        code: 3,
        label: "fault",
        meaning: "fault: an agent faulted and the cell went to safe stop",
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
}
