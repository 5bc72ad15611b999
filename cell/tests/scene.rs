//! trajectory.mcap's 3-D scene, read back: the scene channels carry Foxglove's published schemas
//! (the vendored files, byte for byte), every message of the file validates against its
//! channel's schema (the `jsonschema` crate), and the poses, legs and contacts are the plant's —
//! checked against a replay of the recorded drive commands through a fresh plant, which must
//! retrace the run bit for bit (its digests match the recorded ones).

use hal_sim::FaultInjection;
use host_plant::Plant;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use pkm_cell::inprocess;
use pkm_cell::lockstep::{RunOptions, RunResult};
use pkm_cell::outputs::mcap_out;
use pkm_cell::outputs::scene3d::{self, FORCE_SCALE_M_PER_N, SCENE_PERIOD_TICKS};
use pkm_cell::{Scenario, scenario_bridge};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::sync::OnceLock;

/// Past the first contacts of the reference assembly (first contact at ≈ 2230 ticks, the bore by
/// ≈ 2600), before it is inserted (≈ 3710: the run ends there, and the test counts every tick).
const TICKS: u32 = 3700;

fn shared() -> &'static (RunResult, Vec<u8>) {
    static RUN: OnceLock<(RunResult, Vec<u8>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let opts = RunOptions {
            max_ticks: Some(TICKS),
            ..RunOptions::default()
        };
        let sc = Scenario::reference();
        let r = inprocess::run(&sc, &opts, FaultInjection::NONE, &mut |_| {}).expect("run");
        let bytes = mcap_out::write(Cursor::new(Vec::new()), &r, true)
            .expect("write")
            .into_inner();
        (r, bytes)
    })
}

/// (topic, log time, payload) of every message.
fn messages(bytes: &[u8]) -> Vec<(String, u64, Value)> {
    mcap::MessageStream::new(bytes)
        .expect("mcap")
        .map(|m| {
            let m = m.expect("message");
            let v = serde_json::from_slice(&m.data).expect("JSON payload");
            (m.channel.topic.clone(), m.log_time, v)
        })
        .collect()
}

fn vendored(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/schemas/foxglove/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_scene_channels_carry_foxgloves_published_schemas() {
    let (_, bytes) = shared();
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let want = [
        (scene3d::TF_TOPIC, "foxglove.FrameTransforms"),
        (scene3d::TF_STATIC_TOPIC, "foxglove.FrameTransforms"),
        (scene3d::PARTS_TOPIC, "foxglove.SceneUpdate"),
        (scene3d::MACHINES_TOPIC, "foxglove.SceneUpdate"),
        (scene3d::CONTACTS_TOPIC, "foxglove.SceneUpdate"),
    ];
    for (topic, schema) in want {
        let c = summary
            .channels
            .values()
            .find(|c| c.topic == topic)
            .unwrap_or_else(|| panic!("no channel {topic}"));
        let s = c.schema.as_ref().unwrap();
        assert_eq!(s.name, schema);
        assert_eq!(s.encoding, "jsonschema");
        assert_eq!(c.message_encoding, "json");
        assert_eq!(*s.data, vendored(&schema["foxglove.".len()..]), "{topic}");
        let title: Value = serde_json::from_slice(&s.data).unwrap();
        assert_eq!(title["title"], schema);
    }
}

#[test]
fn without_the_scene_there_are_no_scene_channels() {
    let (r, _) = shared();
    let bytes = mcap_out::write(Cursor::new(Vec::new()), r, false)
        .unwrap()
        .into_inner();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(
        summary
            .channels
            .values()
            .all(|c| c.topic != scene3d::TF_TOPIC && !c.topic.starts_with("/scene"))
    );
}

#[test]
fn every_message_validates_against_its_channels_schema() {
    let (r, bytes) = shared();
    // One transform a tick of the run (it may end before the cap), the scene every few.
    let ticks = u32::try_from(r.recorder.ticks.len()).expect("ticks");
    assert!(
        ticks > 3000,
        "the run is the whole reference assembly ({ticks} ticks)"
    );
    let mut validators: BTreeMap<u16, jsonschema::Validator> = BTreeMap::new();
    let mut per_topic: BTreeMap<String, usize> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let v = validators.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            let schema: Value = serde_json::from_slice(&s.data).unwrap();
            jsonschema::validator_for(&schema).expect("a valid JSON schema")
        });
        let msg: Value = serde_json::from_slice(&m.data).unwrap();
        if let Err(e) = v.validate(&msg) {
            panic!(
                "message {} on {}: {e} at {}",
                m.sequence,
                m.channel.topic,
                e.instance_path()
            );
        }
        *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
    }
    assert_eq!(per_topic[scene3d::TF_TOPIC], ticks as usize);
    assert_eq!(per_topic[scene3d::TF_STATIC_TOPIC], 1);
    assert_eq!(per_topic[scene3d::PARTS_TOPIC], 1);
    let sampled = ticks.div_ceil(SCENE_PERIOD_TICKS) as usize;
    assert_eq!(per_topic[scene3d::MACHINES_TOPIC], sampled);
    assert_eq!(per_topic[scene3d::CONTACTS_TOPIC], sampled);
}

