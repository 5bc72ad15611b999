//! The cell's verdict is the plant's truth: runs where the agents' belief is wrong (a vertical
//! calibration error of the wrist's base they cannot see) must not be judged by their word.

use hal_sim::FaultInjection;
use hil_tests::{reference, run_in_process};
use pkm_cell::lockstep::{RunOptions, RunResult};
use pkm_cell::verdict::{Claim, Place};
use pkm_cell::{Scenario, Verdict};

/// The reference with the 3-CPU's base `z_m` off in z (inside the validated range).
fn hole_offset_z(z_m: f64) -> Scenario {
    let mut sc = reference();
    sc.placement.cpu_base_offset_m[2] = z_m;
    sc.validate().expect("a valid scenario");
    sc
}

fn run(sc: &Scenario) -> RunResult {
    run_in_process(sc, &RunOptions::default(), FaultInjection::NONE)
}

/// Issue 11: with the hole 50 mm / 10 mm lower than the agents think, the run ended "inserted",
/// exit 0, with the true depth 0 mm / 9.7 mm of 20.
#[test]
fn a_hole_lower_than_believed_is_not_reported_inserted() {
    for z in [-0.05, -0.01] {
        let r = run(&hole_offset_z(z));
        assert!(!r.verdict.is_inserted(), "z {z}: {}", r.verdict);
        assert_ne!(r.verdict.exit_code(), 0, "z {z}");
        // The agents believe they are in; the plant has the peg short by more than 5 mm.
        let Verdict::Disagree {
            claim,
            believed_depth_m,
            depth_m,
            ..
        } = r.verdict
        else {
            panic!("z {z}: {}", r.verdict);
        };
        // The agents end believing the peg deep in: inserted, or jammed just short of the depth.
        assert!(
            matches!(claim, Claim::Inserted | Claim::Jammed),
            "z {z}: {claim:?}"
        );
        // ... by more than the calibration error leaves room for (it is ≥ 10 mm).
        assert!(
            believed_depth_m.unwrap() - depth_m > 0.005,
            "z {z}: believed {believed_depth_m:?}, true {depth_m}"
        );
        assert!(depth_m < 0.015, "z {z}: true depth {depth_m}");
        assert_eq!(depth_m, r.truth.depth_m);
        let s = r.verdict.to_string();
        assert!(s.contains("disagree"), "{s}");
    }
}

/// Issue 11: with the hole 5 mm higher than the agents think, the run ended "hole not found"
/// with the peg 5.6 mm inside the bore. (With the reference's lateral and tilt errors the
/// chamfer's impact now stops the translator — `Collision`, tests/tests/contact.rs — so the peg
/// is aligned here: it goes in without a contact, 5 mm deeper than the agents think.)
#[test]
fn a_hole_higher_than_believed_with_the_peg_in_the_bore_is_not_hole_not_found() {
    let mut sc = hole_offset_z(0.005);
    sc.placement.rcc_base_offset_m = [0.0; 3];
    sc.placement.cpu_base_tilt_deg = [0.0; 3];
    let r = run(&sc);
    assert!(
        !matches!(r.verdict, Verdict::HoleNotFound { .. }),
        "{}",
        r.verdict
    );
    assert!(!r.verdict.is_inserted(), "{}", r.verdict);
    assert_ne!(r.verdict.exit_code(), 2);
    assert!(r.truth.depth_m > 0.004, "true depth {}", r.truth.depth_m);
    assert!(
        matches!(
            r.verdict,
            Verdict::Disagree {
                place: Place::InBore,
                ..
            } | Verdict::Jammed { .. }
        ),
        "{}",
        r.verdict
    );
}

/// The nominal run: the agents and the plant agree on the programmed depth.
#[test]
fn the_reference_is_inserted_by_the_plants_truth() {
    let sc = reference();
    let r = run(&sc);
    let Verdict::Inserted { depth_m } = r.verdict else {
        panic!("{}", r.verdict);
    };
    assert!((depth_m - sc.control.insertion_depth_m).abs() <= 0.5e-3);
    let believed = r.belief.depth_m.expect("the translator sent its depth");
    assert!((believed - depth_m).abs() <= 0.5e-3);
}
