//! The 3-D scene of `trajectory.mcap`, for Foxglove's 3-D panel: the true poses as frame
//! transforms and both machines, the parts and the contacts as scene entities, from the run's
//! [`MachineGeometry`] and its per-tick configuration ([`SceneLog`]).
//!
//! Channels (Foxglove's published schemas, `cell/schemas/foxglove/`):
//! - `/tf_static` (`foxglove.FrameTransforms`), once at t = 0, and `/tf`, every tick: the frame
//!   tree `world` → `rcc_base` → `rcc_platform` → `peg` and `world` → `cpu_base` →
//!   `cpu_platform` → `hole`, the true poses (calibration and grasp errors included). The four
//!   transforms that never change are in `/tf_static`, the two that move (the platform's
//!   translation, the wrist's rotation) in `/tf`.
//! - `/scene/parts` (`foxglove.SceneUpdate`), once at t = 0: what is fixed in a moving frame and
//!   follows it (frame-locked): the base and platform triangles, the peg and the hole part
//!   (meshes of the contact model's profiles, chamfers included).
//! - `/scene/machines`, every [`SCENE_PERIOD_TICKS`] ticks: the legs as they extend (3-RCC limbs
//!   and the platform-side slides; the wrist's slides and legs), in W, and the phase as a label.
//! - `/scene/contacts`, on the same ticks: each contact point and the force on the peg there (an
//!   arrow, [`FORCE_SCALE_M_PER_N`]), in the hole frame, coloured by phase; no primitives when
//!   there is no contact.
//!
//! Each topic's every message is complete for that topic (entities are replaced by id), so
//! playback from any point shows the whole scene.

use super::foxglove::*;
use super::palette::{self, Rgb};
use super::parts;
use crate::recorder::{SceneLog, SceneTick};
use crate::timeline::{CellPhase, Timeline};
use host_plant::MachineGeometry;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3 as V3};

pub const TF_TOPIC: &str = "/tf";
pub const TF_STATIC_TOPIC: &str = "/tf_static";
pub const PARTS_TOPIC: &str = "/scene/parts";
pub const MACHINES_TOPIC: &str = "/scene/machines";
pub const CONTACTS_TOPIC: &str = "/scene/contacts";

/// The machines and contacts are drawn at 100 Hz (a viewer draws at most 60 frames per second;
/// the poses are in `/tf` at every tick, the forces in `/plant/state`).
pub const SCENE_PERIOD_TICKS: u32 = 10;

/// Force arrows: length per newton \[m/N\].
pub const FORCE_SCALE_M_PER_N: f64 = 1e-3;

/// Frame names.
pub const WORLD: &str = "world";
pub const RCC_BASE: &str = "rcc_base";
pub const RCC_PLATFORM: &str = "rcc_platform";
pub const PEG: &str = "peg";
pub const CPU_BASE: &str = "cpu_base";
pub const CPU_PLATFORM: &str = "cpu_platform";
pub const HOLE: &str = "hole";

/// Segments around a part's axis in its mesh.
const MESH_STEPS: usize = 48;

/// The platform position and wrist orientation of a recorded tick.
pub fn configuration(t: &SceneTick) -> (V3<f64>, UnitQuaternion<f64>) {
    let q = nalgebra::Quaternion::new(t.q[3], t.q[0], t.q[1], t.q[2]);
    (V3::from(t.p), UnitQuaternion::new_unchecked(q))
}

/// The scene of one run.
pub struct Scene<'a> {
    pub geometry: &'a MachineGeometry,
    pub log: &'a SceneLog,
    pub timeline: &'a Timeline,
}

fn transform(
    timestamp: Time,
    parent: &'static str,
    child: &'static str,
    iso: &Isometry3<f64>,
) -> FrameTransform {
    FrameTransform {
        timestamp,
        parent_frame_id: parent,
        child_frame_id: child,
        translation: iso.translation.vector.into(),
        rotation: iso.rotation.into(),
    }
}

