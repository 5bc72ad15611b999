//! Scenario files: the bundled files load and give the plants the physics tests use,
//! unknown keys and out-of-range values are rejected with the key named.
use host_plant::PlantParams;
use host_plant::params::{Chamfer, ChamferKind};
use pkm_cell::scenario::{Scenario, ScenarioError};
use pkm_cell::scenario_bridge::plant_params;

const REFERENCE: &str = include_str!("../../scenarios/reference.toml");

fn root(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("scenarios")
        .join(name)
}

#[test]
fn the_reference_scenarios_plant_is_the_physics_reference_cell() {
    let sc = Scenario::reference();
    assert_eq!(sc.name, "reference");
    assert_eq!(plant_params(&sc), PlantParams::reference());
}

/// The physics tests build these two cells from `PlantParams::reference()`
/// (`physics/host-plant/tests/support`); the files must give the same plants.
#[test]
fn paper_hardest_and_hole_not_found_are_the_reference_with_three_changes() {
    let mut hardest = PlantParams::reference();
    hardest.placement.rcc_base_offset_m = [5.0e-6, 0.0, 0.0];
    hardest.placement.cpu_base_tilt_deg = [0.05, 0.0, 0.0];
    hardest.parts.hole_chamfer = Chamfer::NONE;
    let sc = Scenario::load(root("paper-hardest.toml")).unwrap();
    assert_eq!(plant_params(&sc), hardest);

    let mut not_found = hardest;
    not_found.placement.rcc_base_offset_m = [4.0e-3, 0.0, 0.0];
    let sc = Scenario::load(root("hole-not-found.toml")).unwrap();
    assert_eq!(plant_params(&sc), not_found);
}

