//! Sweeps: specs that do not load name the key; draws reach the scenario and stay in range;
//! a trial is the same whatever the threads, alone (its `--show` scenario) or in a shard;
//! shards merge to the bytes of the unsharded run; the bundled specs cover the mission's ranges
//! one factor at a time and all at once; a kept trial's files leave out Fig. 10 and the 3-D scene.
use pkm_cell::lockstep::RunOptions;
use pkm_cell::sweep::output::{self, SweepMeta};
use pkm_cell::sweep::row::{Inputs, TrialRow};
use pkm_cell::sweep::run::{run_all, run_trial, trials};
use pkm_cell::sweep::spec::BUNDLED_SPECS;
use pkm_cell::sweep::table;
use pkm_cell::sweep::{Shard, SweepSpec};
use pkm_cell::{Scenario, inprocess};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Every mechanism of the schema, and short runs (5 s: gross motion and first contact).
const TINY: &str = r#"
name = "tiny"
base = "reference"
trials = 4
seed = 7

[set]
run.max_ticks = 5000

[vars]
clearance_m = { uniform = [7.0e-6, 41.0e-6] }

[vary]
friction.mu = { uniform = [0.1, 0.3] }
placement.rcc_base_offset_m = { planar = { magnitude = { uniform = [0.0, 5.0e-4] } } }

[vary.parts.hole_chamfer]
choice = [
    { kind = "linear", size_m = 5.0e-4, angle_deg = 45.0 },
    { kind = "none", size_m = 0.0, angle_deg = 45.0 },
]
labels = ["chamfer, 45\"", "none"]   # a comma and a quote: CSV quoting

[derive]
parts.peg_diameter_m = "parts.hole_diameter_m - clearance_m"
"#;

fn spec(text: &str) -> SweepSpec {
    SweepSpec::from_toml_str(text, "test", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

fn error(text: &str) -> String {
    SweepSpec::from_toml_str(text, "test", Path::new("."))
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

/// The tiny sweep's rows (seed 7, 4 trials, two threads), run once for the tests that need them.
fn tiny_rows() -> &'static Vec<TrialRow> {
    static ROWS: OnceLock<Vec<TrialRow>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let s = spec(TINY);
        let t = trials(&s, 7, 0..4).unwrap();
        run_all(&s, &t, Some(2), None, &|_| {})
            .unwrap()
            .into_iter()
            .map(|d| d.row)
            .collect()
    })
}

/// (text of TINY, replaced by, the error's start: the key, and a part of the rest).
const BAD: &[(&str, &str, &str, &str)] = &[
    ("trials = 4", "trails = 4", "trails: unknown key", ""),
    ("trials = 4", "trials = 0", "trials: 0: must be in [1,", ""),
    (
        "base = \"reference\"",
        "base = \"referense\"",
        "base: \"referense\" is neither",
        "",
    ),
    (
        "base = \"reference\"",
        "base = \"missing.toml\"",
        "cannot read ./missing.toml",
        "",
    ),
    (
        "run.max_ticks = 5000",
        "run.max_ticks = 0",
        "set: run.max_ticks = 0",
        "",
    ),
    (
        "run.max_ticks = 5000",
        "run.max_tick = 5000",
        "set: ",
        "unknown field `max_tick`",
    ),
    (
        "friction.mu = { uniform = [0.1, 0.3] }",
        "friction.mu = 0.2",
        "vary.friction.mu: expected a distribution",
        "",
    ),
    (
        "friction.mu = { uniform = [0.1, 0.3] }",
        "friction.mu = { uniform = [0.1, 5.0] }",
        "vary.friction.mu: 5.0 makes an invalid scenario: ",
        "friction.mu = 5",
    ),
    (
        "friction.mu = { uniform = [0.1, 0.3] }",
        "friction.muu = { uniform = [0.1, 0.3] }",
        "vary.friction.muu: 0.1 makes an invalid scenario: ",
        "unknown field `muu`",
    ),
    (
        "friction.mu = { uniform = [0.1, 0.3] }",
        "friction.mu = { planar = { magnitude = { uniform = [0.1, 0.3] } } }",
        "vary.friction.mu: [0.1, 0.0, 0.0] makes an invalid scenario: ",
        "mu",
    ),
    (
        "friction.mu = { uniform = [0.1, 0.3] }",
        "friction.mu = { uniform = [0.3, 0.1] }",
        "vary.friction.mu.uniform: [0.3, 0.1]: the lower bound exceeds the upper",
        "",
    ),
    (
        "clearance_m = { uniform",
        "\"clear.ance\" = { uniform",
        "vars.clear.ance: a variable's name",
        "",
    ),
    (
        "\"parts.hole_diameter_m - clearance_m\"",
        "\"parts.hole_diameter_m - clearence_m\"",
        "derive.parts.peg_diameter_m: clearence_m: not a variable of [vars]",
        "",
    ),
    (
        "\"parts.hole_diameter_m - clearance_m\"",
        "\"parts.hole_kind - clearance_m\"",
        "derive.parts.peg_diameter_m: parts.hole_kind: not a numeric key of the base scenario",
        "",
    ),
    (
        "\"parts.hole_diameter_m - clearance_m\"",
        "\"parts.hole_diameter_m - (clearance_m\"",
        "derive.parts.peg_diameter_m: missing ')'",
        "",
    ),
    (
        "\"parts.hole_diameter_m - clearance_m\"",
        "\"parts.hole_diameter_m + clearance_m\"",
        "derive.parts.peg_diameter_m: ",
        "(with [vars] at their lower ends) makes an invalid scenario: parts.hole_diameter_m: must be larger than parts.peg_diameter_m",
    ),
];

