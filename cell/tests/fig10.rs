//! Fig. 10 and the 3-D scene for every bundled scenario: `cell run`'s outputs include the
//! animation (a GIF that decodes, a few seconds long, its first frame whole and the others its
//! changes), a still of each key moment the run reached, and an MCAP file whose `/tf` has one
//! message per tick; the animation's frames run forward through the whole run and dwell on its
//! final phases.

use hal_sim::FaultInjection;
use pkm_cell::lockstep::{RunOptions, RunResult};
use pkm_cell::outputs::{self, OutputOptions, fig10, scene3d};
use pkm_cell::timeline::CellPhase;
use pkm_cell::{Scenario, inprocess};
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run(sc: &Scenario) -> RunResult {
    inprocess::run(
        sc,
        &RunOptions::default(),
        FaultInjection::NONE,
        &mut |_| {},
    )
    .expect("run")
}

fn out_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("pkm-fig10-{name}-{}", std::process::id()))
}

/// (frames, width, height, total delay in 1/100 s) of a GIF; the first frame covers it all.
fn gif_info(path: &Path) -> (usize, u16, u16, u32) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts
        .read_info(std::fs::File::open(path).unwrap())
        .expect("a GIF");
    let (w, h) = (d.width(), d.height());
    let (mut n, mut delay) = (0, 0u32);
    while let Some(f) = d.read_next_frame().expect("a frame") {
        if n == 0 {
            assert_eq!((f.left, f.top, f.width, f.height), (0, 0, w, h));
        } else {
            assert!(f.transparent.is_some(), "frame {n} is not a change");
        }
        n += 1;
        delay += u32::from(f.delay);
    }
    (n, w, h, delay)
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn check_outputs(name: &str, want_stills: &[&str]) {
    let r = run(&scenario(name));
    let dir = out_dir(name);
    let files = outputs::write_all(&dir, &r, "can0", &OutputOptions::default()).expect("outputs");
    let (frames, w, h, delay) = gif_info(&dir.join(fig10::GIF_NAME));
    let moments = fig10::moments(&r);
    assert_eq!(frames, fig10::schedule(&r, &moments).len(), "{name}");
    assert_eq!((w, h), (960, 520));
    assert!((300..=1200).contains(&delay), "{name}: {delay} cs");
    let stems: Vec<&str> = moments.iter().map(|m| m.stem).collect();
    assert_eq!(stems, want_stills, "{name}");
    for stem in want_stills {
        let png = format!("fig10_{stem}.png");
        assert!(files.contains(&png), "{name}: {files:?}");
        assert_eq!(png_size(&dir.join(&png)), (1920, 1040));
    }
    let bytes = std::fs::read(dir.join("trajectory.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.unwrap();
    let tf = summary
        .channels
        .values()
        .find(|c| c.topic == scene3d::TF_TOPIC)
        .expect("/tf");
    assert_eq!(
        stats.channel_message_counts[&tf.id],
        r.recorder.ticks.len() as u64
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_reference_run_leaves_fig10_and_the_scene() {
    check_outputs("reference", &["first_contact", "inserted"]);
}

#[test]
fn the_paper_hardest_run_leaves_fig10_and_the_scene() {
    check_outputs("paper-hardest", &["first_contact", "inserted"]);
}

#[test]
fn the_hole_not_found_run_leaves_fig10_and_the_scene() {
    check_outputs("hole-not-found", &["first_contact", "end"]);
}

#[test]
fn without_the_scene_there_is_no_fig10() {
    let sc = scenario("reference");
    let opts = RunOptions {
        max_ticks: Some(200),
        ..RunOptions::default()
    };
    let r = inprocess::run(&sc, &opts, FaultInjection::NONE, &mut |_| {}).unwrap();
    let dir = out_dir("none");
    let files = outputs::write_all(&dir, &r, "can0", &OutputOptions { scene: false }).unwrap();
    assert!(files.iter().all(|f| !f.starts_with("fig10")), "{files:?}");
    assert!(!dir.join(fig10::GIF_NAME).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_animation_runs_forward_and_dwells_on_the_final_phases() {
    let r = run(&scenario("reference"));
    let moments = fig10::moments(&r);
    let frames = fig10::schedule(&r, &moments);
    let n = r.recorder.ticks.len();
    assert_eq!(frames.first().map(|f| f.0), Some(0));
    assert_eq!(frames.last().map(|f| f.0), Some(n - 1));
    assert!(frames.windows(2).all(|w| w[0].0 < w[1].0), "forward");
    // every key moment is a frame, held longer than its neighbours
    for m in &moments {
        let f = frames.iter().find(|f| f.0 == m.index).expect("moment");
        assert!(f.1 > frames[1].1, "{} held", m.stem);
    }
    // every phase entered after the gross motion has a frame
    for (tick, phase) in r.timeline.first_entries() {
        if phase > CellPhase::Approach {
            let i = r
                .recorder
                .ticks
                .iter()
                .position(|t| t.tick >= tick)
                .unwrap();
            assert!(frames.iter().any(|f| f.0 == i), "{phase:?}");
        }
    }
    // most of the animation's time goes to the last part, from just before the first contact
    let contact = moments[0].index - 300;
    let shown = |a: usize, b: usize| -> u32 {
        frames
            .iter()
            .filter(|f| (a..b).contains(&f.0))
            .map(|f| u32::from(f.1))
            .sum()
    };
    assert!(contact > n / 3, "the contact comes late in the run");
    assert!(shown(contact, n) > 3 * shown(0, contact));
}
