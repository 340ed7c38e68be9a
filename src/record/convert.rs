//! nalgebra / scene types → foxglove message types.

use crate::model::Geometry;
use crate::scene::SceneObject;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, ModelPrimitive, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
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
pub fn entity(object: &SceneObject, t: f64) -> SceneEntity {
    let mut e = SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: "world".into(),
        id: object.id.clone(),
        ..Default::default()
    };
    add_shape(&mut e, &object.pose, &object.geometry, object.rgba);
    e
}

/// Adds `geometry` at `at` (in the entity's frame) to `e`: a box, sphere or cylinder
/// primitive (a capsule as its cylinder and two spheres), a mesh as a `ModelPrimitive`
/// carrying its binary STL (nothing for a mesh whose triangles were not read).
pub fn add_shape(e: &mut SceneEntity, at: &Isometry3<f64>, geometry: &Geometry, rgba: [f32; 4]) {
    let (p, c) = (Some(pose(at)), Some(color(rgba)));
    let sphere = |centre: &Isometry3<f64>, radius: f64| {
        let d = 2.0 * radius;
        SpherePrimitive { pose: Some(pose(centre)), size: Some(Vector3 { x: d, y: d, z: d }), color: c }
    };
    match geometry {
        Geometry::Box { half_extents: h } => {
            e.cubes.push(CubePrimitive { pose: p, size: Some(vector(&(h * 2.0))), color: c })
        }
        Geometry::Sphere { radius } => e.spheres.push(sphere(at, *radius)),
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
            let d = 2.0 * radius;
            e.cylinders.push(CylinderPrimitive {
                pose: p,
                size: Some(Vector3 { x: d, y: d, z: *length }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: c,
            });
            if let Geometry::Capsule { .. } = geometry {
                for end in [-0.5, 0.5] {
                    e.spheres.push(sphere(&(at * nalgebra::Translation3::new(0.0, 0.0, end * length)), *radius));
                }
            }
        }
        Geometry::Mesh { mesh: Some(mesh), .. } => e.models.push(ModelPrimitive {
            pose: p,
            scale: Some(Vector3 { x: 1.0, y: 1.0, z: 1.0 }),
            color: c,
            override_color: true,
            url: String::new(),
            media_type: "model/stl".into(),
            data: mesh.stl(),
        }),
        Geometry::Mesh { mesh: None, .. } => {}
    }
}

/// The robot's visuals as one entity per link that has any (id and frame the link's
/// name, locked to that frame, so `/tf` moves it), at t = 0.
pub fn robot_update(model: &crate::RobotModel) -> SceneUpdate {
    let entities = model
        .links()
        .iter()
        .filter(|link| !link.visuals.is_empty())
        .map(|link| {
            let mut e = SceneEntity {
                timestamp: Some(timestamp(0.0)),
                frame_id: link.name.clone(),
                id: link.name.clone(),
                frame_locked: true,
                ..Default::default()
            };
            for v in &link.visuals {
                add_shape(&mut e, &v.origin, &v.geometry, v.rgba);
            }
            e
        })
        .collect();
    SceneUpdate { deletions: vec![], entities }
}