#[test]
fn the_schemas_are_strict_enough_to_catch_a_malformed_message() {
    let schema: Value = serde_json::from_slice(&vendored("FrameTransforms")).unwrap();
    let v = jsonschema::validator_for(&schema).unwrap();
    let (_, bytes) = shared();
    let tf = messages(bytes)
        .into_iter()
        .find(|m| m.0 == scene3d::TF_TOPIC)
        .unwrap()
        .2;
    assert!(v.is_valid(&tf));
    let mut bad = tf.clone();
    bad["transforms"][0]["rotation"]
        .as_object_mut()
        .unwrap()
        .remove("w");
    assert!(!v.is_valid(&bad));
    let mut bad = tf;
    bad["transforms"][0]["timestamp"]["nsec"] = Value::from(1_000_000_000u64);
    assert!(!v.is_valid(&bad));
}

fn iso(t: &Value) -> Isometry3<f64> {
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
    let (p, r) = (&t["translation"], &t["rotation"]);
    Isometry3::from_parts(
        Translation3::new(f(p, "x"), f(p, "y"), f(p, "z")),
        UnitQuaternion::from_quaternion(Quaternion::new(
            f(r, "w"),
            f(r, "x"),
            f(r, "y"),
            f(r, "z"),
        )),
    )
}

/// The frame `child`'s pose in `world`, composed from `/tf_static` and one `/tf` message.
fn pose_in_world(fixed: &Value, tf: &Value, child: &str) -> Isometry3<f64> {
    let all: Vec<&Value> = fixed["transforms"]
        .as_array()
        .unwrap()
        .iter()
        .chain(tf["transforms"].as_array().unwrap())
        .collect();
    let mut pose = Isometry3::identity();
    let mut frame = child.to_owned();
    while frame != scene3d::WORLD {
        let t = all
            .iter()
            .find(|t| t["child_frame_id"] == frame.as_str())
            .copied()
            .unwrap_or_else(|| panic!("no transform to {frame}"));
        pose = iso(t) * pose;
        frame = t["parent_frame_id"].as_str().unwrap().to_owned();
    }
    pose
}

fn same_pose(a: &Isometry3<f64>, b: &Isometry3<f64>, what: &str) {
    let dt = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    assert!(dt <= 1e-12 && dr <= 1e-12, "{what}: {dt} m, {dr} rad");
}

fn point(v: &Value) -> Point3<f64> {
    Point3::new(
        v["x"].as_f64().unwrap(),
        v["y"].as_f64().unwrap(),
        v["z"].as_f64().unwrap(),
    )
}

