//! The fault matrix: each injected fault with the verdict (and exit code) the cell must give,
//! judged from the plant's truth. The README's table is this one (tested below).

use hal_sim::FaultInjection;
use hil_tests::{reference, run_in_process};
use pkm_cell::lockstep::{RunOptions, SilenceTrigger};
use pkm_cell::{RunResult, Scenario, Verdict};
use protocol::Node;

/// What a row injects.
#[derive(Debug, Clone, Copy)]
enum Inject {
    Nothing,
    /// Frame loss probability, per frame and receiver, for scenario seed `seed`.
    Loss {
        p: f64,
        seed: u64,
    },
    /// Corruption probability (1–3 bit flips over identifier and payload).
    Corruption(f64),
    /// Extra delivery rounds drawn from 0..=n per frame and receiver.
    Latency(u32),
    /// The node stops sending from a tick (the run's start, gross motion).
    SilentAtTick(Node, u32),
    /// The node stops sending once the peg is this deep in the bore \[m\].
    SilentAtDepth(Node, f64),
    /// The node's CAN controller goes bus-off (neither sends nor receives) from a tick; it
    /// recovers after the recovery sequence (1.4 ms), or with `false` never (a dead transceiver).
    BusOffAtTick(Node, u32, bool),
    /// The wrist's base this far off in z, unknown to the agents (a calibration error) \[m\].
    HoleOffsetZ(f64),
    /// The bundled hole-not-found scenario (the translator searches and gives up).
    HoleNotFound,
    /// The run's time budget cut to this many ticks.
    MaxTicks(u32),
}

/// What a row expects: a verdict's label (its exit code is the table's).
struct Row {
    fault: &'static str,
    inject: Inject,
    verdict: &'static str,
}

const MATRIX: &[Row] = &[
    Row {
        fault: "none",
        inject: Inject::Nothing,
        verdict: "inserted",
    },
    Row {
        fault: "5 % frame loss",
        inject: Inject::Loss { p: 0.05, seed: 1 },
        verdict: "inserted",
    },
    Row {
        fault: "20 % frame loss (seed 4: the first sensor frame lost)",
        inject: Inject::Loss { p: 0.2, seed: 4 },
        verdict: "inserted",
    },
    Row {
        fault: "50 % frame loss",
        inject: Inject::Loss { p: 0.5, seed: 1 },
        verdict: "inserted",
    },
    Row {
        fault: "corruption 1e-2 per frame (1–3 bit flips)",
        inject: Inject::Corruption(1e-2),
        verdict: "inserted",
    },
    Row {
        fault: "latency 0–1 rounds (the first sensor frame late)",
        inject: Inject::Latency(1),
        verdict: "inserted",
    },
    Row {
        fault: "latency 0–5 rounds (frames up to 2.5 ticks late, out of order)",
        inject: Inject::Latency(5),
        verdict: "inserted",
    },
    Row {
        fault: "latency 0–8 rounds (frames up to 4 ticks late): safe stop, StaleFrame",
        inject: Inject::Latency(8),
        verdict: "fault",
    },
    Row {
        fault: "3-RCC silent from start-up (tick 0)",
        inject: Inject::SilentAtTick(Node::Rcc, 0),
        verdict: "agent-silent",
    },
    Row {
        fault: "3-CPU silent from start-up (tick 0)",
        inject: Inject::SilentAtTick(Node::Cpu, 0),
        verdict: "agent-silent",
    },
    Row {
        fault: "3-RCC silent in gross motion (0.5 s)",
        inject: Inject::SilentAtTick(Node::Rcc, 500),
        verdict: "agent-silent",
    },
    Row {
        fault: "3-CPU silent in gross motion (0.5 s)",
        inject: Inject::SilentAtTick(Node::Cpu, 500),
        verdict: "agent-silent",
    },
    Row {
        fault: "3-RCC silent in the bore (5 mm deep)",
        inject: Inject::SilentAtDepth(Node::Rcc, 0.005),
        verdict: "agent-silent",
    },
    Row {
        fault: "3-CPU silent in the bore (5 mm deep)",
        inject: Inject::SilentAtDepth(Node::Cpu, 0.005),
        verdict: "agent-silent",
    },
    Row {
        fault: "3-RCC bus-off in gross motion (0.5 s), recovers in 1.4 ms: safe stop, BusOff",
        inject: Inject::BusOffAtTick(Node::Rcc, 500, true),
        verdict: "fault",
    },
    Row {
        fault: "3-CPU bus-off in the approach (2.5 s), recovers in 1.4 ms: safe stop, BusOff",
        inject: Inject::BusOffAtTick(Node::Cpu, 2500, true),
        verdict: "fault",
    },
    Row {
        fault: "3-RCC bus-off for good in gross motion (0.5 s)",
        inject: Inject::BusOffAtTick(Node::Rcc, 500, false),
        verdict: "agent-silent",
    },
    Row {
        fault: "hole 10 mm lower than the agents believe",
        inject: Inject::HoleOffsetZ(-0.01),
        verdict: "disagree",
    },
    Row {
        fault: "hole 5 mm higher than the agents believe: the impact stops the translator, Collision",
        inject: Inject::HoleOffsetZ(0.005),
        verdict: "fault",
    },
    Row {
        fault: "hole not where the agents look (hole-not-found scenario)",
        inject: Inject::HoleNotFound,
        verdict: "hole-not-found",
    },
    Row {
        fault: "time budget 3 s (ends in gross motion)",
        inject: Inject::MaxTicks(3000),
        verdict: "timeout",
    },
];