fn line(kind: u8, thickness: f64, points: Vec<Vector3>, color: Rgb) -> LinePrimitive {
    LinePrimitive {
        kind,
        pose: Pose::IDENTITY,
        thickness,
        scale_invariant: false,
        points,
        color: Color::rgb(color, 1.0),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn triangle(corners: [V3<f64>; 3], color: Rgb, alpha: f64) -> TriangleListPrimitive {
    TriangleListPrimitive {
        pose: Pose::IDENTITY,
        points: corners.map(Vector3::from).to_vec(),
        color: Color::rgb(color, alpha),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// A flat triangle with its outline.
fn plate(
    stamp: Time,
    frame: &'static str,
    id: &'static str,
    c: [V3<f64>; 3],
    color: Rgb,
) -> SceneEntity {
    let mut e = SceneEntity::new(stamp, frame, id);
    e.triangles.push(triangle(c, color, 0.35));
    e.lines
        .push(line(LINE_LOOP, 0.004, c.map(Vector3::from).to_vec(), color));
    e
}

fn mesh(meridian: &[[f64; 2]], color: Rgb) -> TriangleListPrimitive {
    let (points, indices) = parts::revolve(meridian, MESH_STEPS);
    TriangleListPrimitive {
        pose: Pose::IDENTITY,
        points: points
            .into_iter()
            .map(|[x, y, z]| Vector3 { x, y, z })
            .collect(),
        color: Color::rgb(color, 1.0),
        colors: Vec::new(),
        indices,
    }
}

/// The phase's colour and label at a tick.
fn phase_style(timeline: &Timeline, tick: u32) -> (Rgb, &'static str) {
    match timeline.phase_at(tick) {
        Some(p) => (palette::phase(p), p.label()),
        None => (palette::phase(CellPhase::Setup), ""),
    }
}

impl Scene<'_> {
    /// `/tf_static`: the transforms that never change.
    pub fn fixed_transforms(&self) -> FrameTransforms {
        let w = &self.geometry.world;
        let s = Time::ZERO;
        FrameTransforms {
            transforms: vec![
                transform(s, WORLD, RCC_BASE, &w.rcc_base),
                transform(s, RCC_PLATFORM, PEG, &w.peg_in_platform),
                transform(s, WORLD, CPU_BASE, &w.cpu_base),
                transform(s, CPU_PLATFORM, HOLE, &w.hole_in_platform),
            ],
        }
    }

    /// `/tf` after tick `t`: the platform's translation and the wrist's rotation.
    pub fn transforms(&self, t: &SceneTick, time_ns: u64) -> FrameTransforms {
        let (p, q) = configuration(t);
        let s = Time::from_ns(time_ns);
        let platform = Isometry3::from_parts(Translation3::from(p), UnitQuaternion::identity());
        let wrist = Isometry3::from_parts(Translation3::identity(), q);
        FrameTransforms {
            transforms: vec![
                transform(s, RCC_BASE, RCC_PLATFORM, &platform),
                transform(s, CPU_BASE, CPU_PLATFORM, &wrist),
            ],
        }
    }

    /// `/scene/parts`: everything rigid in a frame, at t = 0.
    pub fn parts(&self) -> SceneUpdate {
        let g = self.geometry;
        let s = Time::ZERO;
        let (a, b) = (g.rcc.e + g.rcc.b, g.rcc.b);
        let r = g.rcc.r;
        let d = g.cpu.d;
        // The wrist's U joints in its platform frame: d·b_i with b₁ = −v, b₂ = −w, b₃ = −u.
        let u_joints = [
            V3::new(0.0, -d, 0.0),
            V3::new(0.0, 0.0, -d),
            V3::new(-d, 0.0, 0.0),
        ];
        let mut peg = SceneEntity::new(s, PEG, "peg");
        peg.triangles
            .push(mesh(&parts::peg_meridian(&g.parts.peg.solid), palette::PEG));
        let mut hole = SceneEntity::new(s, HOLE, "hole_part");
        hole.triangles.push(mesh(
            &parts::hole_meridian(&g.parts.hole.solid),
            palette::STEEL,
        ));
        SceneUpdate {
            deletions: Vec::new(),
            entities: vec![
                plate(
                    s,
                    RCC_BASE,
                    "rcc/base",
                    r.map(|ri| ri * (-2.0 * a)),
                    palette::RCC,
                ),
                plate(
                    s,
                    RCC_PLATFORM,
                    "rcc/platform",
                    r.map(|ri| ri * (-2.0 * b)),
                    palette::RCC,
                ),
                plate(s, CPU_PLATFORM, "cpu/platform", u_joints, palette::CPU),
                peg,
                hole,
            ],
        }
    }

    /// `/scene/machines` after tick `t`: the legs, and the phase.
    pub fn machines(&self, t: &SceneTick, time_ns: u64) -> SceneUpdate {
        let (p, q) = configuration(t);
        let sk = self.geometry.at(&p, &q);
        let s = Time::from_ns(time_ns);
        let pts = |pairs: &mut dyn Iterator<Item = (Point3<f64>, Point3<f64>)>| {
            pairs
                .flat_map(|(a, b)| [a.into(), b.into()])
                .collect::<Vec<Vector3>>()
        };
        let mut rcc = SceneEntity::new(s, WORLD, "rcc/legs");
        let (r, c) = (&sk.rcc, &sk.cpu);
        rcc.lines.push(line(
            LINE_LIST,
            0.012,
            pts(&mut (0..3).map(|i| (r.r_joints[i], r.limb_ends[i]))),
            palette::RCC,
        ));
        rcc.lines.push(line(
            LINE_LIST,
            0.005,
            pts(&mut (0..3).map(|i| (r.limb_ends[i], r.platform_joints[i]))),
            palette::RCC,
        ));
        let mut cpu = SceneEntity::new(s, WORLD, "cpu/legs");
        cpu.lines.push(line(
            LINE_LIST,
            0.010,
            pts(&mut (0..3).map(|i| (c.drives[i], c.carriages[i]))),
            palette::CPU,
        ));
        cpu.lines.push(line(
            LINE_LIST,
            0.005,
            pts(&mut (0..3).map(|i| (c.carriages[i], c.u_joints[i]))),
            palette::CPU,
        ));
        let (color, label) = phase_style(self.timeline, t.tick);
        let mut text = SceneEntity::new(s, WORLD, "phase");
        text.texts.push(TextPrimitive {
            pose: Pose {
                position: (r.base.translation.vector * 0.5 + V3::new(0.12, 0.0, 0.0)).into(),
                ..Pose::IDENTITY
            },
            billboard: true,
            font_size: 18.0,
            scale_invariant: true,
            color: Color::rgb(color, 1.0),
            text: format!("{label}  t = {:.3} s", time_ns as f64 * 1e-9),
        });
        SceneUpdate {
            deletions: Vec::new(),
            entities: vec![rcc, cpu, text],
        }
    }

    /// `/scene/contacts` after tick `t`: points and forces on the peg, coloured by phase.
    pub fn contacts(&self, t: &SceneTick, time_ns: u64) -> SceneUpdate {
        let s = Time::from_ns(time_ns);
        let (color, label) = phase_style(self.timeline, t.tick);
        let mut e = SceneEntity::new(s, HOLE, "contacts");
        e.metadata.push(KeyValuePair {
            key: "phase".to_owned(),
            value: label.to_owned(),
        });
        e.metadata.push(KeyValuePair {
            key: "arrows".to_owned(),
            value: format!(
                "force on the peg at each contact, {} mm per N",
                FORCE_SCALE_M_PER_N * 1e3
            ),
        });
        for c in self.log.contacts_of(t) {
            let at = V3::from(c.point);
            e.spheres.push(SpherePrimitive {
                pose: Pose {
                    position: at.into(),
                    ..Pose::IDENTITY
                },
                size: Vector3 {
                    x: 1.5e-3,
                    y: 1.5e-3,
                    z: 1.5e-3,
                },
                color: Color::rgb(color, 1.0),
            });
            let f = V3::from(c.force);
            let n = f.norm();
            if n > 1e-9 {
                let length = n * FORCE_SCALE_M_PER_N;
                let head = (0.25 * length).min(4e-3);
                let turn = UnitQuaternion::rotation_between(&V3::x(), &f).unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&V3::z_axis(), std::f64::consts::PI)
                });
                e.arrows.push(ArrowPrimitive {
                    pose: Pose {
                        position: at.into(),
                        orientation: turn.into(),
                    },
                    shaft_length: length - head,
                    shaft_diameter: 0.6e-3,
                    head_length: head,
                    head_diameter: 1.6e-3,
                    color: Color::rgb(color, 1.0),
                });
            }
        }
        SceneUpdate {
            deletions: Vec::new(),
            entities: vec![e],
        }
    }
}
