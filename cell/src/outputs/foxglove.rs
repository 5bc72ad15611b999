//! Foxglove's `foxglove.FrameTransforms` and `foxglove.SceneUpdate` as serde types, field for
//! field after the published JSON schemas vendored in `cell/schemas/foxglove/` (which the MCAP
//! file carries as these channels' schemas; the tests validate every message against them).
//! Enums are integers there (`LineType`), times `{sec, nsec}`; every field the schemas require is
//! written, empty arrays included.

use nalgebra::{Isometry3, Point3 as NPoint3, UnitQuaternion, Vector3 as NVector3};
use serde::Serialize;

/// `foxglove.FrameTransforms`' published schema.
pub const FRAME_TRANSFORMS_SCHEMA: &[u8] =
    include_bytes!("../../schemas/foxglove/FrameTransforms.json");
/// `foxglove.SceneUpdate`'s published schema.
pub const SCENE_UPDATE_SCHEMA: &[u8] = include_bytes!("../../schemas/foxglove/SceneUpdate.json");

/// A time or a duration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    pub const ZERO: Time = Time { sec: 0, nsec: 0 };

    pub fn from_ns(ns: u64) -> Time {
        Time {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<NVector3<f64>> for Vector3 {
    fn from(v: NVector3<f64>) -> Self {
        Vector3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<NPoint3<f64>> for Vector3 {
    fn from(p: NPoint3<f64>) -> Self {
        p.coords.into()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl From<UnitQuaternion<f64>> for Quaternion {
    fn from(q: UnitQuaternion<f64>) -> Self {
        let c = q.coords;
        Quaternion {
            x: c.x,
            y: c.y,
            z: c.z,
            w: c.w,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        position: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
    };
}

impl From<Isometry3<f64>> for Pose {
    fn from(i: Isometry3<f64>) -> Self {
        Pose {
            position: i.translation.vector.into(),
            orientation: i.rotation.into(),
        }
    }
}

/// RGBA in \[0, 1\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

impl Color {
    pub fn rgb(rgb: (u8, u8, u8), a: f64) -> Color {
        let c = |v: u8| f64::from(v) / 255.0;
        Color {
            r: c(rgb.0),
            g: c(rgb.1),
            b: c(rgb.2),
            a,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransform {
    pub timestamp: Time,
    pub parent_frame_id: &'static str,
    pub child_frame_id: &'static str,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransforms {
    pub transforms: Vec<FrameTransform>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneUpdate {
    pub deletions: Vec<SceneEntityDeletion>,
    pub entities: Vec<SceneEntity>,
}

/// Never written (entities are replaced by id), but part of the message.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntityDeletion {
    pub timestamp: Time,
    /// 0 = MATCHING_ID, 1 = ALL
    #[serde(rename = "type")]
    pub kind: u8,
    pub id: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValuePair {
    pub key: String,
    pub value: String,
}

/// A primitive kind the cell does not use (cubes, models): always an empty array.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Unused {}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    pub timestamp: Time,
    pub frame_id: &'static str,
    pub id: &'static str,
    /// Zero: until replaced.
    pub lifetime: Time,
    pub frame_locked: bool,
    pub metadata: Vec<KeyValuePair>,
    pub arrows: Vec<ArrowPrimitive>,
    pub cubes: Vec<Unused>,
    pub spheres: Vec<SpherePrimitive>,
    pub cylinders: Vec<CylinderPrimitive>,
    pub lines: Vec<LinePrimitive>,
    pub triangles: Vec<TriangleListPrimitive>,
    pub texts: Vec<TextPrimitive>,
    pub models: Vec<Unused>,
}

impl SceneEntity {
    /// An entity with no primitives yet, shown until replaced.
    pub fn new(timestamp: Time, frame_id: &'static str, id: &'static str) -> SceneEntity {
        SceneEntity {
            timestamp,
            frame_id,
            id,
            lifetime: Time::ZERO,
            frame_locked: true,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// Identity orientation points along +x; the length is shaft + head.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    pub pose: Pose,
    pub shaft_length: f64,
    pub shaft_diameter: f64,
    pub head_length: f64,
    pub head_diameter: f64,
    pub color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpherePrimitive {
    pub pose: Pose,
    /// Diameters along x, y, z.
    pub size: Vector3,
    pub color: Color,
}

/// Centred on its pose, flat faces ⟂ z; size x, y diameters, z height.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CylinderPrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub bottom_scale: f64,
    pub top_scale: f64,
    pub color: Color,
}

/// `LineType`: 0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST.
pub const LINE_LOOP: u8 = 1;
pub const LINE_LIST: u8 = 2;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    #[serde(rename = "type")]
    pub kind: u8,
    pub pose: Pose,
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: Vec<Vector3>,
    pub color: Color,
    pub colors: Vec<Color>,
    pub indices: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TriangleListPrimitive {
    pub pose: Pose,
    pub points: Vec<Vector3>,
    pub color: Color,
    pub colors: Vec<Color>,
    pub indices: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextPrimitive {
    pub pose: Pose,
    pub billboard: bool,
    pub font_size: f64,
    pub scale_invariant: bool,
    pub color: Color,
    pub text: String,
}