fn scenario(inject: Inject) -> Scenario {
    let mut sc = reference();
    match inject {
        Inject::Loss { seed, .. } => sc.run.seed = seed,
        Inject::HoleOffsetZ(z) => sc.placement.cpu_base_offset_m[2] = z,
        Inject::HoleNotFound => {
            sc = Scenario::load(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../scenarios/hole-not-found.toml"
            ))
            .expect("bundled scenario")
        }
        _ => {}
    }
    sc
}

fn run_row(inject: Inject) -> RunResult {
    let sc = scenario(inject);
    let mut faults = FaultInjection {
        seed: sc.run.seed,
        ..FaultInjection::NONE
    };
    let mut opts = RunOptions::default();
    match inject {
        Inject::Loss { p, .. } => faults.loss = p,
        Inject::Corruption(p) => {
            faults.corruption = p;
            faults.seed ^= 0xC0;
        }
        Inject::Latency(n) => faults.max_latency_rounds = n,
        Inject::SilentAtTick(node, t) => opts.silence = Some((node, SilenceTrigger::AtTick(t))),
        Inject::SilentAtDepth(node, d) => {
            opts.silence = Some((node, SilenceTrigger::AtDepth(d)));
        }
        Inject::BusOffAtTick(node, t, recovers) => {
            opts.bus_off = Some((node, SilenceTrigger::AtTick(t)));
            if !recovers {
                opts.bus_off_recovery_us = None;
            }
        }
        Inject::MaxTicks(n) => opts.max_ticks = Some(n),
        Inject::Nothing | Inject::HoleOffsetZ(_) | Inject::HoleNotFound => {}
    }
    run_in_process(&sc, &opts, faults)
}

/// Which node a silence row silences (the verdict must name it).
fn silenced(inject: Inject) -> Option<Node> {
    match inject {
        Inject::SilentAtTick(n, _)
        | Inject::SilentAtDepth(n, _)
        | Inject::BusOffAtTick(n, _, _) => Some(n),
        _ => None,
    }
}

/// Issue 11: a fault matrix with the expected verdict per row.
#[test]
fn every_fault_of_the_matrix_gets_its_verdict() {
    let mut wrong = Vec::new();
    for row in MATRIX {
        let r = run_row(row.inject);
        let v = r.verdict;
        let node_ok = match (silenced(row.inject), v) {
            (Some(n), Verdict::AgentSilent { node }) => n == node,
            _ => true,
        };
        eprintln!("{:<60} {v} (exit {})", row.fault, v.exit_code());
        if v.label() != row.verdict || !node_ok {
            wrong.push(format!("{}: want {}, got {v}", row.fault, row.verdict));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// Issue 11: a bus-off agent stopped only when the watchdogs noticed its silence (the plant's
/// PlantSilent, the verdict "agent silent"); the controller state now comes through the board,
/// so it stops at once with `BusOff`, holds, and says so once its controller has recovered.
#[test]
fn bus_off_is_a_safe_stop_with_reason_bus_off() {
    for (node, tick) in [(Node::Rcc, 500), (Node::Cpu, 2500)] {
        let r = run_row(Inject::BusOffAtTick(node, tick, true));
        assert_eq!(
            r.verdict,
            Verdict::Fault {
                node,
                reason: protocol::FaultReason::BusOff
            },
            "{node:?}"
        );
        assert_eq!(
            r.silent, None,
            "{node:?}: stopped by itself, not by the drive watchdog"
        );
        assert_eq!(r.silenced_at, Some(tick));
    }
}

/// The README's fault-matrix table is this matrix, with the exit codes of the verdicts.
#[test]
fn the_readme_lists_the_fault_matrix() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    for row in MATRIX {
        let code = pkm_cell::verdict::EXIT_CODES
            .iter()
            .find(|r| r.label == row.verdict)
            .map(|r| r.code)
            .expect("a verdict of the table");
        let line = format!("| {} | {} | {code} |", row.fault, row.verdict);
        assert!(readme.contains(&line), "README lacks `{line}`");
    }
}