#[test]
fn spec_errors_name_the_key() {
    for (from, to, key, rest) in BAD {
        assert!(TINY.contains(from), "{from}");
        let err = error(&TINY.replacen(from, to, 1));
        assert!(
            err.starts_with(key) && err.contains(rest),
            "{from} → {to}:\n  got  {err}\n  want {key}…{rest}…"
        );
    }
}

#[test]
fn draws_reach_the_scenario_within_their_ranges() {
    let s = spec(TINY);
    let mut chamfers = std::collections::BTreeSet::new();
    for i in 0..100 {
        let sc = s.trial(7, i).unwrap().scenario;
        let clearance = sc.parts.hole_diameter_m - sc.parts.peg_diameter_m;
        assert!(
            (7.0e-6 - 1e-15..=41.0e-6 + 1e-15).contains(&clearance),
            "{clearance}"
        );
        assert_eq!(
            sc.parts.hole_diameter_m, 0.0200105,
            "the hole stays nominal"
        );
        assert!((0.1..=0.3).contains(&sc.friction.mu));
        let [x, y, z] = sc.placement.rcc_base_offset_m;
        assert!(x.hypot(y) <= 5.0e-4 + 1e-15 && z == 0.0);
        assert_eq!(sc.run.max_ticks, Some(5000), "[set]");
        assert_eq!(sc.name, format!("tiny-{i}"));
        chamfers.insert(format!("{:?}", sc.parts.hole_chamfer.kind));
    }
    assert_eq!(chamfers.len(), 2, "both choices drawn in 100 trials");
}

#[test]
fn a_quantitys_draws_do_not_depend_on_what_else_the_spec_draws() {
    let alone = spec(
        "name = \"mu\"\nbase = \"reference\"\n[vary]\nfriction.mu = { uniform = [0.1, 0.3] }\n",
    );
    let tiny = spec(TINY);
    for i in 0..20 {
        let a = alone.trial(7, i).unwrap().scenario.friction.mu;
        assert_eq!(
            a,
            tiny.trial(7, i).unwrap().scenario.friction.mu,
            "trial {i}"
        );
        assert_ne!(
            a,
            alone.trial(8, i).unwrap().scenario.friction.mu,
            "another seed"
        );
    }
}