#[test]
fn bundled_scenarios_load() {
    for f in [
        "reference.toml",
        "paper-hardest.toml",
        "hole-not-found.toml",
        "no-chamfer-offset.toml",
    ] {
        let sc = Scenario::load(root(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(!sc.name.is_empty());
    }
}

#[test]
fn paper_hardest_is_within_the_paper_little_misalignments() {
    let sc = Scenario::load(root("paper-hardest.toml")).unwrap();
    let cr = 0.5 * (sc.parts.hole_diameter_m - sc.parts.peg_diameter_m);
    let lateral = sc.placement.rcc_base_offset_m[0].hypot(sc.placement.rcc_base_offset_m[1]);
    assert!(
        lateral < cr,
        "lateral error must be below the radial clearance"
    );
    let c = (sc.parts.hole_diameter_m - sc.parts.peg_diameter_m) / sc.parts.hole_diameter_m;
    let tilt = sc.placement.cpu_base_tilt_deg[0]
        .hypot(sc.placement.cpu_base_tilt_deg[1])
        .to_radians();
    assert!(
        tilt < c / sc.friction.mu,
        "tilt must be below the wedging threshold c/μ"
    );
    assert_eq!(sc.parts.hole_chamfer.kind, ChamferKind::None);
    assert_eq!(sc.parts.peg_chamfer.kind, ChamferKind::None);
}

#[test]
fn toml_round_trip() {
    let sc = Scenario::reference();
    let back = Scenario::from_toml_str(&sc.to_toml_string()).unwrap();
    assert_eq!(back, sc);
}

#[test]
fn unknown_key_is_rejected_and_named() {
    let bad = REFERENCE.replace("mu = 0.2", "mu = 0.2\nmu_static = 0.3");
    let err = Scenario::from_toml_str(&bad).unwrap_err();
    assert!(matches!(err, ScenarioError::Parse(_)));
    assert!(err.to_string().contains("mu_static"), "{err}");
}

#[test]
fn missing_key_is_rejected_and_named() {
    let bad = REFERENCE.replace("hole_depth_m = 0.030\n", "");
    let err = Scenario::from_toml_str(&bad).unwrap_err();
    assert!(err.to_string().contains("hole_depth_m"), "{err}");
}

#[test]
fn negative_stiffness_names_the_key_and_range() {
    let bad = REFERENCE.replace("stiffness_n_per_m = 1.0e8", "stiffness_n_per_m = -1");
    let err = Scenario::from_toml_str(&bad).unwrap_err();
    assert_eq!(
        err.to_string(),
        "contact.stiffness_n_per_m = -1: must be in (1e5, 1e10]"
    );
}

#[test]
fn range_errors_name_their_keys() {
    let cases = [
        ("mu = 0.2", "mu = -0.1", "friction.mu"),
        ("efficiency = 0.9", "efficiency = 1.5", "drive.efficiency"),
        (
            "hole_diameter_m = 0.0200105",
            "hole_diameter_m = 0.019",
            "parts.hole_diameter_m",
        ),
        (
            "rcc_platform_m = [0.0, 0.0, 0.25]",
            "rcc_platform_m = [0.3, 0.0, 0.25]",
            "initial.rcc_platform_m",
        ),
        ("watchdog_ms = 20", "watchdog_ms = 0", "control.watchdog_ms"),
        (
            "insertion_depth_m = 0.020",
            "insertion_depth_m = 0.05",
            "control.insertion_depth_m",
        ),
        ("period_us = 1000", "period_us = 10", "run.period_us"),
        (
            "damping_ratio = 0.5",
            "damping_ratio = nan",
            "contact.damping_ratio",
        ),
        (
            "cpu_base_tilt_deg = [0.2, 0.0, 0.0]",
            "cpu_base_tilt_deg = [20.0, 0.0, 0.0]",
            "placement.cpu_base_tilt_deg[0]",
        ),
        (
            "hole_chamfer = { kind = \"linear\", size_m = 0.0005, angle_deg = 45.0 }",
            "hole_chamfer = { kind = \"linear\", size_m = 0.0, angle_deg = 45.0 }",
            "parts.hole_chamfer.size_m",
        ),
        (
            "max_ticks = 20000",
            "max_ticks = 20000\nduration_s = 3.0",
            "run.duration_s",
        ),
        (
            "counts_per_rev = 16384",
            "counts_per_rev = 3",
            "encoder.counts_per_rev",
        ),
    ];
    for (from, to, key) in cases {
        assert!(REFERENCE.contains(from), "{from}");
        let bad = REFERENCE.replacen(from, to, 1);
        let err = Scenario::from_toml_str(&bad).unwrap_err();
        assert!(err.to_string().starts_with(key), "{key}: got `{err}`");
    }
}

#[test]
fn unknown_chamfer_kind_is_rejected() {
    let bad = REFERENCE.replace("kind = \"linear\"", "kind = \"conical\"");
    let err = Scenario::from_toml_str(&bad).unwrap_err();
    assert!(err.to_string().contains("conical"), "{err}");
}

#[test]
fn missing_file_is_an_io_error() {
    let err = Scenario::load("/nonexistent/scenario.toml").unwrap_err();
    assert!(matches!(err, ScenarioError::Io { .. }));
}

#[test]
fn run_ticks_from_duration() {
    let mut sc = Scenario::reference();
    sc.run.max_ticks = None;
    sc.run.duration_s = Some(2.5);
    assert_eq!(sc.run_ticks(), 2500);
}

/// The reference with a bore deep enough that the agents' depth limit, not the bore, binds:
/// a 0.3 m bore, a 0.35 m peg, and the 3-RCC's base raised so the peg still starts above it.
fn deep_bore() -> String {
    let text = REFERENCE
        .replacen("base_height_m = 0.38", "base_height_m = 0.8", 1)
        .replacen("peg_length_m = 0.08", "peg_length_m = 0.35", 1)
        .replacen("hole_depth_m = 0.030", "hole_depth_m = 0.3", 1);
    Scenario::from_toml_str(&text).expect("the deep-bore cell is valid");
    text
}

fn with_control(base: &str, key: &str, value: &str) -> String {
    let line = base
        .lines()
        .find(|l| l.starts_with(&format!("{key} =")))
        .unwrap_or_else(|| panic!("no `{key}` line"));
    base.replacen(line, &format!("{key} = {value}"), 1)
}

/// `insertion_force_n = 150`, `switch_distance_m = 0.15`, `blend_width_m = 0.08` and
/// `insertion_depth_m = 0.2` passed validation; the agents then refused the `ScenarioParams`
/// frame and faulted `BadParameter` after the run had written its files.
#[test]
fn scenario_ranges_wider_than_the_agents_accept_are_rejected_naming_the_key() {
    use agent_core::supervision::param_limits as agent;
    let base = deep_bore();
    for (key, value, max) in [
        ("insertion_force_n", "150.0", agent::FORCE_MAX_N),
        ("switch_distance_m", "0.15", agent::SWITCH_MAX_M),
        ("blend_width_m", "0.08", agent::BLEND_MAX_M),
        ("insertion_depth_m", "0.2", agent::DEPTH_MAX_M),
    ] {
        let err = Scenario::from_toml_str(&with_control(&base, key, value)).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.starts_with(&format!("control.{key} = ")),
            "{key}: {msg}"
        );
        assert!(
            msg.contains(&format!("{max}]")),
            "{key}: the agents' limit in `{msg}`"
        );
        // The limit itself is what the agents take.
        let at_limit = with_control(&base, key, &format!("{max}"));
        Scenario::from_toml_str(&at_limit).unwrap_or_else(|e| panic!("{key} = {max}: {e}"));
    }
}

/// Whatever the scenario validation takes, the agents take too: every control value around
/// the agents' limits (and zero, an f32 underflow, negative, NaN, infinity), for each
/// activation kind.
#[test]
fn validation_takes_only_what_the_agents_take() {
    use agent_core::supervision::TaskParams;
    use pkm_cell::scenario_bridge::scenario_params;
    let base = deep_bore();
    let probes = [
        "0.0",
        "1e-50",
        "1e-6",
        "0.004",
        "0.05",
        "0.0500001",
        "0.1",
        "0.1000001",
        "100.0",
        "100.0001",
        "150.0",
        "-0.01",
        "nan",
        "inf",
    ];
    let mut accepted = 0;
    for kind in ["step", "smoothstep", "cosine"] {
        let base = base.replacen(
            "activation = \"step\"",
            &format!("activation = \"{kind}\""),
            1,
        );
        for key in [
            "switch_distance_m",
            "blend_width_m",
            "insertion_force_n",
            "insertion_depth_m",
        ] {
            for v in probes {
                let Ok(sc) = Scenario::from_toml_str(&with_control(&base, key, v)) else {
                    continue;
                };
                accepted += 1;
                let p = scenario_params(&sc).expect("a valid scenario's frame");
                // what an agent takes from the frame (and checks before it uses it)
                let task = TaskParams::default().with_scenario(&p);
                assert!(
                    task.is_valid(),
                    "{kind}: {key} = {v} passed validation: {task:?}"
                );
            }
        }
    }
    assert!(
        accepted > 40,
        "only {accepted} probes accepted: the test is vacuous"
    );
}

/// A smooth activation needs a blend: `blend_width_m = 0` with `smoothstep` is refused by the
/// agents (only the step activation has no blend).
#[test]
fn a_smooth_activation_without_a_blend_is_rejected() {
    let text = REFERENCE
        .replacen("activation = \"step\"", "activation = \"smoothstep\"", 1)
        .replacen("blend_width_m = 0.002", "blend_width_m = 0.0", 1);
    let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(err.starts_with("control.blend_width_m"), "{err}");
    let step = REFERENCE.replacen("blend_width_m = 0.002", "blend_width_m = 0.0", 1);
    Scenario::from_toml_str(&step).expect("the step activation has no blend");
}

/// `watchdog_ms = 300` passed validation and failed only when the run built the bus frame
/// (whose field is a u8).
#[test]
fn a_watchdog_beyond_the_bus_frame_is_rejected_by_validation() {
    let text = REFERENCE.replacen("watchdog_ms = 20", "watchdog_ms = 300", 1);
    let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(err.starts_with("control.watchdog_ms = 300"), "{err}");
    let text = REFERENCE.replacen("watchdog_ms = 20", "watchdog_ms = 255", 1);
    Scenario::from_toml_str(&text).expect("255 fits the frame");
}

/// `peg_length_m = 0.14` started the run with the peg 10 mm inside the bore, at 6.2 kN.
#[test]
fn an_initial_pose_inside_the_part_is_rejected() {
    let text = REFERENCE.replacen("peg_length_m = 0.08", "peg_length_m = 0.14", 1);
    let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(err.starts_with("initial.rcc_platform_m:"), "{err}");
}

#[test]
fn a_peg_chamfer_wider_than_the_peg_radius_is_rejected() {
    let text = REFERENCE.replacen(
        "peg_chamfer = { kind = \"none\", size_m = 0.0, angle_deg = 45.0 }",
        "peg_chamfer = { kind = \"linear\", size_m = 0.004, angle_deg = 75.0 }",
        1,
    );
    let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(err.starts_with("parts.peg_chamfer:"), "{err}");
}

#[test]
fn nan_in_a_field_the_chamfer_kind_does_not_use_is_rejected() {
    let text = REFERENCE.replacen(
        "peg_chamfer = { kind = \"none\", size_m = 0.0, angle_deg = 45.0 }",
        "peg_chamfer = { kind = \"none\", size_m = nan, angle_deg = 45.0 }",
        1,
    );
    let err = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(err.starts_with("parts.peg_chamfer.size_m = NaN"), "{err}");
}
