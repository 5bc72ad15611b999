//! The contact phase judged by the plant's truth: how gently and how quickly the peg goes in, and
//! how it stops when it cannot. The bounds are issue 12's targets; the forces are the plant's
//! physical peak over its sub-steps (an impact lasts ≈ 3 ms, a per-tick sample misses most of it).

use agent_core::io::{Agent, TickInput, TickOutput};
use hal_sim::FaultInjection;
use hil_tests::run_in_process;
use host_plant::ContactState;
use pkm_cell::lockstep::{RunOptions, RunResult};
use pkm_cell::timeline::CellPhase;
use pkm_cell::{Scenario, Verdict};

fn bundled(name: &str) -> Scenario {
    let path = format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A bundled scenario with one sweep trial's draws: lateral offset of the translator's base
/// (x, y) \[m\], tilt of the wrist's base (x, y) \[°\], diametral clearance \[m\], μ.
fn trial(
    base: &str,
    offset_m: [f64; 2],
    tilt_deg: [f64; 2],
    clearance_m: f64,
    mu: f64,
) -> Scenario {
    let mut sc = bundled(base);
    sc.placement.rcc_base_offset_m = [offset_m[0], offset_m[1], 0.0];
    sc.placement.cpu_base_tilt_deg = [tilt_deg[0], tilt_deg[1], 0.0];
    sc.parts.peg_diameter_m = sc.parts.hole_diameter_m - clearance_m;
    sc.friction.mu = mu;
    sc
}

fn run(sc: &Scenario) -> RunResult {
    run_in_process(sc, &RunOptions::default(), FaultInjection::NONE)
}

/// The first tick the plant saw a contact.
fn first_contact_tick(r: &RunResult) -> Option<u32> {
    [
        CellPhase::ChamferCrossing,
        CellPhase::OnePoint,
        CellPhase::TwoPoint,
        CellPhase::LineContact,
    ]
    .iter()
    .filter_map(|p| r.timeline.first_tick(*p))
    .min()
}

/// Seconds from the first contact the plant saw to the first tick of `phase`.
fn contact_to_s(r: &RunResult, phase: CellPhase) -> Option<f64> {
    let contact = first_contact_tick(r)?;
    let then = r.timeline.first_tick(phase)?;
    Some(f64::from(then - contact) * f64::from(r.period_us) * 1e-6)
}

/// Seconds from the first contact the plant saw to the agents' "inserted".
fn contact_to_inserted_s(r: &RunResult) -> Option<f64> {
    contact_to_s(r, CellPhase::Inserted)
}

fn summary(r: &RunResult) -> String {
    format!(
        "{}, start→inserted {:?} s, contact→inserted {:?} s, peak {:.1} N, depth {:?} m",
        r.verdict,
        r.insertion_time_s(),
        contact_to_inserted_s(r),
        r.peak_force_n,
        r.final_sample().map(|s| s.depth_m)
    )
}

/// Inserted, to the programmed depth and not past it (a jam that lets go must not throw the peg).
fn assert_inserted_to_depth(sc: &Scenario, r: &RunResult) {
    assert!(
        matches!(r.verdict, Verdict::Inserted { .. }),
        "{}",
        summary(r)
    );
    let depth = r.final_sample().map(|s| s.depth_m).unwrap_or(0.0);
    let want = sc.control.insertion_depth_m;
    assert!(
        (depth - want).abs() < 0.6e-3,
        "true depth {depth} m, programmed {want} m"
    );
}

#[test]
fn the_reference_inserts_within_four_seconds_at_under_sixty_newtons() {
    let sc = bundled("reference");
    let r = run(&sc);
    eprintln!("reference: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.insertion_time_s().unwrap() <= 4.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 1.5, "{}", summary(&r));
    assert!(r.peak_force_n <= 60.0, "{}", summary(&r));
}

#[test]
fn a_peg_beyond_the_search_ends_hole_not_found_at_the_impact_force_and_is_lifted_off() {
    let sc = bundled("hole-not-found");
    let r = run(&sc);
    eprintln!("hole-not-found: {}", summary(&r));
    assert!(
        matches!(r.verdict, Verdict::HoleNotFound { .. }),
        "{}",
        summary(&r)
    );
    assert!(r.peak_force_n <= 100.0, "{}", summary(&r));
    // The safe stop retracts and holds: the translator does not come to rest on the part.
    let end = r.final_sample().unwrap();
    assert!(
        end.contact_force_n() < 1.0,
        "resting on the part with {} N",
        end.contact_force_n()
    );
}

#[test]
fn hole_not_found_gives_up_within_bounded_time_with_the_hole_level() {
    // Issue 13: the search took ≈ 16 s after the first contact to give up and the safe stop held
    // the wrist at its 1.5° search tilt. The peg now lifts off and the wrist rights the hole
    // before the stop, and the moves between the slides overlap the wrist's tilt.
    let sc = bundled("hole-not-found");
    let r = run(&sc);
    let gave_up = contact_to_s(&r, CellPhase::SafeStop);
    eprintln!(
        "hole-not-found: {}, gave up {gave_up:?} s after contact",
        summary(&r)
    );
    assert!(
        matches!(r.verdict, Verdict::HoleNotFound { .. }),
        "{}",
        summary(&r)
    );
    assert!(
        gave_up.unwrap() <= 14.5,
        "gave up {gave_up:?} s after contact"
    );
    // Level: no more than the 0.05° calibration tilt and the wrist's settling (the search tilts
    // 1.5°).
    let end = r.final_sample().unwrap();
    assert!(
        end.tilt_rad.to_degrees() <= 0.15,
        "the hole is left at {:.3}°",
        end.tilt_rad.to_degrees()
    );
}

#[test]
fn one_millimetre_diagonal_offsets_without_chamfer_are_found() {
    // Issue 13 asks for lateral errors up to 1 mm. Diagonal to the leads (±x, ±y) the slide held
    // the peg on its line, so the far wall met off the lead could not centre it, and 1 mm at 45°
    // ended "hole not found"; the slide is now soft square to its lead.
    for (x, y) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        let mut sc = bundled("no-chamfer-offset");
        let e = 1.0e-3 * std::f64::consts::FRAC_1_SQRT_2;
        sc.placement.rcc_base_offset_m = [x * e, y * e, 0.0];
        let r = run(&sc);
        eprintln!("1 mm at ({x}, {y}): {}", summary(&r));
        assert_inserted_to_depth(&sc, &r);
        assert!(r.peak_force_n <= 150.0, "{}", summary(&r));
    }
}

#[test]
fn a_corner_slipping_off_the_rim_is_not_thrown_at_the_far_wall() {
    // Issue 13: a leading corner caught on the rim held back a stiff slide whose set-point ran
    // on; when it slipped, the wound-up spring and the push on the rim's edge threw the peg at
    // the far wall (trial 193 of the chamfer-less mission sweep, seed 1: 435 N). The slide now pushes with at most 10 N
    // and brakes beyond its speed.
    let sc = trial(
        "no-chamfer-offset",
        [4.026e-6, -2.1692e-4],
        [-0.03277, 0.0612],
        7.06e-6,
        0.2693,
    );
    let r = run(&sc);
    eprintln!("rim slip: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 250.0, "{}", summary(&r));
}

#[test]
fn a_chamfer_less_peg_on_the_rim_edge_is_searched_once_the_cones_are_exhausted() {
    // Issue 13: without a chamfer a tilted peg whose corner slid onto the rim's edge looked
    // ridge-stuck; the cones cannot free it and it ended "hole not found" (trial 88 of the
    // chamfer-less mission sweep, seed 1; 9 of its 200 trials). The search now follows the cones.
    let sc = trial(
        "no-chamfer-offset",
        [7.833e-5, -1.9852e-4],
        [0.28832, -0.00186],
        1.4119e-5,
        0.1785,
    );
    let r = run(&sc);
    eprintln!("rim edge: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 150.0, "{}", summary(&r));
}

#[test]
fn a_lateral_error_near_the_chamfer_width_is_captured_gently() {
    // Failure mechanism 1 of issue 12: a stiff x-y loop held the peg on the chamfer beyond
    // ≈ 0.4 mm; the soft lateral axes let the chamfer move it.
    let mut sc = bundled("reference");
    sc.placement.rcc_base_offset_m = [3.2e-4, -3.2e-4, 0.0];
    sc.placement.cpu_base_tilt_deg = [0.0, 0.0, 0.0];
    let r = run(&sc);
    eprintln!("0.45 mm lateral: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 110.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 2.5, "{}", summary(&r));
}

#[test]
fn a_tilt_beyond_the_wedging_angle_is_aligned_by_the_wrist_in_the_bore() {
    // Failure mechanism 3: with a relative tilt above c/μ (0.23° here) the peg wedged in
    // two-point contact; the translator's tilt estimate turns the wrist and the peg goes in.
    let mut sc = bundled("reference");
    sc.placement.rcc_base_offset_m = [0.0, 0.0, 0.0];
    sc.placement.cpu_base_tilt_deg = [0.0, 0.4, 0.0];
    sc.friction.mu = 0.3;
    let r = run(&sc);
    eprintln!("0.4° tilt, μ 0.3: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 60.0, "{}", summary(&r));
    let end = r.final_sample().unwrap();
    assert!(
        end.tilt_rad < 0.4f64.to_radians() / 2.0,
        "the wrist left {} rad of the 0.4° tilt",
        end.tilt_rad
    );
}

#[test]
fn ridge_stuck_peg_is_freed_by_the_cone() {
    // Mission trial 2 (seed 1): a lateral error with a 0.39° tilt. The chamfer centres the tilted
    // peg r·θ off the axis, where its edge straddles the chamfer's lower ridge and friction holds
    // it: "hole not found" at 0.5 mm. The wrist sweeping the hole's axis around a cone takes the
    // relative tilt through ≈ 0 and the peg drops in.
    let sc = trial(
        "reference",
        [-4.0e-5, -1.11e-4],
        [0.388, -0.032],
        8.4e-6,
        0.257,
    );
    let r = run(&sc);
    eprintln!("ridge-stuck: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 100.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 6.0, "{}", summary(&r));
}

#[test]
fn wedged_peg_near_the_axis_is_relieved_and_inserted() {
    // Mission trial 36 (seed 1): 23 µm lateral, 0.45° tilt, μ 0.3, 13.7 µm clearance. The peg
    // entered with a slide too short to be noticed, so the mouth's centre was not probed and the
    // tilt estimate read zero while the peg wedged at 4.7 mm; it entered the bore at 25 mm/s,
    // faster than the wrist could turn. Now: the slide counted from the guard band, the speed
    // near the mouth bounded by the depth, the push taken off while wedged.
    let sc = trial(
        "reference",
        [-1.2e-6, -2.3e-5],
        [-0.299, -0.331],
        13.7e-6,
        0.298,
    );
    let r = run(&sc);
    eprintln!("wedged near the axis: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    // The wedge itself (before the push comes off) is ≈ 116 N.
    assert!(r.peak_force_n <= 150.0, "{}", summary(&r));
}

#[test]
fn a_tilt_at_a_small_clearance_is_estimated_before_the_peg_wedges_at_the_mouth() {
    // Mission trial 282 (seed 1): 7.4 µm clearance, 0.48° tilt, μ 0.25. Two-point contact starts
    // at (D − d)/θ ≈ 0.9 mm, but the tilt estimate only began at a 1.5 mm lever: the peg wedged
    // at 1.4 mm with the wrist never asked to turn. Now the estimate starts at 0.5 mm (its noise,
    // a 0.3 µm count over that lever, is 0.6 mrad, a tenth of the tilt it must see).
    let sc = trial(
        "reference",
        [-1.51e-4, 6.2e-6],
        [0.475, 0.023],
        7.4e-6,
        0.247,
    );
    let r = run(&sc);
    eprintln!("small clearance, 0.48°: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 100.0, "{}", summary(&r));
}

#[test]
fn the_tilt_is_not_estimated_while_the_tip_returns_from_the_far_wall() {
    // Mission trial 559 (seed 1): 14.7 µm clearance, 0.14° tilt, 0.41 mm off, μ 0.29, freed
    // from the chamfer's ridge by the cone. Right after the probe the tip is still at the far
    // wall, half the mouth from its centre: over a 0.65 mm lever the estimate read 0.42° (the
    // wrong way), the wrist turned the hole from 0.24° to 0.35° and the peg jammed at 4.1 mm
    // (3.7 mm with these rounded draws).
    // Now the set-point returns to the centre at the probe's speed, unestimated.
    let sc = trial(
        "reference",
        [-2.416e-4, 3.296e-4],
        [-0.0951, 0.1021],
        14.713e-6,
        0.2927,
    );
    let r = run(&sc);
    eprintln!("trial 559: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
}

#[test]
fn a_stiff_wrist_does_not_jam_the_peg_deep_in_the_bore() {
    // Mission trial 221 (seed 1): 10.7 µm clearance, 0.44° tilt, μ 0.17. The wrist turned the
    // hole to within 0.06° by 12 mm, where two-point contact held the hole off the wrist's
    // set-point; the stiff wrist answered with ≈ 2 N·m (its integral at its limit), an applied
    // moment outside Whitney's sliding parallelogram: jammed at 12–13 mm for 1.2 s. Now in the
    // bore the wrist's goal leads its measured orientation by ≤ 1 mrad (≈ 0.5 N·m) with the
    // integral frozen, and the peg slides.
    let sc = trial(
        "reference",
        [-7.0e-6, -7.1e-6],
        [-0.072, 0.438],
        10.7e-6,
        0.167,
    );
    let r = run(&sc);
    eprintln!("deep two-point, stiff wrist: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 100.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 4.0, "{}", summary(&r));
}

#[test]
fn no_chamfer_offset_is_found_by_the_tilt_and_slide_search() {
    // Issue 13: no chamfer and a 0.5 mm lateral error (40× the radial clearance) ended "hole not
    // found" on the face. The wrist tilts the hole, the translator slides its leading corner into
    // the mouth until it catches the far wall, probes back for the near one, and goes in.
    let sc = bundled("no-chamfer-offset");
    let r = run(&sc);
    eprintln!("no-chamfer-offset: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 150.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 8.0, "{}", summary(&r));
}

/// The largest physical force before the translator starts the search (the first touch).
fn peak_before_search_n(r: &RunResult) -> f64 {
    r.recorder
        .ticks
        .iter()
        .take_while(|t| t.rcc.phase != protocol::Phase::Search)
        .map(|t| t.plant.peak_force_n.max(t.plant.contact_force_n()))
        .fold(0.0, f64::max)
}

#[test]
fn a_flat_face_is_touched_at_the_flat_speed_under_fifty_newtons() {
    // Issue 13: without a chamfer the face was met at the guarded 0.65 mm/s, ≈ 90 N (the
    // chamfer-less median peak of the mission sweep). It is now met at 0.3 mm/s: within 0.1 mm
    // of its believed height, where the calibration tilt puts it; before the search, the touch
    // alone.
    for name in ["hole-not-found", "no-chamfer-offset"] {
        let r = run(&bundled(name));
        let peak = peak_before_search_n(&r);
        eprintln!("{name}: first touch {peak:.1} N, {}", summary(&r));
        let searched = r
            .recorder
            .ticks
            .iter()
            .any(|t| t.rcc.phase == protocol::Phase::Search);
        assert!(searched, "{name}: no search, {}", summary(&r));
        assert!(peak <= 50.0, "{name}: first touch {peak:.1} N");
    }
}

#[test]
fn paper_hardest_slows_into_the_flat_zone_without_a_false_contact_within_four_seconds() {
    // Issue 13: where the set-point slowed from the band's 0.9 mm/s into the face's zone at
    // 0.3 mm/s, the tip stopped in the drives' friction (the feed-forward's tanh at a 0.5 mm/s
    // scale carried 54 % of it) and lagged past the slow-tip criterion: the agents "touched" in
    // the air and ended "disagree: jammed at 0.000 mm". The scale is now 0.2 mm/s (90 %), and
    // the criterion counts only once the tip has followed the set-point down again. And issue
    // 12's bound: a peg inside the clearance crosses the whole band within 4 s from the start.
    let sc = bundled("paper-hardest");
    let r = run(&sc);
    eprintln!("paper-hardest: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 50.0, "{}", summary(&r));
    assert!(r.insertion_time_s().unwrap() <= 4.0, "{}", summary(&r));
}

#[test]
fn a_tilted_peg_meets_the_chamfers_lower_ridge_at_the_ridge_speed() {
    // Issue 13: on the chamfer the push was governed at 0.5 mm/s down to the chamfer's bottom,
    // where the tilted peg's edge meets the bore's edge: 69.9 N (trial 449 of the mission sweep,
    // seed 1; the chamfered trials' peaks above 45 N were all there). Within 60 µm of that ridge
    // the governor is now 0.3 mm/s.
    let sc = trial(
        "reference",
        [1.8355e-4, 6.314e-5],
        [0.18307, 0.15181],
        1.2771e-5,
        0.23478,
    );
    let r = run(&sc);
    eprintln!("ridge: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 50.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 2.0, "{}", summary(&r));
}

#[test]
fn the_search_touches_and_slides_on_the_face_at_governed_speeds() {
    // Issue 13: the search's descent met the tilted face at 0.65 mm/s (≈ 70-90 N), and sliding,
    // the edge riding over the rim let the peg down at 0.5 mm/s into the next contact (≈ 60-70 N).
    // Now the descent is at 0.3 mm/s near the stuck point's height and the slide's descent is
    // governed at 0.25 mm/s; what is left is the far wall met at the slide's 1.5 mm/s.
    let sc = bundled("no-chamfer-offset");
    let r = run(&sc);
    eprintln!("no-chamfer-offset: {}", summary(&r));
    assert_inserted_to_depth(&sc, &r);
    assert!(r.peak_force_n <= 60.0, "{}", summary(&r));
    assert!(contact_to_inserted_s(&r).unwrap() <= 5.0, "{}", summary(&r));
}

#[test]
fn the_reference_inserts_at_a_200_us_period_as_at_1_ms() {
    // Issue 11: limits counted in ticks made a shorter control period time out or jam; every
    // limit is now a time, so the same scenario takes the same time at 5× the tick rate.
    let sc = bundled("reference");
    let slow = run(&sc);
    let mut fast_sc = sc.clone();
    fast_sc.run.period_us = 200;
    let opts = RunOptions {
        max_ticks: Some(40_000),
        ..RunOptions::default()
    };
    let fast = run_in_process(&fast_sc, &opts, FaultInjection::NONE);
    eprintln!("200 µs: {}", summary(&fast));
    assert_inserted_to_depth(&fast_sc, &fast);
    let (a, b) = (
        slow.insertion_time_s().unwrap(),
        fast.insertion_time_s().unwrap(),
    );
    assert!((a - b).abs() < 0.1, "{a} s at 1 ms, {b} s at 200 µs");
}

/// Mechanism 5 of issue 12: the part higher than the agents believe (a vertical calibration error
/// of the wrist's base), met at gross-motion or approach speed. The impact itself is v·√(k·m) at
/// that speed — no controller shapes a 3 ms peak — but the translator must stop there: before,
/// the chamfer threw the peg on into the bore at speed (jammed 8.6 mm deep, or 19 mm deep with
/// 11 kN, the agents believing it 9–20 mm above the mouth).
#[test]
fn hole_higher_than_calibrated_stops_the_translator_at_the_impact() {
    use protocol::{FaultReason, Node};
    for dz in [0.009, 0.02] {
        let mut sc = bundled("reference");
        sc.placement.cpu_base_offset_m = [0.0, 0.0, dz];
        let r = run(&sc);
        eprintln!("hole {dz} m higher: {}", summary(&r));
        assert!(
            matches!(
                r.verdict,
                Verdict::Fault {
                    node: Node::Rcc,
                    reason: FaultReason::Collision
                }
            ),
            "{}",
            summary(&r)
        );
        // Stopped at the mouth: the chamfer (0.5 mm) and the stopping distance, not the bore.
        assert!(r.truth.depth_m < 1.0e-3, "{}", summary(&r));
        let end = r.final_sample().unwrap();
        assert!(
            end.depth_m < 1.0e-3 && end.contact_force_n() < 20.0,
            "{end:?}"
        );
    }
}

/// The set-point's acceleration was fed forward with the rotor's reflected mass alone (33 kg per
/// leg; the ball screw adds 24 kg): decelerating into the guard band the tip overshot its
/// set-point by 0.1 mm and stuck there for 0.15 s (the reference's tip at 0.487 mm from 1.30 to
/// 1.45 s) until the set-point caught up. From the band's top to the first contact the tip now
/// descends at least 0.25 mm/s over every 100 ms (the slowest is the first, ≈ 0.4 mm/s, while
/// the tip takes up the friction's lag of 0.03 mm at the guarded 0.65 mm/s).
#[test]
fn the_tip_does_not_stick_at_the_top_of_the_guard_band() {
    let r = run(&bundled("reference"));
    let contact = first_contact_tick(&r).unwrap();
    let heights: Vec<(u32, f64)> = r
        .recorder
        .ticks
        .iter()
        .filter(|k| k.tick < contact && k.plant.tip_task[2] <= 0.5e-3)
        .map(|k| (k.tick, k.plant.tip_task[2]))
        .collect();
    assert!(heights.len() > 500, "{} ticks in the band", heights.len());
    for w in heights.windows(101) {
        let ((t0, z0), (t1, z1)) = (w[0], w[100]);
        let speed = (z0 - z1) / (f64::from(t1 - t0) * f64::from(r.period_us) * 1e-6);
        assert!(
            speed >= 0.25e-3,
            "ticks {t0}–{t1}: the tip descends at {:.3} mm/s at {:.3} mm",
            speed * 1e3,
            z1 * 1e3
        );
    }
}

/// The longest two-point stall in `ticks` (time \[s\], the plant's contact state, the true depth
/// \[m\]) \[s\]. A stall is a stretch of two-point contact — broken by no more than 5 ms of another
/// state (the state flickers as the contacts chatter) — over which the true depth grows by less
/// than 0.1 mm: slower than 0.33 mm/s over 0.3 s, against the 20 mm/s the bore allows.
fn longest_two_point_stall_s(ticks: impl IntoIterator<Item = (f64, ContactState, f64)>) -> f64 {
    const PROGRESS_M: f64 = 1.0e-4;
    const FLICKER_S: f64 = 0.005;
    let mut longest = 0.0f64;
    // (when the stall began, its depth then, the last two-point tick)
    let mut stall: Option<(f64, f64, f64)> = None;
    for (t, contact, depth) in ticks {
        if contact != ContactState::TwoPoint {
            continue;
        }
        stall = match stall {
            Some((t0, d0, last)) if t - last <= FLICKER_S && depth < d0 + PROGRESS_M => {
                longest = longest.max(t - t0);
                Some((t0, d0, t))
            }
            _ => Some((t, depth, t)),
        };
    }
    longest
}

/// The plant's truth of run `r` for [`longest_two_point_stall_s`].
fn two_point_truth(r: &RunResult) -> impl Iterator<Item = (f64, ContactState, f64)> + '_ {
    r.recorder.ticks.iter().map(|k| {
        let p = &k.plant;
        (p.time_us as f64 * 1e-6, p.contact, p.depth_m)
    })
}

#[test]
fn the_stall_measure_counts_two_point_contact_without_depth_progress() {
    use ContactState::{OnePoint, TwoPoint};
    let at = |ms: u32, c, mm: f64| (f64::from(ms) * 1e-3, c, mm * 1e-3);
    // 0.4 s wedged at 7 mm with one-tick flickers to one-point contact: one stall.
    let wedged = (0..=400).map(|ms| at(ms, if ms % 50 == 25 { OnePoint } else { TwoPoint }, 7.0));
    assert!((longest_two_point_stall_s(wedged) - 0.4).abs() < 2e-3);
    // Sliding in two-point contact at 1 mm/s: progress, never longer than 0.1 s without 0.1 mm.
    let sliding = (0..=1000).map(|ms| at(ms, TwoPoint, 5.0 + f64::from(ms) * 1e-3));
    assert!(longest_two_point_stall_s(sliding) <= 0.101);
    // Two 0.2 s stalls 20 ms apart in one-point contact: two stalls, not one of 0.42 s.
    let apart = (0..=420).map(|ms| {
        at(
            ms,
            if (200..220).contains(&ms) {
                OnePoint
            } else {
                TwoPoint
            },
            3.0,
        )
    });
    assert!((longest_two_point_stall_s(apart) - 0.2).abs() < 2e-3);
}

/// Issue 12's target: no two-point stall longer than 0.3 s in the bundled reference and
/// paper-hardest runs, by the plant's contact state and true depth.
#[test]
fn the_bundled_insertions_never_stall_in_two_point_contact() {
    for name in ["reference", "paper-hardest"] {
        let r = run(&bundled(name));
        let stall = longest_two_point_stall_s(two_point_truth(&r));
        let two_point = r
            .recorder
            .ticks
            .iter()
            .filter(|k| k.plant.contact == ContactState::TwoPoint)
            .count();
        eprintln!(
            "{name}: {}, two-point {two_point} ticks, longest stall {stall:.3} s",
            summary(&r)
        );
        assert!(
            matches!(r.verdict, Verdict::Inserted { .. }),
            "{}",
            summary(&r)
        );
        assert!(stall <= 0.3, "{name}: a two-point stall of {stall:.3} s");
    }
}

/// The translator with its tilt estimate recorded after every tick: board time \[µs\], the
/// estimate (W) \[rad\], and whether it was inserting in the bore (where it estimates).
struct TiltProbe {
    inner: firmware_rcc::RccAgent,
    estimates: Vec<(u64, [f32; 3], bool)>,
}

impl Agent for TiltProbe {
    fn tick(&mut self, input: &TickInput<'_>, out: &mut TickOutput) {
        self.inner.tick(input, out);
        let t = self.inner.machine().tilt_estimate();
        let in_bore = self.inner.machine().stage() == firmware_rcc::plan::RccStage::Bore;
        self.estimates
            .push((input.now_us, [t.x, t.y, t.z], in_bore));
    }
    fn state(&self) -> protocol::AgentState {
        self.inner.state()
    }
    fn phase(&self) -> protocol::Phase {
        self.inner.phase()
    }
    fn fault(&self) -> protocol::FaultReason {
        self.inner.fault()
    }
}

/// Runs `sc` with the translator's tilt estimate recorded.
fn run_probing_tilt(sc: &Scenario) -> (RunResult, Vec<(u64, [f32; 3], bool)>) {
    let opts = RunOptions {
        max_ticks: Some(hil_tests::TEST_MAX_TICKS),
        ..RunOptions::default()
    };
    let make = |rcc, cpu| {
        let probe = TiltProbe {
            inner: firmware_rcc::RccAgent::new(rcc),
            estimates: Vec::new(),
        };
        (probe, firmware_cpu::CpuAgent::new(cpu))
    };
    let (r, agents) =
        pkm_cell::inprocess::run_with(sc, &opts, FaultInjection::NONE, make, &mut |_| {})
            .expect("in-process run");
    let estimates = std::mem::take(&mut agents.rcc.agent().estimates.clone());
    (r, estimates)
}

/// Issue 12: the translator's tilt estimate against the plant's true relative tilt, over a run of
/// the reference with the wrist's base tilted by `tilt` (x, y) \[°\]. The truth (the rotation
/// that turns the hole onto the peg, W ≈ world axes) is the base's tilt error plus the wrist's
/// true orientation, small-angle; it must agree with the plant's tilt angle. Where the geometry
/// forces two-point contact (θ·ℓ ≥ 2·c_R at depth ℓ ≥ 2 mm: a straight peg cannot fit) while
/// the translator inserts in the bore, the wall must be pushing the tip, so the estimate must
/// see the tilt: within 30° of its direction, at least a quarter of its size and never more
/// than it (the wrist is never asked to turn past alignment). Returns how many ticks were so
/// judged.
fn assert_tilt_estimate_sees_forced_contact(tilt: [f64; 2]) -> usize {
    let mut sc = bundled("reference");
    sc.placement.cpu_base_tilt_deg = [tilt[0], tilt[1], 0.0];
    let c_r = (sc.parts.hole_diameter_m - sc.parts.peg_diameter_m) / 2.0;
    let (r, estimates) = run_probing_tilt(&sc);
    // Not asserted inserted: the estimate is judged wherever the peg goes.
    eprintln!("tilt {tilt:?}°: {}", summary(&r));
    let mut estimates = estimates.iter().peekable();
    let (mut est, mut in_bore, mut judged) = ([0.0f32; 3], false, 0);
    for (k, scene) in r.recorder.ticks.iter().zip(&r.recorder.scene.ticks) {
        let p = &k.plant;
        // The estimate of the tick that led to this plant state.
        while let Some((_, e, b)) = estimates.next_if(|(t, ..)| *t < p.time_us) {
            (est, in_bore) = (*e, *b);
        }
        let want = [
            -(tilt[0].to_radians() + 2.0 * scene.q[0]),
            -(tilt[1].to_radians() + 2.0 * scene.q[1]),
        ];
        let theta = want[0].hypot(want[1]);
        assert!(
            (theta - p.tilt_rad).abs() < 1e-4,
            "tick {}: the truth {theta} rad is not the plant's {} rad",
            k.tick,
            p.tilt_rad
        );
        let lever = p.depth_m;
        if !in_bore || lever < 2.0e-3 || theta * lever < 2.0 * c_r {
            continue;
        }
        judged += 1;
        let e = [f64::from(est[0]), f64::from(est[1])];
        let size = e[0].hypot(e[1]);
        let cos = (e[0] * want[0] + e[1] * want[1]) / (size * theta).max(1e-12);
        let at = format!(
            "tilt {tilt:?}°, depth {:.2} mm: estimate ({:.3}, {:.3})°, truth ({:.3}, {:.3})°",
            lever * 1e3,
            e[0].to_degrees(),
            e[1].to_degrees(),
            want[0].to_degrees(),
            want[1].to_degrees()
        );
        assert!(cos >= 30f64.to_radians().cos(), "direction: {at}");
        assert!(size >= 0.25 * theta && size <= theta, "size: {at}");
    }
    judged
}

/// The tilt estimate over tilts of 0.3–0.45° in six directions.
#[test]
fn the_tilt_estimate_points_along_the_true_tilt_wherever_the_peg_must_touch_the_wall() {
    let judged: usize = [
        [0.0, 0.3],
        [-0.25, 0.25],
        [0.0, 0.45],
        [0.45, 0.0],
        [0.3, 0.3],
        [0.0, -0.4],
    ]
    .into_iter()
    .map(assert_tilt_estimate_sees_forced_contact)
    .sum();
    assert!(judged >= 50, "only {judged} ticks forced two-point contact");
}

/// The mouth's centre the probe across the mouth found was off by up to 8 µm (⅔ of the
/// clearance) across the probe's line: the peg enters at the mouth's edge wherever the tilted
/// chamfer drops it, and the stiff probe kept that entry's coordinate across. Off toward the
/// tilt, it hid the offset the wall forces: at (−0.172, −0.416)° the estimate read (−0.009,
/// 0.006)° against (−0.065, 0.033)° at 18.9 mm in two-point contact. Now across the probe the
/// set-point follows the tip and the round far wall slides it level with the centre (the error
/// over 32 tilts of 0.35–0.45°: median 5.4 → 2.1 µm, largest 8.4 → 6.7 µm, that one along the
/// probe). At (±0.3, −0.3)° (main 05244aa: the
/// estimate read ≈ 0.01° against 0.14°, wedged at 14.7 / 11.7 mm) main 1b01b3a already slid
/// through without forced contact.
#[test]
fn the_tilt_estimate_sees_the_residual_tilt_after_the_first_turn() {
    assert_tilt_estimate_sees_forced_contact([-0.3, -0.3]);
    assert_tilt_estimate_sees_forced_contact([0.3, -0.3]);
    assert_tilt_estimate_sees_forced_contact([-0.172, -0.416]);
}