#[test]
fn the_inputs_are_the_true_misalignment_at_the_mating_pose() {
    let r = Inputs::of(&Scenario::reference());
    assert!(
        (r.lateral_error_m - 1.0e-4).abs() < 1e-12,
        "{}",
        r.lateral_error_m
    );
    assert!(
        (r.tilt_error_deg - 0.2).abs() < 1e-9,
        "{}",
        r.tilt_error_deg
    );
    assert!((r.clearance_m - 24.0e-6).abs() < 1e-12);
    assert!((r.hole_chamfer_width_m - 0.5e-3).abs() < 1e-12);
    // a 0.1° tilt of the translator's base about x swings the peg tip 0.38 m below the base
    // (0.30 platform + 0.08 peg) sideways by 0.38·sin 0.1° and tilts the peg by 0.1°
    let mut sc = Scenario::reference();
    sc.placement.rcc_base_offset_m = [0.0; 3];
    sc.placement.cpu_base_tilt_deg = [0.0; 3];
    sc.placement.rcc_base_tilt_deg = [0.1, 0.0, 0.0];
    let t = Inputs::of(&sc);
    let want = 0.38 * 0.1f64.to_radians().sin();
    assert!(
        (t.lateral_error_m - want).abs() < 1e-9,
        "{} vs {want}",
        t.lateral_error_m
    );
    assert!((t.tilt_error_deg - 0.1).abs() < 1e-9);
}

#[test]
fn bundled_specs_cover_the_missions_ranges_one_factor_at_a_time_and_all_at_once() {
    let reference = Inputs::of(&Scenario::reference());
    let varied = |name: &str| -> Vec<Inputs> {
        let s = SweepSpec::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        (0..200)
            .map(|i| Inputs::of(&s.trial(s.seed, i).unwrap().scenario))
            .collect()
    };
    let within = |v: f64, lo: f64, hi: f64| v >= lo - 1e-12 && v <= hi + 1e-12;
    let mission = varied("mission");
    for i in &mission {
        assert!(within(i.clearance_m, 7e-6, 41e-6));
        assert!(within(i.lateral_error_m, 0.0, 0.5e-3));
        assert!(within(i.tilt_error_deg, 0.0, 0.5));
        assert!(within(i.mu, 0.1, 0.3));
        assert!(i.hole_chamfer_width_m == 0.0 || (i.hole_chamfer_width_m - 0.5e-3).abs() < 1e-12);
    }
    // the ranges are filled, not just respected
    let span = |f: &dyn Fn(&Inputs) -> f64| {
        let v: Vec<f64> = mission.iter().map(f).collect();
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(0.0, f64::max),
        )
    };
    assert!(span(&|i| i.lateral_error_m).1 > 0.45e-3);
    assert!(span(&|i| i.tilt_error_deg).1 > 0.45);
    assert!(span(&|i| i.clearance_m).0 < 9e-6 && span(&|i| i.clearance_m).1 > 39e-6);
    assert!(mission.iter().any(|i| i.hole_chamfer_width_m == 0.0));
    // each per-factor spec varies its factor only (by > 0.1 %: a 0.5° tilt changes the lateral
    // error seen in the tilted hole's frame by its cosine, 4e-5)
    type Get = fn(&Inputs) -> f64;
    let factors: [(&str, Get); 5] = [
        ("clearance", |i| i.clearance_m),
        ("lateral", |i| i.lateral_error_m),
        ("tilt", |i| i.tilt_error_deg),
        ("friction", |i| i.mu),
        ("chamfer", |i| i.hole_chamfer_width_m),
    ];
    for (name, _) in &factors {
        let trials = varied(name);
        for (other, get) in &factors {
            let moved = trials
                .iter()
                .any(|i| (get(i) - get(&reference)).abs() > 1e-3 * get(&reference).abs());
            assert_eq!(moved, name == other, "spec {name}: {other} varies: {moved}");
        }
    }
    assert_eq!(BUNDLED_SPECS.len(), 6);
}

#[test]
fn same_spec_and_seed_give_the_same_trials_csv_with_one_thread_or_two() {
    let s = spec(TINY);
    let t = trials(&s, 7, 0..4).unwrap();
    let one: Vec<TrialRow> = run_all(&s, &t, Some(1), None, &|_| {})
        .unwrap()
        .into_iter()
        .map(|d| d.row)
        .collect();
    let columns = SweepMeta::new(&s, 7, 4, None).columns;
    let csv = |rows: &[TrialRow]| table::write(&columns, rows).unwrap();
    assert_eq!(csv(&one), csv(tiny_rows()));
    // the rows are of different trials (different draws, different runs)
    let digests: std::collections::BTreeSet<u64> = one.iter().map(|r| r.digest).collect();
    assert_eq!(digests.len(), 4);
    assert!(
        one.iter().all(|r| r.first_contact_s.is_some()),
        "the runs reach contact"
    );
}