/// The line primitives of the entity `id` of a SceneUpdate, as point pairs.
fn segments(update: &Value, id: &str, line: usize) -> Vec<(Point3<f64>, Point3<f64>)> {
    let e = update["entities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["id"] == id)
        .unwrap();
    let pts: Vec<Point3<f64>> = e["lines"][line]["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(point)
        .collect();
    pts.chunks(2).map(|c| (c[0], c[1])).collect()
}

#[test]
fn the_scene_shows_the_plants_poses_legs_and_contacts() {
    let (r, bytes) = shared();
    let msgs = messages(bytes);
    let by_topic = |topic: &str| -> Vec<&(String, u64, Value)> {
        msgs.iter().filter(|m| m.0 == topic).collect()
    };
    let fixed = &by_topic(scene3d::TF_STATIC_TOPIC)[0].2;
    let (tf, machines, contacts) = (
        by_topic(scene3d::TF_TOPIC),
        by_topic(scene3d::MACHINES_TOPIC),
        by_topic(scene3d::CONTACTS_TOPIC),
    );
    let mut plant: Plant = scenario_bridge::plant(&Scenario::reference()).unwrap();
    let period_ns = u64::from(r.period_us) * 1000;
    let (mut sampled, mut with_contacts) = (0, 0);
    for (k, rec) in r.recorder.ticks.iter().enumerate() {
        plant.step(&rec.cmd);
        assert_eq!(
            plant.digest(),
            r.recorder.plant_digests[k],
            "replay left the run"
        );
        let (time, msg) = (tf[k].1, &tf[k].2);
        assert_eq!(time, (u64::from(rec.tick) + 1) * period_ns);
        let (peg, hole) = plant.part_poses();
        same_pose(&pose_in_world(fixed, msg, scene3d::PEG), &peg, "peg");
        same_pose(&pose_in_world(fixed, msg, scene3d::HOLE), &hole, "hole");
        let sk = plant.skeleton();
        same_pose(
            &pose_in_world(fixed, msg, scene3d::RCC_BASE),
            &sk.rcc.base,
            "base",
        );
        same_pose(
            &pose_in_world(fixed, msg, scene3d::CPU_PLATFORM),
            &sk.cpu.platform,
            "wrist",
        );
        if !rec.tick.is_multiple_of(SCENE_PERIOD_TICKS) {
            continue;
        }
        let i = (rec.tick / SCENE_PERIOD_TICKS) as usize;
        assert_eq!(machines[i].1, time);
        let o = plant.observe();
        for (j, (a, b)) in segments(&machines[i].2, "rcc/legs", 0).iter().enumerate() {
            assert!(
                ((b - a).norm() - o.rcc_lengths[j]).abs() <= 1e-12,
                "limb {j}"
            );
        }
        for (j, (a, b)) in segments(&machines[i].2, "cpu/legs", 0).iter().enumerate() {
            assert!(
                ((b - a).norm() - o.cpu_slides[j]).abs() <= 1e-12,
                "slide {j}"
            );
        }
        // One sphere per contact at its point, one arrow per contact with a force, along it.
        let e = &contacts[i].2["entities"][0];
        assert_eq!(e["frame_id"], scene3d::HOLE);
        let spheres = e["spheres"].as_array().unwrap();
        let arrows = e["arrows"].as_array().unwrap();
        let want: Vec<_> = plant.contacts().collect();
        let pushing: Vec<_> = want.iter().filter(|c| c.force.norm() > 1e-9).collect();
        assert_eq!(spheres.len(), want.len());
        assert_eq!(arrows.len(), pushing.len());
        for (s, c) in spheres.iter().zip(&want) {
            assert!((point(&s["pose"]["position"]).coords - c.point).norm() <= 1e-15);
        }
        for (a, c) in arrows.iter().zip(pushing) {
            assert!((point(&a["pose"]["position"]).coords - c.point).norm() <= 1e-15);
            let q = iso(&serde_json::json!({
                "translation": a["pose"]["position"], "rotation": a["pose"]["orientation"]}));
            let len = a["shaft_length"].as_f64().unwrap() + a["head_length"].as_f64().unwrap();
            let drawn = q.rotation * Vector3::x() * (len / FORCE_SCALE_M_PER_N);
            assert!((drawn - c.force).norm() <= 1e-9 * c.force.norm().max(1.0));
        }
        sampled += 1;
        with_contacts += usize::from(!want.is_empty());
    }
    // Contacts touch ≈ 160 of the reference run's ≈ 3 900 ticks, ≈ 9 of them on a scene tick
    // (every 10th): enough to check the markers against the plant.
    assert!(
        sampled > 350 && with_contacts >= 5,
        "{sampled} {with_contacts}"
    );
}
