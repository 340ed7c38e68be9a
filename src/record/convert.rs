//! nalgebra / scene types → foxglove message types.

use crate::model::Geometry;
use crate::scene::SceneObject;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, Pose, Quaternion, SceneEntity, SpherePrimitive, Timestamp, Vector3,
};
use nalgebra::{Isometry3, UnitQuaternion};

/// Simulated time (s, ≥ 0) → nanoseconds for MCAP log times.
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// Simulated time (s) → protobuf timestamp.
pub fn timestamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A vector (m).
pub fn vector(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 { x: v.x, y: v.y, z: v.z }
}

/// A unit quaternion.
pub fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }
}

/// A pose.
pub fn pose(iso: &Isometry3<f64>) -> Pose {
    Pose { position: Some(vector(&iso.translation.vector)), orientation: Some(quaternion(&iso.rotation)) }
}

/// A colour, 0–1 each.
pub fn color(rgba: [f32; 4]) -> Color {
    Color { r: rgba[0] as f64, g: rgba[1] as f64, b: rgba[2] as f64, a: rgba[3] as f64 }
}

/// A scene object as a foxglove scene entity in the `world` frame, with a stable id.
/// A mesh is drawn as nothing yet (no task makes one; the viewers do not show meshes).
pub fn entity(object: &SceneObject, t: f64) -> SceneEntity {
    let mut e = SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: "world".into(),
        id: object.id.clone(),
        ..Default::default()
    };
    let p = Some(pose(&object.pose));
    let c = Some(color(object.rgba));
    match object.geometry {
        Geometry::Box { half_extents: h } => {
            e.cubes.push(CubePrimitive { pose: p, size: Some(vector(&(h * 2.0))), color: c })
        }
        Geometry::Sphere { radius } => {
            let d = 2.0 * radius;
            e.spheres.push(SpherePrimitive { pose: p, size: Some(Vector3 { x: d, y: d, z: d }), color: c })
        }
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
            let d = 2.0 * radius;
            e.cylinders.push(CylinderPrimitive {
                pose: p,
                size: Some(Vector3 { x: d, y: d, z: length }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: c,
            })
        }
        Geometry::Mesh { .. } => {}
    }
    e
}

/// ROS 2 `std_msgs/msg/String` in little-endian CDR: encapsulation header
/// `00 01 00 00`, u32 length including the NUL, the bytes, NUL.
pub fn cdr_string(s: &str) -> Vec<u8> {
    let mut v = Vec::with_capacity(9 + s.len());
    v.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    v.extend_from_slice(&(s.len() as u32 + 1).to_le_bytes());
    v.extend_from_slice(s.as_bytes());
    v.push(0);
    v
}