#[test]
fn a_trials_shown_scenario_run_alone_reproduces_its_row() {
    let s = spec(TINY);
    let trial = s.trial(7, 2).unwrap();
    let shown = trial.scenario.to_toml_string();
    let sc = Scenario::from_toml_str(&shown).unwrap();
    assert_eq!(sc, trial.scenario);
    let faults = hal_sim::FaultInjection {
        seed: sc.run.seed,
        ..hal_sim::FaultInjection::NONE
    };
    let r = inprocess::run(&sc, &RunOptions::default(), faults, &mut |_| {}).unwrap();
    let alone = TrialRow::new(2, trial.cells(&s), &sc, &r);
    assert_eq!(&alone, &tiny_rows()[2]);
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pkm-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn shards_merge_to_the_bytes_of_the_unsharded_run() {
    let s = spec(TINY);
    let rows = tiny_rows();
    let whole = scratch("whole");
    output::write(&whole, &SweepMeta::new(&s, 7, 4, None), rows).unwrap();
    let mut dirs = Vec::new();
    for k in 0..3 {
        let meta = SweepMeta::new(&s, 7, 4, Some(Shard { index: k, count: 3 }));
        let r = meta.range();
        let dir = scratch(&format!("shard{k}"));
        output::write(&dir, &meta, &rows[r.start as usize..r.end as usize]).unwrap();
        dirs.push(dir);
    }
    let merged = scratch("merged");
    let shuffled = [dirs[2].clone(), dirs[0].clone(), dirs[1].clone()];
    let (meta, merged_rows) = output::merge(&shuffled).unwrap();
    output::write(&merged, &meta, &merged_rows).unwrap();
    for f in ["trials.csv", "summary.json", "sweep.json"] {
        let a = std::fs::read(whole.join(f)).unwrap();
        assert_eq!(a, std::fs::read(merged.join(f)).unwrap(), "{f}");
    }
    // what does not make one sweep
    let err = |d: &[PathBuf]| output::merge(d).unwrap_err().to_string();
    assert_eq!(err(&dirs[..2]), "merge: 2 folders for 3 shards");
    assert!(
        err(&[dirs[0].clone(), dirs[0].clone(), dirs[1].clone()])
            .ends_with("shard 0/3 given twice")
    );
    assert!(err(std::slice::from_ref(&whole)).ends_with("not a shard (no --shard)"));
    let other = scratch("other-seed");
    let meta = SweepMeta::new(&s, 8, 4, Some(Shard { index: 1, count: 3 }));
    output::write(&other, &meta, &rows[1..2]).unwrap();
    let mixed = err(&[dirs[0].clone(), other.clone(), dirs[2].clone()]);
    assert!(mixed.contains("not shards of the same sweep"), "{mixed}");
    for d in dirs.iter().chain([&whole, &merged, &other]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// `--keep-runs`: a trial's own files, but not the slow ones — no Fig. 10, no 3-D scene in its
/// MCAP file.
#[test]
fn a_kept_trial_has_its_files_but_neither_fig10_nor_the_scene() {
    let s = spec(TINY);
    let t = trials(&s, 7, 0..1).unwrap();
    let keep = std::env::temp_dir().join(format!("pkm-sweep-keep-{}", std::process::id()));
    run_trial(&s, &t[0], Some(&keep)).unwrap();
    let dir = keep.join("000000");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for want in [
        "trajectory.mcap",
        "trajectory.csv",
        "scenario.toml",
        "fig11_mutual_position_errors.png",
    ] {
        assert!(names.iter().any(|n| n == want), "no {want} in {names:?}");
    }
    assert!(!names.iter().any(|n| n.starts_with("fig10")), "{names:?}");
    let bytes = std::fs::read(dir.join("trajectory.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    assert!(topics.contains(&"/plant/state"), "{topics:?}");
    assert!(
        topics
            .iter()
            .all(|t| !t.starts_with("/scene") && !t.starts_with("/tf")),
        "{topics:?}"
    );
    std::fs::remove_dir_all(&keep).unwrap();
}
